#!/usr/bin/env bash
# The 121-start grid (perch_sweep --study=start, the bundled nominal scenario) lands every
# start of tests/reference/start_study.csv with no objective above it.
set -u
sweep=$1
root=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$sweep" --study=start --out_dir="$tmp/start" --minloglevel=2 >/dev/null 2>&1 ||
  { echo "FAIL: perch_sweep --study=start"; exit 1; }
python3 "$root/tests/compare_start_study.py" "$tmp/start/study.csv" \
  "$root/tests/reference/start_study.csv"
