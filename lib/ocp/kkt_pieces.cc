#include "perchland/ocp/internal/kkt_pieces.h"

#include <glog/logging.h>

#include <algorithm>
#include <type_traits>

#include "perchland/internal/hessian_jet.h"
#include "perchland/internal/pack4.h"
#include "perchland/internal/second_order.h"
#include "perchland/ocp/optimality.h"

namespace perchland {
namespace internal {

// The RK4 step is invariant under a shift of the position (uniform air, steady wind):
// F(x + a e_x + b e_z, u) = F(x, u) + a e_x + b e_z. So the position columns of dF are unit
// vectors, and all curvature lies on the other kArcCurved entries of the arc (u, w, theta,
// omega_y, delta_e, delta_t), which one HessianJet pass over those six gives exactly.
constexpr int kArcCurved = kArc - 2;

namespace {

// F of four arcs, one per lane, as a function of their curved entries y = z[2..kArc) (Pack4
// lanes), the positions held at `position`'s.
struct CurvedArcs {
  const ShootingDefect& d;
  const Pack4* position;  // x, z
  template <typename T>
  void operator()(const T* y, T* out) const {
    static_assert(kX == 0 && kZ == 1, "the position leads the state");
    T arc[kArc];
    arc[kX] = T(position[kX]);
    arc[kZ] = T(position[kZ]);
    for (int j = 0; j < kArcCurved; ++j) arc[2 + j] = y[j];
    const auto next = d.Propagate(arc, arc + kStateSize);
    for (int i = 0; i < kStateSize; ++i) out[i] = next[i];
  }
};

// Unit position columns, the curved ones from jc.
void SetArcJacobian(const Eigen::Matrix<double, kStateSize, kArcCurved>& jc,
                    ArcJacobian* jacobian) {
  jacobian->setZero();
  (*jacobian)(kX, kX) = 1.0;
  (*jacobian)(kZ, kZ) = 1.0;
  jacobian->rightCols<kArcCurved>() = jc;
}

}  // namespace

void EvaluateArcsFirstOrder(const ShootingDefect& d, const ArcLanes& z, int lanes,
                            double (*value)[kStateSize], ArcJacobian* jacobian) {
  const Pack4 position[2] = {LanesOf(z, kX), LanesOf(z, kZ)};
  Eigen::Matrix<double, kStateSize, kArcCurved> jc[4];
  EvaluateFirstOrderLanes<kArcCurved, kStateSize>(
      CurvedArcs{d, position}, {z[0] + 2, z[1] + 2, z[2] + 2, z[3] + 2}, lanes, kStateSize,
      {value[0], value[1], value[2], value[3]}, {&jc[0], &jc[1], &jc[2], &jc[3]});
  for (int l = 0; l < lanes; ++l) SetArcJacobian(jc[l], &jacobian[l]);
}

void EvaluateArcsSecondOrder(const ShootingDefect& d, const ArcLanes& z,
                             const double (*weights)[kStateSize], int lanes,
                             double (*value)[kStateSize], ArcJacobian* jacobian,
                             ArcHessian* hessian) {
  const Pack4 position[2] = {LanesOf(z, kX), LanesOf(z, kZ)};
  Eigen::Matrix<double, kStateSize, kArcCurved> jc[4];
  Eigen::Matrix<double, kArcCurved, kArcCurved> hc[4];
  EvaluateSecondOrderExactLanes<kArcCurved, kStateSize>(
      CurvedArcs{d, position}, {z[0] + 2, z[1] + 2, z[2] + 2, z[3] + 2}, lanes, kStateSize,
      {weights[0], weights[1], weights[2], weights[3]}, {value[0], value[1], value[2], value[3]},
      {&jc[0], &jc[1], &jc[2], &jc[3]}, {&hc[0], &hc[1], &hc[2], &hc[3]});
  for (int l = 0; l < lanes; ++l) {
    SetArcJacobian(jc[l], &jacobian[l]);
    hessian[l].setZero();
    hessian[l].bottomRightCorner<kArcCurved, kArcCurved>() = hc[l];
  }
}

void EvaluateArcFirstOrder(const ShootingDefect& d, const double* z, double* value,
                           ArcJacobian* jacobian) {
  const ArcLanes lanes = {z, z, z, z};
  double v[1][kStateSize];
  EvaluateArcsFirstOrder(d, lanes, 1, v, jacobian);
  std::copy(v[0], v[0] + kStateSize, value);
}

void EvaluateArcSecondOrder(const ShootingDefect& d, const double* z, const double* weights,
                            double* value, ArcJacobian* jacobian, ArcHessian* hessian) {
  const ArcLanes lanes = {z, z, z, z};
  double w[4][kStateSize];
  for (auto& wl : w) std::copy(weights, weights + kStateSize, wl);
  double v[1][kStateSize];
  EvaluateArcsSecondOrder(d, lanes, w, 1, v, jacobian, hessian);
  std::copy(v[0], v[0] + kStateSize, value);
}

namespace {

// The pieces of arcs k in [begin, end): Jacobians (and curvature), defects.
void EvaluateArcPieces(const ShootingTranscription& ocp, const Trajectory& t, const Multipliers& m,
                       bool second_order, int begin, int end, Pieces* pc) {
  const ShootingDefect& d = *ocp.defect;
  // Four arcs per pass, one per lane (a last, partial group repeats its last arc): each
  // arc's numbers are its own lane's, whatever the split.
  for (int g = begin; g < end; g += 4) {
    const int lanes = std::min(4, end - g);
    double z[4][kArc], w[4][kStateSize], f[4][kStateSize];
    for (int l = 0; l < 4; ++l) {
      const int k = g + std::min(l, lanes - 1);
      for (int j = 0; j < kStateSize; ++j) z[l][j] = t.states(k, j);
      for (int j = 0; j < kInputSize; ++j) z[l][kStateSize + j] = t.inputs(k, j);
      if (second_order)
        for (int i = 0; i < kStateSize; ++i) w[l][i] = -m.lambda[kStateSize * k + i];
    }
    const ArcLanes arcs = {z[0], z[1], z[2], z[3]};
    if (second_order) {
      EvaluateArcsSecondOrder(d, arcs, w, lanes, f, &pc->A[g], &pc->HA[g]);
    } else {
      EvaluateArcsFirstOrder(d, arcs, lanes, f, &pc->A[g]);
    }
    for (int l = 0; l < lanes; ++l)
      for (int i = 0; i < kStateSize; ++i)
        pc->c[kStateSize * (g + l) + i] = t.states(g + l + 1, i) - f[l][i];
  }
}

// The pieces of nodes k in [begin + 1, end]: the rows' values, the air-data rows' Jacobians
// (and curvature).
void EvaluateNodePieces(const ShootingTranscription& ocp, const Trajectory& t, const Multipliers& m,
                        bool second_order, int begin, int end, Pieces* pc) {
  // Nodes four per pass where consecutive ones share their constraints (a shorter run repeats
  // its last node): each node's numbers are its own lane's.
  for (int k = begin + 1; k <= end;) {
    const auto& fn = ocp.node_constraints[k];
    const int run = ocp.NodeRun(k, end, 4);
    if (fn) {
      CHECK_LE(fn->Size(), kMaxNodeRows);
      // The state rows' values (their gradients are sign e_state, no curvature).
      for (int node = k; node < k + run; ++node) {
        const int off = ocp.NodeRowOffset(node);
        for (int i = 0; i < fn->Size(); ++i) {
          const StateConstraints::RowGradient& r = fn->row_gradients()[i];
          if (r.state >= 0)
            pc->g[off + i] = BoundResidual(fn->bounds()[i], t.states(node, r.state));
        }
      }
    }
    // The curved rows (airspeed, AoA, corridor) differentiated: row i of pc->G is curved row i.
    const std::vector<int> none;
    const std::vector<int>& air = fn ? fn->curved_rows() : none;
    const int rows = static_cast<int>(air.size());
    if (rows == 0) {
      // No curvature (zeroed here rather than all nodes first, serially).
      if (second_order)
        for (int l = 0; l < run; ++l) pc->HG[k + l].setZero();
      k += run;
      continue;
    }
    const double* x[4];
    double w[4][kMaxNodeRows], v[4][kMaxNodeRows];
    for (int l = 0; l < 4; ++l) {
      const int node = k + std::min(l, run - 1);
      x[l] = t.states.row(node).data();
      if (second_order)
        for (int i = 0; i < rows; ++i) w[l][i] = m.mu[ocp.NodeRowOffset(node) + air[i]];
    }
    auto eval = [&fn](const auto* xs, auto* out) { fn->EvaluateCurvedRows(xs, out); };
    double* const value[4] = {v[0], v[1], v[2], v[3]};
    NodeJacobian* const jacobian[4] = {&pc->G[k], &pc->G[k + std::min(1, run - 1)],
                                       &pc->G[k + std::min(2, run - 1)],
                                       &pc->G[k + std::min(3, run - 1)]};
    if (second_order) {
      NodeHessian* const hessian[4] = {&pc->HG[k], &pc->HG[k + std::min(1, run - 1)],
                                       &pc->HG[k + std::min(2, run - 1)],
                                       &pc->HG[k + std::min(3, run - 1)]};
      EvaluateSecondOrderExactLanes<kStateSize, kMaxNodeRows>(
          eval, x, run, rows, {w[0], w[1], w[2], w[3]}, value, jacobian, hessian);
    } else {
      EvaluateFirstOrderLanes<kStateSize, kMaxNodeRows>(eval, x, run, rows, value, jacobian);
    }
    for (int l = 0; l < run; ++l) {
      const int off = ocp.NodeRowOffset(k + l);
      for (int i = 0; i < rows; ++i) pc->g[off + air[i]] = v[l][i];
    }
    k += run;
  }
}

}  // namespace

void EvaluatePieces(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                    const Multipliers& m, bool second_order, Pieces* pc, WorkerTeam* team) {
  const int n = ocp.num_arcs;
  pc->A.resize(n);
  pc->c.resize(lay.nl);
  pc->g.resize(lay.nm);
  pc->G.resize(n + 1);
  if (second_order) {
    pc->HA.resize(n);
    pc->HG.resize(n + 1);
    pc->HG[0].setZero();
  }
  // Stages k in [begin, end): arc k, node k + 1 and the input rows of arc k + 1.
  auto stages = [&](int begin, int end) {
    EvaluateArcPieces(ocp, t, m, second_order, begin, end, pc);
    EvaluateNodePieces(ocp, t, m, second_order, begin, end, pc);
    if (ocp.input_constraints) {
      for (int k = begin + 1; k <= std::min(end, n - 1); ++k)
        (*ocp.input_constraints)(t.inputs.row(k).data(), pc->g.data() + ocp.InputRowOffset(k));
    }
  };
  if (team) {
    team->Run(n, [&stages](int, int begin, int end) { stages(begin, end); });
  } else {
    stages(0, n);
  }
}

void StationarityOfNodes(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                         const Multipliers& m, const Pieces& pc, int begin, int end, double* r) {
  ObjectiveGradientOfNodes(ocp, lay, t, begin, end, r);
  const int n = lay.n;
  const auto* inputs = ocp.input_constraints ? &ocp.input_constraints->row_gradients() : nullptr;
  for (int k = begin + 1; k <= end; ++k) {
    // x_k: the end of arc k - 1 (+lambda_{k-1}), the start of arc k (-A_k^T lambda_k), then
    // node k's rows; u_k: the start of arc k, then its bound rows.
    double* rx = r + lay.X(k);
    const auto lam_prev = m.lambda.segment<kStateSize>(kStateSize * (k - 1));
    for (int i = 0; i < kStateSize; ++i) rx[i] += lam_prev[i];
    Eigen::Matrix<double, kArc, 1> at;
    if (k < n) {
      const auto lam = m.lambda.segment<kStateSize>(kStateSize * k);
      at = -pc.A[k].transpose() * lam;
      for (int j = 0; j < kStateSize; ++j) rx[j] += at[j];
    }
    const auto& fn = ocp.node_constraints[k];
    if (fn) {
      const int off = ocp.NodeRowOffset(k);
      for (int i = 0; i < fn->Size(); ++i) {
        const StateConstraints::RowGradient& r = fn->row_gradients()[i];
        if (r.state >= 0) {
          rx[r.state] += r.sign * m.mu[off + i];
        } else {
          for (int j = 0; j < kStateSize; ++j) rx[j] += pc.G[k](r.curved_index, j) * m.mu[off + i];
        }
      }
    }
    if (k == n) continue;
    double* ru = r + lay.U(k);
    for (int j = 0; j < kInputSize; ++j) ru[j] += at[kStateSize + j];
    if (!inputs) continue;
    const int off = ocp.InputRowOffset(k);
    for (size_t i = 0; i < inputs->size(); ++i)
      ru[(*inputs)[i].input] += (*inputs)[i].sign * m.mu[off + i];
  }
}

void Stationarity(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                  const Multipliers& m, const Pieces& pc, double* r) {
  StationarityOfNodes(ocp, lay, t, m, pc, 0, lay.n, r);
}

void ObjectiveGradientOfNodes(const ShootingTranscription& ocp, const Layout& lay,
                              const Trajectory& t, int begin, int end, double* r) {
  for (int k = begin + 1; k <= end; ++k)
    ocp.cost->NodeGradient(t.states, t.inputs, k, r + lay.X(k), k < lay.n ? r + lay.U(k) : nullptr);
}

void ObjectiveGradient(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                       double* r) {
  ObjectiveGradientOfNodes(ocp, lay, t, 0, lay.n, r);
}

void ObjectiveHessian(const ShootingTranscription& ocp, const Layout& lay,
                      std::vector<Triplet>* trip) {
  auto index = [&lay](const CostVariable& v) {
    return v.input ? (lay.U(v.node) < 0 ? -1 : lay.U(v.node) + v.index)
                   : (lay.X(v.node) < 0 ? -1 : lay.X(v.node) + v.index);
  };
  for (const CostHessianEntry& e : ocp.cost->HessianEntries(lay.n)) {
    const int a = index(e.row), b = index(e.col);
    if (a >= 0 && b >= 0) trip->emplace_back(a, b, e.value);  // fixed variables dropped
  }
}

std::vector<InequalityRow> InequalityRows(const ShootingTranscription& ocp, const Layout& lay) {
  std::vector<InequalityRow> rows;
  InequalityRows(ocp, lay, &rows);
  return rows;
}

void InequalityRows(const ShootingTranscription& ocp, const Layout& lay,
                    std::vector<InequalityRow>* out) {
  std::vector<InequalityRow>& rows = *out;
  rows.assign(lay.nm, InequalityRow());
  for (int k = 1; k <= lay.n; ++k) {
    const auto& fn = ocp.node_constraints[k];
    if (!fn) continue;
    for (int i = 0; i < fn->Size(); ++i) {
      const StateConstraints::RowGradient& g = fn->row_gradients()[i];
      InequalityRow& r = rows[ocp.NodeRowOffset(k) + i];
      r.node = k;
      r.local = g.curved_index;
      r.p_index = lay.X(k) + std::max(g.state, 0);
      r.sign = g.sign;
    }
  }
  if (ocp.input_constraints) {
    const auto& inputs = ocp.input_constraints->row_gradients();
    for (int k = 1; k < lay.n; ++k) {
      for (size_t i = 0; i < inputs.size(); ++i) {
        InequalityRow& r = rows[ocp.InputRowOffset(k) + i];
        r.local = -1;
        r.sign = inputs[i].sign;
        r.p_index = lay.U(k) + inputs[i].input;
      }
    }
  }
}

Eigen::VectorXd LagrangianGradient(const ShootingTranscription& ocp, const Trajectory& t,
                                   const Multipliers& m) {
  const Layout lay(ocp);
  Pieces pc;
  EvaluatePieces(ocp, lay, t, m, false, &pc);
  Eigen::VectorXd r(lay.np);
  Stationarity(ocp, lay, t, m, pc, r.data());
  return r;
}

Eigen::MatrixXd LagrangianHessian(const ShootingTranscription& ocp, const Trajectory& t,
                                  const Multipliers& m) {
  const Layout lay(ocp);
  Pieces pc;
  EvaluatePieces(ocp, lay, t, m, true, &pc);
  std::vector<Triplet> trip;
  ObjectiveHessian(ocp, lay, &trip);
  for (int k = 0; k < lay.n; ++k)
    for (int a = 0; a < kArc; ++a)
      for (int b = 0; b < kArc; ++b) {
        const int ia = lay.Arc(k, a), ib = lay.Arc(k, b);
        if (ia >= 0 && ib >= 0) trip.emplace_back(ia, ib, pc.HA[k](a, b));
      }
  for (int k = 1; k <= lay.n; ++k)
    for (int a = 0; a < kStateSize; ++a)
      for (int b = 0; b < kStateSize; ++b)
        trip.emplace_back(lay.X(k) + a, lay.X(k) + b, pc.HG[k](a, b));
  Eigen::SparseMatrix<double> W(lay.np, lay.np);
  W.setFromTriplets(trip.begin(), trip.end());
  return Eigen::MatrixXd(W);
}

}  // namespace internal

double LagrangianGradientNorm(const ShootingTranscription& ocp, const Trajectory& t,
                              const Multipliers& m) {
  return internal::LagrangianGradient(ocp, t, m).cwiseAbs().maxCoeff();
}

void EvaluateTranscriptionPieces(const ShootingTranscription& ocp, const Trajectory& t,
                                 const Multipliers& m, bool second_order,
                                 TranscriptionPieces* pieces) {
  internal::EvaluatePieces(ocp, internal::Layout(ocp), t, m, second_order, pieces);
}

}  // namespace perchland
