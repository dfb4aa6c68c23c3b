#!/usr/bin/env bash
# The main job on the bundled default scenario: installs what is missing, builds Release,
# generates the nominal deep-stall + perch landing into out/generate.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT_DIR:-$root/out}
BUILD_DIR=$build bash "$root/scripts/build.sh"
mkdir -p "$out"
echo "== perch_generate: nominal scenario ($root/data/scenarios/nominal.yaml)"
"$build/apps/perch_generate" --out_dir="$out/generate" --minloglevel=1 "$@"
echo "== wrote $out/generate/reference.csv and $out/generate/summary.json"
