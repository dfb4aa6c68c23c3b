// What GenerateLanding returns: the status read off the independent check, the landing, and a
// report per stage of the pipeline (generation.h).
#ifndef PERCHLAND_GENERATION_RESULT_H_
#define PERCHLAND_GENERATION_RESULT_H_

#include <optional>
#include <string>
#include <vector>

#include "perchland/generation/phases.h"
#include "perchland/generation/verification.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/feasibility.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

enum class GenerationStatus {
  kConverged,     // feasible to feasibility_tolerance and KKT-converged
  kFeasible,      // feasible, but the solver did not meet its optimality tolerance
  kInfeasible,    // no point within feasibility_tolerance found
  kInvalidInput,  // the scenario or options cannot be solved as given (no trim, ...)
};
const char* GenerationStatusName(GenerationStatus s);

// The stages of GenerateLanding and of the studies' second passes (values stored in study files:
// new ones go last).
enum class GenerationStage {
  kWarmStart,            // from the given guess and multipliers
  kThrustHomotopy,       // the heavier-thrust-weight solve
  kHomotopyWarmStart,    // the true problem from the homotopy's solution
  kColdStart,            // the direct solve from the guess
  kHorizonContinuation,  // a continuation plan (continuation.h): t_f / wind for headwinds
  // Nothing feasible found: the infeasibility minimised from the last iterate
  // (ocp/feasibility.h); a feasible point found there is solved again from it.
  kFeasibilityRestoration,
};
// "warm_start", "thrust_homotopy", ... (snake_case, as in summary.json and study.csv).
const char* GenerationStageName(GenerationStage stage);

struct StageReport {
  GenerationStage stage = GenerationStage::kColdStart;
  // Interior-point iterations (kHorizonContinuation: of all its solves; for
  // kFeasibilityRestoration the Levenberg-Marquardt iterations of the minimisation).
  int iterations = 0;
  int exact_iterations = 0;  // of which with the exact Hessian
  int inertia_corrections = 0;
  double seconds = 0.0;
  double objective = 0.0;
  double max_defect = 0.0;
  double max_violation = 0.0;
  bool converged = false;
  std::string message;
  // The cold-start path's thrust-weight factor (ColdStartPath; 1 for the direct solve and
  // for the stages outside the cold start).
  double thrust_weight_factor = 1.0;
};

// One fixed-t_f landing of a free-arrival-time search (arrival_time.h).
struct ArrivalTimeSample {
  double tf = 0.0;  // [s]
  // From the start's guess (the linear guess, or the caller's: a re-plan's plan flown), else
  // warm from the best landing then (a step of the pattern search).
  bool from_guess = false;
  bool certified = false;  // solved with the infeasibility minimised when nothing landed
  // The stage whose solve the sample's result is (GenerationResult::found_by): kWarmStart
  // for a re-plan's first solve from its plan and for a primal-dual step.
  GenerationStage found_by = GenerationStage::kColdStart;
  GenerationStatus status = GenerationStatus::kInfeasible;
  double objective = 0.0;
  // max(defect, violation) of the landing by re-integration; for a landing from the guess
  // with none feasible, the infeasibility minimised (ocp/feasibility.h) when it ran.
  double infeasibility = 0.0;
  double seconds = 0.0;
};

// What a free-arrival-time search did (arrival_time.h).
struct ArrivalTimeReport {
  Interval range;                          // the interval searched [s]
  double tf = 0.0;                         // the t_f chosen [s] (0: no landing)
  double tf_start = 0.0;                   // where the search started [s]
  std::vector<ArrivalTimeSample> samples;  // in the order solved
  // No landing at any probe across the interval; each probe's infeasibility is > 0.
  bool infeasible_over_range = false;
  bool time_limit_reached = false;
  // "t_f = 26.3 s of [15, 90] (14 fixed-t_f solves, 3 from the guess, 12 landed; ...)"
  std::string Describe() const;
};

struct GenerationResult {
  GenerationStatus status = GenerationStatus::kInvalidInput;
  std::string reason;  // why the status is not kConverged (empty when it is)
  Trajectory trajectory;
  Multipliers multipliers;
  TrimResult trim;
  double objective = 0.0;           // J = sum_{k>=1} dt (w_t delta_t^2 + w_r |u_k - u_{k-1}|^2)
  VerificationReport verification;  // independent re-integration check
  // When nothing feasible was found: the infeasibility minimised from the last iterate. A
  // local minimiser with positive violation (infeasibility.local_minimiser) is the reason
  // the status gives.
  std::optional<InfeasibilityReport> infeasibility;
  double stationarity = 0.0;  // ||grad_p L||_inf at the returned multipliers
  double kkt_error = 0.0;     // the solver's scaled KKT error at the end
  std::vector<StageReport> stages;
  GenerationStage found_by = GenerationStage::kColdStart;  // the stage whose landing this is
  double solve_seconds = 0.0;
  bool time_limit_reached = false;  // GenerationOptions::max_seconds stopped the search
  LandingPhases phases;
  // A free arrival time (Scenario::tf_range): the search; the landing's t_f is
  // trajectory.tf_index * dt = arrival_time->tf.
  std::optional<ArrivalTimeReport> arrival_time;

  bool Feasible() const {
    return status == GenerationStatus::kConverged || status == GenerationStatus::kFeasible;
  }
  // The iterations, exact-Hessian iterations and inertia corrections of every stage, summed
  // (the other fields of the report left at their defaults).
  StageReport Totals() const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_RESULT_H_
