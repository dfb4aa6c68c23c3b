// Primal-dual interior-point method on a ShootingTranscription (after Waechter & Biegler's
// IPOPT, 2006): the globaliser of the landing OCP.
//
//   min f(p) - tau sum ln s_i   s.t.  c(p) = 0,  g(p) + s = 0,  s > 0      (f = J / 2)
//
// Far from feasibility the constraint curvature is left out (Gauss-Newton: the reduced
// KKT matrix is the convex cost Hessian plus barrier terms, so every step is well defined);
// once the primal infeasibility is small the exact Hessian takes over for fast local
// convergence (exact_hessian_after_error).
//
// Each step solves the symmetric reduced KKT system
//   [ W + G^T S^-1 M G + dw I    C^T   ] [dp]   [ -grad L + G^T (mu - tau/s - S^-1 M (g+s)) ]
//   [ C                         -dc I  ] [dl] = [ -c                                       ]
// with W the exact Hessian of the Lagrangian (the defect curvature lambda^T d2F that
// Gauss-Newton drops, by second-order forward-mode AD: internal/hessian_jet.h), solved stage
// by stage by a Riccati recursion (the default) or by a sparse LDL^T of the whole matrix
// (InteriorPointOptions::linear_solver). The regularised matrix is quasi-definite when
// W + G^T S^-1 M G + dw I > 0, and the factorisation's pivot signs give the inertia: dw grows
// until there are exactly np positive pivots (inertia correction), which makes every step a
// descent direction.
// Steps keep s, mu > 0 (fraction to the boundary) and are accepted by backtracking on the
// l1 merit phi + nu theta (barrier objective phi = f - tau sum ln s, infeasibility
// theta = |c|_1 + |g + s|_1, nu raised until the step is a descent direction); a rejected
// full step first gets up to four second-order corrections (IPOPT's).
// tau decreases monotonically (Fiacco-McCormick) once the barrier problem is solved to
// kappa_eps * tau.
//
// Why an interior point and not the augmented Lagrangian over Ceres LM of the design
// sketch: the penalty loop stalls near max defect 1e-3 on this problem, in a basin that
// cheats on the pitch defects, and a Newton step on the KKT system from there did not
// converge. The functors and Jets are the same; only the outer solver differs.
#ifndef PERCHLAND_OCP_INTERIOR_POINT_H_
#define PERCHLAND_OCP_INTERIOR_POINT_H_

#include <chrono>
#include <limits>
#include <memory>
#include <string>

#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"

namespace perchland {

struct InteriorPointOptions {
  int max_iterations = 1500;
  double tolerance = 1e-9;              // KKT error (scaled as in IPOPT) at tau = 0
  double constraint_tolerance = 1e-10;  // max |c|, |g + s| at the end
  // IPOPT's acceptable termination: the solve also stops (not converged, `acceptable` set)
  // when the KKT error has stayed at or below acceptable_tolerance, with the constraints
  // within constraint_tolerance, for acceptable_iterations iterations in a row; 0 turns it
  // off. Such a point is feasible and as good a landing (or continuation seed) as the
  // converged one a few iterations away, which the solve sometimes never reaches (the error
  // stalls near 1e-6 for thousands of iterations).
  double acceptable_tolerance = 1e-5;
  int acceptable_iterations = 15;
  // Stops (not converged, `stalled` set) when the barrier parameter has not decreased for
  // this many iterations in a row: the barrier problem is not being solved, which on this OCP
  // means the iterates are not getting feasible or the steps have shrunk to nothing (failed
  // continuation steps sit at one tau for any budget, while steps that succeed have waited up
  // to ~3000 iterations: docs/results.md, "Known limits"). 0 turns it off.
  int stall_iterations = 0;
  // Stops (not converged, `stalled` set) when the infeasibility has not once been below
  // exact_hessian_after_error (> 0) within this many iterations: a continuation step that
  // has not come near feasibility by then is failing (docs/results.md, "Known limits"). 0 turns it
  // off.
  int max_iterations_to_exact = 0;
  double initial_tau = 0.1;
  double warm_start_tau = 1e-2;  // barrier parameter of a warm start
  double kappa_eps = 10.0;       // barrier problem solved when error <= kappa_eps * tau
  double kappa_tau = 0.2;        // tau <- min(kappa_tau tau, tau^theta_tau)
  double theta_tau = 1.5;
  double min_fraction_to_boundary = 0.99;
  double slack_push = 1e-2;  // initial slacks >= this
  double initial_bound_multiplier = 1.0;
  bool slack_reset = true;  // s <- max(s, -g) after each step
  // The Newton step's linear system: stage by stage (a Riccati recursion, O(N), the default),
  // or a sparse LDL^T of the whole reduced KKT matrix (AMD ordering; kept to check the other).
  enum class LinearSolver { kRiccati, kSparseLdlt };
  LinearSolver linear_solver = LinearSolver::kRiccati;
  double constraint_regularization = 1e-9;  // dc of the sparse LDL^T (the Riccati needs none)
  double armijo = 1e-4;
  int max_backtracks = 40;
  // The step length after a rejected trial: half of it (kHalving), or the minimiser of the
  // quadratic through the merit at 0, its slope and the rejected trial, kept within a tenth
  // and a half of the step (kInterpolation; fewer trial points per iteration: the
  // continuation's steps use it). The two reach different local optima from the same start.
  enum class Backtracking { kHalving, kInterpolation };
  Backtracking backtracking = Backtracking::kHalving;
  // Second-order corrections of a rejected full step (IPOPT's, up to 4): without them the
  // l1 merit can reject every full step near a solution (the Maratos effect). Tried in every
  // exact-Hessian iteration, and in a Gauss-Newton one when its primal infeasibility is at
  // most second_order_correction_infeasibility (the default: always). The continuation's
  // steps set 0: in their failing Gauss-Newton iterations a correction is rarely accepted and
  // costs a solve and trial points (ContinuationPlan, docs/results.md "Known limits").
  bool second_order_corrections = true;
  double second_order_correction_infeasibility = std::numeric_limits<double>::infinity();
  // Hessian of the Lagrangian: < 0 Gauss-Newton throughout (cost curvature and barrier
  // only: the reduced KKT matrix is then convex); 0 exact throughout; > 0 Gauss-Newton
  // until the primal infeasibility falls below this value, exact afterwards.
  // Why: from the linear guess Gauss-Newton reaches a feasible point where the exact Hessian
  // (strongly indefinite through the stall blend) does not; the exact Hessian then
  // converges to the KKT point in a few steps.
  double exact_hessian_after_error = 1e-3;
  // A restoration phase inside the solve (after IPOPT's, which is entered when the line search
  // can no longer make progress): after restoration_after iterations in a row whose step is
  // shorter than restoration_step while the primal infeasibility is above
  // constraint_tolerance, the infeasibility is minimised from the iterate (ocp/feasibility.h,
  // capped at restoration_max_iterations) and the solve goes on from there with fresh slacks
  // and multipliers at the same barrier parameter, at most max_restorations times. Why: far
  // from feasibility the l1 merit can pin the iterates where every step is cut to nothing,
  // for any budget; the infeasibility's own descent leaves that place (docs/results.md). 0
  // turns it off, the default: where no landing exists it spends max_restorations phases
  // before giving up (docs/results.md has what it lands and what it costs).
  int restoration_after = 0;
  double restoration_step = 1e-3;
  int max_restorations = 5;
  int restoration_max_iterations = 2000;
  bool log_progress = true;
  // Threads for the loops over the stages inside the solve (the evaluation of the pieces and
  // of each line-search trial point, the stage blocks, the step to the boundary), kept for the
  // solve's length (helpers wait between loops). 1: this thread only. The iterates are the
  // same bit for bit for any count. GenerateLanding sets it from GenerationOptions::threads
  // (and refuses options whose solver.threads is not the default).
  int threads = 1;
  // Wall-clock deadline: checked before each iteration; reached, the solve stops with the
  // message "time limit". GenerateLanding sets it from GenerationOptions::max_seconds (and
  // refuses options whose solver.deadline is not the default).
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();

