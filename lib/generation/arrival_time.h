// A free arrival time (docs/method.md, "Free arrival time"): t_f as a decision within an
// interval, for the landing and the re-plan.
//
// The landing OCP keeps t_f on a node of the scenario's grid (the tracker, the reference file
// and the re-plan all run on that grid), so t_f ranges over the grid's times in the interval
// and the free-t_f optimum is the lowest of J*(t_f), the landing at a fixed t_f. The search:
//   1. the fixed-t_f landing at the first t_f (Scenario::tf clamped into the interval), from
//      the start's guess with the whole pipeline of GenerateLanding;
//   2. when it has no landing: probes from the linear guess on a grid of probe_step seconds
//      across the interval: outward from the first t_f while the infeasibility falls, the
//      side `prefer_later` names first (a headwind needs more time: GenerateLanding prefers
//      later t_f in one), then at half the step either side of the least infeasible,
//      halving down to one arc, then the rest of the grid, until one lands. When none does,
//      every probe of the grid is solved again with the infeasibility minimised
//      (ocp/feasibility.h): the scenario is infeasible over the interval when each stays > 0
//      (the report lists them);
//   3. a pattern search of J*: the t_f one step either side of the best landing, each solved
//      warm from that landing stretched onto its grid (TimeStretchedGuess); a lower landing
//      moves the best there (the same direction is tried first next, the step times `grow`),
//      else the step halves, down to one arc. It ends at a landing whose neighbours one arc
//      either side are not lower (a local minimum of J* on the grid).
#ifndef PERCHLAND_GENERATION_ARRIVAL_TIME_H_
#define PERCHLAND_GENERATION_ARRIVAL_TIME_H_

#include <chrono>
#include <functional>

#include "perchland/generation/result.h"
#include "perchland/problem/scenario.h"

namespace perchland {

struct ArrivalTimeOptions {
  double first_step = 2.0;  // [s] the pattern search's first step (rounded to whole arcs)
  double probe_step = 2.5;  // [s] the spacing of step 2's probes (rounded to whole arcs)
  // The factor the pattern search's step grows by after a step that lowered J (>= 1). A
  // landing's search starts wide (2 s) and only shrinks; a re-plan's starts one arc from a t_f
  // that is already near its optimum (the plan's, moved for a wind change), and keeps to one
  // arc: the optimum is mostly within an arc there (docs/results.md), and a grown step
  // overshoots it.
  double grow = 1.0;
  // Whether the pattern search solves a t_f again that has landed, when the best has moved
  // since (a warm start from another landing can end in another local minimum of that
  // fixed-t_f problem). A re-plan's does not: the repeats cost more than they found.
  bool resolve_landed = true;
  // Whether a step starts from the best landing's primal-dual point (its multipliers mapped
  // onto the step's t_f; then, when that has not landed, from its trajectory alone) or from
  // its trajectory alone. A re-plan's one-arc steps land fast from there; the landing's wide
  // steps mostly do not, and would be tried twice (docs/results.md, 2026-12-24).
  bool primal_dual_steps = false;
  // Whether the pattern search takes J* as unimodal around its best: a t_f is then not tried
  // when a landing between it and the best is higher (past a rise, J* is taken to rise on):
  // saves the grown step back past the t_f the search came from (docs/results.md).
  bool assume_unimodal = false;
  // Whether the search ends by solving its best landing on at its t_f when that is not a KKT
  // point (a step that stopped at max_step_iterations with a lower feasible J), as a step is
  // solved (from its primal-dual point with primal_dual_steps, else from its trajectory) but
  // with the warm start's cap; a converged landing not higher replaces it. Lets the steps stop
  // early without ending the search off a KKT point (docs/results.md).
  bool polish = false;
  // Interior-point iterations of a pattern-search step (a warm start that has not converged
  // by then has failed: the step halves).
  int max_step_iterations = 300;
  bool Validate(std::string* error = nullptr) const;  // positive and finite, grow >= 1

  // A re-plan's search (ReplanOptions' default): steps of one arc of 0.1 s, no t_f solved
  // twice (but the polish's), 40 iterations a step, primal-dual steps, J* taken as unimodal
  // (which only matters once a user grows the steps), the best polished to a KKT point. Why:
  // the plan's t_f is near a local minimum of J*, where wide steps mostly fail and one-arc
  // steps from the primal-dual point land or wander (the measurements: docs/results.md,
  // 2026-12-24).
  static ArrivalTimeOptions ForReplan();
};

// How a fixed-t_f landing of the search starts.
enum class FixedArrivalStart {
  kGuess,    // from the start's guess, no infeasibility minimisation (a probe)
  kWarm,     // from the landing `warm` (a step of the pattern search)
  kCertify,  // from the guess, minimising the infeasibility when nothing lands
  kPolish,   // from the landing `warm` at its own t_f, on to a KKT point
             // (ArrivalTimeOptions::polish)
};
// One fixed-t_f landing of the search at `tf` [s]; `warm` is set for kWarm and kPolish only.
// GenerateLanding gives its own solves; a test may give any.
using FixedArrivalSolve = std::function<GenerationResult(double tf, FixedArrivalStart start,
                                                         const GenerationResult* warm)>;

// Runs the search of the header over the grid times k dt in `range` (which must hold one),
// from tf_start. Returns the lowest landing found, its GenerationResult::arrival_time filled
// (every sample; the chosen t_f); when none, the sample nearest to feasible with its reason,
// status kInfeasible (or kInvalidInput when a solve said so). Stops before a solve once
// `deadline` has passed (ArrivalTimeReport::time_limit_reached).
GenerationResult SearchArrivalTime(
    const Interval& range, double dt, double tf_start, bool prefer_later,
    const FixedArrivalSolve& solve, const ArrivalTimeOptions& options,
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

}  // namespace perchland

#endif  // PERCHLAND_GENERATION_ARRIVAL_TIME_H_
