#!/usr/bin/env bash
# The main job on the bundled default scenario: installs what is missing, builds Release,
# generates the nominal landing, tracks it in 100 gusty Monte Carlo runs, runs the two
# feasibility studies and the turbulence study, draws the figures and writes out/report.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT_DIR:-$root/out}
BUILD_DIR=$build bash "$root/scripts/build.sh"
mkdir -p "$out"
quiet=--minloglevel=1

echo "== 1/6 perch_generate: nominal scenario ($root/data/scenarios/nominal.yaml)"
"$build/apps/perch_generate" --out_dir="$out/generate" $quiet
echo "== 2/6 perch_track: 100 gusty runs of the nominal reference"
"$build/apps/perch_track" --reference="$out/generate/reference.csv" --runs=100 \
  --out_dir="$out/track" $quiet
echo "== 3/6 perch_sweep: start-position grid"
"$build/apps/perch_sweep" --study=start --out_dir="$out/sweep_start" $quiet
echo "== 4/6 perch_sweep: constant-wind sweep"
"$build/apps/perch_sweep" --study=wind --out_dir="$out/sweep_wind" $quiet

echo "== 6/6 figures and report"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
figures=""
if "$py" -c "import matplotlib" 2>/dev/null; then
  "$py" "$root/tools/plot_landing.py" --generate "$out/generate" --track "$out/track" \
    --start_sweep "$out/sweep_start" --wind_sweep "$out/sweep_wind" --turbulence "$out/turbulence" \
    --out "$out/figures" >/dev/null
  figures="--figures $out/figures"
else
  echo "matplotlib is missing, so no figures: apt-get install python3-matplotlib" >&2
  echo "(the CSV and JSON results are in $out)" >&2
fi
# shellcheck disable=SC2086
"$py" "$root/tools/make_report.py" --generate "$out/generate" --track "$out/track" \
  --start_sweep "$out/sweep_start" --wind_sweep "$out/sweep_wind" --turbulence "$out/turbulence" \
  $figures --out "$out/report.md" >/dev/null
echo "== report: $out/report.md"
