#!/usr/bin/env bash
# Sharded studies equal the single-process one (wall-clock fields aside): 4 shards of a
# 40-run perch_track study run by GNU Parallel and merged by perch_merge; the same shards
# through the Python module on a Dask LocalCluster of 2 worker processes; the Slurm scripts
# run with a stand-in sbatch that runs the array tasks and then the merge locally. Then the
# merge's error paths.
# perch_sweep's start-grid and turbulence studies in shards, joined by perch_sweep
# --merge_from and by perch_merge, equal the unsharded ones too.
#   app_shard_test.sh PERCH_GENERATE PERCH_TRACK PERCH_MERGE SOURCE_DIR PYTHONPATH PERCH_SWEEP
set -uo pipefail
generate=$1 track=$2 merge=$3 root=$4 pypath=$5 sweep=$6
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

# perch_sweep: a 9-case start grid in 3 shards, the turbulence study (4 runs a level) in 2.
same_sweep() { "$py" "$root/tests/same_study.py" --sweep "$@"; }
grid=(--study=start --spacing=10 --minloglevel=2)
"$sweep" "${grid[@]}" --out_dir="$tmp/grid" 2>/dev/null || bad "sweep: start grid failed"
for i in 0 1 2; do
  "$sweep" "${grid[@]}" --shard=$i/3 --threads=1 --out_dir="$tmp/grid_$i" 2>/dev/null ||
    bad "sweep: start shard $i failed"
done
"$merge" --out_dir="$tmp/grid_pm" "$tmp"/grid_{1,0,2} --minloglevel=2 2>/dev/null &&
  ok || bad "merge: perch_merge of the start-grid shards failed"
same_sweep "$tmp/grid" "$tmp/grid_pm" study.csv && ok || bad "merge: perch_merge start grid differs"
out=$("$sweep" "${grid[@]}" --merge_from="$tmp/grid_0,$tmp/grid_2" --out_dir="$tmp/grid_m1" 2>&1)
[ $? -eq 2 ] && grep -q "is in none of the shards" <<<"$out" && ok || bad "sweep: missing shard: $out"
"$sweep" "${grid[@]}" --merge_from="$tmp/grid_2,$tmp/grid_0,$tmp/grid_1" \
  --out_dir="$tmp/grid_merged" 2>/dev/null && ok || bad "sweep: start merge failed"
same_sweep "$tmp/grid" "$tmp/grid_merged" study.csv && ok || bad "sweep: merged start grid differs"
turb=(--study=turbulence --runs=4 --reference="$ref" --minloglevel=2)
"$sweep" "${turb[@]}" --out_dir="$tmp/turb" 2>/dev/null || bad "sweep: turbulence failed"
for i in 0 1; do
  "$sweep" "${turb[@]}" --shard=$i/2 --threads=1 --out_dir="$tmp/turb_$i" 2>/dev/null ||
    bad "sweep: turbulence shard $i failed"
done
"$sweep" "${turb[@]}" --merge_from="$tmp/turb_0,$tmp/turb_1" --out_dir="$tmp/turb_merged" \
  2>/dev/null && ok || bad "sweep: turbulence merge failed"
same_sweep "$tmp/turb" "$tmp/turb_merged" levels.csv && ok || bad "sweep: merged turbulence differs"
"$merge" --out_dir="$tmp/turb_pm" "$tmp"/turb_{1,0} --minloglevel=2 2>/dev/null &&
  ok || bad "merge: perch_merge of the turbulence shards failed"
same_sweep "$tmp/turb" "$tmp/turb_pm" levels.csv && ok || bad "merge: perch_merge turbulence differs"
out=$("$merge" --out_dir="$tmp/m6" "$tmp/grid_0" "$tmp/turb_1" 2>&1)
[ $? -eq 2 ] && grep -q "not a shard of the same perch_sweep study" <<<"$out" && ok ||
  bad "merge: mixed sweep shards: $out"
out=$("$sweep" --study=wind --shard=0/2 --out_dir="$tmp/w" 2>&1)
[ $? -eq 2 ] && grep -q "continue from one another" <<<"$out" && ok || bad "sweep: wind shard: $out"

awk -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN {
  printf "single process %.1f s, GNU Parallel (4 shards, 2 jobs) %.1f s, Dask %.1f s\n", b - a, c - b, d - c }'
echo "$passed passed, $fail failed"
exit $fail
