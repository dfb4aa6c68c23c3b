// Powell-Hestenes-Rockafellar augmented Lagrangian over Ceres (DESIGN.md, "The constrained
// problem as least squares"). Each inner problem is one ceres::Solve of
//   cost residuals                                   (already sqrt(w) * (...))
//   sqrt(rho_b) (c_j + lambda_j / rho_b)             each defect row
//   sqrt(rho_b) max(0, g_i + mu_i / rho_b)           each inequality row
// with one penalty rho_b per residual block (an arc's defect, a node's or an arc's
// inequalities). The functors read lambda, mu and rho through pointers, so the outer
// updates lambda += rho c, mu = max(0, mu + rho g) never rebuild the problem.
//
// Gauss-Newton drops the lambda * Hessian(c) curvature, so on this problem the loop alone
// stalls near max defect ~1e-3 (issue 3 facts); it is the globalisation stage, and the
// KKT Newton refinement (kkt_newton.h) supplies the accuracy.
#ifndef PERCHLAND_OCP_AUGMENTED_LAGRANGIAN_H_
#define PERCHLAND_OCP_AUGMENTED_LAGRANGIAN_H_

#include <ceres/types.h>

#include <string>

#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"

namespace perchland {

struct AugmentedLagrangianOptions {
  int max_outer_iterations = 40;
  int max_inner_iterations = 100;  // Levenberg-Marquardt iterations per outer iteration
  double initial_penalty = 10.0;
  double penalty_growth = 10.0;
  double max_penalty = 1e7;
  // A block's penalty grows only when its violation fell by less than this factor.
  double required_decrease = 0.25;
  double violation_tolerance = 1e-3;  // stop at max(|c|, max(g, 0)) below this
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  int num_threads = 1;
  // The input box U as Ceres parameter bounds (projected steps) instead of hinge residuals.
  bool input_bounds_as_parameter_bounds = false;
  // One penalty for all blocks instead of one per block.
  bool global_penalty = false;
  bool log_progress = true;  // one glog line per outer iteration
};

struct AugmentedLagrangianSummary {
  bool converged = false;  // violation_tolerance reached
  int outer_iterations = 0;
  int inner_iterations = 0;  // Ceres iterations, all outer iterations together
  double objective = 0.0;    // J
  double max_defect = 0.0;
  double max_violation = 0.0;  // inequalities
  double seconds = 0.0;
  std::string BriefReport() const;
};

// Runs the loop from `trajectory` (in/out) and `multipliers` (in/out; resized and zeroed
// when their sizes do not match the transcription).
AugmentedLagrangianSummary SolveAugmentedLagrangian(const ShootingTranscription& ocp,
                                                    const AugmentedLagrangianOptions& options,
                                                    Trajectory* trajectory,
                                                    Multipliers* multipliers);

struct FeasibilityOptions {
  int max_iterations = 500;  // Levenberg-Marquardt iterations
  // The cost residuals enter scaled by this: a small pull towards cheap inputs among the
  // many feasible points (0: pure feasibility).
  double cost_weight = 1e-4;
  double tolerance = 1e-12;  // Ceres function tolerance
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
};

struct FeasibilitySummary {
  int iterations = 0;
  double max_defect = 0.0;
  double max_violation = 0.0;
  double seconds = 0.0;
  std::string message;  // Ceres' termination message
};

// Feasibility restoration as nonlinear least squares on Ceres: minimise
//   sum |c|^2 + sum max(0, g)^2 (+ cost_weight * cost)
// over states and inputs with Levenberg-Marquardt (the same penalty functors with zero
// multipliers and unit penalty). Measured: from points near the cheating basin it restores
// feasibility to ~1e-13 in ~1 s (issue 3 facts).
FeasibilitySummary RestoreFeasibility(const ShootingTranscription& ocp,
                                      const FeasibilityOptions& options, Trajectory* trajectory);

}  // namespace perchland

#endif  // PERCHLAND_OCP_AUGMENTED_LAGRANGIAN_H_
