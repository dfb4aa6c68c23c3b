#include "perchland/ocp/augmented_lagrangian.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "perchland/ocp/penalty.h"

namespace perchland {
namespace {

double MaxPositive(const Eigen::VectorXd& g) {
  return g.size() ? std::max(0.0, g.maxCoeff()) : 0.0;
}

double MaxAbs(const Eigen::VectorXd& c) { return c.size() ? c.cwiseAbs().maxCoeff() : 0.0; }

// The penalty form of the transcription on `t`'s arrays: cost residuals (times
// sqrt(cost_weight)), sqrt(rho)(c + lambda/rho) per arc, sqrt(rho) max(0, g + mu/rho) per
// node and (unless the inputs are bounded as parameters) per input arc; x_0, u_0 constant.
void AddPenaltyProblem(const ShootingTranscription& ocp, double cost_weight, const double* lambda,
                       const double* mu, const std::vector<double>& rho_defect,
                       const std::vector<double>& rho_node, const std::vector<double>& rho_input,
                       bool input_hinges, Trajectory* t, ceres::Problem* problem) {
  const int n = ocp.num_arcs;
  double* x = t->states.data();
  double* u = t->inputs.data();
  auto xb = [&](int k) { return x + kStateSize * k; };
  auto ub = [&](int k) { return u + kInputSize * k; };
  for (int k = 0; k <= n; ++k) problem->AddParameterBlock(xb(k), kStateSize);
  for (int k = 0; k < n; ++k) problem->AddParameterBlock(ub(k), kInputSize);
  problem->SetParameterBlockConstant(xb(0));
  problem->SetParameterBlockConstant(ub(0));
  const double w = std::sqrt(cost_weight);
  for (int k = 1; k < n && w > 0; ++k) {
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<ThrustCost, 1, kInputSize>(
                                  new ThrustCost(w * ocp.thrust_scale)),
                              nullptr, ub(k));
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<InputRateCost, 2, kInputSize, kInputSize>(
            new InputRateCost(w * ocp.rate_scale)),
        nullptr, ub(k - 1), ub(k));
  }
  for (int k = 0; k < n; ++k) {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PenalizedDefect, kStateSize, kStateSize, kInputSize,
                                        kStateSize>(
            new PenalizedDefect(ocp.defect, lambda + kStateSize * k, &rho_defect[k])),
        nullptr, xb(k), ub(k), xb(k + 1));
  }
  for (int k = 1; k <= n; ++k) {
    const auto& f = ocp.node_constraints[k];
    if (!f || f->Size() == 0) continue;
    CHECK_LE(f->Size(), PenalizedInequality<StateConstraints>::kMaxRows);
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PenalizedInequality<StateConstraints>, ceres::DYNAMIC,
                                        kStateSize>(
            new PenalizedInequality<StateConstraints>(f, mu + ocp.NodeRowOffset(k), &rho_node[k]),
            f->Size()),
        nullptr, xb(k));
  }
  if (!input_hinges || !ocp.input_constraints || ocp.input_constraints->Size() == 0) return;
  for (int k = 1; k < n; ++k) {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PenalizedInequality<InputConstraints>, ceres::DYNAMIC,
                                        kInputSize>(
            new PenalizedInequality<InputConstraints>(ocp.input_constraints,
                                                      mu + ocp.InputRowOffset(k), &rho_input[k]),
            ocp.input_constraints->Size()),
        nullptr, ub(k));
  }
}

}  // namespace

std::string AugmentedLagrangianSummary::BriefReport() const {
  std::ostringstream os;
  os << "augmented Lagrangian: " << (converged ? "converged" : "not converged") << ", "
     << outer_iterations << " outer / " << inner_iterations
     << " inner iterations, J = " << objective << ", max defect " << max_defect
     << ", max violation " << max_violation << ", " << seconds << " s";
  return os.str();
}

