#include "perchland/generation/verification.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "perchland/model/dynamics.h"

namespace perchland {
namespace {

// Tracks the largest violation of v in iv.
void Check(const char* name, double v, const Interval& iv, int k, double t, double* worst,
           std::string* what) {
  const double viol = std::max(iv.lo - v, v - iv.hi);
  if (viol > *worst) {
    *worst = viol;
    std::ostringstream os;
    os << name << " = " << v << " outside [" << iv.lo << ", " << iv.hi << "] at node " << k
       << " (t = " << t << " s)";
    *what = os.str();
  }
}

}  // namespace

VerificationReport VerifyLanding(const AircraftParams& p, const Scenario& s, const State& start,
                                 const Trajectory& traj, const std::vector<State>& held) {
  VerificationReport r;
  const Wind wind = s.SteadyWind();
  const int n = traj.NumArcs();
  r.initial_state_matches = (traj.StateAt(0) - start).cwiseAbs().maxCoeff() <= 1e-9;
  State x = traj.StateAt(0), window = x;
  std::vector<State> reint(n + 1);
  reint[0] = x;
  const int window_arcs = std::max(1, static_cast<int>(std::lround(kVerificationWindow / traj.dt)));
  for (int k = 0; k < n; ++k) {
    const Input u = traj.InputAt(k);
    const State next = Rk4Step(p, traj.StateAt(k), u, wind, traj.dt);
    r.max_defect = std::max(r.max_defect, (traj.StateAt(k + 1) - next).cwiseAbs().maxCoeff());
    x = Rk4Step(p, x, u, wind, traj.dt);
    r.max_reintegration_error =
        std::max(r.max_reintegration_error, (x - traj.StateAt(k + 1)).cwiseAbs().maxCoeff());
    if (k % window_arcs == 0) window = traj.StateAt(k);
    window = Rk4Step(p, window, u, wind, traj.dt);
    reint[k + 1] = window;
    r.max_window_reintegration_error = std::max(
        r.max_window_reintegration_error, (window - traj.StateAt(k + 1)).cwiseAbs().maxCoeff());
    State fine = traj.StateAt(k);
    for (int j = 0; j < 10; ++j) fine = Rk4Step(p, fine, u, wind, traj.dt / 10);
    r.fine_integration_gap = std::max(r.fine_integration_gap, (fine - next).cwiseAbs().maxCoeff());
  }
  double worst = 0.0;
  std::string what;
  for (int k = 1; k <= n; ++k) {
    const State& xk = reint[k];
    // Node 1 is fixed by the start and its input, the held nodes passed whatever the plan:
    // checked against the bounds widened to hold them, as the OCP has them (BuildLandingOcp).
    const StateConstraintSet set = LandingNodeBounds(s, k, traj.tf_index, reint[1], held);
    const AirData<double> air = ComputeAirData(xk, wind);
    const double t = traj.Time(k);
    Check("x", xk[kX], set.x, k, t, &worst, &what);
    Check("z", xk[kZ], set.z, k, t, &worst, &what);
    Check("u", xk[kU], set.u, k, t, &worst, &what);
    Check("w", xk[kW], set.w, k, t, &worst, &what);
    Check("Va", air.Va, set.airspeed, k, t, &worst, &what);
    Check("alpha", air.alpha, set.alpha, k, t, &worst, &what);
    Check("theta", xk[kTheta], set.theta, k, t, &worst, &what);
    Check("omega_y", xk[kOmegaY], set.omega_y, k, t, &worst, &what);
  }
  for (int k = 0; k < n; ++k) {
    Check("delta_e", traj.inputs(k, kDeltaE), s.delta_e, k, traj.Time(k), &worst, &what);
    Check("delta_t", traj.inputs(k, kDeltaT), s.delta_t, k, traj.Time(k), &worst, &what);
  }
  bool finite = traj.states.allFinite() && traj.inputs.allFinite();
  if (!finite) {
    worst = kInf;
    what = "non-finite state or input";
  }
  r.max_violation = worst;
  r.worst_constraint = what;
  if (!finite) r.max_defect = kInf;
  return r;
}

}  // namespace perchland
