#include "perchland/tracking/internal/tracking_sqp.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "perchland/ocp/internal/second_order.h"

namespace perchland {
namespace internal {
namespace {

constexpr int kArcSize = kStateSize + kInputSize;
constexpr int kMaxNodeRows = 16;
using ArcJacobian = Eigen::Matrix<double, kStateSize, kArcSize>;
using ArcHessian = Eigen::Matrix<double, kArcSize, kArcSize>;
using NodeJacobian = Eigen::Matrix<double, kMaxNodeRows, kStateSize>;
using NodeHessian = Eigen::Matrix<double, kStateSize, kStateSize>;

}  // namespace

// Everything one iteration needs at the current point.
struct TrackingSqp::Linearisation {
  std::vector<ArcJacobian> F_jac;   // dF/d(x_j, u_j), arc j
  std::vector<ArcHessian> F_hess;   // -sum_i lambda_j,i d2F_i, arc j
  Eigen::VectorXd c;                // defects x_{j+1} - F(x_j, u_j), 6N
  std::vector<NodeJacobian> G;      // dg_X/dx_j, node j (index j, 0 unused)
  std::vector<NodeHessian> G_hess;  // sum z d2g_X, node j
  Eigen::VectorXd g;                // node rows (nodes 1..N), then input rows (arcs 0..N-1)
  Eigen::MatrixXd G_input;          // dg_U/du (ni x 2), constant
};

TrackingSqp::TrackingSqp(TrackingOcp ocp) : ocp_(std::move(ocp)) {
  CHECK(ocp_.defect && ocp_.state_bounds && ocp_.corridor && ocp_.input_bounds);
  CHECK_GE(ocp_.horizon, 1);
  CHECK_LE(ocp_.state_bounds->Size() + ocp_.corridor->Size(), kMaxNodeRows);
  n_ = ocp_.horizon;
  ns_ = ocp_.state_bounds->Size();
  nr_ = ns_ + ocp_.corridor->Size();
  ni_ = ocp_.input_bounds->Size();
  ResetMultipliers();
}

void TrackingSqp::ResetMultipliers() {
  lambda_ = Eigen::VectorXd::Zero(kStateSize * n_);
  z_ = Eigen::VectorXd::Zero(nr_ * n_ + ni_ * n_);
  have_multipliers_ = false;
}

void TrackingSqp::ShiftMultipliers() {
  const int nl = kStateSize * n_;
  lambda_.head(nl - kStateSize) = lambda_.tail(nl - kStateSize).eval();
  lambda_.tail(kStateSize).setZero();
  Eigen::VectorXd nodes = z_.head(nr_ * n_), inputs = z_.tail(ni_ * n_);
  nodes.head(nr_ * (n_ - 1)) = nodes.tail(nr_ * (n_ - 1)).eval();
  inputs.head(ni_ * (n_ - 1)) = inputs.tail(ni_ * (n_ - 1)).eval();
  z_ << nodes, inputs;
}

void TrackingSqp::Linearise(const StateMatrix& x, const InputMatrix& u, bool second_order,
                            Linearisation* lin) const {
  lin->F_jac.resize(n_);
  lin->F_hess.resize(n_);
  lin->G.resize(n_ + 1);
  lin->G_hess.resize(n_ + 1);
  lin->c.resize(kStateSize * n_);
  lin->g.resize(nr_ * n_ + ni_ * n_);
  const ShootingDefect& defect = *ocp_.defect;
  auto propagate = [&defect](const auto* z, auto* out) {
    const auto next = defect.Propagate(z, z + kStateSize);
    for (int i = 0; i < kStateSize; ++i) out[i] = next[i];
  };
  const StateConstraints& bounds = *ocp_.state_bounds;
  const LineOfSightCorridor& corridor = *ocp_.corridor;
  const int ns = ns_;
  auto node_rows = [&bounds, &corridor, ns](const auto* xj, auto* g) {
    bounds(xj, g);
    corridor(xj, g + ns);
  };
  for (int j = 0; j < n_; ++j) {
    double arc[kArcSize], next[kStateSize];
    for (int i = 0; i < kStateSize; ++i) arc[i] = x(j, i);
    for (int i = 0; i < kInputSize; ++i) arc[kStateSize + i] = u(j, i);
    if (second_order) {
      double w[kStateSize];
      for (int i = 0; i < kStateSize; ++i) w[i] = -lambda_[kStateSize * j + i];
      EvaluateSecondOrder<kArcSize, kStateSize>(propagate, arc, kStateSize, w, next, &lin->F_jac[j],
                                                &lin->F_hess[j], true);
    } else {
      EvaluateFirstOrder<kArcSize, kStateSize>(propagate, arc, kStateSize, next, &lin->F_jac[j]);
      lin->F_hess[j].setZero();
    }
    for (int i = 0; i < kStateSize; ++i) lin->c[kStateSize * j + i] = x(j + 1, i) - next[i];
  }
  for (int j = 1; j <= n_; ++j) {
    double xj[kStateSize];
    for (int i = 0; i < kStateSize; ++i) xj[i] = x(j, i);
    double* g = lin->g.data() + nr_ * (j - 1);
    if (second_order) {
      EvaluateSecondOrder<kStateSize, kMaxNodeRows>(node_rows, xj, nr_, z_.data() + nr_ * (j - 1),
                                                    g, &lin->G[j], &lin->G_hess[j], true);
    } else {
      EvaluateFirstOrder<kStateSize, kMaxNodeRows>(node_rows, xj, nr_, g, &lin->G[j]);
      lin->G_hess[j].setZero();
    }
  }
  lin->G_input.setZero(ni_, kInputSize);
  const std::vector<Bound>& ib = ocp_.input_bounds->bounds();
  for (int r = 0; r < ni_; ++r)
    lin->G_input(r, ib[r].quantity == Quantity::kDeltaE ? kDeltaE : kDeltaT) =
        ib[r].upper ? 1.0 : -1.0;
  for (int j = 0; j < n_; ++j) (*ocp_.input_bounds)(&u(j, 0), lin->g.data() + nr_ * n_ + ni_ * j);
}

void TrackingSqp::BackwardDefectMultipliers(const Eigen::VectorXd& grad, const Linearisation& lin,
                                            Eigen::VectorXd* lambda) const {
  // The x_j rows of grad L: grad_j + lambda_{j-1} - A_j^T lambda_j + G_j^T z_j = 0.
  const int x_offset = kInputSize * n_;
  Eigen::Matrix<double, kStateSize, 1> next = Eigen::Matrix<double, kStateSize, 1>::Zero();
  for (int j = n_; j >= 1; --j) {
    Eigen::Matrix<double, kStateSize, 1> r =
        -grad.segment<kStateSize>(x_offset + kStateSize * (j - 1)) -
        lin.G[j].topRows(nr_).transpose() * z_.segment(nr_ * (j - 1), nr_);
    if (j < n_) r += lin.F_jac[j].leftCols<kStateSize>().transpose() * next;
    lambda->segment<kStateSize>(kStateSize * (j - 1)) = r;
    next = r;
  }
}

double TrackingSqp::SimulateAndMerit(const StateMatrix& xr, const InputMatrix& ur,
                                     double soft_weight, StateMatrix* x, const InputMatrix& u,
                                     Eigen::VectorXd* node_rows) const {
  double f = 0.0, violation = 0.0;
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < kInputSize; ++i) f += ocp_.qu[i] * std::pow(u(j, i) - ur(j, i), 2);
    x->row(j + 1) = ocp_.defect->Propagate(&(*x)(j, 0), &u(j, 0)).transpose();
  }
  node_rows->resize(nr_ * n_);
  for (int j = 1; j <= n_; ++j) {
    const auto& q = j == n_ ? ocp_.qxf : ocp_.qx;
    for (int i = 0; i < kStateSize; ++i) f += q[i] * std::pow((*x)(j, i) - xr(j, i), 2);
    double* g = node_rows->data() + nr_ * (j - 1);
    (*ocp_.state_bounds)(&(*x)(j, 0), g);
    (*ocp_.corridor)(&(*x)(j, 0), g + ns_);
    for (int r = 0; r < nr_; ++r) violation += std::max(g[r], 0.0);
  }
  return f + soft_weight * violation;
}

