// Continuation for landings that do not converge from the linear guess (docs/method.md,
// "Continuation"): the landing is reached from one that does converge through a sequence of
// neighbouring problems, each solve started from the previous landing stretched onto the next
// grid (TimeStretchedGuess). A ContinuationPlan says which problems, as data: paths tried in
// order, each a start and an ordered list of legs, each leg one quantity (t_f or the wind)
// moved from one value to another by a step rule. RunContinuationPlan runs a plan with any
// solve function; GenerateLanding runs DefaultHeadwindPlan (or GenerationOptions::
// continuation_plan) with its own solves, and the wind study builds its chain back with
// PlanFromLanding.
#ifndef PERCHLAND_GENERATION_CONTINUATION_H_
#define PERCHLAND_GENERATION_CONTINUATION_H_

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "perchland/generation/result.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

enum class ContinuationQuantity {
  kFinalTime,  // t_f [s] at a fixed wind
  kWind,       // the steady wind u_s [m/s]; t_f follows it by ContinuationLeg::tf_per_wind
};
const char* ContinuationQuantityName(ContinuationQuantity q);  // "t_f", "u_s"

// A problem of the continuation: the landing scenario at this wind and time at the net.
struct ContinuationPoint {
  double wind_us = 0.0;  // [m/s], positive = tailwind
  double tf = 0.0;       // [s]
};

// How a leg moves: a first step; after a failed solve a step half as long as the failed one,
// down to min_step (a shorter one fails the leg); after a success the step doubles up to
// max_step when max_step >= step (with max_step = step it regrows to the first step), else it
// stays. The success right after a failure does not grow the step (the next one does).
struct ContinuationStepRule {
  double step = 1.0;
  double min_step = 0.1;
  double max_step = 0.0;
};

struct ContinuationLeg {
  ContinuationQuantity quantity = ContinuationQuantity::kFinalTime;
  double from = 0.0;  // where the leg starts (the previous leg's `to`, or the path's start)
  double to = 0.0;
  ContinuationStepRule rule;
  // kWind: t_f moves with the wind, t_f = t_f(from) + tf_per_wind * (u_s - from) [s per m/s]
  // (-headwind_stretch for the stretched horizon of docs/method.md); 0 keeps t_f.
  double tf_per_wind = 0.0;
  // kWind: a failed step is tried again as an L before it is halved: the new wind at the old
  // t_f, then t_f over to the new wind's by this rule.
  std::optional<ContinuationStepRule> l_retry;
};

// How a path starts.
enum class ContinuationStartKind {
  kGivenLanding,  // ContinuationPath::start_landing, a landing at `start` (no solve)
  kColdStart,     // GenerateLanding's cold start from the linear guess; must be feasible
  // The direct solve from the linear guess with the plan's iteration budget; its last iterate,
  // feasible or not, is the first step's guess (the unstretched t_f of a headwind is often
  // not solved to feasibility, but lands near enough for the t_f leg).
  kDirectSolve,
};

// A start and its legs.
struct ContinuationPath {
  ContinuationPoint start;
  ContinuationStartKind start_kind = ContinuationStartKind::kColdStart;
  std::optional<Trajectory> start_landing;  // kGivenLanding
  std::vector<ContinuationLeg> legs;
  ContinuationPoint End() const;  // where the legs lead
  std::string Describe() const;   // "from the guess at u_s = -2, t_f = 24: t_f to 44 (step 2); ..."
};

