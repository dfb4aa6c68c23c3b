#include "perchland/problem/scenario.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "perchland/model/dynamics.h"

namespace perchland {

namespace {
Interval WidenedInterval(Interval iv, double v, double margin) {
  if (v < iv.lo) iv.lo = v - margin;
  if (v > iv.hi) iv.hi = v + margin;
  return iv;
}
}  // namespace

StateConstraintSet WidenedToHold(const StateConstraintSet& set, const State& x, const Wind& wind,
                                 double margin) {
  const AirData<double> air = ComputeAirData<double>(x, Wind{wind.us, wind.ws, 0.0, 0.0});
  StateConstraintSet w = set;
  w.x = WidenedInterval(set.x, x[kX], margin);
  w.z = WidenedInterval(set.z, x[kZ], margin);
  w.u = WidenedInterval(set.u, x[kU], margin);
  w.w = WidenedInterval(set.w, x[kW], margin);
  w.airspeed = WidenedInterval(set.airspeed, air.Va, margin);
  w.alpha = WidenedInterval(set.alpha, air.alpha, margin);
  w.theta = WidenedInterval(set.theta, x[kTheta], margin);
  w.omega_y = WidenedInterval(set.omega_y, x[kOmegaY], margin);
  return w;
}

StateConstraintSet LandingNodeBounds(const Scenario& s, int k, int tf_index, const State& x1,
                                     const std::vector<State>& held) {
  const GenerationSpec& g = s.generation;
  StateConstraintSet set = k < tf_index ? g.before_tf : (k == tf_index ? g.at_tf : g.after_tf);
  const Wind wind = s.SteadyWind();
  // Only the approach's nodes are widened: a set at or after t_f that does not hold the
  // state the aircraft must pass through there is a landing that does not exist (with a free
  // t_f, an arrival time the search must not take; widened, it was taken: docs/results.md).
  if (k >= tf_index) return set;
  if (k == 1) set = WidenedToHold(set, x1, wind, kCommittedNodeMargin);
  if (k >= 1 && k - 1 < static_cast<int>(held.size()))
    set = WidenedToHold(set, held[k - 1], wind, kCommittedNodeMargin);
  return set;
}

int Scenario::ArcsToTf() const { return static_cast<int>(std::lround(tf / dt)); }
int Scenario::TotalArcs() const { return static_cast<int>(std::lround((tf + Tp) / dt)); }

Scenario Scenario::WithArrivalTime(double t) const {
  Scenario s = *this;
  s.tf = dt * std::round(t / dt);
  s.tf_range.reset();
  return s;
}

Scenario WithSteadyWind(Scenario scenario, double us, bool stretch_for_headwind) {
  scenario.wind_us = us;
  if (stretch_for_headwind && us < 0.0 && !scenario.tf_range)
    scenario.tf -= scenario.headwind_stretch * us;
  return scenario;
}

namespace {

// Collects one message per problem, each naming the YAML key.
class ScenarioChecks {
 public:
  void Add(const std::string& key, const std::string& what) {
    problems_.push_back(key + ": " + what);
  }
  bool Finite(const std::string& key, double v) {
    if (!std::isfinite(v)) Add(key, "non-finite value");
    return std::isfinite(v);
  }
  void Positive(const std::string& key, double v) {
    if (Finite(key, v) && !(v > 0.0)) Add(key, "must be positive");
  }
  void NotNegative(const std::string& key, double v, const char* what = "must not be negative") {
    if (Finite(key, v) && v < 0) Add(key, what);
  }
  void Weights(const std::string& key, const double* w, size_t n) {
    for (size_t i = 0; i < n; ++i)
      if (!(w[i] >= 0) || !std::isfinite(w[i])) Add(key, "weights must be >= 0");
  }
  void Ordered(const std::string& key, const Interval& iv) {
    if (std::isnan(iv.lo) || std::isnan(iv.hi))
      Add(key, "NaN bound");
    else if (iv.lo > iv.hi)
      Add(key, "lower bound above upper bound");
  }
  void Set(const std::string& key, const StateConstraintSet& c) {
    Ordered(key + ".x", c.x);
    Ordered(key + ".z", c.z);
    Ordered(key + ".u", c.u);
    Ordered(key + ".w", c.w);
    Ordered(key + ".airspeed", c.airspeed);
    Ordered(key + ".alpha_deg", c.alpha);
    Ordered(key + ".theta_deg", c.theta);
    Ordered(key + ".omega_y", c.omega_y);
  }
  std::vector<std::string> Problems() && { return std::move(problems_); }

