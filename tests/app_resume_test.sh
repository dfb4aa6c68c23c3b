#!/usr/bin/env bash
# Interrupted studies resume to the results of an uninterrupted one: perch_track killed
# with SIGKILL mid-way, then --resume; perch_track stopped with SIGINT (a summary marked
# partial, exit 130), then --resume; perch_sweep's start grid killed and resumed. The
# summaries are compared field by field, wall-clock timings left out (two uninterrupted
# runs differ in those too).
set -u
generate=$1
track=$2
sweep=$3
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL $1"; fail=1; failed=$((failed + 1)); }
py=/usr/bin/python3
[ -x "$py" ] || py=python3

"$generate" --out_dir="$tmp/gen" --minloglevel=1 >/dev/null 2>&1 || { echo "FAIL: perch_generate"; exit 1; }
ref=$tmp/gen/reference.csv
runs=40
common=(--reference="$ref" --runs=$runs --minloglevel=1)

# Starts "$@" in the background and kills it with signal $1 once $2 files match $3.
interrupt() {
  local sig=$1 want=$2 pattern=$3
  shift 3
  "$@" >"$tmp/bg.log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 600); do
    local n
    n=$(compgen -G "$pattern" | wc -l)
    [ "$n" -ge "$want" ] && break
    sleep 0.05
  done
  kill -"$sig" $pid 2>/dev/null
  { wait $pid; } 2>/dev/null
  return $?
}

# Same summaries but the wall-clock fields.
same() { "$py" "$root/tests/same_study.py" --summary "$1" "$2"; }

"$track" "${common[@]}" --threads=2 --out_dir="$tmp/full" >/dev/null 2>&1 || bad "uninterrupted run"

# SIGKILL mid-way, then --resume.
interrupt KILL 6 "$tmp/killed/run_*.json" "$track" "${common[@]}" --threads=1 --out_dir="$tmp/killed"
done_runs=$(compgen -G "$tmp/killed/run_*.json" | wc -l)
if [ -e "$tmp/killed/summary.json" ] || [ "$done_runs" -ge $runs ]; then
  bad "sigkill: the study was not interrupted mid-way ($done_runs runs)"
else
  ok
fi
: > "$tmp/killed/run_039.json"  # a truncated record is recomputed, not trusted
"$track" "${common[@]}" --threads=2 --out_dir="$tmp/killed" --resume >"$tmp/resume.log" 2>&1 ||
  bad "sigkill: --resume exit $?"
same "$tmp/full/summary.json" "$tmp/killed/summary.json" && ok || bad "sigkill: resumed summary differs"
cmp -s "$tmp/full/run_005.csv" "$tmp/killed/run_005.csv" ||
  "$py" -c "
import csv,sys
a=[r[:-2] for r in csv.reader(open('$tmp/full/run_005.csv'))]
b=[r[:-2] for r in csv.reader(open('$tmp/killed/run_005.csv'))]
sys.exit(a!=b)" && ok || bad "sigkill: run_005.csv differs beyond solve times"

# SIGINT: stops after the runs in flight, summary marked partial, exit 130.
interrupt INT 4 "$tmp/stopped/run_*.json" "$track" "${common[@]}" --threads=1 --out_dir="$tmp/stopped"
rc=$?
[ $rc = 130 ] && ok || bad "sigint: exit $rc, expected 130"
grep -q '"partial": true' "$tmp/stopped/summary.json" 2>/dev/null && ok || bad "sigint: no partial summary"
grep -q "interrupted after" "$tmp/bg.log" && ok || bad "sigint: no message"
"$track" "${common[@]}" --threads=2 --out_dir="$tmp/stopped" --resume >/dev/null 2>&1 || bad "sigint: --resume"
same "$tmp/full/summary.json" "$tmp/stopped/summary.json" && ok || bad "sigint: resumed summary differs"
grep -q '"partial": false' "$tmp/stopped/summary.json" && ok || bad "sigint: resumed summary still partial"

# perch_sweep: a 3 x 3 start grid killed after two solves, resumed.
grid=(--study=start --x_lo=-284 --x_hi=-280 --z_lo=-204 --z_hi=-200 --minloglevel=1)
"$sweep" "${grid[@]}" --out_dir="$tmp/sweep_full" >/dev/null 2>&1 || bad "sweep: uninterrupted"
interrupt KILL 2 "$tmp/sweep_cut/solves/*.json" "$sweep" "${grid[@]}" --threads=1 --out_dir="$tmp/sweep_cut"
[ -e "$tmp/sweep_cut/summary.json" ] && bad "sweep: not interrupted" || ok
"$sweep" "${grid[@]}" --out_dir="$tmp/sweep_cut" --resume >/dev/null 2>&1 || bad "sweep: --resume"
same "$tmp/sweep_full/summary.json" "$tmp/sweep_cut/summary.json" && ok || bad "sweep: summary differs"
cut -d, -f1-7,9- "$tmp/sweep_full/study.csv" > "$tmp/a.csv"
cut -d, -f1-7,9- "$tmp/sweep_cut/study.csv" > "$tmp/b.csv"
cmp -s "$tmp/a.csv" "$tmp/b.csv" && ok || bad "sweep: study.csv differs beyond solve times"

echo "resume test: $passed passed, $failed failed"
exit $fail
