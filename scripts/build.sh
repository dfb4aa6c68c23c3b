#!/usr/bin/env bash
# Configures and builds perchland (Release) into ${BUILD_DIR:-build}.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/deps.sh"
build=${BUILD_DIR:-$root/build}
# For this machine's CPU (the figures of docs/results.md are measured so); a portable build is
# plain cmake, or PERCHLAND_NATIVE_ARCH=OFF here.
native=${PERCHLAND_NATIVE_ARCH:-ON}
echo "build.sh: PERCHLAND_NATIVE_ARCH=$native (ON: -march=native, binaries for this CPU only)"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPERCHLAND_NATIVE_ARCH="$native" "$@" \
  >/dev/null
cmake --build "$build" -j"${JOBS:-2}"
