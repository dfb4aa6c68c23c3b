# Shared by the app end-to-end tests (sourced). Set before use:
#   app        the binary under test
#   tmp        a scratch directory
#   forbidden  a file the app must not leave behind on bad input (e.g. reference.csv)
# check NAME EXPECTED_RC PATTERN -- ARGS...: runs "$app" --out_dir=$tmp/NAME ARGS, and fails
# the test (fail=1) when the exit code is wrong, when bad input left $forbidden, or when
# PATTERN is not in the output.
fail=0
passed=0
failed=0
check() {
  local name=$1 want=$2 pattern=$3
  shift 4
  local out="$tmp/$name"
  mkdir -p "$out"
  "$app" --out_dir="$out" --minloglevel=1 "$@" >"$out/stdout" 2>"$out/stderr"
  local rc=$?
  if [ "$want" = 0 ] && [ $rc -ne 0 ]; then
    echo "FAIL $name: exit $rc"; cat "$out/stderr"; fail=1; failed=$((failed + 1)); return
  fi
  if [ "$want" != 0 ] && [ $rc -eq 0 ]; then
    echo "FAIL $name: exit 0 on bad input"; fail=1; failed=$((failed + 1)); return
  fi
  if [ "$want" != 0 ] && [ -e "$out/$forbidden" ]; then
    echo "FAIL $name: $forbidden written on failure"; fail=1; failed=$((failed + 1)); return
  fi
  if ! grep -q -- "$pattern" "$out/stdout" "$out/stderr"; then
    echo "FAIL $name: no '$pattern' in output"; cat "$out/stderr"; fail=1; failed=$((failed + 1))
    return
  fi
  echo "ok $name (exit $rc)"
  passed=$((passed + 1))
}
