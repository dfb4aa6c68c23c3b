// The landing OCP of docs/method.md, "Generation OCP" (paper section III-B): build the
// multiple-shooting transcription from a Scenario and solve it to a feasible, locally optimal
// reference.
//
// Pipeline:
//   1. start: the linear guess (docs/method.md, "Generation OCP"), a user guess, or a previous
//      solution with its multipliers (warm start: tried first, falls back to 2-3);
//   2. the cold-start paths (GenerationOptions::cold_start_paths): the direct solve and
//      thrust-weight homotopies from the start, on as many threads as there are cores; keep
//      the lowest converged landing.
//      Each solve is the primal-dual interior point of ocp/interior_point.h (Gauss-Newton
//      steps until the infeasibility is below the path's switch, exact-Hessian steps to KKT
//      error 1e-9; the Newton systems by a Riccati recursion);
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
#include <vector>

#include "perchland/generation/arrival_time.h"
#include "perchland/generation/continuation.h"
#include "perchland/generation/result.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/interior_point.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/ocp_factory.h"
#include "perchland/ocp/transcription.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// One way to solve the landing OCP from the start. thrust_weight_factor 1: the direct solve
// (stage kColdStart). > 1: a thrust-weight homotopy: the OCP with its thrust weight times this
// factor, solved to GenerationOptions::homotopy_tolerance (kThrustHomotopy), then the true
// problem warm-started from that solution (kHomotopyWarmStart): a heavier thrust cost
// favours other basins (the homotopy reaches lower optima of the nominal landing than the
// direct solve at many starts, not at all).
struct ColdStartPath {
  double thrust_weight_factor = 1.0;
  // Replaces InteriorPointOptions::exact_hessian_after_error on this path when set.
  std::optional<double> exact_hessian_after_error;
  // Caps each of the path's solves when > 0 (else the solver's max_iterations): a path that
  // has not converged by then is given up, another path may have.
  int max_iterations = 0;
  // Replaces InteriorPointOptions::restoration_after on this path when set (the solve's
  // restoration phase after that many short steps in a row; 0 off).
  std::optional<int> restoration_after;
};

// The default cold-start paths (docs/method.md, "Cold start"); measured on the start grid.
std::vector<ColdStartPath> DefaultColdStartPaths();

struct GenerationOptions {
  // The state and input flown at t = 0 (both fixed in the OCP): a landing planned from any
  // state, e.g. a re-plan in flight (replan.h). Empty: the scenario's start, trimmed level
  // flight at (x0, z0) and airspeed0. A given start must be finite and before the net
  // (x < net_x), else kInvalidInput; the scenario's x0, z0 and airspeed0 are then not used.
  std::optional<LandingStart> start;
  // Where to start. Empty: the linear guess of docs/method.md, "Generation OCP". A user guess
  // (another planner's trajectory; on another grid of the same horizon it is resampled; on
  // another horizon, t_f + T_p, it is refused with kInvalidInput) replaces it. With
  // `warm_start_multipliers` as well (a previous solution of a neighbouring problem, e.g.
  // GenerationResult::multipliers) the solver starts from its primal-dual point; if that fails it
  // falls back to a cold start from the linear guess.
  std::optional<Trajectory> initial_guess;
  std::optional<Multipliers> warm_start_multipliers;
  // The interior point's exact_hessian_after_error in that warm start (the other solves use
  // solver's): exact from the first iteration by default. A primal-dual point near a KKT
  // point is where Newton converges fast; Gauss-Newton there (solver's 1e-3, right from the
  // linear guess) converges linearly (docs/results.md, 2026-12-24).
  double warm_start_exact_hessian_after_error = 0.0;
  // Caps every solve from a primal-dual point when > 0 (else solver.max_iterations): the warm
  // start, and a free t_f's primal-dual steps and polish, which keep the lower of this and
  // their own cap. A warm start that has not landed by then has failed, and the cold start
  // follows: a warm start that lands does so quickly, and one that fails would otherwise run
  // the solver's whole budget first (docs/results.md, 2026-12-24, third part).
  int warm_start_max_iterations = 0;
  // With a warm start that landed at a J above (1 + this) times the J of its own guess (the
  // neighbouring solution's cost on this problem): the first cold-start path (the direct
  // solve) from the start's linear guess as well, the lower of the two landings kept, a
  // feasible one too (SolveCold's paths rank converged first; here the J decides, as the
  // point is to leave a poor basin), the stages of both reported. A neighbouring problem may have
  // its optimum in another basin, and a landing that costs much more than the plan it came from
  // is where that shows (docs/results.md, 2026-12-24, third part). Infinity (the default): never.
  double solve_from_guess_above_warm_cost = std::numeric_limits<double>::infinity();

