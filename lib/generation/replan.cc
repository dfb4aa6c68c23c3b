#include "perchland/generation/replan.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "perchland/generation/internal/multiplier_map.h"
#include "perchland/model/dynamics.h"
#include "perchland/ocp/ocp_factory.h"

namespace perchland {
namespace {

// The arcs of `previous` flown by `now`, or -1 (with *error) when `now` is off its grid or not
// before its t_f.
int ArcsFlown(const Trajectory& previous, double now, std::string* error) {
  std::ostringstream os;
  const double k = now / previous.dt;
  const int k0 = static_cast<int>(std::lround(k));
  if (!std::isfinite(now) || now < 0.0) {
    os << "Replan: now = " << now << " s must be finite and >= 0";
  } else if (std::abs(k - k0) > 1e-6) {
    os << "Replan: now = " << now << " s is not on the plan's grid of " << previous.dt << " s";
  } else if (k0 >= previous.tf_index) {
    os << "Replan: now = " << now
       << " s is not before the plan's t_f = " << previous.tf_index * previous.dt << " s";
  }
  *error = os.str();
  return error->empty() ? k0 : -1;
}

}  // namespace

LandingStart RecoveringStart(const AircraftParams& aircraft, const Scenario& scenario,
                             const State& state, const Input& input, const InputMatrix& next,
                             double recovery_time) {
  LandingStart start{state, input, {}};
  const int arcs =
      std::min(static_cast<int>(std::lround(std::max(0.0, recovery_time) / scenario.dt)),
               scenario.TotalArcs());
  State x = state;
  for (int j = 0; j < arcs && next.rows() > 0; ++j) {
    const Input u = next.row(std::min<Eigen::Index>(j, next.rows() - 1)).transpose();
    x = Rk4Step<double>(aircraft, x, u, scenario.SteadyWind(), scenario.dt);
    if (!x.allFinite()) break;
    start.held.push_back(x);
  }
  return start;
}

Scenario ReplanScenario(const Scenario& scenario, int previous_tf_index, const ReplanStart& start,
                        double arrival_per_wind) {
  Scenario s = scenario;
  const int k0 = static_cast<int>(std::lround(start.now / scenario.dt));
  s.tf = (previous_tf_index - k0) * scenario.dt;
  if (s.tf_range) {
    // The shift for a whole landing, scaled by the part of it left: the headwind acts over the
    // time left, and late re-plans' optima barely move (docs/results.md, 2026-12-24).
    const double left = s.tf / (previous_tf_index * scenario.dt);
    const double shift = arrival_per_wind * (scenario.wind_us - start.wind.us) * left;
    s.tf = std::max(2 * scenario.dt, s.tf + scenario.dt * std::round(shift / scenario.dt));
  }
  // A free t_f: the interval of the arrival time left, the search starting at the plan's.
  if (s.tf_range) {
    const double now = k0 * scenario.dt;
    s.tf_range = Interval{std::max(s.tf_range->lo - now, 2 * scenario.dt), s.tf_range->hi - now};
  }
  s.wind_us = start.wind.us;
  s.wind_ws = start.wind.ws;
  s.x0 = start.state[kX];
  s.z0 = start.state[kZ];
  return s;
}

GenerationResult Replan(const AircraftParams& aircraft, const Scenario& scenario,
                        const ReplanStart& start, const GenerationResult& previous,
                        const ReplanOptions& replan) {
  const Trajectory& plan = previous.trajectory;
  GenerationResult bad;
  bad.status = GenerationStatus::kInvalidInput;
  if (plan.NumArcs() < 1 || std::abs(plan.dt - scenario.dt) > 1e-9 * scenario.dt) {
    std::ostringstream os;
    os << "Replan: the previous plan has " << plan.NumArcs() << " arcs of " << plan.dt
       << " s; the scenario's dt is " << scenario.dt << " s";
    bad.reason = os.str();
    return bad;
  }
  if (!std::isfinite(replan.arrival_per_wind)) {
    bad.reason = "ReplanOptions::arrival_per_wind: must be finite";
    return bad;
  }
  if (!(replan.recovery_time >= 0.0) || !std::isfinite(replan.recovery_time)) {
    bad.reason = "ReplanOptions::recovery_time: must be finite and >= 0";
    return bad;
  }
  const int k0 = ArcsFlown(plan, start.now, &bad.reason);
  if (k0 < 0) return bad;
  const Scenario s = ReplanScenario(scenario, plan.tf_index, start, replan.arrival_per_wind);
  GenerationOptions options = replan.generation;
  // The recovery: the previous plan's inputs flown from the state.
  InputMatrix next = plan.inputs.bottomRows(plan.NumArcs() - k0);
  next.row(0) = start.input.transpose();
  options.start =
      RecoveringStart(aircraft, s, start.state, start.input, next, replan.recovery_time);
  options.initial_guess.reset();
  options.warm_start_multipliers.reset();
  // The remaining part of the plan, node k0 on as node 0 on (the start replaced by the state
  // flown); with a free t_f whose search starts elsewhere (arrival_per_wind), stretched onto
  // that t_f, so that a re-plan after a change of the wind still starts warm.
  Trajectory rest;
  rest.dt = plan.dt;
  rest.tf_index = plan.tf_index - k0;
  rest.states = plan.states.bottomRows(plan.states.rows() - k0);
  rest.inputs = plan.inputs.bottomRows(plan.NumArcs() - k0);
  rest.states.row(0) = start.state.transpose();
  rest.inputs.row(0) = start.input.transpose();
  const ShootingTranscription to = BuildLandingOcp(aircraft, s, *options.start);
  const bool stretched = to.tf_index != rest.tf_index;
  if (stretched || rest.SpansHorizon(s.tf + s.Tp)) {
    options.initial_guess = stretched ? TimeStretchedGuess(rest, to) : rest;
    // Its multipliers too, row for row, when the plan was solved on this scenario's grid (the
    // row layouts of the plan's problem and of this one).
    Scenario flown = scenario;
    flown.tf = plan.tf_index * plan.dt;
    const ShootingTranscription from =
        BuildLandingOcp(aircraft, flown, LandingStart{plan.StateAt(0), plan.InputAt(0), {}});
    const int rest_tf = rest.tf_index;
    Multipliers m;
    if (from.num_arcs == plan.NumArcs() && (stretched || to.num_arcs == rest.NumArcs()) &&
        internal::MapMultipliers(
            from, to, previous.multipliers,
            [&](int j) { return k0 + internal::StretchedNode(j, to.tf_index, rest_tf); }, &m))
      options.warm_start_multipliers = m;
  }
  return GenerateLanding(aircraft, s, options);
}

}  // namespace perchland
