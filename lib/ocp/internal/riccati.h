// Internal to ocp/: the Newton step's KKT system of a ShootingTranscription solved stage by
// stage (a Riccati recursion), in O(N) with fixed-size 8 x 8 blocks.
//
// The system, in the interior point's unknowns p = (x_1..x_N, u_1..u_{N-1}) and the defect
// multipliers l (Layout), is
//     W dp + J^T dl = r_p,    J dp = r_l,
// where W is the Hessian of the Lagrangian plus the barrier terms (block tridiagonal: blocks on
// (x_k, x_k), (u_k, x_k), (u_k, u_k) and (u_k, u_{k-1})) plus dw on the diagonal, and J holds
// the defect rows  dx_{k+1} - A_k dx_k - B_k du_k  (x_0, u_0 fixed).
//
// Why a Riccati recursion: it is the block LDL^T of this system in stage order, with no fill
// outside the stage blocks, no sparse assembly, no permutation, and an inertia test for free:
// W is positive definite on the null space of J (the inertia IPOPT's correction asks for)
// if and only if every stage's reduced input Hessian Quu_k is positive definite.
// The input-rate cost couples u_k to u_{k-1}; the recursion carries u_{k-1} as part of the
// stage state y_k = (x_k, u_{k-1}), so the stage blocks are 8 x 8 and 8 x 2.
#ifndef PERCHLAND_OCP_INTERNAL_RICCATI_H_
#define PERCHLAND_OCP_INTERNAL_RICCATI_H_

#include <Eigen/Core>
#include <vector>

#include "perchland/ocp/internal/kkt_pieces.h"

namespace perchland {
namespace internal {

class RiccatiKktSolver {
 public:
  static constexpr int kY = kStateSize + kInputSize;  // stage state (x_k, u_{k-1})
  using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;
  using InputStateMatrix = Eigen::Matrix<double, kInputSize, kStateSize>;
  using InputMatrix = Eigen::Matrix<double, kInputSize, kInputSize>;
  using StateInputMatrix = Eigen::Matrix<double, kStateSize, kInputSize>;

  // The Hessian blocks of W (without dw) and the dynamics, filled by the caller before
  // Factorize. Indices are stages: Hxx[k] for k = 1..N; Hux, Huu, A, B for k = 1..N-1;
  // Hup[k] = d2/du_k du_{k-1} for k = 2..N-1. Entries of unused stages are ignored.
  struct Blocks {
    std::vector<StateMatrix> Hxx;
    std::vector<InputStateMatrix> Hux;
    std::vector<InputMatrix> Huu;
    std::vector<InputMatrix> Hup;
    std::vector<StateMatrix> A;
    std::vector<StateInputMatrix> B;
  };

  explicit RiccatiKktSolver(const Layout& layout);

  // Zeroes the Hessian blocks (the dynamics are overwritten by the caller).
  void ClearHessian();
  // Adds W's entry (i, j) of p (both orders of an off-diagonal pair are expected, as in a
  // full symmetric matrix; the lower one, i >= j in stage order, is the one kept).
  // CHECK-fails on an entry outside the block-tridiagonal pattern above.
  void AddHessianEntry(int i, int j, double value);

  int num_stages() const { return lay_.n; }  // N
  Blocks& blocks() { return blocks_; }
  const Blocks& blocks() const { return blocks_; }

  // The backward recursion with dw added to W's diagonal. False when some Quu_k is not
  // positive definite: then W + dw I is not positive definite on the null space of J, and
  // the caller raises dw.
  bool Factorize(double dw);

  // (dp, dl) of the factorised system for the right-hand side (r_p, r_l), stacked as in
  // Layout (np then nl). Precondition: the last Factorize returned true.
  void Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution);

 private:
  using StageMatrix = Eigen::Matrix<double, kY, kY>;
  using StageVector = Eigen::Matrix<double, kY, 1>;
  using GainMatrix = Eigen::Matrix<double, kInputSize, kY>;
  using InputVector = Eigen::Matrix<double, kInputSize, 1>;

  // Cholesky factor L of a 2 x 2 symmetric input Hessian (lower triangle read), written out:
  // Eigen's LLT solves through its general triangular kernels, which cost more than the
  // arithmetic at this size (measured: a tenth of an iteration at N = 845).
  struct InputCholesky {
    double l11 = 1.0, l21 = 0.0, l22 = 1.0;
    // False unless the matrix is positive definite (both pivots > 0).
    bool Compute(const InputMatrix& a);
    // a^{-1} b for b with two rows.
    template <typename Rhs>
    Rhs Solve(const Rhs& b) const {
      static_assert(Rhs::RowsAtCompileTime == 2, "two rows: the inputs");
      Rhs x;
      x.row(0) = b.row(0) / l11;
      x.row(1) = (b.row(1) - l21 * x.row(0)) / l22;
      x.row(1) /= l22;
      x.row(0) = (x.row(0) - l21 * x.row(1)) / l11;
      return x;
    }
  };
  static_assert(kInputSize == 2, "InputCholesky is 2 x 2");

  const Layout lay_;
  Blocks blocks_;
  // Factorisation, per stage k = 1..N-1 (P also for N): the cost-to-go Hessian P_k, the
  // Cholesky factor of Quu_k and Qux_k.
  std::vector<StageMatrix> P_;
  std::vector<InputCholesky> quu_;
  std::vector<GainMatrix> qux_;
  // Solve's scratch: the cost-to-go gradients p_k and the inputs' feed-forward terms.
  std::vector<StageVector> cost_gradient_;
  std::vector<InputVector> feed_forward_;
};

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_OCP_INTERNAL_RICCATI_H_
