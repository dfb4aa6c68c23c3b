// Independent feasibility check of a landing trajectory: re-integrates the returned inputs
// with the model's RK4 step (no solver code) and tests every bound of docs/method.md,
// "Generation OCP" on every node of the re-integrated states, reading the constraint sets from
// the Scenario. The re-integration restarts from the trajectory's state every
// kVerificationWindow seconds: many landings are open-loop unstable (a headwind's descent at
// the stall: the error of one arc grows e-fold in about a second), so that single shooting
// over the whole horizon measures the growth of round-off, not the landing (docs/method.md,
// "Verification"). Over the whole horizon it is reported as max_reintegration_error.
#ifndef PERCHLAND_VERIFICATION_H_
#define PERCHLAND_VERIFICATION_H_

#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// [s] how long each re-integration of VerifyLanding runs before it restarts from the
// trajectory's state.
constexpr double kVerificationWindow = 1.0;

struct VerificationReport {
  // Multiple-shooting consistency: max_k |x_{k+1} - RK4(x_k, u_k)|.
  double max_defect = 0.0;
  // Single shooting from x_0 with the returned inputs over the whole horizon:
  // max |x_k(reintegrated) - x_k| (the open-loop sensitivity; information, not a pass
  // criterion).
  double max_reintegration_error = 0.0;
  // The same, restarted from x_k every kVerificationWindow seconds: the states the bounds are
  // tested on.
  double max_window_reintegration_error = 0.0;
  // Largest bound violation on the re-integrated states and the inputs (0 when none).
  double max_violation = 0.0;
  std::string worst_constraint;  // which bound at which node, when max_violation > 0
  // The same states integrated with 10 RK4 substeps per arc: how far the discrete model
  // is from the continuous one (information, not a pass criterion).
  double fine_integration_gap = 0.0;
  bool initial_state_matches = false;  // x_0 equals the trimmed start
  bool Passed(double tol) const {
    return initial_state_matches && max_defect <= tol && max_violation <= tol;
  }
};

// `held`: the states the aircraft passes through at nodes 1, 2, ... whatever the plan
// (LandingStart::held); their bounds, and node 1's, are those of LandingNodeBounds.
VerificationReport VerifyLanding(const AircraftParams& aircraft, const Scenario& scenario,
                                 const State& start, const Trajectory& trajectory,
                                 const std::vector<State>& held = {});

}  // namespace perchland

#endif  // PERCHLAND_VERIFICATION_H_
