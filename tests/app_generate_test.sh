#!/usr/bin/env bash
# perch_generate end to end: a good run, and every bad input exits non-zero with a message
# and leaves no reference.csv claiming success.
set -u
app=$1
data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
forbidden=reference.csv
# shellcheck source=app_check.sh
source "$(dirname "$0")/app_check.sh"

check nominal 0 "converged" --
head -1 "$tmp/nominal/reference.csv" | grep -q '^t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha' ||
  { echo "FAIL nominal: header"; fail=1; }
[ "$(wc -l < "$tmp/nominal/reference.csv")" -eq 247 ] || { echo "FAIL nominal: row count"; fail=1; }
grep -q '"status": "converged"' "$tmp/nominal/summary.json" || { echo "FAIL nominal: summary"; fail=1; }
# From a landing: a warm start of the same scenario (its first stage lands on the guess's
# optimum, where the linear guess's lands at 1018.57), a continuation from the landing's wind.
nominal_csv="$tmp/nominal/reference.csv"
check warm_start 0 "J = 908.6" -- --initial_guess="$nominal_csv"
python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["stages"][0]
sys.exit(not abs(s["objective"] - 908.609) < 1e-2)' "$tmp/warm_start/summary.json" ||
  { echo "FAIL warm_start: the first stage did not start from the guess"; fail=1; }
check from_calm 0 "converged" -- --wind=-0.5 --initial_guess="$nominal_csv" --guess_wind=0
grep -q 'from the given landing at u_s = 0' "$tmp/from_calm/summary.json" ||
  { echo "FAIL from_calm: the continuation is not in the summary"; fail=1; }
check guess_wind_alone 1 "needs --initial_guess" -- --guess_wind=-1
check nan_guess_wind 1 "guess_wind: must be a finite number" -- \
  --initial_guess="$nominal_csv" --guess_wind=nan
check guess_wind_and_tf 1 "not a given or free t_f" -- \
  --wind=-3 --tf=24 --initial_guess="$nominal_csv" --guess_wind=0
check guess_wrong_wind 1 "spans 24.5 s; at -0.5 m/s it should span" -- \
  --wind=-1 --initial_guess="$nominal_csv" --guess_wind=-0.5
check guess_tailwind 1 "headwinds or calm" -- \
  --wind=1 --initial_guess="$nominal_csv" --guess_wind=0
check warm_wrong_horizon 1 "initial_guess spans 24.5 s" -- \
  --wind=-0.5 --initial_guess="$nominal_csv"
mkdir -p "$tmp/own"
cp "$nominal_csv" "$tmp/own/reference.csv"
check own_output 1 "is this run's output" -- --initial_guess="$tmp/own/reference.csv" \
  --guess_wind=0 --wind=-1 --out_dir="$tmp/own"
[ -e "$tmp/own/reference.csv" ] || { echo "FAIL own_output: the input was removed"; fail=1; }
printf 't,x,z\n0,1\n' > "$tmp/bad.csv"
check malformed_guess 1 "bad.csv" -- --initial_guess="$tmp/bad.csv"
# From a state in flight (a re-plan's start): that state and input at t = 0.
state=-280,-200,24.7,2.3,0.07,0.01
check from_state 0 "converged" -- --initial_state=$state --initial_input=-0.10932,0.33352
head -2 "$tmp/from_state/reference.csv" | tail -1 | grep -q '^0,-280,-200,24.69' ||
  { echo "FAIL from_state: the plan does not start at the state given"; fail=1; }
check state_without_input 1 "give both or neither" -- --initial_state=$state
check short_state 1 "needs 6 comma-separated numbers, got 2" -- --initial_state=1,2 \
  --initial_input=0,0.3
check nan_state 1 "'nan' is not a finite number" -- --initial_state=-280,-200,nan,2,0,0 \
  --initial_input=0,0.3
check state_past_net 1 "is not before the net" -- --initial_state=5,-3,7,1,0,0 \
  --initial_input=0,0.3
check nan_wind 1 "wind: must be a finite number" -- --wind=nan
check nan_x0 1 "x0: must be a finite number" -- --x0=nan
check unreachable 1 "net unreachable" -- --tf=4
check tf_not_multiple 1 "multiple of timing.dt" -- --tf=24.05
# A free t_f: in calm air the search keeps 24 s (J = 908.61); bad intervals and values.
check free_tf 0 "converged" -- --tf=free --tf_range=20,30
python3 -c 'import json, sys; a = json.load(open(sys.argv[1]))["arrival_time"]
sys.exit(not (abs(a["tf"] - 24) < 1e-9 and a["range"] == [20, 30] and len(a["samples"]) > 2))' \
  "$tmp/free_tf/summary.json" || { echo "FAIL free_tf: arrival_time in the summary"; fail=1; }
check tf_range_reversed 1 "has lo above hi" -- --tf=free --tf_range=30,20
check tf_range_with_fixed_tf 1 "needs --tf=free" -- --tf=24 --tf_range=20,30
check tf_not_a_number 1 "'abc' is not a finite number" -- --tf=abc
check tf_range_nan 1 "is not a finite number" -- --tf_range=15,nan
check tf_range_no_grid_time 1 "holds no multiple of timing.dt" -- --tf_range=20.01,20.09
check start_behind_net 1 "start must lie before the net" -- --x0=10
check missing_scenario 1 "cannot open" -- --scenario="$tmp/none.yaml"
printf 'name: [broken\n' > "$tmp/broken.yaml"
check malformed_scenario 1 "malformed YAML" -- --scenario="$tmp/broken.yaml"
sed 's/mass: 13.5 /mass: -1 /' "$data/aircraft/aerosonde.yaml" > "$tmp/neg.yaml"
check negative_mass 1 "mass" -- --aircraft="$tmp/neg.yaml"
echo "app test: $passed passed, $failed failed"
exit $fail
