// NMPC tracking of a landing reference (docs/method.md, paper section III-C): every 0.1 s,
// N' = 5 arcs of RK4 shooting over the reference window, the error-state cost Qx / Qxf / Qu,
// X_MPC (AoA, pitch, pitch-rate limits, the line-of-sight corridors) and U; the steady wind
// known, the gusts not. The problem is the factory's (ocp/ocp_factory.h, BuildTrackingOcp):
// the generation's functors and problem type. Each step is solved to a KKT point by an SQP,
// warm-started from the previous plan shifted by one arc (docs/nmpc.md). The tracker owns
// its solver and workspace: a step after the first allocates nothing.
#ifndef PERCHLAND_NMPC_H_
#define PERCHLAND_NMPC_H_

#include <memory>
#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct NmpcOptions {
  // Wall-clock budget of one step [s], checked between SQP iterations, with the iteration
  // count bounded too.
  double time_budget = 0.05;

  // SQP to a KKT point (stationarity, defects, violation and complementarity tested): the
  // states condensed out of each QP, a dense interior-point QP, an l1-merit line search.
  int max_sqp_iterations = 20;
  double kkt_tolerance = 1e-7;         // stationarity and complementarity, relative
  double constraint_tolerance = 1e-8;  // max |defect| [state units]
  // Exact Hessian of the Lagrangian (defect and corridor curvature from the Jets' exact
  // Jacobians, the condensed Hessian's eigenvalues floored) or the cost Hessian alone.
  bool exact_hessian = true;
  // l1 weight of the state rows (X_MPC and the corridors), soft so that every QP has a
  // solution; exact (the hard solution) while the multipliers stay below it.
  double soft_weight = 1e5;

  // True when every field is usable; else *error names each bad field and why.
  bool Validate(std::string* error = nullptr) const;
};

// How one NMPC step ended.
enum class NmpcStepStatus {
  kConverged,     // a KKT point
  kNotConverged,  // the iteration limit came first; the last iterate's input is applied
  kOverBudget,    // the time budget came first
  kFallback,      // the solve failed; the shifted previous input is applied
};
// "converged", "not_converged", "over_budget", "fallback" (as in the run CSV files).
const char* NmpcStepStatusName(NmpcStepStatus status);

struct NmpcStepReport {
  Input input = Input::Zero();  // to apply now (inside U)
  bool converged = false;       // a KKT point
  bool softened = false;        // converged with a state row of X_MPC violated
  bool over_budget = false;     // stopped by the time budget
  bool fallback = false;        // the solve failed: the shifted previous input is returned
  int outer_iterations = 0;     // SQP iterations (QP solves)
  int inner_iterations = 0;     // QP interior-point iterations
  double solve_seconds = 0.0;
  double objective = 0.0;     // tracking cost of the plan (docs/method.md, "NMPC tracking", no 1/2)
  double stationarity = 0.0;  // max |grad_u L|
  double max_defect = 0.0;
  double max_violation = 0.0;
  // The step's outcome in one word, from the flags above (fallback, then over budget, then
  // converged): what the run CSV's status column says.
  NmpcStepStatus status() const;
};

class NmpcTracker {
 public:
  // `reference` is a landing from GenerateLanding (its grid must be the scenario's dt and
  // its length at least t_f + T_p; the window past its end holds its last node).
  // Throws std::invalid_argument for invalid options, a reference on another grid or an
  // empty one, or a horizon below one arc.
  NmpcTracker(const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
              const NmpcOptions& options = NmpcOptions());
  ~NmpcTracker();
  NmpcTracker(const NmpcTracker&) = delete;
  NmpcTracker& operator=(const NmpcTracker&) = delete;

  // One control step at step k (time k dt) from the measured state.
  NmpcStepReport Step(int k, const State& measured);
  // Hands over to a new reference in flight (a re-plan, replan.h): its node 0 is step
  // `first_step` (time first_step dt), so Step(k) tracks its node k - first_step from then on.
  // The warm start (the plan and multipliers of the last step) is kept, so the input does not
  // jump at the hand-over beyond what the new reference asks. Throws std::invalid_argument for
  // a reference on another grid, without arcs, or first_step < 0.
  void SetReference(const Trajectory& reference, int first_step);
  // The steady wind the NMPC predicts with from the next step on (the scenario's at first):
  // an estimate of the wind the aircraft flies in (state_estimator.h). Its gust terms are
  // ignored. Throws std::invalid_argument for a non-finite wind.
  void SetSteadyWind(const Wind& wind);
  Wind SteadyWind() const;
  // The model the NMPC predicts with from the next step on (the constructor's at first): one
  // corrected to the plant, e.g. with the estimator's scale factors (state_estimator.h).
  // Throws std::invalid_argument for parameters that ValidateAircraft refuses.
  void SetModel(const AircraftParams& aircraft);
  const AircraftParams& Model() const;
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
