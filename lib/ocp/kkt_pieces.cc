#include "perchland/ocp/internal/kkt_pieces.h"

#include <glog/logging.h>

#include <algorithm>
#include <type_traits>

#include "perchland/ocp/internal/second_order.h"

namespace perchland {
namespace internal {

// The RK4 step is invariant under a shift of the position (uniform air, steady wind):
// F(x + a e_x + b e_z, u) = F(x, u) + a e_x + b e_z. So the position columns of dF are unit
// vectors, and all curvature lies on the other kArcCurved entries of the arc (u, w, theta,
// omega_y, delta_e, delta_t), which one HessianJet pass over those six gives exactly.
constexpr int kArcCurved = kArc - 2;

void EvaluateArcSecondOrder(const ShootingDefect& d, const double* z, const double* weights,
                            double* value, ArcJacobian* jacobian, ArcHessian* hessian) {
  static_assert(kX == 0 && kZ == 1, "the position leads the state");
  auto propagate_curved = [&d, z](const auto* y, auto* out) {
    using T = std::decay_t<decltype(y[0])>;
    T arc[kArc];
    arc[kX] = T(z[kX]);
    arc[kZ] = T(z[kZ]);
    for (int j = 0; j < kArcCurved; ++j) arc[2 + j] = y[j];
    const auto next = d.Propagate(arc, arc + kStateSize);
    for (int i = 0; i < kStateSize; ++i) out[i] = next[i];
  };
  Eigen::Matrix<double, kStateSize, kArcCurved> jc;
  Eigen::Matrix<double, kArcCurved, kArcCurved> hc;
  EvaluateSecondOrderExact<kArcCurved, kStateSize>(propagate_curved, z + 2, kStateSize, weights,
                                                   value, &jc, &hc);
  jacobian->setZero();
  (*jacobian)(kX, kX) = 1.0;
  (*jacobian)(kZ, kZ) = 1.0;
  jacobian->rightCols<kArcCurved>() = jc;
  hessian->setZero();
  hessian->bottomRightCorner<kArcCurved, kArcCurved>() = hc;
}

void EvaluatePieces(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                    const Multipliers& m, bool second_order, Pieces* pc, WorkerTeam* team) {
  const int n = ocp.num_arcs;
  pc->A.resize(n);
  pc->c.resize(lay.nl);
  pc->g.resize(lay.nm);
  pc->G.resize(n + 1);
  if (second_order) {
    pc->HA.resize(n);
    pc->HG.assign(n + 1, NodeHessian::Zero());  // nodes without constraints have none
  }
  const ShootingDefect& d = *ocp.defect;
  auto propagate = [&d](const auto* z, auto* out) {
    const auto next = d.Propagate(z, z + kStateSize);
    for (int i = 0; i < kStateSize; ++i) out[i] = next[i];
  };
  // Stages k in [begin, end): arc k, node k + 1 and the input rows of arc k + 1.
  auto stages = [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      double z[kArc], f[kStateSize];
      for (int j = 0; j < kStateSize; ++j) z[j] = t.states(k, j);
      for (int j = 0; j < kInputSize; ++j) z[kStateSize + j] = t.inputs(k, j);
      if (second_order) {
        double w[kStateSize];
        for (int i = 0; i < kStateSize; ++i) w[i] = -m.lambda[kStateSize * k + i];
        EvaluateArcSecondOrder(d, z, w, f, &pc->A[k], &pc->HA[k]);
      } else {
        EvaluateFirstOrder<kArc, kStateSize>(propagate, z, kStateSize, f, &pc->A[k]);
      }
      for (int i = 0; i < kStateSize; ++i) pc->c[kStateSize * k + i] = t.states(k + 1, i) - f[i];
    }
    for (int k = begin + 1; k <= end; ++k) {
      const auto& fn = ocp.node_constraints[k];
      if (!fn || fn->Size() == 0) continue;
      CHECK_LE(fn->Size(), kMaxNodeRows);
      const int off = ocp.NodeRowOffset(k);
      auto eval = [&fn](const auto* x, auto* out) { (*fn)(x, out); };
      if (second_order) {
        EvaluateSecondOrderExact<kStateSize, kMaxNodeRows>(eval, t.states.row(k).data(), fn->Size(),
                                                           m.mu.data() + off, pc->g.data() + off,
                                                           &pc->G[k], &pc->HG[k]);
      } else {
        EvaluateFirstOrder<kStateSize, kMaxNodeRows>(eval, t.states.row(k).data(), fn->Size(),
                                                     pc->g.data() + off, &pc->G[k]);
      }
    }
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

// d g_row / d u for an input bound row: +-1 on one input.
void InputBoundGradient(const Bound& b, int* input_index, double* sign) {
  *input_index = b.quantity == Quantity::kDeltaE ? kDeltaE : kDeltaT;
  *sign = b.upper ? 1.0 : -1.0;
}

// Stationarity grad_p L into r[0..np).
void Stationarity(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                  const Multipliers& m, const Pieces& pc, double* r) {
  const int n = ocp.num_arcs;
  ObjectiveGradient(ocp, lay, t, r);
  for (int k = 0; k < n; ++k) {
    const auto lam = m.lambda.segment<kStateSize>(kStateSize * k);
    for (int i = 0; i < kStateSize; ++i) r[lay.X(k + 1) + i] += lam[i];
    const Eigen::Matrix<double, kArc, 1> at = -pc.A[k].transpose() * lam;
    for (int j = 0; j < kArc; ++j) {
      const int idx = lay.Arc(k, j);
      if (idx >= 0) r[idx] += at[j];
    }
  }
  for (int k = 1; k <= n; ++k) {
    const auto& fn = ocp.node_constraints[k];
    if (!fn) continue;
    const int off = ocp.NodeRowOffset(k);
    for (int i = 0; i < fn->Size(); ++i)
      for (int j = 0; j < kStateSize; ++j) r[lay.X(k) + j] += pc.G[k](i, j) * m.mu[off + i];
  }
  if (ocp.input_constraints) {
    const auto& bounds = ocp.input_constraints->bounds();
    for (int k = 1; k < n; ++k) {
      const int off = ocp.InputRowOffset(k);
      for (size_t i = 0; i < bounds.size(); ++i) {
        int j;
        double s;
        InputBoundGradient(bounds[i], &j, &s);
        r[lay.U(k) + j] += s * m.mu[off + i];
      }
    }
  }
}

void ObjectiveGradient(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                       double* r) {
  std::fill(r, r + lay.np, 0.0);
  const double st = ocp.thrust_scale * ocp.thrust_scale;
  const double sr = ocp.rate_scale * ocp.rate_scale;
  for (int k = 1; k < lay.n; ++k) {
    r[lay.U(k) + kDeltaT] += st * t.inputs(k, kDeltaT);
    for (int j = 0; j < kInputSize; ++j) {
      const double du = sr * (t.inputs(k, j) - t.inputs(k - 1, j));
      r[lay.U(k) + j] += du;
      if (lay.U(k - 1) >= 0) r[lay.U(k - 1) + j] -= du;
    }
  }
}

void ObjectiveHessian(const ShootingTranscription& ocp, const Layout& lay,
                      std::vector<Triplet>* jac) {
  const double st = ocp.thrust_scale * ocp.thrust_scale;
  const double sr = ocp.rate_scale * ocp.rate_scale;
  for (int k = 1; k < lay.n; ++k) {
    jac->emplace_back(lay.U(k) + kDeltaT, lay.U(k) + kDeltaT, st);
    for (int j = 0; j < kInputSize; ++j) {
      jac->emplace_back(lay.U(k) + j, lay.U(k) + j, sr);
      if (lay.U(k - 1) >= 0) {
        jac->emplace_back(lay.U(k - 1) + j, lay.U(k - 1) + j, sr);
        jac->emplace_back(lay.U(k) + j, lay.U(k - 1) + j, -sr);
        jac->emplace_back(lay.U(k - 1) + j, lay.U(k) + j, -sr);
      }
    }
  }
}

std::vector<InequalityRow> InequalityRows(const ShootingTranscription& ocp, const Layout& lay) {
  std::vector<InequalityRow> rows(lay.nm);
  for (int k = 1; k <= lay.n; ++k) {
    if (!ocp.node_constraints[k]) continue;
    for (int i = 0; i < ocp.node_constraints[k]->Size(); ++i) {
      InequalityRow& r = rows[ocp.NodeRowOffset(k) + i];
      r.node = k;
      r.local = i;
      r.p_index = lay.X(k);
    }
  }
  if (ocp.input_constraints) {
    const auto& bounds = ocp.input_constraints->bounds();
    for (int k = 1; k < lay.n; ++k) {
      for (size_t i = 0; i < bounds.size(); ++i) {
        InequalityRow& r = rows[ocp.InputRowOffset(k) + i];
        int j;
        InputBoundGradient(bounds[i], &j, &r.sign);
        r.p_index = lay.U(k) + j;
      }
    }
  }
  return rows;
}

void AddStep(const Layout& lay, const Eigen::VectorXd& dp, double alpha, Trajectory* t) {
  for (int k = 1; k <= lay.n; ++k)
    for (int j = 0; j < kStateSize; ++j) t->states(k, j) += alpha * dp[lay.X(k) + j];
  for (int k = 1; k < lay.n; ++k)
    for (int j = 0; j < kInputSize; ++j) t->inputs(k, j) += alpha * dp[lay.U(k) + j];
}

double LagrangianGradientNorm(const ShootingTranscription& ocp, const Trajectory& t,
                              const Multipliers& m) {
  return LagrangianGradient(ocp, t, m).cwiseAbs().maxCoeff();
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
}  // namespace perchland
