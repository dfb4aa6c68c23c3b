// NMPC tracking of a landing reference (SPEC section 5, paper section III-C): N' = 5 arcs
// of RK4 shooting over the reference window, error-state cost Qx / Qxf / Qu, X_MPC by the
// augmented-Lagrangian penalty functors, steady wind known and gusts not. It reuses the
// generation functors (ShootingDefect, StateConstraints, InputConstraints, the penalty
// wrappers of ocp/penalty.h) on one ceres::Problem built once; each step writes the
// measured state, the reference window and the shifted previous solution into the
// parameter arrays and solves.
#ifndef PERCHLAND_NMPC_H_
#define PERCHLAND_NMPC_H_

#include <ceres/types.h>

#include <memory>
#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/scenario.h"
#include "perchland/trajectory.h"

namespace perchland {

struct NmpcOptions {
  // Wall-clock budget of one step [s]: checked between outer iterations and passed to Ceres
  // (which checks it between its own iterations), with the iteration counts bounded too.
  double time_budget = 0.05;
  // Measured over 100 gusty runs of the nominal reference (2 cores): one multiplier update
  // per step (the multipliers carry over, shifted, from step to step) with rho = 1e5 tracks
  // as well as eight updates of 30 iterations at rho = 1e6, at 0.5 ms instead of 2.3 ms.
  int max_outer_iterations = 1;   // augmented-Lagrangian updates per step
  int max_inner_iterations = 10;  // Levenberg-Marquardt iterations per update
  double penalty = 1e5;           // rho of defects and inequalities
  double violation_tolerance = 1e-4;
  ceres::LinearSolverType linear_solver = ceres::DENSE_NORMAL_CHOLESKY;
};

struct NmpcStepReport {
  Input input = Input::Zero();  // to apply now (inside U)
  bool converged = false;       // violation_tolerance met
  bool over_budget = false;     // stopped by the time budget
  bool fallback = false;        // the solve failed: the shifted previous input is returned
  int outer_iterations = 0;
  int inner_iterations = 0;
  double solve_seconds = 0.0;
  double max_defect = 0.0;
  double max_violation = 0.0;
  std::string status;  // "converged", "not_converged", "over_budget", "fallback"
};

class NmpcTracker {
 public:
  // `reference` is a landing from GenerateLanding (its grid must be the scenario's dt and
  // its length at least t_f + T_p; the window past its end holds its last node).
  NmpcTracker(const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
              const NmpcOptions& options = NmpcOptions());
  ~NmpcTracker();
  NmpcTracker(const NmpcTracker&) = delete;
  NmpcTracker& operator=(const NmpcTracker&) = delete;

  // One control step at reference node k (time k dt) from the measured state.
  NmpcStepReport Step(int k, const State& measured);
  // Forgets the warm start (the next step starts from the reference window).
  void Reset();

  // The predicted states and inputs of the last step (horizon + 1 nodes, horizon arcs).
  const StateMatrix& PredictedStates() const;
  const InputMatrix& PredictedInputs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perchland

#endif  // PERCHLAND_NMPC_H_
