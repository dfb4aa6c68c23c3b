#!/usr/bin/env bash
# No result lost or faked by the file system: writes that fail (a file size limit, ulimit -f,
# standing for a full disk) stop the apps with a message naming the file and leave no file
# that passes for a result; --resume then completes the study as an uninterrupted one; files
# cut short are refused on reading (a reference, naming its line) or not counted (a run of
# --resume, a shard's run in perch_merge).
#   app_disk_full_test.sh PERCH_GENERATE PERCH_TRACK PERCH_MERGE SOURCE_DIR
set -u
generate=$1 track=$2 merge=$3 root=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail=0 passed=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL $1"; fail=1; }
same() { "$py" "$root/tests/same_study.py" "$1" "$2" >/dev/null; }

# perch_generate: reference.csv (about 68 kB) past a 16 kB limit.
out=$( (ulimit -f 16; "$generate" --out_dir="$tmp/gen_full" --minloglevel=2) 2>&1)
rc=$?
[ $rc -eq 2 ] && grep -q "reference.csv: write failed" <<<"$out" && ok ||
  bad "generate: a failed write not reported (exit $rc): $out"
[ ! -e "$tmp/gen_full/reference.csv" ] && [ ! -e "$tmp/gen_full/summary.json" ] && ok ||
  bad "generate: a file left after a failed write"
ls "$tmp/gen_full"/*.tmp >/dev/null 2>&1 && bad "generate: a temporary file left" || ok

"$generate" --out_dir="$tmp/gen" --minloglevel=2 >/dev/null 2>&1 || { echo "FAIL: perch_generate"; exit 1; }
ref=$tmp/gen/reference.csv
"$track" --reference="$ref" --runs=3 --threads=1 --out_dir="$tmp/fresh" --minloglevel=2 2>/dev/null ||
  bad "track: the fresh study failed"

# perch_track: a run's CSV (about 150 kB) past a 64 kB limit.
out=$( (ulimit -f 64; "$track" --reference="$ref" --runs=3 --threads=1 --out_dir="$tmp/full" \
  --minloglevel=2) 2>&1)
rc=$?
[ $rc -eq 2 ] && grep -q "run_00[0-2].csv: write failed" <<<"$out" && ok ||
  bad "track: a failed write not reported (exit $rc): $out"
[ ! -e "$tmp/full/summary.json" ] && ok || bad "track: summary.json written after a failed write"
"$track" --reference="$ref" --runs=3 --threads=1 --out_dir="$tmp/full" --resume --minloglevel=2 \
  2>/dev/null && same "$tmp/fresh" "$tmp/full" && ok || bad "track: the resumed study differs"

# A run file cut short is not resumed from: run 1's CSV cut, --resume runs it again.
cp -r "$tmp/fresh" "$tmp/cut"
size=$(stat -c %s "$tmp/cut/run_001.csv")
truncate -s $((size / 2)) "$tmp/cut/run_001.csv"
log=$("$track" --reference="$ref" --runs=3 --threads=1 --out_dir="$tmp/cut" --resume \
  --minloglevel=0 2>&1)
grep -q "resume: 2 of 3 runs already complete" <<<"$log" && same "$tmp/fresh" "$tmp/cut" && ok ||
  bad "track: a cut run file was counted as done"
# ... cut one byte short (inside its last line) too.
truncate -s $(($(stat -c %s "$tmp/cut/run_002.csv") - 1)) "$tmp/cut/run_002.csv"
log=$("$track" --reference="$ref" --runs=3 --threads=1 --out_dir="$tmp/cut" --resume \
  --minloglevel=0 2>&1)
grep -q "resume: 2 of 3 runs already complete" <<<"$log" && ok ||
  bad "track: a run file one byte short was counted as done"

# perch_merge: a shard whose run file is cut short is refused, naming the file.
"$track" --reference="$ref" --runs=2 --shard=0/2 --out_dir="$tmp/s0" --minloglevel=2 2>/dev/null
"$track" --reference="$ref" --runs=2 --shard=1/2 --out_dir="$tmp/s1" --minloglevel=2 2>/dev/null
truncate -s 1000 "$tmp/s1/run_001.csv"
out=$("$merge" --out_dir="$tmp/m" "$tmp/s0" "$tmp/s1" 2>&1)
[ $? -eq 2 ] && grep -q "run_001.json: missing, truncated or of another study" <<<"$out" && ok ||
  bad "merge: a cut shard run accepted: $out"

# A reference cut at any of 40 bytes is refused, naming the file (and the line).
size=$(stat -c %s "$ref")
for i in $(seq 1 40); do
  at=$((size * i / 41 + i))
  head -c $at "$ref" >"$tmp/cut.csv"
  out=$("$track" --reference="$tmp/cut.csv" --runs=1 --out_dir="$tmp/x" --minloglevel=2 2>&1)
  rc=$?
  if [ $rc -ne 2 ] || ! grep -q "cut.csv" <<<"$out"; then
    bad "track: a reference cut at byte $at accepted (exit $rc): $out"
    break
  fi
done
[ $fail -eq 0 ] && ok

echo "$passed passed, $fail failed"
exit $fail
