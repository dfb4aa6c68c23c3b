#!/usr/bin/env bash
# The figure tool on a small fixture made by the apps: every PNG exists, is not tiny and is
# not blank (its pixels vary).
set -u
generate=$1
track=$2
root=$3
sweep=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
"$py" -c "import matplotlib" || { echo "matplotlib missing: apt-get install python3-matplotlib"; exit 1; }
"$generate" --out_dir="$tmp/gen" --minloglevel=1 >/dev/null || { echo "generate failed"; exit 1; }
"$track" --reference="$tmp/gen/reference.csv" --runs=2 --out_dir="$tmp/trk" --minloglevel=1 \
  >/dev/null 2>&1 || { echo "track failed"; exit 1; }
"$sweep" --study=turbulence --reference="$tmp/gen/reference.csv" --runs=2 --out_dir="$tmp/turb" \
  --minloglevel=1 >/dev/null 2>&1 || { echo "turbulence study failed"; exit 1; }
"$sweep" --study=robustness --reference="$tmp/gen/reference.csv" --runs=1 --factors=sensor_noise \
  --out_dir="$tmp/rob" --minloglevel=1 >/dev/null 2>&1 || { echo "robustness study failed"; exit 1; }
"$py" "$root/tools/plot_landing.py" --generate "$tmp/gen" --track "$tmp/trk" \
  --turbulence "$tmp/turb" --robustness "$tmp/rob" --out "$tmp/fig" > "$tmp/list" ||
  { echo "plot tool failed"; exit 1; }
"$py" - "$tmp/list" <<'PY'
import sys
import matplotlib.image as mpimg
import os
paths = [l.strip() for l in open(sys.argv[1]) if l.strip()]
expected = {"trajectory.png", "inputs.png", "states.png", "forces.png", "corridors.png", "gusts.png",
            "turbulence.png", "robustness.png", "wind_estimate.png"}
names = {os.path.basename(p) for p in paths}
passed = failed = 0
for name in sorted(expected):
    ok = name in names
    if ok:
        p = [q for q in paths if q.endswith(name)][0]
        img = mpimg.imread(p)
        ok = os.path.getsize(p) > 20000 and img.shape[0] >= 400 and img.shape[1] >= 600 and img.std() > 0.02
    print(("ok " if ok else "FAIL ") + name)
    passed += ok
    failed += not ok
print("plot tool: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
PY
