#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite.
#   scripts/test.sh              Release build in ${BUILD_DIR:-build}
#   scripts/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build (-O1,
#                                Eigen's asserts on) in ${SANITIZE_BUILD_DIR:-build-sanitize};
#                                no Python module (ASan would have to be preloaded into the
#                                interpreter); skips the tests too slow under them (the long continuations,
#                                the larger Monte Carlos, the figure and install checks)
# Further arguments go to ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = --sanitize ]; then
  shift
  build=${SANITIZE_BUILD_DIR:-$root/build-sanitize}
  bash "$root/scripts/deps.sh"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
    -DPERCHLAND_SANITIZE=ON -DPERCHLAND_NATIVE_ARCH=ON -DPERCHLAND_BUILD_BENCH=OFF \
    -DPERCHLAND_BUILD_PYTHON=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}"
  cd "$build"
  # Slow under the sanitizers (a minute or more each; the code they run is run by the
  # tests kept) or not about our code (the install check, the figures).
  slow='HeadwindWithStretchedHorizon|ContinuesFromAStrongerHeadwind|WindStudy|PaperGrid|'
  slow+='install_consumer|SameLandingOnOneOrTwoThreads|app_resume|NineteenOfTwenty|plot_tool|'
  slow+='app_perch_sweep|WarmStartFromNeighbour|AcceptsAUserGuess|RestartWithTighterTolerance|'
  slow+='StopsAtTheTimeLimit|start_study_reference|ReplanLandsWhatTheNmpcAloneMisses|'
  slow+='ThreadedReplanTakesOverAfterItsBudget|AbortsWhenTheNetIsUnreachable|ReplanAfterAWindStepLands'
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest --output-on-failure -j"${JOBS:-2}" -E "$slow" "$@"
  exit
fi
build=${BUILD_DIR:-$root/build}
BUILD_DIR=$build bash "$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j"${JOBS:-2}" "$@"
