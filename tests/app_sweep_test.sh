#!/usr/bin/env bash
# perch_sweep --study=turbulence and --study=robustness end to end: the levels and points
# files and summaries, and bad input
# exiting non-zero with a message naming the problem and leaving no summary.json.
set -u
generate=$1
sweep=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
app=$sweep
forbidden=summary.json
# shellcheck source=app_check.sh
source "$(dirname "$0")/app_check.sh"
"$generate" --out_dir="$tmp/gen" --minloglevel=1 >/dev/null 2>&1 || { echo "FAIL: perch_generate"; exit 1; }
ref=$tmp/gen/reference.csv

check turbulence 0 "turbulence study: 8 levels" -- --study=turbulence --reference="$ref" --runs=1
s=$tmp/turbulence/summary.json
for key in '"study": "turbulence"' '"levels"' '"met_ci95"' '"clip": null' '"runs_per_level": 1'; do
  grep -q -- "$key" "$s" || { echo "FAIL turbulence: no $key in summary.json"; fail=1; }
done
[ "$(wc -l < "$tmp/turbulence/levels.csv")" = 9 ] || { echo "FAIL turbulence: levels.csv rows"; fail=1; }
head -1 "$tmp/turbulence/levels.csv" | grep -q '^noise_std,clip,runs,tracked,met,met_fraction' ||
  { echo "FAIL turbulence: levels.csv header"; fail=1; }

check robustness 0 "robustness study: 6 points" -- --study=robustness --reference="$ref" \
  --runs=1 --factors=sensor_noise
s=$tmp/robustness/summary.json
for key in '"study": "robustness"' '"points"' '"landed_ci95"' '"missed"' '"replanning": true'; do
  grep -q -- "$key" "$s" || { echo "FAIL robustness: no $key in summary.json"; fail=1; }
done
[ "$(wc -l < "$tmp/robustness/points.csv")" = 7 ] || { echo "FAIL robustness: points.csv rows"; fail=1; }
head -1 "$tmp/robustness/points.csv" | grep -q '^factor,value,replanning,runs,landed,aborted,missed' ||
  { echo "FAIL robustness: points.csv header"; fail=1; }
check bad_factor 2 "factors: no point has any of 'lifts'" -- --study=robustness \
  --reference="$ref" --runs=1 --factors=lifts
check bad_tf_range 2 "replan_tf_range" -- --study=robustness --reference="$ref" --runs=1 \
  --replan_tf_range=60,15

check bad_study 2 "expected wind, start, turbulence or robustness" -- --study=gusts
check zero_runs 2 "runs: must be at least 1" -- --study=turbulence --reference="$ref" --runs=0
check no_reference 2 "cannot open" -- --study=turbulence --reference="$tmp/absent.csv"
echo "app test: $passed passed, $failed failed"
exit $fail