// The dense arrays of one solve, sized once.
struct TrackingSqp::Workspace {
  Workspace(int nu_vars, int nw, int m)
      : grad(nw),
        t0(nw),
        hc(nu_vars),
        b(m),
        soft(m),
        w(nw),
        W(nw, nw),
        T(nw, nu_vars),
        Hc(nu_vars, nu_vars),
        A(m, nu_vars) {}
  Linearisation lin;
  Eigen::VectorXd grad, t0, hc, b, soft, w, trial_rows;
  Eigen::MatrixXd W, T, Hc, A;
};

double TrackingSqp::CostAndGradient(const StateMatrix& x, const InputMatrix& u,
                                    const StateMatrix& xr, const InputMatrix& ur,
                                    Eigen::VectorXd* grad) const {
  grad->setZero();
  double f = 0.0;
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < kInputSize; ++i) {
      const double e = u(j, i) - ur(j, i);
      f += ocp_.qu[i] * e * e;
      (*grad)[U(j) + i] = 2.0 * ocp_.qu[i] * e;
    }
  for (int j = 1; j <= n_; ++j) {
    const auto& q = j == n_ ? ocp_.qxf : ocp_.qx;
    for (int i = 0; i < kStateSize; ++i) {
      const double e = x(j, i) - xr(j, i);
      f += q[i] * e * e;
      (*grad)[X(j) + i] = 2.0 * q[i] * e;
    }
  }
  return f;
}

