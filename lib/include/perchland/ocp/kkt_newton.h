// Newton refinement on the KKT conditions of a ShootingTranscription (DESIGN.md; issue 3):
//   stationarity  grad f + C^T lambda + G^T mu = 0       (f = J / 2)
//   defects       c(p) = 0
//   complementarity phi_tau(-g_i, mu_i) = -g_i + mu_i - sqrt(g_i^2 + mu_i^2 + 2 tau) = 0
// phi_tau = 0 holds exactly when -g_i > 0, mu_i > 0, -g_i mu_i = tau: a smoothed
// Fischer-Burmeister function, so tau plays the barrier parameter of an interior point and
// every iterate with tau > 0 is strictly feasible at the solution. tau goes 1e-2 -> 1e-12.
//
// Why this stage: the augmented-Lagrangian loop over Gauss-Newton cannot see the curvature
// lambda^T Hessian(c) of the shooting defects, which is large near the perch (elevator
// saturated, omega_y at its bound), and stalls at max defect ~1e-3 in a basin that cheats
// on the pitch defects. Newton on the full KKT system (Hessian of the Lagrangian from the
// same functors, ocp/second_order.h) converges from that point in tens of
// steps. Its Jacobian is unsymmetric (the FB rows) and badly conditioned; squaring it into
// normal equations (Ceres LM) stalls, so it is factorised by a sparse LU on J itself, and
// steps are globalised by backtracking on ||r||^2.
//
// The multipliers must be good at the start (zero multipliers make Newton diverge): a
// least-squares estimate at frozen states and inputs (EstimateMultipliers) provides them.
#ifndef PERCHLAND_OCP_KKT_NEWTON_H_
#define PERCHLAND_OCP_KKT_NEWTON_H_

#include <Eigen/SparseCore>
#include <string>

#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"

namespace perchland {

struct KktNewtonOptions {
  double initial_tau = 1e-2;
  double final_tau = 1e-12;
  double tau_reduction = 0.1;  // tau <- tau_reduction * tau when a stage converged
  int max_iterations = 200;    // Newton steps over all tau stages
  // A tau stage ends when ||r||_inf <= max(stage_tolerance_factor * sqrt(tau), final_tol).
  double stage_tolerance_factor = 1.0;
  double final_tolerance = 1e-9;  // ||r||_inf at final_tau
  double armijo = 1e-4;
  int max_backtracks = 30;
  bool log_progress = true;
};

struct KktNewtonSummary {
  bool converged = false;
  std::string message;
  int iterations = 0;
  double final_tau = 0.0;
  double residual_norm = 0.0;  // ||r||_inf at the end
  double stationarity = 0.0;   // ||grad_p L||_inf
  double max_defect = 0.0;
  double max_violation = 0.0;
  double objective = 0.0;
  double seconds = 0.0;
  double factorization_seconds = 0.0;
  double evaluation_seconds = 0.0;
  std::string BriefReport() const;
};

// Refines `trajectory` and `multipliers` in place.
KktNewtonSummary SolveKktNewton(const ShootingTranscription& ocp, const KktNewtonOptions& options,
                                Trajectory* trajectory, Multipliers* multipliers);

struct MultiplierEstimateOptions {
  // Inequalities with g > -active_threshold, or a positive multiplier, get a free mu.
  double active_threshold = 1e-2;
  double regularization = 1e-10;
};

// Least-squares multipliers at fixed states and inputs: argmin ||grad f + C^T lambda +
// G_A^T mu_A||^2 over the defects and the (near-)active inequalities A, mu clipped at 0.
// Returns ||grad_p L||_inf at the estimate.
double EstimateMultipliers(const ShootingTranscription& ocp, const Trajectory& trajectory,
                           const MultiplierEstimateOptions& options, Multipliers* multipliers);

// The KKT residual r(z) at smoothing tau and, when `jacobian` is non-null, its Jacobian
// (exposed for tests and diagnostics). z = (x_1..x_N, u_1..u_{N-1}, lambda, mu).
Eigen::VectorXd KktResidual(const ShootingTranscription& ocp, const Trajectory& trajectory,
                            const Multipliers& multipliers, double tau,
                            Eigen::SparseMatrix<double>* jacobian = nullptr);

// ||grad_p L||_inf of (trajectory, multipliers): the first-order optimality measure.
double LagrangianGradientNorm(const ShootingTranscription& ocp, const Trajectory& trajectory,
                              const Multipliers& multipliers);

}  // namespace perchland

#endif  // PERCHLAND_OCP_KKT_NEWTON_H_
