// The landing scenario as data: start, net, timing, wind, the constraint sets of the
// generation OCP and the NMPC, weights, gusts and the success test (docs/method.md, "Generation
// OCP", "NMPC tracking", "Gusts", "Success at t_f").
#ifndef PERCHLAND_SCENARIO_H_
#define PERCHLAND_SCENARIO_H_

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "perchland/model/state.h"
#include "perchland/problem/plant.h"

namespace perchland {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A closed interval; an absent side is +-infinity.
struct Interval {
  double lo = -kInf;
  double hi = kInf;
  bool Contains(double v, double tol = 0.0) const { return v >= lo - tol && v <= hi + tol; }
  bool IsBounded() const { return lo > -kInf || hi < kInf; }
};

// Bounds on the state and air data at one node (one column of the docs/method.md, "Generation OCP"
// table).
struct StateConstraintSet {
  Interval x, z, u, w, airspeed, alpha, theta, omega_y;
};

// `set` widened just enough to hold the state x (its airspeed and AoA in the steady part of
// `wind`), each side it violates moved `margin` past x's value; unchanged when x satisfies it.
// For node 1 of a landing, which the plan cannot move: x_1 = F(x_0, u_0) with both fixed
// (a re-plan from a state a gust has pushed across a bound).
StateConstraintSet WidenedToHold(const StateConstraintSet& set, const State& x, const Wind& wind,
                                 double margin);
// The margin the landing OCP and its verification widen held nodes' bounds by.
constexpr double kCommittedNodeMargin = 1e-4;

// Where a landing starts: the state x_0 and the input u_0 flown at t = 0 (both fixed in the
// landing OCP), and the states the aircraft passes through at nodes 1, 2, ... whatever the
// plan does (a re-plan's recovery: replan.h). The bounds of those nodes are widened to hold
// them; node 1, which is F(x_0, u_0), is always held.
struct LandingStart {
  State state = State::Zero();
  Input input = Input::Zero();
  std::vector<State> held;  // held[j] at node j + 1
};

// The generation OCP of docs/method.md, "Generation OCP".
struct GenerationSpec {
  StateConstraintSet before_tf;       // X_g1, t0 < t < t_f
  StateConstraintSet at_tf;           // X_f, t = t_f
  StateConstraintSet after_tf;        // X_g2, t_f < t <= t_f + T_p
  double thrust_weight = 1000.0;      // on delta_t^2, times dt
  double input_rate_weight = 4000.0;  // on |u_k - u_{k-1}|^2, times dt
  // Terminal node of the linear initial guess (docs/method.md, "Generation OCP"): x, z, Va, alpha,
  // theta, q.
  double guess_x = 0.0, guess_z = -3.2, guess_airspeed = 7.0;
  double guess_alpha = 1.9198621771937625, guess_theta = 1.5707963267948966;
  double guess_omega_y = 0.0;
};

// NMPC tracking of docs/method.md, "NMPC tracking".
struct NmpcSpec {
  int horizon = 5;  // N' arcs
  std::array<double, 6> Qx = {200, 200, 10, 10, 1, 1};
  double terminal_factor = 10.0;  // Qxf = factor * Qx
  std::array<double, 2> Qu = {20, 20};
  Interval alpha, theta, omega_y;
  // Line-of-sight position corridor: z >= z_floor + z_slope * x for x < 0, z >= z_floor for
  // x >= 0, z <= z_ceiling.
  double corridor_z_floor = -4.7, corridor_z_slope = 0.9812, corridor_z_ceiling = -1.7;
  // Line-of-sight airspeed corridor: Va <= va_max + va_slope * x for x < 0, va_max after.
  double corridor_va_max = 7.5, corridor_va_slope = -0.55;
};

// Bounded Dryden gusts of docs/method.md, "Gusts".
struct GustSpec {
  double sigma_u = 1.06, sigma_w = 0.7;  // intensities [m/s]
  double L_u = 200.0, L_w = 50.0;        // wavelengths [m]
  double airspeed = 25.0;                // V of the filters [m/s]
  double noise_std = 0.5;                // driving white noise standard deviation
  double clip = 0.2;                     // |gust| <= clip [m/s]
};

// Success test at t_f of docs/method.md, "Success at t_f".
struct SuccessSpec {
  double airspeed_fraction = 0.3;  // Va(t_f) <= c1 * Va_r
  Interval z = {-4.7, -1.7};       // net opening
};

struct Scenario {
  std::string name = "nominal";
  double x0 = -280.0, z0 = -200.0;  // start [m], z down
  double airspeed0 = 25.0;          // trimmed start airspeed Va_r [m/s]
  double net_x = 0.0;               // net plane
  Interval net_z = {-4.7, -1.7};    // net opening [m]
  double tf = 24.0;                 // time at the net [s]
  // A free arrival time (docs/method.md, "Free arrival time"): when set, t_f is a decision
  // within this interval [s] (YAML `timing: tf: [lo, hi]`), searched on the grid of dt from
  // `tf` (clamped into it; YAML `timing: tf_start`); unset, t_f = tf (the paper's problem).
  std::optional<Interval> tf_range;
  double Tp = 0.5;                      // prediction horizon past t_f [s]
  double dt = 0.1;                      // shooting step [s]
  double wind_us = 0.0, wind_ws = 0.0;  // steady inertial wind [m/s]
  // Headwind horizon stretch (docs/method.md, "Choices where the paper is silent"): t_f = tf -
  // stretch * us for us < 0.
  double headwind_stretch = 10.0;
  Interval delta_e = {-0.6981317007977318, 0.6981317007977318};  // [rad]
  Interval delta_t = {0.0, 1.0};
  GenerationSpec generation;
  NmpcSpec nmpc;
  GustSpec gusts;
  SuccessSpec success;
  // The aircraft and air the closed loop flies (YAML `plant:`); the default is the model in
  // the planned wind, measured exactly. Generation and the NMPC's model never read it.
  PlantSpec plant;

