#include "perchland/ocp/kkt_newton.h"

#include <glog/logging.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "kkt_pieces.h"

namespace perchland {
namespace {

using namespace internal;  // NOLINT: the shared solver pieces

struct FbValue {
  double phi, da, db;  // phi and its partials in a = -g and b = mu
};

FbValue Fischer(double a, double b, double tau) {
  const double s = std::sqrt(a * a + b * b + 2.0 * tau);
  return {a + b - s, 1.0 - a / s, 1.0 - b / s};
}

// Residual r(z) and, with `jac`, the Jacobian triplets.
void Residual(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
              const Multipliers& m, double tau, Eigen::VectorXd* r, std::vector<Triplet>* jac,
              Pieces* pc) {
  EvaluatePieces(ocp, lay, t, m, jac != nullptr, pc);
  r->resize(lay.nz);
  Stationarity(ocp, lay, t, m, *pc, r->data());
  r->segment(lay.np, lay.nl) = pc->c;
  for (int i = 0; i < lay.nm; ++i) (*r)[lay.M(i)] = Fischer(-pc->g[i], m.mu[i], tau).phi;
  if (!jac) return;

  const int n = ocp.num_arcs;
  jac->clear();
  ObjectiveHessian(ocp, lay, jac);
  for (int k = 0; k < n; ++k) {
    // Lagrangian curvature of the defect, then C (rows of c_k) and C^T (stationarity).
    for (int a = 0; a < kArc; ++a) {
      const int ia = lay.Arc(k, a);
      if (ia < 0) continue;
      for (int b = 0; b < kArc; ++b) {
        const int ib = lay.Arc(k, b);
        if (ib >= 0) jac->emplace_back(ia, ib, pc->HA[k](a, b));
      }
    }
    for (int i = 0; i < kStateSize; ++i) {
      const int row = lay.L(k) + i;
      jac->emplace_back(row, lay.X(k + 1) + i, 1.0);
      jac->emplace_back(lay.X(k + 1) + i, row, 1.0);
      for (int j = 0; j < kArc; ++j) {
        const int col = lay.Arc(k, j);
        if (col < 0) continue;
        jac->emplace_back(row, col, -pc->A[k](i, j));
        jac->emplace_back(col, row, -pc->A[k](i, j));
      }
    }
  }
  for (int k = 1; k <= n; ++k) {
    const auto& fn = ocp.node_constraints[k];
    if (!fn) continue;
    const int off = ocp.NodeRowOffset(k);
    for (int a = 0; a < kStateSize; ++a)
      for (int b = 0; b < kStateSize; ++b)
        jac->emplace_back(lay.X(k) + a, lay.X(k) + b, pc->HG[k](a, b));
    for (int i = 0; i < fn->Size(); ++i) {
      const FbValue fb = Fischer(-pc->g[off + i], m.mu[off + i], tau);
      const int row = lay.M(off + i);
      for (int j = 0; j < kStateSize; ++j) {
        jac->emplace_back(lay.X(k) + j, row, pc->G[k](i, j));
        jac->emplace_back(row, lay.X(k) + j, -fb.da * pc->G[k](i, j));
      }
      jac->emplace_back(row, row, fb.db);
    }
  }
  if (ocp.input_constraints) {
    const auto& bounds = ocp.input_constraints->bounds();
    for (int k = 1; k < n; ++k) {
      const int off = ocp.InputRowOffset(k);
      for (size_t i = 0; i < bounds.size(); ++i) {
        int j;
        double s;
        InputBoundGradient(bounds[i], &j, &s);
        const FbValue fb = Fischer(-pc->g[off + i], m.mu[off + i], tau);
        const int row = lay.M(off + static_cast<int>(i));
        jac->emplace_back(lay.U(k) + j, row, s);
        jac->emplace_back(row, lay.U(k) + j, -fb.da * s);
        jac->emplace_back(row, row, fb.db);
      }
    }
  }
}

void Step(const Layout& lay, const Eigen::VectorXd& dz, double alpha, const Trajectory& t0,
          const Multipliers& m0, Trajectory* t, Multipliers* m) {
  *t = t0;
  *m = m0;
  for (int k = 1; k <= lay.n; ++k)
    for (int j = 0; j < kStateSize; ++j) t->states(k, j) += alpha * dz[lay.X(k) + j];
  for (int k = 1; k < lay.n; ++k)
    for (int j = 0; j < kInputSize; ++j) t->inputs(k, j) += alpha * dz[lay.U(k) + j];
  m->lambda += alpha * dz.segment(lay.np, lay.nl);
  m->mu += alpha * dz.segment(lay.np + lay.nl, lay.nm);
}

}  // namespace

std::string KktNewtonSummary::BriefReport() const {
  std::ostringstream os;
  os << "KKT Newton: " << (converged ? "converged" : "not converged: " + message) << ", "
     << iterations << " iterations, tau " << final_tau << ", ||r|| " << residual_norm
     << ", J = " << objective << ", max defect " << max_defect << ", max violation "
     << max_violation << ", " << seconds << " s (factorisation " << factorization_seconds
     << " s, evaluation " << evaluation_seconds << " s)";
  return os.str();
}

Eigen::VectorXd KktResidual(const ShootingTranscription& ocp, const Trajectory& t,
                            const Multipliers& m, double tau, Eigen::SparseMatrix<double>* jac) {
  const Layout lay(ocp);
  Pieces pc;
  Eigen::VectorXd r;
  std::vector<Triplet> trip;
  Residual(ocp, lay, t, m, tau, &r, jac ? &trip : nullptr, &pc);
  if (jac) {
    jac->resize(lay.nz, lay.nz);
    jac->setFromTriplets(trip.begin(), trip.end());
  }
  return r;
}

double LagrangianGradientNorm(const ShootingTranscription& ocp, const Trajectory& t,
                              const Multipliers& m) {
  const Layout lay(ocp);
  Pieces pc;
  EvaluatePieces(ocp, lay, t, m, false, &pc);
  Eigen::VectorXd r(lay.np);
  Stationarity(ocp, lay, t, m, pc, r.data());
  return r.cwiseAbs().maxCoeff();
}

double EstimateMultipliers(const ShootingTranscription& ocp, const Trajectory& t,
                           const MultiplierEstimateOptions& options, Multipliers* m) {
  const Layout lay(ocp);
  if (m->lambda.size() != lay.nl) m->lambda = Eigen::VectorXd::Zero(lay.nl);
  if (m->mu.size() != lay.nm) m->mu = Eigen::VectorXd::Zero(lay.nm);
  Multipliers zero{Eigen::VectorXd::Zero(lay.nl), Eigen::VectorXd::Zero(lay.nm)};
  Pieces pc;
  EvaluatePieces(ocp, lay, t, zero, false, &pc);
  Eigen::VectorXd grad_f(lay.np);
  Stationarity(ocp, lay, t, zero, pc, grad_f.data());

  // Rows of M: defects, then the active inequalities; columns: p. Stationarity reads
  // grad f + M^T y = 0.
  std::vector<int> active;
  for (int i = 0; i < lay.nm; ++i)
    if (pc.g[i] > -options.active_threshold || m->mu[i] > 0.0) active.push_back(i);
  std::vector<Triplet> trip;
  const int n = ocp.num_arcs;
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < kStateSize; ++i) {
      trip.emplace_back(kStateSize * k + i, lay.X(k + 1) + i, 1.0);
      for (int j = 0; j < kArc; ++j) {
        const int col = lay.Arc(k, j);
        if (col >= 0) trip.emplace_back(kStateSize * k + i, col, -pc.A[k](i, j));
      }
    }
  }
  // Map each inequality row to its gradient.
  std::vector<int> row_node(lay.nm, -1);
  for (int k = 1; k <= n; ++k) {
    if (!ocp.node_constraints[k]) continue;
    for (int i = 0; i < ocp.node_constraints[k]->Size(); ++i)
      row_node[ocp.NodeRowOffset(k) + i] = k;
  }
  for (size_t a = 0; a < active.size(); ++a) {
    const int row = active[a];
    const int r = lay.nl + static_cast<int>(a);
    if (row_node[row] >= 0) {
      const int k = row_node[row];
      const int local = row - ocp.NodeRowOffset(k);
      for (int j = 0; j < kStateSize; ++j) trip.emplace_back(r, lay.X(k) + j, pc.G[k](local, j));
    } else {
      int idx;
      double s;
      InputRowGradient(ocp, lay, row, &idx, &s);
      trip.emplace_back(r, idx, s);
    }
  }
  const int rows = lay.nl + static_cast<int>(active.size());
  Eigen::SparseMatrix<double> M(rows, lay.np);
  M.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseMatrix<double> MMt = M * M.transpose();
  for (int i = 0; i < rows; ++i) MMt.coeffRef(i, i) += options.regularization;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(MMt);
  const Eigen::VectorXd y = ldlt.solve(-(M * grad_f));
  m->lambda = y.head(lay.nl);
  m->mu.setZero();
  for (size_t a = 0; a < active.size(); ++a)
    m->mu[active[a]] = std::max(0.0, y[lay.nl + static_cast<int>(a)]);
  return LagrangianGradientNorm(ocp, t, *m);
}

