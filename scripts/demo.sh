#!/usr/bin/env bash
# The main job on the bundled default scenario: installs what is missing, builds Release,
# generates the nominal landing, tracks it in 100 gusty Monte Carlo runs, draws the figures
# and writes out/report.md, then prints where the report is and the headline numbers.
#   scripts/demo.sh          the landing and its tracking (about a minute after the build)
#   scripts/demo.sh --full   adds the start-position grid, the wind study and the
#                            turbulence study (about 1.5, 2.5 and 3 minutes on 2 cores)
#   scripts/demo.sh --full --resume   after an interruption: keeps the studies' finished
#                            cases and runs (same settings), computes the rest
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT_DIR:-$root/out}
full=0
resume=()
for arg in "$@"; do
  case $arg in
    --full) full=1 ;;
    --resume) resume=(--resume) ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$arg' (expected --full, --resume)" >&2; exit 2 ;;
  esac
done
BUILD_DIR=$build bash "$root/scripts/build.sh"
mkdir -p "$out"
quiet=--minloglevel=1
steps=$((full ? 6 : 3))
start=$(date +%s)

echo "== 1/$steps perch_generate: nominal scenario ($root/data/scenarios/nominal.yaml)"
"$build/apps/perch_generate" --out_dir="$out/generate" $quiet
echo "== 2/$steps perch_track: 100 gusty runs of the nominal reference"
"$build/apps/perch_track" --reference="$out/generate/reference.csv" --runs=100 \
  --out_dir="$out/track" "${resume[@]}" $quiet
studies=()
if [ $full = 1 ]; then
  echo "== 3/$steps perch_sweep: start-position grid (121 starts)"
  "$build/apps/perch_sweep" --study=start --out_dir="$out/sweep_start" "${resume[@]}" $quiet
  echo "== 4/$steps perch_sweep: constant-wind study (+2 ... -6 m/s)"
  "$build/apps/perch_sweep" --study=wind --out_dir="$out/sweep_wind" "${resume[@]}" $quiet
  echo "== 5/$steps perch_sweep: turbulence study (200 gusty runs at each of 8 intensities)"
  "$build/apps/perch_sweep" --study=turbulence --reference="$out/generate/reference.csv" \
    --out_dir="$out/turbulence" "${resume[@]}" $quiet
  studies=(--start_sweep "$out/sweep_start" --wind_sweep "$out/sweep_wind"
           --turbulence "$out/turbulence")
fi

echo "== $steps/$steps figures and report"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
figures=()
if "$py" -c "import matplotlib" 2>/dev/null; then
  "$py" "$root/tools/plot_landing.py" --generate "$out/generate" --track "$out/track" \
    "${studies[@]}" --out "$out/figures" >/dev/null
  figures=(--figures "$out/figures")
else
  echo "matplotlib is missing, so no figures: apt-get install python3-matplotlib" >&2
  echo "(the CSV and JSON results are in $out)" >&2
fi
"$py" "$root/tools/make_report.py" --generate "$out/generate" --track "$out/track" \
  "${studies[@]}" "${figures[@]}" --out "$out/report.md" >/dev/null
echo "== report: $out/report.md ($(( $(date +%s) - start )) s)"
"$py" - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
g = json.load(open(os.path.join(out, "generate", "summary.json")))
t = json.load(open(os.path.join(out, "track", "summary.json")))
print("   landing J = %.2f (%s); %d of %d gusty runs met the requirements; NMPC step median %.2f ms"
      % (g["objective"], g["status"], t["met_requirements"], t["runs"], t["solve_ms"]["median"]))
PY
