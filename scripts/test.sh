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
#   scripts/test.sh --tsan      ThreadSanitizer build (-O1) in ${TSAN_BUILD_DIR:-build-tsan}: the
#                                tests that start threads (the worker team, the parallel
#                                cold-start paths, the studies, the parallel Monte Carlo, the
#                                threaded re-plan); any report fails
#   scripts/test.sh --fuzz SECONDS   the libFuzzer targets of the parsers (tests/fuzz/, clang,
#                                coverage + ASan + UBSan) in ${FUZZ_BUILD_DIR:-build-fuzz}, each
#                                for SECONDS from its seed corpus (tests/fuzz/corpus/<target>,
#                                copied: the repository's corpus is not changed) with its
#                                dictionary; a finding fails the run and is kept in
#                                <build>/findings/<target>/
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
  slow+='ThreadedReplanTakesOverAfterItsBudget|AbortsWhenTheNetIsUnreachable|ReplanAfterAWindStepLands|'
  slow+='EveryReturnedLandingVerifies|'
  # Their paths run in tests kept: the neighbour rounds in SameResultsOnOneOrTwoThreads, the
  # feasibility restoration in Replan.ToAChangedWindLands, the t_f search in the other
  # FreeArrivalTime tests.
  slow+='NeighbourRoundsNeverRaiseAStart|TailwindOfOneMetrePerSecondIsLocallyInfeasible|'
  slow+='AtMostTheBestOfAFixedSweep'
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest --output-on-failure -j"${JOBS:-2}" -E "$slow" "$@"
  exit
fi
if [ "${1:-}" = --tsan ]; then
  shift
  build=${TSAN_BUILD_DIR:-$root/build-tsan}
  bash "$root/scripts/deps.sh"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
    -DPERCHLAND_TSAN=ON -DPERCHLAND_NATIVE_ARCH=ON -DPERCHLAND_BUILD_BENCH=OFF \
    -DPERCHLAND_BUILD_PYTHON=OFF -DPERCHLAND_BUILD_APPS=OFF >/dev/null
  threaded=(worker_team_test generation_test studies_test study_files_test tracking_test
            closed_loop_test)
  cmake --build "$build" -j"${JOBS:-2}" --target "${threaded[@]}"
  cd "$build"
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
  tests='WorkerTeam|SameLandingOnOneOrTwoThreads|StartStudy.SameResultsOnOneOrTwoThreads|'
  tests+='GenerationStudy|'
  tests+='SameResultsWhateverTheThreadCount|ThreadedReplanRunsBesideTheLoop'
  ctest --output-on-failure -j"${JOBS:-2}" -R "$tests" "$@"
  exit
fi
if [ "${1:-}" = --fuzz ]; then
  seconds=${2:?"--fuzz SECONDS"}
  build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
  bash "$root/scripts/deps.sh"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
    -DCMAKE_CXX_COMPILER=clang++ -DPERCHLAND_FUZZ=ON -DPERCHLAND_BUILD_TESTS=OFF \
    -DPERCHLAND_BUILD_APPS=OFF -DPERCHLAND_BUILD_BENCH=OFF -DPERCHLAND_BUILD_PYTHON=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}"
  fz=$root/tests/fuzz
  declare -A dict=([aircraft_yaml]=yaml [scenario_yaml]=yaml [trajectory_csv]=csv
                   [records]=json [shard_merge]=json [flags]="")
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  fail=0
  run_target() {  # one target for $seconds; prints its executions
    local t=$1 work=$build/fuzz_work/$1 d=()
    rm -rf "$work" && mkdir -p "$work/corpus" "$build/findings/$t"
    cp "$fz/corpus/$t"/* "$work/corpus/"
    [ -n "${dict[$t]}" ] && d=(-dict="$fz/${dict[$t]}.dict")
    if "$build/tests/fuzz/fuzz_$t" "${d[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$build/findings/$t/" "$work/corpus" \
        >"$work/log" 2>&1; then
      echo "fuzz_$t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log" |
        grep -o '[0-9]*$') executions in ${seconds} s, no finding"
    else
      tail -40 "$work/log"
      echo "fuzz_$t: FINDING (kept in $build/findings/$t/)"
      return 1
    fi
  }
  targets=(aircraft_yaml scenario_yaml trajectory_csv records shard_merge flags)
  # Two at a time (the machine's cores).
  for ((i = 0; i < ${#targets[@]}; i += 2)); do
    run_target "${targets[i]}" & a=$!
    b=""
    if [ $((i + 1)) -lt ${#targets[@]} ]; then run_target "${targets[i + 1]}" & b=$!; fi
    wait $a || fail=1
    [ -z "$b" ] || wait $b || fail=1
  done
  [ $fail -eq 0 ] && echo "fuzz: ${#targets[@]} passed, 0 failed"
  exit $fail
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