  // The interior point's settings, but its threads and deadline: those are set from `threads`
  // and `max_seconds` below (GenerateLanding refuses other values there).
  InteriorPointOptions solver;
  // The cold start: each path solves from the start above on its own (on up to `threads`
  // threads); the lowest converged landing is kept (ties: the earlier path). Over the start
  // grid no single path finds the lowest optimum at every start (docs/results.md, "Known limits").
  std::vector<ColdStartPath> cold_start_paths = DefaultColdStartPaths();
  // Runs the paths one after another in list order, stopping at the first that lands (a
  // quick landing rather than the lowest of all paths): a re-plan's fallback, where the
  // direct solve usually lands and the homotopies would only add time (ReplanOptions).
  bool cold_start_until_landed = false;
  double homotopy_tolerance = 1e-4;  // KKT and constraint tolerance of a homotopy's first solve
  // Threads of the generator: 0 = one per core, 1 = this thread only (e.g. inside a study that
  // already runs cases in parallel). The cold-start paths, which are independent, run side by
  // side on them; a solve that runs alone (one cold-start path, a warm start, each step of a
  // continuation) splits its loops over the stages on them, on grids of 400 arcs or more
  // (this sets InteriorPointOptions::threads). The result is the same either way.
  int threads = 0;
  // When nothing converged from the start and the scenario's t_f was stretched for a
  // headwind: run DefaultHeadwindPlan (continuation.h).
  bool horizon_continuation = true;
  // A plan to run before the cold start (e.g. PlanFromLanding: from a landing at another
  // wind). When it reaches the scenario, its landing is returned; else the pipeline goes on
  // with the cold start (unless cold_start_after_continuation is false) and the default plan.
  std::optional<ContinuationPlan> continuation_plan;
  bool cold_start_after_continuation = true;
  // A free arrival time (Scenario::tf_range): the search's steps (arrival_time.h).
  ArrivalTimeOptions arrival_time;
  // Step 4 of the pipeline: when nothing is feasible, minimise the infeasibility (the reason
  // then says whether the scenario is locally infeasible). A caller that tries many guesses
  // and drops the failures (RunStartStudy's neighbour rounds) turns it off.
  bool restore_feasibility = true;
  double feasibility_tolerance = 1e-6;  // on defects and every bound, by re-integration
  // Wall-clock limit of the whole call [s] (continuations included). When it is reached the
  // solves stop and the best verified landing of this scenario found so far is returned with
  // its own status (kConverged / kFeasible), or kInfeasible when there is none;
  // GenerationResult::time_limit_reached says so and the reason names the limit.
  double max_seconds = std::numeric_limits<double>::infinity();
  bool log_progress = true;  // glog lines per barrier level
  // The interior point whose workspace this call's solves on this thread use (a caller that
  // generates many landings on one thread keeps one: a solve of a size solved before then
  // allocates nothing and touches no fresh memory). Null: one of the call's own. Not for two
  // calls at once; nested calls (a continuation's) pass it on.
  InteriorPoint* workspace = nullptr;

  // True when every field (the solver's too) is usable; else *error names each bad field.
  // GenerateLanding returns kInvalidInput with that message.
  bool Validate(std::string* error = nullptr) const;
};

// The linear initial guess of docs/method.md, "Generation OCP" on the transcription's grid:
// from the trimmed start (x0, z0, airspeed0, the trim's AoA and pitch, no pitch rate), or
// from a given start's position and air data, to the scenario's guess terminal point.
Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& scenario,
                              const TrimResult& trim);
Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& scenario,
                              const LandingStart& start);

// A guess for a scenario with another t_f from a solved landing (the continuation of
// docs/method.md, "Choices where the paper is silent"): the target's node at time t' takes
// the source's node at t = t' tf_src / tf_target (past t_f the prediction part is mapped one
// to one), positions and attitude as they were, body velocities and pitch rate scaled by
// tf_src / tf_target, inputs as they were. States are interpolated linearly, inputs sampled.
// Throws std::invalid_argument when the source or the target has no t_f (tf_index < 1) or the
// source no arcs.
Trajectory TimeStretchedGuess(const Trajectory& source, const ShootingTranscription& target);

// Never throws for a normal outcome: infeasible or unconverged is a status with a reason.
GenerationResult GenerateLanding(const AircraftParams& aircraft, const Scenario& scenario,
                                 const GenerationOptions& options = GenerationOptions());

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_H_
