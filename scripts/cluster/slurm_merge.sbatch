#!/usr/bin/env bash
#SBATCH --job-name=perch_merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:20:00
# The merge of a sharded perch_track study, after every shard task succeeded
# (submit_track.sh gives it --dependency=afterok on the array job).
set -euo pipefail
shards=()
for ((i = 0; i < PERCHLAND_SHARDS; ++i)); do shards+=("$PERCHLAND_OUT/shard_$i"); done
"$PERCHLAND_BIN/perch_merge" --out_dir="$PERCHLAND_OUT/merged" "${shards[@]}"
