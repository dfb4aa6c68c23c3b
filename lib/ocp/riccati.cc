#include "perchland/ocp/internal/riccati.h"

#include <glog/logging.h>

#include <cmath>

namespace perchland {
namespace internal {

RiccatiKktSolver::RiccatiKktSolver(const Layout& layout) : lay_(layout) {
  const int n = lay_.n;
  blocks_.Hxx.assign(n + 1, StateMatrix::Zero());
  blocks_.Hux.assign(n, InputStateMatrix::Zero());
  blocks_.Huu.assign(n, InputMatrix::Zero());
  blocks_.Hup.assign(n, InputMatrix::Zero());
  blocks_.A.assign(n, StateMatrix::Zero());
  blocks_.B.assign(n, StateInputMatrix::Zero());
  P_.assign(n + 1, StageMatrix::Zero());
  quu_.assign(n, InputCholesky());
  qux_.assign(n, GainMatrix::Zero());
}

void RiccatiKktSolver::ClearHessian() {
  for (auto& h : blocks_.Hxx) h.setZero();
  for (auto& h : blocks_.Hux) h.setZero();
  for (auto& h : blocks_.Huu) h.setZero();
  for (auto& h : blocks_.Hup) h.setZero();
}

void RiccatiKktSolver::AddHessianEntry(int i, int j, double value) {
  if (i < j) return;  // the upper triangle: its mirror is the entry kept
  const int nx = kStateSize * lay_.n;
  auto stage_of = [&](int idx, bool* is_input, int* comp) {
    *is_input = idx >= nx;
    const int local = *is_input ? idx - nx : idx;
    const int size = *is_input ? kInputSize : kStateSize;
    *comp = local % size;
    return local / size + 1;
  };
  bool ui, uj;
  int ci, cj;
  const int ki = stage_of(i, &ui, &ci), kj = stage_of(j, &uj, &cj);
  if (!ui && !uj && ki == kj) {
    blocks_.Hxx[ki](ci, cj) += value;
    if (ci != cj) blocks_.Hxx[ki](cj, ci) += value;
  } else if (ui && !uj && ki == kj) {
    blocks_.Hux[ki](ci, cj) += value;
  } else if (ui && uj && ki == kj) {
    blocks_.Huu[ki](ci, cj) += value;
    if (ci != cj) blocks_.Huu[ki](cj, ci) += value;
  } else if (ui && uj && ki == kj + 1) {
    blocks_.Hup[ki](ci, cj) += value;
  } else {
    LOG(FATAL) << "Hessian entry (" << i << ", " << j << ") outside the stage-wise pattern";
  }
}

bool RiccatiKktSolver::InputCholesky::Compute(const InputMatrix& a) {
  if (!(a(0, 0) > 0.0)) return false;
  l11 = std::sqrt(a(0, 0));
  l21 = a(1, 0) / l11;
  const double pivot = a(1, 1) - l21 * l21;
  if (!(pivot > 0.0)) return false;
  l22 = std::sqrt(pivot);
  return true;
}

bool RiccatiKktSolver::Factorize(double dw) {
  const int n = lay_.n;
  P_[n].setZero();
  P_[n].topLeftCorner<kStateSize, kStateSize>() = blocks_.Hxx[n];
  P_[n].topLeftCorner<kStateSize, kStateSize>().diagonal().array() += dw;
  for (int k = n - 1; k >= 1; --k) {
    const StageMatrix& P = P_[k + 1];
    const auto Pxx = P.topLeftCorner<kStateSize, kStateSize>();
    const auto Pxu = P.topRightCorner<kStateSize, kInputSize>();
    const auto Puu = P.bottomRightCorner<kInputSize, kInputSize>();
    const StateMatrix& A = blocks_.A[k];
    const StateInputMatrix& B = blocks_.B[k];
    // With ybar = (A x + B u, u): B^T P B, (B^T Pxx + Pux) A and A^T Pxx A.
    const StateInputMatrix M = Pxx * B + Pxu;  // P_{k+1} Bbar, its x rows
    InputMatrix Quu = blocks_.Huu[k] + B.transpose() * M + Pxu.transpose() * B + Puu;
    Quu.diagonal().array() += dw;
    GainMatrix& Qux = qux_[k];
    Qux.leftCols<kStateSize>() = blocks_.Hux[k] + M.transpose() * A;
    Qux.rightCols<kInputSize>() = blocks_.Hup[k];
    if (!quu_[k].Compute(Quu)) return false;
    StageMatrix Pk = StageMatrix::Zero();
    Pk.topLeftCorner<kStateSize, kStateSize>() = blocks_.Hxx[k] + A.transpose() * Pxx * A;
    Pk.topLeftCorner<kStateSize, kStateSize>().diagonal().array() += dw;
    Pk.noalias() -= Qux.transpose() * quu_[k].Solve(Qux);
    P_[k] = 0.5 * (Pk + Pk.transpose());
  }
  return true;
}

void RiccatiKktSolver::Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) {
  const int n = lay_.n;
  CHECK_EQ(rhs.size(), lay_.np + lay_.nl);
  solution->resize(lay_.np + lay_.nl);
  auto rx = [&](int k) { return rhs.segment<kStateSize>(lay_.X(k)); };
  auto ru = [&](int k) { return rhs.segment<kInputSize>(lay_.U(k)); };
  auto rl = [&](int k) { return rhs.segment<kStateSize>(lay_.np + kStateSize * k); };
  // Backward: the cost-to-go gradient p_k and the feed-forward terms of the inputs, for the
  // QP min 1/2 dp' W dp - r_p' dp s.t. J dp = r_l.
  std::vector<StageVector>& p = cost_gradient_;
  std::vector<InputVector>& ff = feed_forward_;
  p.resize(n + 1);
  ff.resize(n);
  p[n].setZero();
  p[n].head<kStateSize>() = -rx(n);
  for (int k = n - 1; k >= 1; --k) {
    const StageMatrix& P = P_[k + 1];
    StageVector b = StageVector::Zero();
    b.head<kStateSize>() = rl(k);
    const StageVector v = P * b + p[k + 1];
    const auto vx = v.head<kStateSize>();
    const InputVector qu = -ru(k) + blocks_.B[k].transpose() * vx + v.tail<kInputSize>();
    ff[k] = -quu_[k].Solve(qu);
    StageVector qx = StageVector::Zero();
    qx.head<kStateSize>() = -rx(k) + blocks_.A[k].transpose() * vx;
    p[k] = qx + qux_[k].transpose() * ff[k];
  }
  // Forward: y_1 = (r_l,0, 0); u_k = -Quu^{-1} Qux y_k + ff_k; the multipliers from the
  // cost-to-go gradient at the next stage state, dl_k = -(P y + p)_x.
  StageVector y = StageVector::Zero();
  y.head<kStateSize>() = rl(0);
  auto dl = [&](int k) { return solution->segment<kStateSize>(lay_.np + kStateSize * k); };
  for (int k = 1; k <= n; ++k) {
    solution->segment<kStateSize>(lay_.X(k)) = y.head<kStateSize>();
    dl(k - 1) = -(P_[k] * y + p[k]).head<kStateSize>();
    if (k == n) break;
    const InputVector u = ff[k] - quu_[k].Solve(InputVector(qux_[k] * y));
    solution->segment<kInputSize>(lay_.U(k)) = u;
    StageVector next;
    next.head<kStateSize>() = blocks_.A[k] * y.head<kStateSize>() + blocks_.B[k] * u + rl(k);
    next.tail<kInputSize>() = u;
    y = next;
  }
}

}  // namespace internal
}  // namespace perchland