bool TrackingSqp::KktPoint(const Workspace& ws, const TrackingSqpOptions& o,
                           TrackingSqpSummary* sum) {
  // With the inequality multipliers of the last QP, the defect multipliers solve the x-rows
  // of grad L = 0 exactly (backward); the residual left is on the input rows.
  const Linearisation& lin = ws.lin;
  const int m_nodes = nr_ * n_, m = m_nodes + ni_ * n_;
  Eigen::VectorXd lam(kStateSize * n_);
  BackwardDefectMultipliers(ws.grad, lin, &lam);
  double stat = 0.0;
  for (int j = 0; j < n_; ++j) {
    const Eigen::Vector2d r =
        ws.grad.segment<kInputSize>(U(j)) -
        lin.F_jac[j].rightCols<kInputSize>().transpose() * lam.segment<kStateSize>(kStateSize * j) +
        lin.G_input.transpose() * z_.segment(m_nodes + ni_ * j, ni_);
    stat = std::max(stat, r.cwiseAbs().maxCoeff());
  }
  double comp = 0.0;
  for (int r = 0; r < m; ++r) {
    const double gr = lin.g[r];
    const bool soft_row = r < m_nodes;
    comp = std::max(comp, z_[r] * std::max(-gr, 0.0));
    if (gr > 0 && soft_row) comp = std::max(comp, (o.soft_weight - z_[r]) * gr);
  }
  lambda_ = lam;
  sum->stationarity = stat;
  sum->complementarity = comp;
  const double scale = 1.0 + ws.grad.lpNorm<Eigen::Infinity>();
  if (stat <= o.tolerance * scale && comp <= o.tolerance * scale &&
      sum->max_defect <= o.constraint_tolerance) {
    sum->converged = true;
    sum->softened = sum->max_violation > o.constraint_tolerance;
    return true;
  }
  return false;
}

