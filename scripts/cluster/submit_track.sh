#!/usr/bin/env bash
# Submits a sharded perch_track Monte Carlo to Slurm: one array task per shard
# (slurm_track.sbatch), then the merge (slurm_merge.sbatch) once every task has succeeded.
#   scripts/cluster/submit_track.sh RUNS SHARDS OUT_DIR [perch_track flags...]
#   e.g. scripts/cluster/submit_track.sh 10000 100 /scratch/$USER/turb --reference=ref.csv
# PERCHLAND_BIN: the directory of perch_track and perch_merge (default: build/apps of this
# checkout). Shards write OUT_DIR/shard_<i>; the merge writes OUT_DIR/merged.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 RUNS SHARDS OUT_DIR [perch_track flags...]" >&2
  exit 2
fi
runs=$1 shards=$2 out=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
export PERCHLAND_BIN=${PERCHLAND_BIN:-$here/../../build/apps}
export PERCHLAND_RUNS=$runs PERCHLAND_SHARDS=$shards PERCHLAND_OUT=$out
export PERCHLAND_TRACK_FLAGS="$*"
mkdir -p "$out"
array=$(sbatch --parsable --array=0-$((shards - 1)) --output="$out/slurm_%A_%a.log" \
  "$here/slurm_track.sbatch")
array=${array%%;*}  # --parsable prints "jobid[;cluster]"
merge=$(sbatch --parsable --dependency=afterok:"$array" --output="$out/slurm_merge_%j.log" \
  "$here/slurm_merge.sbatch")
echo "submitted shards as job $array (tasks 0-$((shards - 1))), the merge as job ${merge%%;*}"