KktNewtonSummary SolveKktNewton(const ShootingTranscription& ocp, const KktNewtonOptions& o,
                                Trajectory* t, Multipliers* m) {
  const auto start = Clock::now();
  const Layout lay(ocp);
  KktNewtonSummary s;
  Pieces pc;
  Eigen::VectorXd r;
  std::vector<Triplet> trip;
  Eigen::SparseMatrix<double> J(lay.nz, lay.nz);
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  bool analyzed = false;
  double tau = o.initial_tau;
  Trajectory t_try;
  Multipliers m_try;
  Eigen::VectorXd r_try;
  int failed_searches = 0;
  for (s.iterations = 0; s.iterations < o.max_iterations;) {
    auto t_eval = Clock::now();
    Residual(ocp, lay, *t, *m, tau, &r, &trip, &pc);
    s.evaluation_seconds += Seconds(t_eval);
    const double norm = r.cwiseAbs().maxCoeff();
    if (!std::isfinite(norm)) {
      s.message = "non-finite KKT residual";
      break;
    }
    const bool last_stage = tau <= o.final_tau * 1.0000001;
    const double stage_tol =
        last_stage ? o.final_tolerance
                   : std::max(o.stage_tolerance_factor * std::sqrt(tau), o.final_tolerance);
    if (norm <= stage_tol) {
      if (last_stage) {
        s.converged = true;
        break;
      }
      tau = std::max(o.final_tau, tau * o.tau_reduction);
      continue;
    }
    J.setFromTriplets(trip.begin(), trip.end());
    auto t_fact = Clock::now();
    if (!analyzed) {
      lu.analyzePattern(J);
      analyzed = true;
    }
    lu.factorize(J);
    s.factorization_seconds += Seconds(t_fact);
    if (lu.info() != Eigen::Success) {
      s.message = "singular KKT Jacobian";
      break;
    }
    const Eigen::VectorXd dz = lu.solve(-r);
    if (!dz.allFinite()) {
      s.message = "non-finite Newton step";
      break;
    }
    ++s.iterations;
    // Backtracking on ||r||^2 (the directional derivative of ||r||^2 along a Newton step
    // is -2 ||r||^2).
    const double merit = r.squaredNorm();
    double alpha = 1.0;
    bool accepted = false;
    for (int b = 0; b < o.max_backtracks; ++b, alpha *= 0.5) {
      Step(lay, dz, alpha, *t, *m, &t_try, &m_try);
      t_eval = Clock::now();
      Residual(ocp, lay, t_try, m_try, tau, &r_try, nullptr, &pc);
      s.evaluation_seconds += Seconds(t_eval);
      const double merit_try = r_try.squaredNorm();
      if (std::isfinite(merit_try) && merit_try <= (1.0 - 2.0 * o.armijo * alpha) * merit) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // Take the shortest step anyway: a few of these are survivable, many mean a stall.
      if (++failed_searches > 10) {
        s.message = "line search failed repeatedly";
        break;
      }
    } else {
      failed_searches = 0;
    }
    *t = t_try;
    *m = m_try;
    if (o.log_progress) {
      LOG(INFO) << "  Newton " << s.iterations << ": tau " << tau << ", ||r|| " << norm << " -> "
                << r_try.cwiseAbs().maxCoeff() << ", step " << alpha
                << ", J = " << ocp.Objective(*t);
    }
  }
  if (!s.converged && s.message.empty()) s.message = "iteration limit";
  s.final_tau = tau;
  EvaluatePieces(ocp, lay, *t, *m, false, &pc);
  s.residual_norm = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
  s.max_defect = pc.c.cwiseAbs().maxCoeff();
  s.max_violation = pc.g.size() ? std::max(0.0, pc.g.maxCoeff()) : 0.0;
  s.objective = ocp.Objective(*t);
  s.stationarity = LagrangianGradientNorm(ocp, *t, *m);
  s.seconds = Seconds(start);
  return s;
}

}  // namespace perchland