  // True when every field is usable; else *error names each bad field and why.
  bool Validate(std::string* error = nullptr) const;
};

struct InteriorPointSummary {
  bool converged = false;
  bool acceptable = false;  // stopped by the acceptable termination (converged is false)
  bool stalled = false;     // stopped by stall_iterations or max_iterations_to_exact
  std::string message;
  int iterations = 0;
  int inertia_corrections = 0;       // factorisations repeated with a larger dw
  int exact_iterations = 0;          // iterations with the exact Hessian (the rest Gauss-Newton)
  int rejected_steps = 0;            // line searches that found no acceptable point
  int second_order_corrections = 0;  // steps accepted after a second-order correction
  int trial_points = 0;              // points the line searches evaluated (defects, bounds)
  int restorations = 0;              // restoration phases (InteriorPointOptions::restoration_after)
  double restoration_seconds = 0.0;
  double tau = 0.0;
  double kkt_error = 0.0;
  double objective = 0.0;  // J
  double max_defect = 0.0;
  double max_violation = 0.0;
  double seconds = 0.0;
  double factorization_seconds = 0.0;
  double evaluation_seconds = 0.0;   // derivatives at the iterates
  double line_search_seconds = 0.0;  // trial points
  std::string BriefReport() const;
};

// How a solve starts its multipliers.
enum class MultiplierStart {
  kInitialize,  // lambda = 0, mu = initial_bound_multiplier (a cold start)
  kWarmStart,   // the given ones, when their sizes match (a neighbouring solution); else
                // initialised as kInitialize
};

namespace internal {
class InteriorPointSolver;
}

// The interior point as an object that owns its workspace (every vector, stage block and the
// worker threads of options.threads), as acados' and OCS2's solvers do: a solve of a size
// solved before allocates nothing and touches no fresh memory. Keep one per thread that solves
// many problems (a continuation, a study); not reentrant, not for two threads at once.
class InteriorPoint {
 public:
  InteriorPoint();
  ~InteriorPoint();
  InteriorPoint(InteriorPoint&&) noexcept;
  InteriorPoint& operator=(InteriorPoint&&) noexcept;

  // Solves `ocp` from `trajectory` (in/out, on the problem's grid) with `multipliers` (in/out).
  // The problem must have a fixed u_0 (fixed_initial_input) and at most
  // ShootingTranscription::kMaxNodeRows rows per node; a problem or call that breaks this
  // returns at once, not converged, its message naming why. `options` is assumed valid
  // (InteriorPointOptions::Validate).
  InteriorPointSummary Solve(const ShootingTranscription& ocp, const InteriorPointOptions& options,
                             Trajectory* trajectory, Multipliers* multipliers,
                             MultiplierStart start = MultiplierStart::kInitialize);

 private:
  std::unique_ptr<internal::InteriorPointSolver> solver_;
};

// One solve with a solver of its own (its workspace allocated for this solve only).
InteriorPointSummary SolveInteriorPoint(const ShootingTranscription& ocp,
                                        const InteriorPointOptions& options, Trajectory* trajectory,
                                        Multipliers* multipliers,
                                        MultiplierStart start = MultiplierStart::kInitialize);

}  // namespace perchland

#endif  // PERCHLAND_OCP_INTERIOR_POINT_H_