void TrackingSqp::BuildCondensedQp(bool second_order, const TrackingSqpOptions& o,
                                   Workspace* ws) const {
  const Linearisation& lin = ws->lin;
  const int nu_vars = kInputSize * n_, m_nodes = nr_ * n_;
  Eigen::MatrixXd& W = ws->W;
  Eigen::MatrixXd& T = ws->T;
  Eigen::VectorXd& t0 = ws->t0;
  // Full-space Hessian of the Lagrangian (or of the cost alone).
  W.setZero();
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < kInputSize; ++i) W(U(j) + i, U(j) + i) = 2.0 * ocp_.qu[i];
  for (int j = 1; j <= n_; ++j) {
    const auto& q = j == n_ ? ocp_.qxf : ocp_.qx;
    for (int i = 0; i < kStateSize; ++i) W(X(j) + i, X(j) + i) = 2.0 * q[i];
  }
  if (second_order) {
    for (int j = 0; j < n_; ++j) {
      const ArcHessian& H = lin.F_hess[j];
      W.block<kInputSize, kInputSize>(U(j), U(j)) += H.bottomRightCorner<2, 2>();
      if (j >= 1) {
        W.block<kStateSize, kStateSize>(X(j), X(j)) += H.topLeftCorner<6, 6>();
        W.block<kStateSize, kInputSize>(X(j), U(j)) += H.topRightCorner<6, 2>();
        W.block<kInputSize, kStateSize>(U(j), X(j)) += H.bottomLeftCorner<2, 6>();
      }
    }
    for (int j = 1; j <= n_; ++j) W.block<kStateSize, kStateSize>(X(j), X(j)) += lin.G_hess[j];
  }
  // Condensing: dx_{j+1} = A_j dx_j + B_j du_j - c_j from dx_0 = 0, i.e. w = T du + t0.
  T.setZero();
  t0.setZero();
  T.topRows(nu_vars).setIdentity();
  for (int j = 0; j < n_; ++j) {
    const auto Aj = lin.F_jac[j].leftCols<kStateSize>();
    const auto Bj = lin.F_jac[j].rightCols<kInputSize>();
    const int row = X(j + 1);
    if (j >= 1) {
      T.middleRows<kStateSize>(row) = Aj * T.middleRows<kStateSize>(X(j));
      t0.segment<kStateSize>(row) = Aj * t0.segment<kStateSize>(X(j));
    }
    T.block<kStateSize, kInputSize>(row, U(j)) += Bj;
    t0.segment<kStateSize>(row) -= lin.c.segment<kStateSize>(kStateSize * j);
  }
  // (Small products: coefficient-wise, Eigen's blocked GEMM costs more at these sizes.)
  const Eigen::MatrixXd WT = W.lazyProduct(T);
  ws->Hc.noalias() = T.transpose().lazyProduct(WT);
  ws->hc.noalias() = T.transpose() * (W * t0 + ws->grad);
  if (second_order) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(ws->Hc);
    const Eigen::VectorXd ev = eig.eigenvalues().cwiseMax(o.min_curvature);
    if (eig.eigenvalues().minCoeff() < o.min_curvature)
      ws->Hc = eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose();
  }
  // Linearised inequalities in du: node rows (soft), input rows (hard).
  for (int j = 1; j <= n_; ++j) {
    const auto Gj = lin.G[j].topRows(nr_);
    ws->A.middleRows(nr_ * (j - 1), nr_) = Gj * T.middleRows<kStateSize>(X(j));
    ws->b.segment(nr_ * (j - 1), nr_) =
        -lin.g.segment(nr_ * (j - 1), nr_) - Gj * t0.segment<kStateSize>(X(j));
  }
  ws->A.bottomRows(ni_ * n_).setZero();
  for (int j = 0; j < n_; ++j) {
    ws->A.block(m_nodes + ni_ * j, U(j), ni_, kInputSize) = lin.G_input;
    ws->b.segment(m_nodes + ni_ * j, ni_) = -lin.g.segment(m_nodes + ni_ * j, ni_);
  }
  ws->soft.head(m_nodes).setConstant(o.soft_weight);
  ws->soft.tail(ni_ * n_).setConstant(std::numeric_limits<double>::infinity());
}

