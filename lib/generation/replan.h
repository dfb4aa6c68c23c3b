// Re-planning in flight: the rest of a landing from the state the aircraft is in, warm-started
// from the plan it is flying (docs/method.md, "Re-planning").
#ifndef PERCHLAND_GENERATION_REPLAN_H_
#define PERCHLAND_GENERATION_REPLAN_H_

#include "perchland/generation/generation.h"
#include "perchland/generation/result.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// Where a re-plan starts: at time `now` [s] of the plan being flown (a multiple of its dt; the
// NMPC's step times are), the aircraft at `state` flying `input`, in the steady wind `wind`
// now believed (u_s, w_s; its gust terms are ignored).
struct ReplanStart {
  double now = 0.0;
  State state = State::Zero();
  Input input = Input::Zero();
  Wind wind;
};

// A start that recovers: `state` and `input` at t = 0, and as held states (LandingStart::held)
// the states that flying next.row(0), next.row(1), ... (the last row held past the end) from
// `state` passes through over recovery_time [s], on the scenario's dt in its steady wind.
// For a landing from a state a gust has pushed across a bound it cannot be steered back
// inside at once (ReplanOptions::recovery_time).
LandingStart RecoveringStart(const AircraftParams& aircraft, const Scenario& scenario,
                             const State& state, const Input& input, const InputMatrix& next,
                             double recovery_time);

// The scenario of the rest of the landing: `scenario` with the arrival time kept (t_f becomes
// the time left to it, previous_tf_index arcs of the plan minus the ones flown), the
// prediction part kept, the steady wind `start.wind`, the start at start.state (x0, z0). With
// a free t_f (tf_range) the interval is moved by the time flown (its lower end at least two
// arcs), the search starting at the time left to the plan's t_f moved by
// arrival_per_wind [s per m/s] times the headwind gained (scenario.wind_us - start.wind.us)
// times the part of the plan left (time left / the plan's t_f).
Scenario ReplanScenario(const Scenario& scenario, int previous_tf_index, const ReplanStart& start,
                        double arrival_per_wind = 0.0);

struct ReplanOptions {
  // The generator's options; `start`, `initial_guess` and `warm_start_multipliers` are set by
  // Replan. Their arrival-time search defaults to a re-plan's (ArrivalTimeOptions::ForReplan:
  // from one arc around the plan's t_f, not 2 s).
  GenerationOptions generation = DefaultGeneration();
  // The recovery [s]: the bounds of the nodes within it are widened to hold the states that
  // the previous plan's inputs, flown from the start, pass through (LandingStart::held). A
  // state a gust has pushed across a bound the plan rides (the approach holds pitch >= 0 with
  // the elevator at its limit) cannot be steered back in one step, and the hard bounds made
  // such re-plans infeasible at node 2 (docs/results.md, "Known limits"). Bounds that response
  // keeps are not touched; 0: node 1 only.
  double recovery_time = 1.0;
  // With a free t_f: where the arrival-time search starts, relative to the plan's t_f, per
  // m/s of headwind gained [s per m/s] for a whole landing, scaled by the part left
  // (ReplanScenario). The free-t_f wind study's optima move by about 1 s per m/s
  // (docs/results.md); 0 starts at the plan's t_f.
  double arrival_per_wind = 1.0;

  // ReplanOptions' generation: the re-plan's arrival-time search (ArrivalTimeOptions::
  // ForReplan); the warm start capped at 100 iterations and the direct solve at 200 (a solve
  // that lands does so well within them); the cold start's paths up to the first that lands;
  // the direct solve from the guess beside a warm landing 10 % above the plan's cost to go (a
  // basin the changed wind has made poor). Measurements: docs/results.md, 2026-12-24.
  static GenerationOptions DefaultGeneration() {
    GenerationOptions o;
    o.arrival_time = ArrivalTimeOptions::ForReplan();
    o.warm_start_max_iterations = 100;
    o.cold_start_paths.front().max_iterations = 200;
    o.cold_start_until_landed = true;
    o.solve_from_guess_above_warm_cost = 0.1;
    return o;
  }
};

// The rest of the landing from `start`: GenerateLanding of ReplanScenario from start.state and
// start.input (GenerationOptions::start, with the recovery's held states), warm-started from
// the remaining part of `previous` (its trajectory and multipliers shifted by the arcs
// flown), falling back to the cold start from the linear guess when that fails; the same
// verification and statuses as GenerateLanding. The returned trajectory's node k is at time
// now + k dt (NmpcTracker::SetReference takes it with its first node at step now / dt).
// kInvalidInput when `now` is not on the plan's grid or not before its t_f, the plan is not
// on the scenario's dt, or recovery_time < 0.
GenerationResult Replan(const AircraftParams& aircraft, const Scenario& scenario,
                        const ReplanStart& start, const GenerationResult& previous,
                        const ReplanOptions& options = ReplanOptions());

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_REPLAN_H_
