#include "perchland/tracking/internal/tracking_sqp.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "perchland/ocp/pieces.h"

namespace perchland {
namespace internal {
namespace {

constexpr int kStageSize = kStateSize + kInputSize;
// Every row of one node's g_X over x_j (the pieces' NodeJacobian holds the curved rows only).
using NodeRowsJacobian = Eigen::Matrix<double, TrackingSqp::kMaxNodeRows, kStateSize>;

}  // namespace

// Everything one iteration needs at the current point: the transcription's pieces (arc
// Jacobians and curvature, the curved node rows' Jacobians and curvature, defects, g; four
// arcs or nodes per pass, exact), and the node rows' full Jacobians built from them.
struct TrackingSqp::Linearisation {
  TranscriptionPieces pieces;       // A, HA (-sum lambda d2F), G (curved rows), HG, c, g
  std::vector<NodeRowsJacobian> G;  // dg_X/dx_j, every row of node j (index j, 0 unused)
  Eigen::MatrixXd G_input;          // dg_U/du (ni x 2), constant
  Trajectory point;                 // the iterate, as the pieces take it
  Multipliers multipliers;          // lambda_, z_ (the curvature's weights)
};

namespace {

// The problem's shape the SQP needs, as std::invalid_argument.
void CheckTrackingProblem(const ShootingTranscription& ocp) {
  std::ostringstream os;
  if (!ocp.defect || !ocp.cost || !ocp.input_constraints) {
    os << "the problem needs a defect, a cost and input constraints";
  } else if (ocp.fixed_initial_input) {
    os << "u_0 must be free (fixed_initial_input false): the SQP decides the input to apply";
  } else if (ocp.num_arcs < 1 ||
             static_cast<int>(ocp.node_constraints.size()) != ocp.num_arcs + 1) {
    os << "needs at least one arc and a constraint entry per node";
  } else {
    for (int j = 1; j <= ocp.num_arcs; ++j) {
      const auto& fn = ocp.node_constraints[j];
      if (!fn || fn->Size() != ocp.node_constraints[1]->Size() ||
          fn->Size() > TrackingSqp::kMaxNodeRows) {
        os << "node " << j << ": every node 1..N needs the same constraint rows (at most "
           << TrackingSqp::kMaxNodeRows << ")";
        break;
      }
    }
  }
  if (!os.str().empty()) throw std::invalid_argument("TrackingSqp: " + os.str());
}

}  // namespace

// The dense arrays of the solves, sized once (a solve allocates nothing).
struct TrackingSqp::Workspace {
  Workspace(int n, int nr, int ni)
      : nu_vars(kInputSize * n),
        nw(nu_vars + kStateSize * n),
        m(nr * n + ni * n),
        grad(nw),
        t0(nw),
        hc(nu_vars),
        b(m),
        soft(m),
        w(nw),
        w_grad(nw),
        lambda(kStateSize * n),
        trial_rows(nr * n),
        b_soc(m),
        node_rows(TrackingSqp::kMaxNodeRows),
        W(nw, nw),
        W_cost(nw, nw),
        T(nw, nu_vars),
        Hc(nu_vars, nu_vars),
        stage_rows(kStageSize, nu_vars),
        stage_product(kStageSize, nu_vars),
        eigenvectors(nu_vars, nu_vars),
        scaled_eigenvectors(nu_vars, nu_vars),
        A(m, nu_vars),
        floored_hessian(nu_vars, nu_vars),
        eigenvalues(nu_vars),
        subdiagonal(std::max(nu_vars - 1, 1)),
        householder(std::max(nu_vars - 1, 1)),
        householder_workspace(nu_vars),
        floored(nu_vars),
        curvature_check(nu_vars),
        qp_solver(nu_vars, m),
        qp(qp_solver.MakeResult()),
        soc(qp_solver.MakeResult()) {
    lin.G.resize(n + 1);
    // Sized here, not at the first curvature (a solve may converge on first-order pieces).
    lin.pieces.HA.resize(n);
    lin.pieces.HG.resize(n + 1);
    lin.G_input.setZero(ni, kInputSize);
    lin.point.states.resize(n + 1, kStateSize);
    lin.point.inputs.resize(n, kInputSize);
    lin.multipliers.lambda.resize(kStateSize * n);
    lin.multipliers.mu.resize(m);
    x_start.resize(n + 1, kStateSize);
    u_start.resize(n, kInputSize);
  }
  int nu_vars, nw, m;
  Linearisation lin;
  Eigen::VectorXd grad, t0, hc, b, soft, w, w_grad, lambda, trial_rows, b_soc, node_rows;
  Eigen::MatrixXd W, W_cost, T, Hc;
  // BuildCondensedQp's, one stage (x_j, u_j) at a time: its rows of T and their product with
  // its Hessian block (8 x 2N, the leading corner used).
  Eigen::MatrixXd stage_rows, stage_product;
  Eigen::MatrixXd eigenvectors, scaled_eigenvectors, A;
  Eigen::Matrix<double, kStageSize, kStageSize> stage_block;
  Eigen::Matrix<double, kStageSize, 1> stage_vector, stage_gradient;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> floored_hessian;
  // FloorCurvature's: the eigen-decomposition of Hc (SelfAdjointEigenSolver's steps).
  Eigen::VectorXd eigenvalues, subdiagonal, householder, householder_workspace, floored;
  Eigen::LLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      curvature_check;  // of Hc - min_curvature I
  DenseQpSolver qp_solver;
  DenseQpResult qp, soc;  // the QP's solution and its second-order correction's
  StateMatrix x_start;    // the line search's start
  InputMatrix u_start;
};

TrackingSqp::TrackingSqp(ShootingTranscription ocp) : ocp_(std::move(ocp)) {
  CheckTrackingProblem(ocp_);
  n_ = ocp_.num_arcs;
  nr_ = ocp_.node_constraints[1]->Size();
  ni_ = ocp_.input_constraints->Size();
  ws_ = std::make_unique<Workspace>(n_, nr_, ni_);
  // The cost's (constant) Hessian over w, of J = 2 (J / 2).
  ws_->W_cost.setZero();
  for (const CostHessianEntry& e : ocp_.cost->HessianEntries(n_)) {
    auto index = [this](const CostVariable& v) {
      return v.input ? U(v.node) + v.index : (v.node >= 1 ? X(v.node) + v.index : -1);
    };
    const int a = index(e.row), b = index(e.col);
    if (a < 0 || b < 0) continue;
    // The condensing works stage by stage (x_j with u_j): the cost may not couple stages.
    if (e.row.node != e.col.node && e.value != 0.0)
      throw std::invalid_argument(
          "TrackingSqp: the cost couples the variables of two stages (nodes " +
          std::to_string(e.row.node) + " and " + std::to_string(e.col.node) + ")");
    ws_->W_cost(a, b) += 2.0 * e.value;
  }
  const std::vector<InputConstraints::RowGradient>& rows = ocp_.input_constraints->row_gradients();
  for (int r = 0; r < ni_; ++r) ws_->lin.G_input(r, rows[r].input) = rows[r].sign;
  ResetMultipliers();
}

TrackingSqp::~TrackingSqp() = default;

void TrackingSqp::ResetMultipliers() {
  have_curvature_ = false;
  lambda_.setZero(kStateSize * n_);
  z_.setZero(nr_ * n_ + ni_ * n_);
  have_multipliers_ = false;
}

void TrackingSqp::ShiftMultipliers() {
  if (have_curvature_) {  // arc j + 1's curvature to arc j, node j + 1's to node j; the last stay
    std::vector<TranscriptionPieces::ArcHessian>& HA = ws_->lin.pieces.HA;
    std::vector<TranscriptionPieces::NodeHessian>& HG = ws_->lin.pieces.HG;
    for (int j = 0; j + 1 < n_; ++j) HA[j] = HA[j + 1];
    for (int j = 1; j < n_; ++j) HG[j] = HG[j + 1];
  }
  // One arc forward in place (a forward copy: each entry moves to a lower index); the last
  // node's and the last arc's inequality multipliers stay as they were, the last defect's are 0.
  auto shift = [](double* v, int block, int blocks) {
    for (int i = 0; i < block * (blocks - 1); ++i) v[i] = v[i + block];
  };
  shift(lambda_.data(), kStateSize, n_);
  lambda_.tail(kStateSize).setZero();
  shift(z_.data(), nr_, n_);
  shift(z_.data() + nr_ * n_, ni_, n_);
}

void TrackingSqp::Linearise(const StateMatrix& x, const InputMatrix& u, bool second_order,
                            Linearisation* lin) const {
  // The transcription's pieces (ocp/pieces.h), shared with the interior point: the node and
  // multiplier layouts are the SQP's (node rows of nodes 1..N, then the input rows of arcs
  // 0..N-1), so lambda_ and z_ weigh them as they are.
  lin->point.states = x;
  lin->point.inputs = u;
  if (second_order) {
    lin->multipliers.lambda = lambda_;
    lin->multipliers.mu = z_;
  }
  TranscriptionPieces& pc = lin->pieces;
  EvaluateTranscriptionPieces(ocp_, lin->point, lin->multipliers, second_order, &pc);
  // Arc 0's input rows (the pieces' start at arc 1, as the generation's u_0 is fixed).
  (*ocp_.input_constraints)(&u(0, 0), pc.g.data() + ocp_.InputRowOffset(0));
  for (int j = 1; j <= n_; ++j) {
    const StateConstraints& fn = *ocp_.node_constraints[j];
    NodeRowsJacobian& G = lin->G[j];
    for (int r = 0; r < nr_; ++r) {
      const StateConstraints::RowGradient& rg = fn.row_gradients()[r];
      if (rg.state >= 0) {
        G.row(r).setZero();
        G(r, rg.state) = rg.sign;
      } else {
        G.row(r) = pc.G[j].row(rg.curved_index);
      }
    }
  }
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
    if (j < n_) r += lin.pieces.A[j].leftCols<kStateSize>().transpose() * next;
    lambda->segment<kStateSize>(kStateSize * (j - 1)) = r;
    next = r;
  }
}

double TrackingSqp::SimulateAndMerit(double soft_weight, StateMatrix* x, const InputMatrix& u,
                                     Eigen::VectorXd* node_rows) const {
  for (int j = 0; j < n_; ++j)
    x->row(j + 1) = ocp_.defect->Propagate(&(*x)(j, 0), &u(j, 0)).transpose();
  const double f = ocp_.cost->Value(*x, u);
  double violation = 0.0;
  for (int j = 1; j <= n_; ++j) {
    double* g = node_rows->data() + nr_ * (j - 1);
    (*ocp_.node_constraints[j])(&(*x)(j, 0), g);
    for (int r = 0; r < nr_; ++r) violation += std::max(g[r], 0.0);
  }
  return f + soft_weight * violation;
}

double TrackingSqp::CostAndGradient(const StateMatrix& x, const InputMatrix& u,
                                    Eigen::VectorXd* grad) const {
  // The slot's gradient is of J / 2; doubling it is exact.
  double g[kStateSize];
  for (int j = 0; j < n_; ++j) {
    ocp_.cost->NodeGradient(x, u, j, nullptr, g);
    for (int i = 0; i < kInputSize; ++i) (*grad)[U(j) + i] = 2.0 * g[i];
  }
  for (int j = 1; j <= n_; ++j) {
    ocp_.cost->NodeGradient(x, u, j, g, nullptr);
    for (int i = 0; i < kStateSize; ++i) (*grad)[X(j) + i] = 2.0 * g[i];
  }
  return ocp_.cost->Value(x, u);
}

bool TrackingSqp::KktPoint(const TrackingSqpOptions& o, TrackingSqpSummary* sum) {
  // With the inequality multipliers of the last QP, the defect multipliers solve the x-rows
  // of grad L = 0 exactly (backward); the residual left is on the input rows.
  const Workspace& ws = *ws_;
  const Linearisation& lin = ws.lin;
  const int m_nodes = nr_ * n_, m = m_nodes + ni_ * n_;
  Eigen::VectorXd& lam = ws_->lambda;
  BackwardDefectMultipliers(ws.grad, lin, &lam);
  const std::vector<InputConstraints::RowGradient>& rows = ocp_.input_constraints->row_gradients();
  double stat = 0.0;
  for (int j = 0; j < n_; ++j) {
    // G_U^T z_j: one signed multiplier per row (its gradient is sign e_input).
    Eigen::Vector2d gz = Eigen::Vector2d::Zero();
    for (int r = 0; r < ni_; ++r) gz[rows[r].input] += rows[r].sign * z_[m_nodes + ni_ * j + r];
    const Eigen::Vector2d r = ws.grad.segment<kInputSize>(U(j)) -
                              lin.pieces.A[j].rightCols<kInputSize>().transpose() *
                                  lam.segment<kStateSize>(kStateSize * j) +
                              gz;
    stat = std::max(stat, r.cwiseAbs().maxCoeff());
  }
  double comp = 0.0;
  for (int r = 0; r < m; ++r) {
    const double gr = lin.pieces.g[r];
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

void TrackingSqp::FloorCurvature(double min_curvature) {
  // SelfAdjointEigenSolver::compute's steps on the workspace (it allocates the Householder
  // workspace itself): scale to [-1, 1], tridiagonalise, accumulate Q, QR on the tridiagonal.
  Workspace& ws = *ws_;
  const int n = ws.nu_vars;
  // Every eigenvalue above the floor when Hc - floor I has a Cholesky factor: nothing to
  // floor, and one n x n factorisation instead of the eigen-decomposition.
  ws.floored_hessian = ws.Hc;
  ws.floored_hessian.diagonal().array() -= min_curvature;
  ws.curvature_check.compute(ws.floored_hessian);
  if (ws.curvature_check.info() == Eigen::Success) return;
  Eigen::MatrixXd& V = ws.eigenvectors;
  Eigen::VectorXd& ev = ws.eigenvalues;
  if (n == 1) {
    ev[0] = ws.Hc(0, 0);
    V.setOnes();
  } else {
    V = ws.Hc.triangularView<Eigen::Lower>();
    double scale = V.cwiseAbs().maxCoeff();
    if (scale == 0.0) scale = 1.0;
    V.triangularView<Eigen::Lower>() /= scale;
    Eigen::internal::tridiagonalization_inplace(V, ws.householder);
    ev = V.diagonal();
    ws.subdiagonal = V.diagonal<-1>();
    Eigen::Tridiagonalization<Eigen::MatrixXd>::HouseholderSequenceType(V, ws.householder)
        .setLength(n - 1)
        .setShift(1)
        .evalTo(V, ws.householder_workspace);
    Eigen::internal::computeFromTridiagonal_impl(ev, ws.subdiagonal, 30, true, V);
    ev *= scale;
  }
  if (!(ev.minCoeff() < min_curvature)) return;
  ws.floored = ev.cwiseMax(min_curvature);
  // Hc = V diag(floored) V^T, as Eigen evaluates the product (V D first, then the GEMM).
  // Hc = V diag(floored) V^T as Eigen evaluates that expression, without its temporaries: V D
  // into a matrix, the product into a row-major one (the expression's plain type), copied.
  ws.scaled_eigenvectors.noalias() = V * ws.floored.asDiagonal();
  ws.floored_hessian.noalias() = ws.scaled_eigenvectors * V.transpose();
  ws.Hc = ws.floored_hessian;
}

void TrackingSqp::BuildCondensedQp(bool second_order, const TrackingSqpOptions& o) {
  Workspace* ws = ws_.get();
  const Linearisation& lin = ws->lin;
  const int nu_vars = kInputSize * n_, m_nodes = nr_ * n_;
  Eigen::MatrixXd& W = ws->W;
  Eigen::MatrixXd& T = ws->T;
  Eigen::VectorXd& t0 = ws->t0;
  // Full-space Hessian of the Lagrangian (or of the cost alone).
  W = ws->W_cost;
  if (second_order) {
    for (int j = 0; j < n_; ++j) {
      const TranscriptionPieces::ArcHessian& H = lin.pieces.HA[j];
      W.block<kInputSize, kInputSize>(U(j), U(j)) += H.bottomRightCorner<2, 2>();
      if (j >= 1) {
        W.block<kStateSize, kStateSize>(X(j), X(j)) += H.topLeftCorner<6, 6>();
        W.block<kStateSize, kInputSize>(X(j), U(j)) += H.topRightCorner<6, 2>();
        W.block<kInputSize, kStateSize>(U(j), X(j)) += H.bottomLeftCorner<2, 6>();
      }
    }
    for (int j = 1; j <= n_; ++j) W.block<kStateSize, kStateSize>(X(j), X(j)) += lin.pieces.HG[j];
  }
  // Condensing: dx_{j+1} = A_j dx_j + B_j du_j - c_j from dx_0 = 0, i.e. w = T du + t0.
  T.setZero();
  t0.setZero();
  T.topRows(nu_vars).setIdentity();
  for (int j = 0; j < n_; ++j) {
    const auto Aj = lin.pieces.A[j].leftCols<kStateSize>();
    const auto Bj = lin.pieces.A[j].rightCols<kInputSize>();
    const int row = X(j + 1);
    if (j >= 1) {
      T.middleRows<kStateSize>(row).noalias() = Aj * T.middleRows<kStateSize>(X(j));
      t0.segment<kStateSize>(row) = Aj * t0.segment<kStateSize>(X(j));
    }
    T.block<kStateSize, kInputSize>(row, U(j)) += Bj;
    t0.segment<kStateSize>(row) -= lin.pieces.c.segment<kStateSize>(kStateSize * j);
  }
  // Hc = T^T W T and hc = T^T (W t0 + grad), stage by stage: W couples only x_j with u_j, and
  // stage j's rows of T, Z_j = [dx_j; du_j] in du, are zero past column 2 j + 2.
  ws->Hc.setZero();
  ws->hc.setZero();
  for (int j = 0; j <= n_; ++j) {
    const int cols = std::min(kInputSize * (j + 1), nu_vars);  // Z_j's nonzero columns
    const int nx = j >= 1 ? kStateSize : 0, nu = j < n_ ? kInputSize : 0;
    const int r = nx + nu;
    auto Z = ws->stage_rows.topLeftCorner(r, cols);
    auto Wj = ws->stage_block.topLeftCorner(r, r);
    auto rhs = ws->stage_vector.head(r);
    if (nx) {
      Z.topRows(nx) = T.block(X(j), 0, nx, cols);
      Wj.topLeftCorner(nx, nx) = W.block(X(j), X(j), nx, nx);
      rhs.head(nx) = t0.segment(X(j), nx);
    }
    if (nu) {
      Z.bottomRows(nu) = T.block(U(j), 0, nu, cols);
      Wj.bottomRightCorner(nu, nu) = W.block(U(j), U(j), nu, nu);
      rhs.tail(nu) = t0.segment(U(j), nu);
    }
    if (nx && nu) {
      Wj.topRightCorner(nx, nu) = W.block(X(j), U(j), nx, nu);
      Wj.bottomLeftCorner(nu, nx) = W.block(U(j), X(j), nu, nx);
    }
    auto WZ = ws->stage_product.topLeftCorner(r, cols);
    WZ.noalias() = Wj.lazyProduct(Z);
    ws->Hc.topLeftCorner(cols, cols).noalias() += Z.transpose().lazyProduct(WZ);
    // W t0 + grad on stage j, then its share of hc.
    auto g = ws->stage_gradient.head(r);
    g.noalias() = Wj * rhs;
    if (nx) g.head(nx) += ws->grad.segment(X(j), nx);
    if (nu) g.tail(nu) += ws->grad.segment(U(j), nu);
    ws->hc.head(cols).noalias() += Z.transpose() * g;
  }
  if (second_order) FloorCurvature(o.min_curvature);
  // Linearised inequalities in du: node rows (soft), input rows (hard).
  for (int j = 1; j <= n_; ++j) {
    const auto Gj = lin.G[j].topRows(nr_);
    ws->A.middleRows(nr_ * (j - 1), nr_).noalias() = Gj * T.middleRows<kStateSize>(X(j));
    ws->node_rows.head(nr_).noalias() = Gj * t0.segment<kStateSize>(X(j));
    ws->b.segment(nr_ * (j - 1), nr_) =
        -lin.pieces.g.segment(nr_ * (j - 1), nr_) - ws->node_rows.head(nr_);
  }
  ws->A.bottomRows(ni_ * n_).setZero();
  for (int j = 0; j < n_; ++j) {
    ws->A.block(m_nodes + ni_ * j, U(j), ni_, kInputSize) = lin.G_input;
    ws->b.segment(m_nodes + ni_ * j, ni_) = -lin.pieces.g.segment(m_nodes + ni_ * j, ni_);
  }
  ws->soft.head(m_nodes).setConstant(o.soft_weight);
  ws->soft.tail(ni_ * n_).setConstant(std::numeric_limits<double>::infinity());
}

double TrackingSqp::LineSearch(const DenseQpResult& qp, const TrackingSqpOptions& o, StateMatrix* x,
                               InputMatrix* u, double* phi, TrackingSqpSummary* sum) {
  // Armijo backtracking on the exact-penalty merit f + w |g_X^+|_1 of the inputs; a full step
  // that fails gets one second-order correction (the QP again with the node rows shifted by
  // their values at the trial point) before it is shortened.
  Workspace* ws = ws_.get();
  const int m_nodes = nr_ * n_;
  double violation0 = 0.0;
  for (int r = 0; r < m_nodes; ++r) violation0 += std::max(ws->lin.pieces.g[r], 0.0);
  const double slack_sum = qp.t.head(m_nodes).sum();
  const double slope =
      std::min(0.0, ws->hc.dot(qp.v) - o.soft_weight * std::max(violation0 - slack_sum, 0.0));
  const InputMatrix& u0 = ws->u_start;
  const StateMatrix& x0 = ws->x_start;
  ws->u_start = *u;
  ws->x_start = *x;
  const double phi0 = *phi;
  auto try_inputs = [&](const Eigen::VectorXd& du, double step) {
    for (int j = 0; j < n_; ++j)
      u->row(j) = u0.row(j) + step * du.segment<kInputSize>(U(j)).transpose();
    *phi = SimulateAndMerit(o.soft_weight, x, *u, &ws->trial_rows);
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
    Eigen::VectorXd& b_soc = ws->b_soc;
    b_soc = ws->b;
    b_soc.head(m_nodes) = -ws->trial_rows;
    b_soc.head(m_nodes).noalias() += ws->A.topRows(m_nodes) * qp.v;
    DenseQpResult& soc = ws->soc;
    ws->qp_solver.Solve(ws->Hc, ws->hc, ws->A, b_soc, ws->soft, o.qp, &soc);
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
    return 0.0;
  }
  return step;
}

TrackingSqpSummary TrackingSqp::Solve(const TrackingSqpOptions& o, StateMatrix* x, InputMatrix* u) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  CHECK_EQ(x->rows(), n_ + 1);
  CHECK_EQ(u->rows(), n_);
  const int m_nodes = nr_ * n_;
  TrackingSqpSummary sum;
  Workspace& ws = *ws_;
  // The iterates are kept dynamically feasible: states are the simulation of the inputs from
  // x_0. The multiple-shooting QP of each iteration then is the condensed Newton step of the
  // inputs, and the merit needs no defect term (so the second-order growth of the defects
  // along a step cannot make the line search reject it, the Maratos effect).
  double phi = SimulateAndMerit(o.soft_weight, x, *u, &ws.trial_rows);
  double step = 0.0, stationarity = 0.0, scale = 1.0;  // the last iteration's
  bool have_curvature = false;  // the pieces hold a curvature (this solve's or shifted)
  for (int it = 0;; ++it) {
    const bool second_order = o.exact_hessian && have_multipliers_;
    const bool shifted = second_order && it == 0 && o.shift_curvature && have_curvature_;
    const bool check_first =
        second_order && it > 0 && step == 1.0 && stationarity <= o.first_order_check * scale;
    const bool curvature_now = second_order && !shifted && !check_first;
    Linearise(*x, *u, curvature_now, &ws.lin);
    sum.curvature_evaluations += curvature_now;
    sum.first_order_checks += check_first;
    have_curvature = have_curvature || curvature_now || shifted;
    sum.objective = CostAndGradient(*x, *u, &ws.grad);
    sum.max_defect = ws.lin.pieces.c.cwiseAbs().maxCoeff();
    sum.max_violation = std::max(0.0, ws.lin.pieces.g.head(m_nodes).maxCoeff());
    if (have_multipliers_ && KktPoint(o, &sum)) break;
    stationarity = sum.stationarity;
    scale = 1.0 + ws.grad.lpNorm<Eigen::Infinity>();
    if (check_first) {  // not a KKT point after all: the curvature for the QP
      Linearise(*x, *u, true, &ws.lin);
      ++sum.curvature_evaluations;
      have_curvature = true;
    }
    if (it >= o.max_iterations ||
        std::chrono::duration<double>(Clock::now() - start).count() >= o.time_limit)
      break;
    BuildCondensedQp(second_order, o);
    DenseQpResult& qp = ws.qp;
    ws.qp_solver.Solve(ws.Hc, ws.hc, ws.A, ws.b, ws.soft, o.qp, &qp);
    sum.iterations = it + 1;
    sum.qp_iterations += qp.iterations;
    if (!qp.v.allFinite()) break;
    ws.w.noalias() = ws.T * qp.v;
    ws.w += ws.t0;
    z_ = qp.z;
    // The QP's defect multipliers, backward over its x-rows (for the next exact Hessian).
    ws.w_grad.noalias() = ws.W * ws.w;
    ws.w_grad += ws.grad;
    BackwardDefectMultipliers(ws.w_grad, ws.lin, &lambda_);
    have_multipliers_ = true;
    step = LineSearch(qp, o, x, u, &phi, &sum);
  }
  have_curvature_ = have_curvature;
  return sum;
}

}  // namespace internal
}  // namespace perchland
