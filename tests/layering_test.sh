#!/usr/bin/env bash
# The layering check passes on the tree, and fails, naming the file, on a tree with a model
# file that includes generation, a public header that includes an internal one and a module
# that includes another module's internal header.
set -euo pipefail
root=$1
python3 "$root/tools/check_layering.py" "$root"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$root/lib" "$work/lib"
mkdir -p "$work/apps" "$work/bench"
echo '#include "perchland/generation/generation.h"' >>"$work/lib/model/trim.cc"
echo '#include "perchland/ocp/internal/kkt_pieces.h"' >>"$work/lib/ocp/interior_point.h"
echo '#include "perchland/ocp/internal/kkt_pieces.h"' >>"$work/lib/tracking/nmpc.cc"
if python3 "$root/tools/check_layering.py" "$work" >"$work/out.txt"; then
  echo "FAIL: the check passed a tree with wrong includes"; cat "$work/out.txt"; exit 1
fi
grep -q "lib/model/trim.cc:.*model may not include generation/generation.h" "$work/out.txt" ||
  { echo "FAIL: no message for trim.cc"; cat "$work/out.txt"; exit 1; }
grep -q "lib/ocp/interior_point.h:.*public header includes the internal" "$work/out.txt" ||
  { echo "FAIL: no message for interior_point.h"; cat "$work/out.txt"; exit 1; }
grep -q "lib/tracking/nmpc.cc:.*tracking includes ocp's internal" "$work/out.txt" ||
  { echo "FAIL: no message for nmpc.cc"; cat "$work/out.txt"; exit 1; }
echo "layering_test: ok"
