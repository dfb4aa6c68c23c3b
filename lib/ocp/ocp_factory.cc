#include "perchland/ocp/ocp_factory.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perchland/model/dynamics.h"

namespace perchland {

LandingStart TrimmedStart(const Scenario& s, const TrimResult& trim) {
  LandingStart start;
  start.state = trim.state;
  start.state[kX] = s.x0;
  start.state[kZ] = s.z0;
  start.input = trim.input;
  return start;
}

ShootingTranscription BuildLandingOcp(const AircraftParams& aircraft, const Scenario& s,
                                      const LandingStart& start, int factor) {
  ShootingTranscription ocp;
  ocp.dt = s.dt * factor;
  // A coarse grid keeps t_f on a node; its horizon past t_f rounds up to whole coarse arcs.
  ocp.tf_index = s.ArcsToTf() / factor;
  ocp.num_arcs = ocp.tf_index + (s.TotalArcs() - s.ArcsToTf() + factor - 1) / factor;
  const Wind wind = s.SteadyWind();
  ocp.defect = std::make_shared<ShootingDefect>(aircraft, wind, ocp.dt);
  // The rate cost penalises differences per fine step; on a grid `factor` times coarser the
  // same input history has `factor` times larger differences over `factor` times fewer arcs.
  ocp.cost = std::make_shared<InputEffortCost>(
      std::sqrt(ocp.dt * s.generation.thrust_weight),
      std::sqrt(ocp.dt * s.generation.input_rate_weight) / factor);
  auto before = std::make_shared<StateConstraints>(BoundsOf(s.generation.before_tf), wind);
  auto at = std::make_shared<StateConstraints>(BoundsOf(s.generation.at_tf), wind);
  auto after = std::make_shared<StateConstraints>(BoundsOf(s.generation.after_tf), wind);
  ocp.node_constraints.assign(ocp.num_arcs + 1, nullptr);
  for (int k = 1; k <= ocp.num_arcs; ++k)
    ocp.node_constraints[k] = k < ocp.tf_index ? before : (k == ocp.tf_index ? at : after);
  // Node 1 is F(x_0, u_0), both fixed, and start.held's nodes are passed whatever the plan:
  // bounds they break (a re-plan from a state pushed across one) are widened to hold them, as
  // VerifyLanding checks them; every other node keeps its phase's set.
  const State x1 = Rk4Step<double>(aircraft, start.state, start.input, wind, ocp.dt);
  const std::vector<State> none;
  const std::vector<State>& held = factor == 1 ? start.held : none;
  const int last_held = std::min(ocp.num_arcs, std::max(1, static_cast<int>(held.size())));
  for (int k = 1; k <= last_held; ++k) {
    const StateConstraintSet set = LandingNodeBounds(s, k, ocp.tf_index, x1, held);
    const std::vector<Bound> bounds = BoundsOf(set);
    const std::vector<Bound>& phase = ocp.node_constraints[k]->bounds();
    bool widened = bounds.size() != phase.size();
    for (size_t i = 0; !widened && i < bounds.size(); ++i)
      widened = bounds[i].value != phase[i].value;
    if (widened) ocp.node_constraints[k] = std::make_shared<StateConstraints>(bounds, wind);
  }
  ocp.input_constraints = std::make_shared<InputConstraints>(InputBoundsOf(s.delta_e, s.delta_t));
  ocp.x0 = start.state;
  ocp.u0 = start.input;
  ocp.fixed_initial_input = true;
  ocp.Finalize();
  return ocp;
}

TrackingOcp BuildTrackingOcp(const AircraftParams& aircraft, const Scenario& s) {
  const NmpcSpec& spec = s.nmpc;
  const int n = spec.horizon;
  const Wind wind = s.SteadyWind();
  std::array<double, kStateSize> qx, qxf;
  for (int i = 0; i < kStateSize; ++i) {
    qx[i] = spec.Qx[i];
    qxf[i] = spec.terminal_factor * spec.Qx[i];
  }
  TrackingOcp t;
  t.cost = std::make_shared<TrackingErrorCost>(
      n, qx, qxf, std::array<double, kInputSize>{spec.Qu[0], spec.Qu[1]});
  ShootingTranscription& ocp = t.ocp;
  ocp.num_arcs = n;
  ocp.dt = s.dt;
  ocp.tf_index = n;
  t.defect = std::make_shared<ShootingDefect>(aircraft, wind, s.dt);
  ocp.defect = t.defect;
  ocp.cost = t.cost;
  StateConstraintSet x_mpc;
  x_mpc.alpha = spec.alpha;
  x_mpc.theta = spec.theta;
  x_mpc.omega_y = spec.omega_y;
  t.node_constraints =
      std::make_shared<StateConstraints>(BoundsOf(x_mpc), wind, LineOfSightCorridor(spec, wind));
  ocp.node_constraints.assign(n + 1, t.node_constraints);
  ocp.node_constraints[0] = nullptr;
  ocp.input_constraints = std::make_shared<InputConstraints>(InputBoundsOf(s.delta_e, s.delta_t));
  ocp.fixed_initial_input = false;
  ocp.Finalize();
  return t;
}

void TrackingOcp::SetSteadyWind(const Wind& wind) const {
  const Wind steady{wind.us, wind.ws, 0.0, 0.0};
  defect->set_wind(steady);
  node_constraints->set_wind(steady);
}

void TrackingOcp::SetAircraft(const AircraftParams& aircraft) const {
  defect->set_aircraft(aircraft);
}

}  // namespace perchland