 private:
  std::vector<std::string> problems_;
};

void CheckStartNetAndTiming(const Scenario& s, ScenarioChecks* c) {
  c->Finite("start.x", s.x0);
  c->Finite("start.z", s.z0);
  c->Positive("start.airspeed", s.airspeed0);
  c->Finite("net.x", s.net_x);
  c->Ordered("net.z", s.net_z);
  c->Positive("timing.dt", s.dt);
  c->Positive("timing.tf", s.tf);
  c->NotNegative("timing.Tp", s.Tp);
  c->Finite("timing.headwind_stretch", s.headwind_stretch);
  if (std::isfinite(s.dt) && s.dt > 0 && std::isfinite(s.tf) && std::isfinite(s.Tp)) {
    auto multiple = [&](const std::string& key, double v) {
      const double n = v / s.dt;
      if (std::abs(n - std::round(n)) > 1e-9 * std::max(1.0, n))
        c->Add(key, "must be a multiple of timing.dt");
    };
    multiple("timing.tf", s.tf);
    multiple("timing.Tp", s.Tp);
    if (s.tf / s.dt < 2) c->Add("timing.tf", "needs at least two shooting arcs before t_f");
    if (s.tf / s.dt > 1e5) c->Add("timing.tf", "more than 1e5 shooting arcs");
  }
  if (s.tf_range) {
    const Interval& r = *s.tf_range;
    const bool lo_finite = c->Finite("timing.tf (lower end)", r.lo);  // both reported
    const bool hi_finite = c->Finite("timing.tf (upper end)", r.hi);
    const bool finite = lo_finite && hi_finite;
    if (finite) c->Ordered("timing.tf", r);
    if (finite && r.lo <= r.hi && std::isfinite(s.dt) && s.dt > 0) {
      if (r.lo < 2 * s.dt) c->Add("timing.tf", "the interval must start at two arcs or later");
      if (std::ceil(r.lo / s.dt - 1e-9) > std::floor(r.hi / s.dt + 1e-9))
        c->Add("timing.tf", "the interval holds no multiple of timing.dt");
    }
  }
  c->Finite("wind.us", s.wind_us);
  c->Finite("wind.ws", s.wind_ws);
  if (std::isfinite(s.x0) && std::isfinite(s.net_x) && !(s.x0 < s.net_x))
    c->Add("start.x", "start must lie before the net (x0 < net.x)");
  c->Ordered("inputs.delta_e_deg", s.delta_e);
  c->Ordered("inputs.delta_t", s.delta_t);
}

void CheckGeneration(const GenerationSpec& g, ScenarioChecks* c) {
  c->NotNegative("generation.thrust_weight", g.thrust_weight);
  c->NotNegative("generation.input_rate_weight", g.input_rate_weight);
  c->Set("generation.before_tf", g.before_tf);
  c->Set("generation.at_tf", g.at_tf);
  c->Set("generation.after_tf", g.after_tf);
  c->Positive("generation.initial_guess_end.airspeed", g.guess_airspeed);
  c->Finite("generation.initial_guess_end.x", g.guess_x);
  c->Finite("generation.initial_guess_end.z", g.guess_z);
  c->Finite("generation.initial_guess_end.alpha_deg", g.guess_alpha);
  c->Finite("generation.initial_guess_end.theta_deg", g.guess_theta);
  c->Finite("generation.initial_guess_end.omega_y", g.guess_omega_y);
}

void CheckNmpc(const NmpcSpec& m, ScenarioChecks* c) {
  if (m.horizon < 1) c->Add("nmpc.horizon", "must be at least 1");
  c->Weights("nmpc.Qx", m.Qx.data(), m.Qx.size());
  c->Weights("nmpc.Qu", m.Qu.data(), m.Qu.size());
  c->NotNegative("nmpc.terminal_factor", m.terminal_factor);
  c->Ordered("nmpc.alpha_deg", m.alpha);
  c->Ordered("nmpc.theta_deg", m.theta);
  c->Ordered("nmpc.omega_y", m.omega_y);
  c->Finite("nmpc.position_corridor.z_floor", m.corridor_z_floor);
  c->Finite("nmpc.position_corridor.z_slope", m.corridor_z_slope);
  c->Finite("nmpc.position_corridor.z_ceiling", m.corridor_z_ceiling);
  if (m.corridor_z_floor > m.corridor_z_ceiling)
    c->Add("nmpc.position_corridor", "z_floor above z_ceiling");
  c->Finite("nmpc.airspeed_corridor.va_max", m.corridor_va_max);
  c->Finite("nmpc.airspeed_corridor.va_slope", m.corridor_va_slope);
}

void CheckGustsAndSuccess(const Scenario& s, ScenarioChecks* c) {
  const GustSpec& gs = s.gusts;
  c->NotNegative("gusts.sigma_u", gs.sigma_u, "negative");
  c->NotNegative("gusts.sigma_w", gs.sigma_w, "negative");
  c->Positive("gusts.L_u", gs.L_u);
  c->Positive("gusts.L_w", gs.L_w);
  c->Positive("gusts.airspeed", gs.airspeed);
  c->NotNegative("gusts.noise_std", gs.noise_std, "negative");
  c->NotNegative("gusts.clip", gs.clip, "negative");
  c->Positive("success.airspeed_fraction", s.success.airspeed_fraction);
  c->Ordered("success.z", s.success.z);
}

}  // namespace

std::vector<std::string> ValidateScenario(const Scenario& s) {
  ScenarioChecks c;
  CheckStartNetAndTiming(s, &c);
  CheckGeneration(s.generation, &c);
  CheckNmpc(s.nmpc, &c);
  CheckGustsAndSuccess(s, &c);
  std::vector<std::string> problems = std::move(c).Problems();
  for (std::string& p : ValidatePlant(s.plant)) problems.push_back(std::move(p));
  return problems;
}

}  // namespace perchland
