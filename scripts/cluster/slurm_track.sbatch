#!/usr/bin/env bash
#SBATCH --job-name=perch_track
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
# One shard of a perch_track Monte Carlo per array task (submitted by submit_track.sh, which
# sets PERCHLAND_BIN, PERCHLAND_RUNS, PERCHLAND_SHARDS, PERCHLAND_OUT, PERCHLAND_TRACK_FLAGS).
# A task that is cut off can be submitted again: --resume keeps its finished runs.
set -euo pipefail
i=${SLURM_ARRAY_TASK_ID:?not an array task}
# shellcheck disable=SC2086  # the flags are words
"$PERCHLAND_BIN/perch_track" --runs="$PERCHLAND_RUNS" --shard="$i/$PERCHLAND_SHARDS" \
  --threads="${SLURM_CPUS_PER_TASK:-0}" --out_dir="$PERCHLAND_OUT/shard_$i" --resume \
  --minloglevel=1 $PERCHLAND_TRACK_FLAGS
