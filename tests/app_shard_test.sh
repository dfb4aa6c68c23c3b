#!/usr/bin/env bash
# Sharded studies equal the single-process one (wall-clock fields aside): 4 shards of a
# 40-run perch_track study run by GNU Parallel and merged by perch_merge; the same shards
# through the Python module on a Dask LocalCluster of 2 worker processes; the Slurm scripts
# run with a stand-in sbatch that runs the array tasks and then the merge locally. Then the
# merge's error paths.
#   app_shard_test.sh PERCH_GENERATE PERCH_TRACK PERCH_MERGE SOURCE_DIR PYTHONPATH
set -uo pipefail
generate=$1 track=$2 merge=$3 root=$4 pypath=$5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail=0 passed=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL $1"; fail=1; }
same() { "$py" "$root/tests/same_study.py" "$1" "$2"; }

"$generate" --out_dir="$tmp/gen" --minloglevel=2 >/dev/null || { echo "FAIL: perch_generate"; exit 1; }
ref=$tmp/gen/reference.csv
runs=40
t0=$(date +%s.%N)
"$track" --reference="$ref" --runs=$runs --out_dir="$tmp/single" --minloglevel=2 ||
  { echo "FAIL: the single-process study"; exit 1; }
t1=$(date +%s.%N)

# GNU Parallel: 4 shards, 2 at a time, then the merge.
parallel --will-cite -j2 "$track" --reference="$ref" --runs=$runs --shard={}/4 --threads=1 \
  --out_dir="$tmp/parallel/shard_{}" --minloglevel=2 ::: 0 1 2 3 || bad "parallel: a shard failed"
t2=$(date +%s.%N)
"$merge" --out_dir="$tmp/parallel/merged" "$tmp"/parallel/shard_{3,1,0,2} --minloglevel=2 &&
  ok || bad "parallel: perch_merge failed"
same "$tmp/single" "$tmp/parallel/merged" && ok || bad "parallel: merged study differs"

# Dask: the same shards through the Python module, 2 worker processes.
PYTHONPATH=$pypath "$py" "$root/examples/python/dask_monte_carlo.py" --reference "$ref" \
  --runs $runs --shards 4 --workers 2 --out "$tmp/dask" >"$tmp/dask.log" 2>&1 &&
  ok || { cat "$tmp/dask.log"; bad "dask: the example failed"; }
t3=$(date +%s.%N)
same "$tmp/single" "$tmp/dask/merged" && ok || bad "dask: merged study differs"

# Slurm: syntax, then submit_track.sh with a stand-in sbatch that runs the array's tasks and,
# for the dependent job, the merge, recording how each was submitted.
for f in submit_track.sh slurm_track.sbatch slurm_merge.sbatch; do
  bash -n "$root/scripts/cluster/$f" && ok || bad "slurm: $f does not parse"
done
mkdir -p "$tmp/fakebin"
cat >"$tmp/fakebin/sbatch" <<'SB'
#!/usr/bin/env bash
echo "sbatch $*" >>"$SBATCH_LOG"
array="" script="" dependency=""
for a in "$@"; do
  case $a in
    --array=*) array=${a#--array=} ;;
    --dependency=*) dependency=${a#--dependency=} ;;
    --*) ;;
    *) script=$a ;;
  esac
done
if [ -n "$array" ]; then
  for i in $(seq "${array%-*}" "${array#*-}"); do
    SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=1 bash "$script" >&2 || exit 1
  done
  echo 1001
else
  [ "$dependency" = afterok:1001 ] || { echo "merge submitted without afterok on the array" >&2; exit 1; }
  bash "$script" >&2 || exit 1
  echo 1002
fi
SB
chmod +x "$tmp/fakebin/sbatch"
SBATCH_LOG=$tmp/sbatch.log PATH="$tmp/fakebin:$PATH" PERCHLAND_BIN=$(dirname "$track") \
  bash "$root/scripts/cluster/submit_track.sh" $runs 4 "$tmp/slurm" --reference="$ref" \
  >"$tmp/slurm.log" 2>&1 && ok || { cat "$tmp/slurm.log"; bad "slurm: submit_track.sh failed"; }
grep -q -- "--array=0-3" "$tmp/sbatch.log" && grep -q -- "--dependency=afterok:1001" "$tmp/sbatch.log" &&
  ok || bad "slurm: not one array of 4 tasks and a dependent merge"
same "$tmp/single" "$tmp/slurm/merged" && ok || bad "slurm: merged study differs"

# The merge refuses what does not make one study.
out=$("$merge" --out_dir="$tmp/m1" "$tmp"/parallel/shard_{0,1,2} 2>&1)
[ $? -eq 2 ] && grep -q "shard 3 is missing" <<<"$out" && ok || bad "merge: missing shard: $out"
out=$("$merge" --out_dir="$tmp/m2" "$tmp"/parallel/shard_{0,1,2,2} 2>&1)
[ $? -eq 2 ] && grep -q "given twice" <<<"$out" && ok || bad "merge: duplicate shard: $out"
"$track" --reference="$ref" --runs=$runs --shard=3/4 --seed=7 --threads=1 \
  --out_dir="$tmp/other_3" --minloglevel=2 || bad "other seed shard failed"
out=$("$merge" --out_dir="$tmp/m3" "$tmp"/parallel/shard_{0,1,2} "$tmp/other_3" 2>&1)
[ $? -eq 2 ] && grep -q "another study" <<<"$out" && ok || bad "merge: mixed studies: $out"
rm "$tmp/parallel/shard_2/run_025.csv"
out=$("$merge" --out_dir="$tmp/m4" "$tmp"/parallel/shard_{0,1,2,3} 2>&1)
[ $? -eq 2 ] && grep -q "run_025.json: missing, truncated" <<<"$out" && ok ||
  bad "merge: a run file gone: $out"
out=$("$merge" --out_dir="$tmp/m5" "$tmp/single" 2>&1)
[ $? -eq 2 ] && grep -q "not a shard" <<<"$out" && ok || bad "merge: not a shard: $out"
out=$("$track" --reference="$ref" --runs=4 --shard=4/4 --out_dir="$tmp/x" 2>&1)
[ $? -eq 2 ] && grep -q -- "--shard" <<<"$out" && ok || bad "track: bad --shard accepted: $out"
out=$("$track" --reference="$ref" --runs=2 --shard=0/3 --out_dir="$tmp/x" 2>&1)
[ $? -eq 2 ] && grep -q "3 shards for 2 runs" <<<"$out" && ok || bad "track: too many shards: $out"

awk -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN {
  printf "single process %.1f s, GNU Parallel (4 shards, 2 jobs) %.1f s, Dask %.1f s\n", b - a, c - b, d - c }'
echo "$passed passed, $fail failed"
exit $fail