struct ContinuationPlan {
  std::vector<ContinuationPath> paths;  // tried in order; the first that reaches its end wins
  int max_iterations_per_solve = 1500;  // interior-point iterations of each solve
  // A step's solve gives up once the barrier parameter has not decreased for this many
  // iterations in a row (InteriorPointOptions::stall_iterations; 0: never): a failed step is
  // known early and retried shorter. Not applied to a kDirectSolve start, whose last iterate
  // is the first step's guess.
  int stall_iterations_per_step = 1000;
  // And once its infeasibility has not come below exact_hessian_after_error_per_step within
  // this many iterations (InteriorPointOptions::max_iterations_to_exact; 0: never).
  int max_iterations_to_exact_per_step = 500;
  // InteriorPointOptions::exact_hessian_after_error of each step. A step starts at a
  // neighbour's landing, where the exact Hessian from an infeasibility of 0.1 on converges in
  // far fewer iterations than Gauss-Newton to 1e-3 (the start from the linear guess needs the
  // latter; docs/results.md, "Known limits").
  double exact_hessian_after_error_per_step = 0.1;
  // InteriorPointOptions::second_order_correction_infeasibility of each step; 0: corrections
  // in the exact-Hessian iterations only (in a failing step's Gauss-Newton iterations they
  // are seldom accepted and cost trial points: docs/method.md, "Continuation").
  double second_order_correction_infeasibility_per_step = 0.0;
  // When > 0: once a path reaches its end, one step to a headwind this much stronger [m/s] at
  // the same t_f and one back; the lower of the two landings at the end is kept. A stronger
  // headwind at a fixed t_f lowers J, and the way back often keeps a lower basin than the
  // path reached (docs/results.md, "Known limits").
  double end_excursion_wind = 0.0;
  // When not empty: after the excursion, these legs from the end out and back to it (they
  // must end where they start); the lower of the two landings at the end is kept. The default
  // plans past the anchor go 1 m/s stronger by L steps and come back over the wind with t_f
  // following, the way the wind study's chain back reaches lower landings than the way out.
  std::vector<ContinuationLeg> end_round_trip;
  std::string Describe() const;
  // True when every path chains (each leg starts where the previous one or the start ends),
  // every step rule can move (0 < min_step <= step), the paths end at one point and the
  // round trip chains from it back to it; else *error names the first problem.
  bool Validate(std::string* error = nullptr) const;
};

// The default plan for a headwind scenario whose t_f was stretched (docs/method.md,
// "Continuation"); an empty plan when the scenario has no stretched t_f. Winds weaker than
// kContinuationAnchorWind: t_f from the unstretched value at the scenario's wind; else the
// anchor's landing (its t_f leg, 0.5 m/s stronger and back), then over the wind to this one
// with t_f following (these two swapped from half the anchor's wind on); else half the wind
// from the guess and over the wind in four steps; else the calm landing over the wind in four
// steps. At the anchor: the same without the anchor's path.
// Stronger: each of the anchor's paths, then L steps of 0.5 m/s: the wind at a fixed t_f,
// then t_f over to the new wind's, and at the end the round trip (1 m/s stronger by L steps,
// back over the wind). Every plan ends with the excursion (0.5 m/s stronger at the final t_f
// and back), before the round trip.
constexpr double kContinuationAnchorWind = -2.0;  // [m/s]
ContinuationPlan DefaultHeadwindPlan(const Scenario& scenario);

// One path from a given landing of the scenario at another wind `from` (its t_f stretched as
// the scenario's is) to the scenario's wind: into a stronger headwind by the default plan's
// L steps and end excursion, into a weaker one over the wind with t_f stretched along and L
// retries (the wind study's chain back). Preconditions, checked by FitLandingToWind: both
// winds are headwinds or calm and they differ (at the scenario's own wind the landing is a
// warm start, GenerationOptions::initial_guess), and the landing's tf_index is at the t_f of
// from_wind_us.
ContinuationPlan PlanFromLanding(const Scenario& scenario, const Trajectory& landing,
                                 double from_wind_us);

// Readies a landing of unknown t_f (read from a file, given as arrays) for PlanFromLanding:
// sets its tf_index at the t_f of `from_wind_us` (the scenario's t_f with its headwind stretch
// moved to that wind). False, with *error saying why, when a wind is a tailwind, the two winds
// are equal, t_f there is under a step, or the landing does not span that t_f plus T_p
// (Trajectory::SpansHorizon).
bool FitLandingToWind(const Scenario& scenario, double from_wind_us, Trajectory* landing,
                      std::string* error);

// What RunContinuationPlan did.
struct ContinuationOutcome {
  bool reached = false;   // a feasible landing at the plan's end point
  GenerationResult last;  // the last solve (the landing at the end when reached)
  int solves = 0;
  StageReport totals;  // iterations, exact iterations, inertia corrections of every solve
  std::string path;    // what was run, for the stage message
};

// One solve of the continuation: the problem at `point`, from `guess` stretched onto its grid
// (a step), or, when guess is null, a path's start from the linear guess solved as `start`
// says (kColdStart or kDirectSolve). Returns the solve's result; `Feasible()` decides.
using ContinuationSolve = std::function<GenerationResult(
    const ContinuationPoint& point, const Trajectory* guess, ContinuationStartKind start)>;

// Runs the plan: each path's start, then its legs, every solve from the previous feasible
// landing; a path that fails a leg gives way to the next path. Stops before a solve once
// `deadline` has passed. Throws std::invalid_argument (with Validate's message) when
// plan.Validate() fails.
ContinuationOutcome RunContinuationPlan(
    const ContinuationPlan& plan, const ContinuationSolve& solve,
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max(),
    bool log_progress = false);

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_CONTINUATION_H_
