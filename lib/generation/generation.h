// The landing OCP of docs/method.md, "Generation OCP" (paper section III-B): build the
// multiple-shooting transcription from a Scenario and solve it to a feasible, locally optimal
// reference.
//
// Pipeline:
//   1. start: the linear guess (docs/method.md, "Generation OCP"), a user guess, or a previous
//      solution with its multipliers (warm start: tried first, falls back to 2-3);
//   2. thrust-weight homotopy: solve with 3x the thrust weight, then the true problem
//      warm-started from it; and the direct solve from the start (on a second thread when
//      there are two cores); keep the lower landing.
//      Each solve is the primal-dual interior point of ocp/interior_point.h (Gauss-Newton
//      steps until the infeasibility is below 1e-3, exact-Hessian steps to KKT error 1e-10);
//   3. for a headwind with t_f stretched, when 2 found nothing feasible: the continuation
//      plan (continuation.h; a given GenerationOptions::continuation_plan runs before 1-2);
//   4. when still nothing is feasible: the infeasibility minimised from the last iterate
//      (ocp/feasibility.h): solved again from a feasible point found there, or reported as
//      local infeasibility (GenerationResult::infeasibility);
//   5. independent check of every landing: re-integrate the returned inputs and test every
//      bound (verification.h); the status is read off that check, not off the solver.
// Why an interior point and not a penalty loop over Ceres LM: see ocp/interior_point.h.
#ifndef PERCHLAND_GENERATION_H_
#define PERCHLAND_GENERATION_H_

#include <limits>
#include <optional>
#include <string>

#include "perchland/generation/continuation.h"
#include "perchland/generation/result.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/interior_point.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct GenerationOptions {
  // Where to start. Empty: the linear guess of docs/method.md, "Generation OCP". A user guess
  // (another planner's trajectory; on another grid of the same horizon it is resampled) replaces
  // it. With `warm_start_multipliers` as well (a previous solution of a neighbouring problem, e.g.
  // GenerationResult::multipliers) the solver starts from its primal-dual point; if that fails it
  // falls back to a cold start from the linear guess.
  std::optional<Trajectory> initial_guess;
  std::optional<Multipliers> warm_start_multipliers;

  InteriorPointOptions solver;
  // > 1: first solve with thrust_weight times this factor from the start above, then the
  // true problem warm-started from that solution (a homotopy that reaches a lower optimum
  // of the nominal landing than the direct solve; README, "Known limits"). 1 disables it.
  double thrust_weight_homotopy = 3.0;
  double homotopy_tolerance = 1e-4;  // KKT and constraint tolerance of that first solve
  // Also solve directly from the start and keep the lower of the two converged landings
  // (over the start grid neither path is always lower).
  bool also_solve_directly = true;
  // Threads for the two paths above, which are independent: 0 = two when the machine has
  // two cores or more, 1 = one after the other (e.g. inside a study that already runs cases
  // in parallel). The result is the same either way.
  int threads = 0;
  // When nothing converged from the start and the scenario's t_f was stretched for a
  // headwind: run DefaultHeadwindPlan (continuation.h).
  bool horizon_continuation = true;
  // A plan to run before the cold start (e.g. PlanFromLanding: from a landing at another
  // wind). When it reaches the scenario, its landing is returned; else the pipeline goes on
  // with the cold start (unless cold_start_after_continuation is false) and the default plan.
  std::optional<ContinuationPlan> continuation_plan;
  bool cold_start_after_continuation = true;
  double feasibility_tolerance = 1e-6;  // on defects and every bound, by re-integration
  // Wall-clock limit of the whole call [s] (continuations included). When it is reached the
  // solves stop and the best verified landing of this scenario found so far is returned with
  // its own status (kConverged / kFeasible), or kInfeasible when there is none;
  // GenerationResult::time_limit_reached says so and the reason names the limit.
  double max_seconds = std::numeric_limits<double>::infinity();
  bool log_progress = true;  // glog lines per barrier level

  // True when every field (the solver's too) is usable; else *error names each bad field.
  // GenerateLanding returns kInvalidInput with that message.
  bool Validate(std::string* error = nullptr) const;
};

// The transcription of the landing OCP on the scenario's grid (or a grid with arc length
// scenario.dt * grid_factor, t_f on a node, the horizon past t_f rounded up), the fixed
// start being `trim` placed at (x0, z0).
ShootingTranscription BuildLandingTranscription(const AircraftParams& aircraft,
                                                const Scenario& scenario, const TrimResult& trim,
                                                int grid_factor = 1);

// The linear initial guess of docs/method.md, "Generation OCP" on the transcription's grid.
Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& scenario,
                              const TrimResult& trim);

// A guess for a scenario with another t_f from a solved landing (the continuation of
// docs/method.md, "Choices where the paper is silent"): the target's node at time t' takes
// the source's node at t = t' tf_src / tf_target (past t_f the prediction part is mapped one
// to one), positions and attitude as they were, body velocities and pitch rate scaled by
// tf_src / tf_target, inputs as they were. States are interpolated linearly, inputs sampled.
// Precondition: the source has a t_f (tf_index >= 1).
Trajectory TimeStretchedGuess(const Trajectory& source, const ShootingTranscription& target);

// Never throws for a normal outcome: infeasible or unconverged is a status with a reason.
GenerationResult GenerateLanding(const AircraftParams& aircraft, const Scenario& scenario,
                                 const GenerationOptions& options = GenerationOptions());

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_H_