  // The steady wind the aircraft flies in, no gust (what the OCP and the NMPC know).
  Wind SteadyWind() const { return Wind{wind_us, wind_ws, 0.0, 0.0}; }
  // The steady wind plus a body-frame gust (ug, wg) [m/s] (what the plant flies in).
  Wind WindWithGust(double ug, double wg) const { return Wind{wind_us, wind_ws, ug, wg}; }

  // The fixed-t_f scenario at this arrival time: tf = t (rounded to the grid), tf_range unset.
  Scenario WithArrivalTime(double t) const;

  // Number of arcs to t_f and in total (t_f and T_p must be multiples of dt).
  int ArcsToTf() const;
  int TotalArcs() const;
};

// The state bounds of node k (1..N) of a landing with t_f at node tf_index: the phase's set
// (before, at or after t_f), widened before t_f at node 1 to hold x1 = F(x_0, u_0) and at
// node j + 1 to hold held[j] (never at or after t_f: the net's sets are the landing). The OCP
// (BuildLandingOcp) and the independent check (VerifyLanding) both use it.
StateConstraintSet LandingNodeBounds(const Scenario& scenario, int k, int tf_index, const State& x1,
                                     const std::vector<State>& held);

// Sets the steady wind and, for a headwind, stretches t_f as docs/method.md, "Choices where the
// paper is silent" says (not when t_f is free: tf_range set).
Scenario WithSteadyWind(Scenario scenario, double us, bool stretch_for_headwind = true);

// Consistency of a scenario: finite values, lo <= hi in every interval, positive dt, t_f
// and T_p multiples of dt, start behind the net, ... Returns one message per problem, naming
// the YAML key (empty when fine).
std::vector<std::string> ValidateScenario(const Scenario& scenario);

}  // namespace perchland

#endif  // PERCHLAND_SCENARIO_H_
