#!/usr/bin/env bash
# perch_track end to end: a short gusty study writes its files and records the NMPC settings;
# bad flags and bad reference files exit non-zero with a message naming the problem and
# leave no summary.json claiming success.
set -u
generate=$1
track=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
app=$track
forbidden=summary.json
# shellcheck source=app_check.sh
source "$(dirname "$0")/app_check.sh"
"$generate" --out_dir="$tmp/gen" --minloglevel=1 >/dev/null 2>&1 || { echo "FAIL: perch_generate"; exit 1; }
ref=$tmp/gen/reference.csv

check two_runs 0 "2 runs" -- --reference="$ref" --runs=2 --threads=2 --horizon=5 \
  --sqp_iterations=15 --kkt_tolerance=1e-6
s=$tmp/two_runs/summary.json
for key in '"runs": 2' '"horizon": 5' '"method": "sqp"' '"sqp_iterations": 15' \
  '"kkt_tolerance": 1e-06' '"time_budget_ms": null' '"p99"' '"not_converged_steps"'; do
  grep -q -- "$key" "$s" || { echo "FAIL two_runs: no $key in summary.json"; fail=1; }
done
head -1 "$tmp/two_runs/run_001.csv" | grep -q '^t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha' ||
  { echo "FAIL two_runs: run_001.csv header"; fail=1; }
head -1 "$tmp/two_runs/run_001.csv" | grep -q ',wind_us_est,wind_ws_est,wind_us_std,wind_ws_std,' ||
  { echo "FAIL two_runs: run_001.csv has no wind sigma columns"; fail=1; }
head -1 "$tmp/two_runs/run_001.csv" | grep -q ',wind_ws_std,wind_changes,x_est,' ||
  { echo "FAIL two_runs: run_001.csv has no wind_changes column"; fail=1; }

# The penalty tracker and its flags were removed (docs/nmpc.md has its last figures).
check removed_method 1 "unknown command line flag 'nmpc_method'" -- --reference="$ref" --nmpc_method=penalty
check nan_tolerance 2 "kkt_tolerance: must be a finite number" -- --reference="$ref" --kkt_tolerance=nan
check negative_horizon 2 "horizon: must not be negative" -- --reference="$ref" --horizon=-1
check zero_runs 2 "runs: must be at least 1" -- --reference="$ref" --runs=0
check negative_persistence 2 "replan_wind_persistence: must not be negative" -- \
  --reference="$ref" --replan_wind_persistence=-1
check nan_abort_margin 2 "abort_airspeed_margin: must be a finite number" -- \
  --reference="$ref" --abort_airspeed_margin=nan
check zero_change_window 2 "wind_change_detection: WINDOW must be positive" -- \
  --reference="$ref" --wind_change_detection=0,0.1
check nan_change_threshold 2 "wind_change_detection: 'nan' is not a finite number" -- \
  --reference="$ref" --wind_change_detection=2,nan
check zero_monitor_gate 2 "model_monitor: GATE must be positive" -- \
  --reference="$ref" --model_monitor=0
check negative_height_margin 2 "abort_height_margin: must not be negative" -- \
  --reference="$ref" --abort_height_margin=-0.02
check negative_mismatch_margin 2 "abort_mismatch_margin: must not be negative" -- \
  --reference="$ref" --abort_mismatch_margin=-0.1
check negative_late_decision 2 "abort_late_decision_time: must not be negative" -- \
  --reference="$ref" --abort_late_decision_time=-1
check nan_decision_time 2 "abort_decision_time: must be a finite number" -- \
  --reference="$ref" --abort_decision_time=nan
check long_monitor 2 "model_monitor: needs 1 to 3 comma-separated numbers" -- \
  --reference="$ref" --model_monitor=0.07,2,0.5,1
# A free t_f: a reference file needs its t_f given; the calm reference flown in a headwind at
# its own t_f (not the stretched one).
check free_tf_file 2 "give the reference's t_f" -- --reference="$ref" --tf=free
check calm_reference_in_headwind 0 "1 runs" -- --reference="$ref" --wind=-0.5 --tf=24 --gusts=false
cut -d, -f1-5 "$ref" > "$tmp/missing_columns.csv"
check missing_columns 2 "missing_columns.csv" -- --reference="$tmp/missing_columns.csv"
sed '5s/^\([^,]*\),[^,]*,/\1,nan,/' "$ref" > "$tmp/nan.csv"
check nan_value 2 "nan.csv" -- --reference="$tmp/nan.csv"
check no_file 2 "cannot open" -- --reference="$tmp/absent.csv"
echo "app test: $passed passed, $failed failed"
exit $fail
