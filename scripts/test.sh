#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite.
#   scripts/test.sh              Release build in ${BUILD_DIR:-build}
#   scripts/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build in
#                                ${SANITIZE_BUILD_DIR:-build-sanitize}; skips the tests too
#                                slow under them (the long continuations, the install check)
# Further arguments go to ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = --sanitize ]; then
  shift
  build=${SANITIZE_BUILD_DIR:-$root/build-sanitize}
  bash "$root/scripts/deps.sh"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPERCHLAND_SANITIZE=ON \
    -DPERCHLAND_BUILD_BENCH=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}"
  cd "$build"
  # Slow under the sanitizers (minutes each in Release already) or not about our code.
  slow='HeadwindWithStretchedHorizon|ContinuesFromAStrongerHeadwind|WindStudy|PaperGrid|'
  slow+='install_consumer|SameLandingOnOneOrTwoThreads|app_resume'
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest --output-on-failure -j"${JOBS:-2}" -E "$slow" "$@"
  exit
fi
build=${BUILD_DIR:-$root/build}
BUILD_DIR=$build bash "$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j"${JOBS:-2}" "$@"
