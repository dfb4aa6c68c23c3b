#include "perchland/ocp/feasibility.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <memory>
#include <sstream>
#include <vector>

#include "perchland/ocp/internal/penalty.h"

namespace perchland {

std::string InfeasibilityReport::BriefReport() const {
  std::ostringstream os;
  os << (feasible ? "feasible point found"
                  : (local_minimiser ? "converged to a local minimiser of the infeasibility"
                                     : "infeasibility not minimised"))
     << ": max violation " << initial_violation << " -> " << violation << " (theta " << theta
     << ", |grad theta| " << gradient << ", " << iterations << " iterations";
  if (!worst.empty()) os << "; worst " << worst;
  os << ")";
  return os.str();
}

namespace {

// max(|c|_inf, max g) and the row that attains it.
double Violation(const ShootingTranscription& ocp, const Trajectory& t, std::string* worst) {
  const Eigen::VectorXd c = ocp.Defects(t), g = ocp.Inequalities(t);
  Eigen::Index ic = 0, ig = 0;
  const double vc = c.size() ? c.cwiseAbs().maxCoeff(&ic) : 0.0;
  const double vg = g.size() ? std::max(0.0, g.maxCoeff(&ig)) : 0.0;
  if (worst) {
    std::ostringstream os;
    if (vc >= vg)
      os << "defect of arc " << ic / kStateSize << " (t = " << (ic / kStateSize) * ocp.dt
         << " s), state " << ic % kStateSize << ": " << c[ic];
    else
      os << ocp.DescribeInequality(static_cast<int>(ig)) << ", by " << vg;
    *worst = os.str();
  }
  return std::max(vc, vg);
}

// Ends the minimisation when |grad theta|_inf <= stationarity |r|_2 (theta = |r|^2 / 2).
class StationarityCallback : public ceres::IterationCallback {
 public:
  explicit StationarityCallback(double stationarity) : stationarity_(stationarity) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    // Only after an accepted step: a rejected one reports no new gradient.
    const bool stationary = s.step_is_successful && s.iteration > 0 && s.cost > 0.0 &&
                            s.gradient_max_norm <= stationarity_ * std::sqrt(2.0 * s.cost);
    return stationary ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double stationarity_;
};

}  // namespace

InfeasibilityReport MinimizeInfeasibility(const ShootingTranscription& ocp, Trajectory* t,
                                          const InfeasibilityOptions& options) {
  CHECK(t != nullptr);
  CHECK_EQ(t->NumArcs(), ocp.num_arcs) << "MinimizeInfeasibility: the trajectory's grid";
  InfeasibilityReport rep;
  rep.initial_violation = Violation(ocp, *t, nullptr);
  const int n = ocp.num_arcs;
  // The penalty wrappers with zero multipliers and rho = 1 are c and max(0, g).
  static const double kZeros[PenalizedInequality<StateConstraints>::kMaxRows] = {};
  static const double kOne = 1.0;
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  double* x = t->states.data();
  double* u = t->inputs.data();
  auto X = [x](int k) { return x + kStateSize * k; };
  auto U = [u](int k) { return u + kInputSize * k; };
  for (int k = 0; k < n; ++k) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PenalizedDefect, kStateSize, kStateSize, kInputSize,
                                        kStateSize>(new PenalizedDefect(ocp.defect, kZeros, &kOne)),
        nullptr, X(k), U(k), X(k + 1));
  }
  for (int k = 1; k <= n; ++k) {
    const auto& fn = ocp.node_constraints[k];
    if (!fn || fn->Size() == 0) continue;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PenalizedInequality<StateConstraints>, ceres::DYNAMIC,
                                        kStateSize>(
            new PenalizedInequality<StateConstraints>(fn, kZeros, &kOne), fn->Size()),
        nullptr, X(k));
  }
  if (ocp.input_constraints && ocp.input_constraints->Size() > 0) {
    for (int k = 1; k < n; ++k) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PenalizedInequality<InputConstraints>, ceres::DYNAMIC,
                                          kInputSize>(
              new PenalizedInequality<InputConstraints>(ocp.input_constraints, kZeros, &kOne),
              ocp.input_constraints->Size()),
          nullptr, U(k));
    }
  }
  problem.SetParameterBlockConstant(X(0));
  problem.SetParameterBlockConstant(U(0));

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.gradient_tolerance = 1e-12;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.max_solver_time_in_seconds = options.max_seconds;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  // Stop at the certificate's own test: LM crawls on these hinge residuals long after the
  // gradient is negligible against the residual, and Ceres' tolerances do not see it.
  StationarityCallback stationary(options.stationarity);
  so.callbacks.push_back(&stationary);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  rep.iterations = static_cast<int>(summary.iterations.size());
  rep.termination = summary.message;
  rep.theta = summary.final_cost;
  ceres::Problem::EvaluateOptions eo;
  for (int k = 1; k <= n; ++k) eo.parameter_blocks.push_back(X(k));
  for (int k = 1; k < n; ++k) eo.parameter_blocks.push_back(U(k));
  double cost = 0.0;
  std::vector<double> gradient;
  problem.Evaluate(eo, &cost, nullptr, &gradient, nullptr);
  rep.gradient = 0.0;
  for (double g : gradient) rep.gradient = std::max(rep.gradient, std::abs(g));
  rep.violation = Violation(ocp, *t, &rep.worst);
  rep.feasible = rep.violation <= options.feasible_violation;
  // Stationary: |J^T r|_inf small against |r|_2, the residual that remains, where
  // Levenberg-Marquardt stopped (on that test, or a tolerance of its own).
  const bool stopped = summary.termination_type == ceres::CONVERGENCE ||
                       summary.termination_type == ceres::USER_SUCCESS;
  rep.local_minimiser =
      !rep.feasible && stopped && rep.gradient <= options.stationarity * std::sqrt(2.0 * rep.theta);
  return rep;
}

}  // namespace perchland