AugmentedLagrangianSummary SolveAugmentedLagrangian(const ShootingTranscription& ocp,
                                                    const AugmentedLagrangianOptions& options,
                                                    Trajectory* t, Multipliers* m) {
  const auto start = std::chrono::steady_clock::now();
  const int n = ocp.num_arcs;
  const int ng = ocp.NumInequalities();
  if (m->lambda.size() != kStateSize * n) m->lambda = Eigen::VectorXd::Zero(kStateSize * n);
  if (m->mu.size() != ng) m->mu = Eigen::VectorXd::Zero(ng);

  // Penalties per block: arcs 0..N-1 (defects), nodes 1..N, input arcs 1..N-1.
  std::vector<double> rho_defect(n, options.initial_penalty);
  std::vector<double> rho_node(n + 1, options.initial_penalty);
  std::vector<double> rho_input(n, options.initial_penalty);

  ceres::Problem problem;
  const bool box_inputs = options.input_bounds_as_parameter_bounds && ocp.input_constraints;
  AddPenaltyProblem(ocp, 1.0, m->lambda.data(), m->mu.data(), rho_defect, rho_node, rho_input,
                    !box_inputs, t, &problem);
  if (box_inputs) {
    // Simple boxes on the inputs: Ceres projects its steps onto them, so the inputs never
    // leave U and those rows need no multipliers here.
    for (int k = 1; k < n; ++k) {
      double* uk = t->inputs.data() + kInputSize * k;
      for (const Bound& b : ocp.input_constraints->bounds()) {
        const int j = b.quantity == Quantity::kDeltaE ? kDeltaE : kDeltaT;
        if (b.upper) {
          problem.SetParameterUpperBound(uk, j, b.value);
          uk[j] = std::min(uk[j], b.value);
        } else {
          problem.SetParameterLowerBound(uk, j, b.value);
          uk[j] = std::max(uk[j], b.value);
        }
      }
    }
  }

  ceres::Solver::Options so;
  so.linear_solver_type = options.linear_solver;
  so.max_num_iterations = options.max_inner_iterations;
  so.num_threads = options.num_threads;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;

  AugmentedLagrangianSummary summary;
  Eigen::VectorXd c = ocp.Defects(*t), g = ocp.Inequalities(*t);
  // Per-block violations of the previous outer iteration.
  auto block_violation_defect = [&](int k) {
    return c.segment<kStateSize>(kStateSize * k).cwiseAbs().maxCoeff();
  };
  auto block_violation = [&](int offset, int size) {
    double v = 0.0;
    for (int i = 0; i < size; ++i) v = std::max(v, g[offset + i]);
    return v;
  };
  std::vector<double> prev_defect(n), prev_node(n + 1, 0.0), prev_input(n, 0.0);
  for (int k = 0; k < n; ++k) prev_defect[k] = block_violation_defect(k);
  for (int k = 1; k <= n; ++k)
    if (ocp.node_constraints[k])
      prev_node[k] = block_violation(ocp.NodeRowOffset(k), ocp.node_constraints[k]->Size());
  const int in_size = ocp.input_constraints ? ocp.input_constraints->Size() : 0;
  for (int k = 1; k < n; ++k) prev_input[k] = block_violation(ocp.InputRowOffset(k), in_size);

  double prev_global = kInf;
  for (int outer = 1; outer <= options.max_outer_iterations; ++outer) {
    ceres::Solver::Summary inner;
    ceres::Solve(so, &problem, &inner);
    summary.outer_iterations = outer;
    summary.inner_iterations += static_cast<int>(inner.iterations.size()) - 1;
    c = ocp.Defects(*t);
    g = ocp.Inequalities(*t);
    summary.max_defect = MaxAbs(c);
    summary.max_violation = MaxPositive(g);
    summary.objective = ocp.Objective(*t);
    if (options.log_progress) {
      LOG(INFO) << "  ALM " << outer << ": J = " << summary.objective << ", max defect "
                << summary.max_defect << ", max violation " << summary.max_violation
                << (g.size() && summary.max_violation > 0
                        ? " (" +
                              ocp.DescribeInequality(static_cast<int>(
                                  std::max_element(g.data(), g.data() + g.size()) - g.data())) +
                              ")"
                        : std::string())
                << ", " << inner.iterations.size() - 1 << " LM iterations (" << inner.message
                << ")";
    }
    // Multiplier updates.
    for (int k = 0; k < n; ++k) {
      m->lambda.segment<kStateSize>(kStateSize * k) +=
          rho_defect[k] * c.segment<kStateSize>(kStateSize * k);
    }
    for (int k = 1; k <= n; ++k) {
      if (!ocp.node_constraints[k]) continue;
      const int off = ocp.NodeRowOffset(k);
      for (int i = 0; i < ocp.node_constraints[k]->Size(); ++i)
        m->mu[off + i] = std::max(0.0, m->mu[off + i] + rho_node[k] * g[off + i]);
    }
    for (int k = 1; k < n; ++k) {
      const int off = ocp.InputRowOffset(k);
      for (int i = 0; i < in_size; ++i)
        m->mu[off + i] = std::max(0.0, m->mu[off + i] + rho_input[k] * g[off + i]);
    }
    if (std::max(summary.max_defect, summary.max_violation) <= options.violation_tolerance) {
      summary.converged = true;
      break;
    }
    // Penalties grow only where the violation did not fall enough.
    auto grow = [&](double now, double* prev, double* rho) {
      if (now > options.violation_tolerance && now > options.required_decrease * *prev)
        *rho = std::min(options.max_penalty, *rho * options.penalty_growth);
      *prev = now;
    };
    if (options.global_penalty) {
      // One penalty for every block: grows when the overall violation did not fall enough.
      const double now = std::max(summary.max_defect, summary.max_violation);
      double rho = rho_defect[0];
      grow(now, &prev_global, &rho);
      std::fill(rho_defect.begin(), rho_defect.end(), rho);
      std::fill(rho_node.begin(), rho_node.end(), rho);
      std::fill(rho_input.begin(), rho_input.end(), rho);
      continue;
    }
    for (int k = 0; k < n; ++k) grow(block_violation_defect(k), &prev_defect[k], &rho_defect[k]);
    for (int k = 1; k <= n; ++k) {
      if (!ocp.node_constraints[k]) continue;
      grow(block_violation(ocp.NodeRowOffset(k), ocp.node_constraints[k]->Size()), &prev_node[k],
           &rho_node[k]);
    }
    for (int k = 1; k < n; ++k)
      grow(block_violation(ocp.InputRowOffset(k), in_size), &prev_input[k], &rho_input[k]);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

FeasibilitySummary RestoreFeasibility(const ShootingTranscription& ocp,
                                      const FeasibilityOptions& options, Trajectory* t) {
  const auto start = std::chrono::steady_clock::now();
  const int n = ocp.num_arcs;
  const Eigen::VectorXd zero_lambda = Eigen::VectorXd::Zero(kStateSize * n);
  const Eigen::VectorXd zero_mu = Eigen::VectorXd::Zero(ocp.NumInequalities());
  const std::vector<double> unit(n + 1, 1.0);
  ceres::Problem problem;
  AddPenaltyProblem(ocp, options.cost_weight, zero_lambda.data(), zero_mu.data(), unit, unit, unit,
                    true, t, &problem);
  ceres::Solver::Options so;
  so.linear_solver_type = options.linear_solver;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.tolerance;
  so.gradient_tolerance = options.tolerance * 1e-4;
  so.parameter_tolerance = options.tolerance;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  FeasibilitySummary r;
  r.iterations = static_cast<int>(cs.iterations.size()) - 1;
  r.max_defect = MaxAbs(ocp.Defects(*t));
  r.max_violation = MaxPositive(ocp.Inequalities(*t));
  r.message = cs.message;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace perchland
