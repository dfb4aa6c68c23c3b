#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite.
#   scripts/test.sh              Release build in ${BUILD_DIR:-build}
#   scripts/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build (-O1,
#                                Eigen's asserts on) in ${SANITIZE_BUILD_DIR:-build-sanitize};
#                                no Python module (ASan would have to be preloaded into the
#                                interpreter); skips the tests too slow under them (the long continuations,
#                                the larger Monte Carlos, the figure and install checks)
#   scripts/test.sh --package   a portable build (no -march=native) in
#                                ${PACKAGE_BUILD_DIR:-build-portable}, its Debian package
#                                (cpack -G DEB), unpacked into a scratch root: no
#                                -march=native in its interface, every Depends installed, the
#                                find_package consumer and the Python package on it, its apps run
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
if [ "${1:-}" = --package ]; then
  build=${PACKAGE_BUILD_DIR:-$root/build-portable}
  bash "$root/scripts/deps.sh"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPERCHLAND_NATIVE_ARCH=OFF \
    -DPERCHLAND_BUILD_TESTS=OFF -DPERCHLAND_BUILD_BENCH=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}"
  rm -f "$build"/perchland_*.deb
  (cd "$build" && cpack -G DEB >/dev/null)
  deb=$(ls "$build"/perchland_*.deb)
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  dpkg-deb -x "$deb" "$tmp/root"
  fail=0
  depends=$(dpkg-deb -f "$deb" Depends)
  for p in ${depends//,/ }; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
      { echo "package: Depends $p is not an installed Debian package"; fail=1; }
  done
  if grep -rq -- "-march=native" "$tmp/root/usr/lib" 2>/dev/null; then
    echo "package: -march=native in the installed interface"; fail=1
  fi
  cmake -DSOURCE_DIR="$root" -DWORK_DIR="$tmp/consumer" -DPREFIX="$tmp/root/usr" \
    -DPYTHON=/usr/bin/python3 -DPYTHON_DIR=lib/python3/dist-packages \
    -P "$root/tests/install_consumer/run.cmake" || { echo "package: the consumer failed"; fail=1; }
  "$tmp/root/usr/bin/perch_generate" --out_dir="$tmp/gen" --minloglevel=2 >"$tmp/gen.log" 2>&1 &&
    "$tmp/root/usr/bin/perch_track" --reference="$tmp/gen/reference.csv" --runs=2 \
      --out_dir="$tmp/track" --minloglevel=2 >>"$tmp/gen.log" 2>&1 ||
    { cat "$tmp/gen.log"; echo "package: its apps failed"; fail=1; }
  [ $fail -eq 0 ] && echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1)) checked"
  exit $fail
fi
build=${BUILD_DIR:-$root/build}
BUILD_DIR=$build bash "$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j"${JOBS:-2}" "$@"
