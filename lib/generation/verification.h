// Independent feasibility check of a landing trajectory: re-integrates the returned inputs
// from the start with the model's RK4 step (single shooting, no solver code) and tests every
// bound of docs/method.md, "Generation OCP" on every node, reading the constraint sets from the
// Scenario.
#ifndef PERCHLAND_VERIFICATION_H_
#define PERCHLAND_VERIFICATION_H_

#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct VerificationReport {
  // Multiple-shooting consistency: max_k |x_{k+1} - RK4(x_k, u_k)|.
  double max_defect = 0.0;
  // Single shooting from x_0 with the returned inputs: max |x_k(reintegrated) - x_k|.
  double max_reintegration_error = 0.0;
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