void TrackingSqp::LineSearch(const DenseQpResult& qp, const StateMatrix& xr, const InputMatrix& ur,
                             const TrackingSqpOptions& o, Workspace* ws, StateMatrix* x,
                             InputMatrix* u, double* phi, TrackingSqpSummary* sum) const {
  // Armijo backtracking on the exact-penalty merit f + w |g_X^+|_1 of the inputs; a full step
  // that fails gets one second-order correction (the QP again with the node rows shifted by
  // their values at the trial point) before it is shortened.
  const int m_nodes = nr_ * n_;
  double violation0 = 0.0;
  for (int r = 0; r < m_nodes; ++r) violation0 += std::max(ws->lin.g[r], 0.0);
  const double slack_sum = qp.t.head(m_nodes).sum();
  const double slope =
      std::min(0.0, ws->hc.dot(qp.v) - o.soft_weight * std::max(violation0 - slack_sum, 0.0));
  const InputMatrix u0 = *u;
  const StateMatrix x0 = *x;
  const double phi0 = *phi;
  auto try_inputs = [&](const Eigen::VectorXd& du, double step) {
    for (int j = 0; j < n_; ++j)
      u->row(j) = u0.row(j) + step * du.segment<kInputSize>(U(j)).transpose();
    *phi = SimulateAndMerit(xr, ur, o.soft_weight, x, *u, &ws->trial_rows);
    // The round-off allowance lets through the last, tiny steps of the local convergence,
    // whose decrease the merit cannot resolve.
    return std::isfinite(*phi) &&
           *phi <= phi0 + 1e-4 * step * slope + 1e-13 * (1.0 + std::abs(phi0));
  };
  double step = 1.0;
  // A step this short, or whose predicted decrease is this small, changes the merit by less
  // than its round-off (the states, hundreds of metres, carry 1e-13 m of it, weighted by up
  // to 2000): take it as it is.
  const double v_norm = qp.v.lpNorm<Eigen::Infinity>();
  bool accepted = try_inputs(qp.v, 1.0) || v_norm <= 1e-7 ||
                  (v_norm <= 1e-4 && -slope <= 1e-10 * (1.0 + std::abs(phi0)));
  if (!accepted) {
    Eigen::VectorXd b_soc = ws->b;
    b_soc.head(m_nodes) = -ws->trial_rows + ws->A.topRows(m_nodes) * qp.v;
    const DenseQpResult soc = SolveDenseQp(ws->Hc, ws->hc, ws->A, b_soc, ws->soft, o.qp);
    sum->qp_iterations += soc.iterations;
    if (soc.v.allFinite()) accepted = try_inputs(soc.v, 1.0);
    if (accepted) ++sum->second_order_corrections;
  }
  while (!accepted && step > 1e-6) {
    step *= 0.5;
    ++sum->line_search_backtracks;
    accepted = try_inputs(qp.v, step);
  }
  if (!accepted) {  // no decrease along the direction: stay
    *u = u0;
    *x = x0;
    *phi = phi0;
  }
}

TrackingSqpSummary TrackingSqp::Solve(const StateMatrix& xr, const InputMatrix& ur,
                                      const TrackingSqpOptions& o, StateMatrix* x, InputMatrix* u) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  CHECK_EQ(x->rows(), n_ + 1);
  CHECK_EQ(u->rows(), n_);
  CHECK_EQ(xr.rows(), n_ + 1);
  CHECK_EQ(ur.rows(), n_);
  const int nu_vars = kInputSize * n_, nw = nu_vars + kStateSize * n_;
  const int m_nodes = nr_ * n_, m = m_nodes + ni_ * n_;
  TrackingSqpSummary sum;
  Workspace ws(nu_vars, nw, m);
  // The iterates are kept dynamically feasible: states are the simulation of the inputs from
  // x_0. The multiple-shooting QP of each iteration then is the condensed Newton step of the
  // inputs, and the merit needs no defect term (so the second-order growth of the defects
  // along a step cannot make the line search reject it, the Maratos effect).
  double phi = SimulateAndMerit(xr, ur, o.soft_weight, x, *u, &ws.trial_rows);
  for (int it = 0;; ++it) {
    const bool second_order = o.exact_hessian && have_multipliers_;
    Linearise(*x, *u, second_order, &ws.lin);
    sum.objective = CostAndGradient(*x, *u, xr, ur, &ws.grad);
    sum.max_defect = ws.lin.c.cwiseAbs().maxCoeff();
    sum.max_violation = std::max(0.0, ws.lin.g.head(m_nodes).maxCoeff());
    if (have_multipliers_ && KktPoint(ws, o, &sum)) break;
    if (it >= o.max_iterations ||
        std::chrono::duration<double>(Clock::now() - start).count() >= o.time_limit)
      break;
    BuildCondensedQp(second_order, o, &ws);
    const DenseQpResult qp = SolveDenseQp(ws.Hc, ws.hc, ws.A, ws.b, ws.soft, o.qp);
    sum.iterations = it + 1;
    sum.qp_iterations += qp.iterations;
    if (!qp.v.allFinite()) break;
    ws.w = ws.T * qp.v + ws.t0;
    z_ = qp.z;
    // The QP's defect multipliers, backward over its x-rows (for the next exact Hessian).
    BackwardDefectMultipliers(ws.W * ws.w + ws.grad, ws.lin, &lambda_);
    have_multipliers_ = true;
    LineSearch(qp, xr, ur, o, &ws, x, u, &phi, &sum);
  }
  return sum;
}

}  // namespace internal
}  // namespace perchland
