// Internal to the NMPC: a dense strictly convex QP with hard linear inequalities,
//
//   min  1/2 v^T H v + h^T v   s.t.  A v <= b,
//
// solved by the dual active-set method of Goldfarb and Idnani ("A numerically stable dual
// method for solving strictly convex quadratic programs", Math. Programming 27, 1983): from
// the unconstrained minimum, the most violated row enters the active set, rows whose
// multiplier would turn negative leave it, every iterate dual feasible; the factors (J = L^-T
// rotated, R upper triangular with J^T N_active = [R; 0]) are updated by Givens rotations, so
// an iteration costs O(n^2) after one Cholesky factorisation of H. The NMPC's condensed QP
// has few rows active, so that is far less than the interior point's Newton systems
// (dense_qp.h); docs/nmpc.md has the measurements.
// The solver owns its workspace, sized once: a solve allocates nothing.
#ifndef PERCHLAND_SRC_DUAL_ACTIVE_SET_QP_H_
#define PERCHLAND_SRC_DUAL_ACTIVE_SET_QP_H_

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace perchland {
namespace internal {

enum class DualActiveSetStatus {
  kSolved,          // v optimal, z its multipliers
  kInfeasible,      // no v meets every row (a row enters with no step that fixes it)
  kNotConvex,       // H is not positive definite (its Cholesky factorisation failed)
  kIterationLimit,  // max_iterations active-set changes without an optimum
};
const char* DualActiveSetStatusName(DualActiveSetStatus status);

class DualActiveSetQp {
 public:
  DualActiveSetQp(int num_variables, int num_rows);

  // H (n x n) symmetric; A (m x n), b (m), h (n) of the construction sizes (CHECKed).
  // kSolved: *v the minimiser, *z (m) its multipliers (>= 0, zero off the active set:
  // H v + h + A^T z = 0). Otherwise *v and *z hold the last iterate. *iterations: the active
  // set's changes (rows added and dropped). Rows i with (*ignore)[i] set (ignore null: none)
  // are not constraints of this solve (their z is 0).
  DualActiveSetStatus Solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                            const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int max_iterations,
                            Eigen::VectorXd* v, Eigen::VectorXd* z, int* iterations,
                            const std::vector<char>* ignore = nullptr);

  int ActiveRows() const { return q_; }
  // The rows of the active set at the end of the last solve and their multipliers
  // (0 <= j < ActiveRows()).
  int ActiveRow(int j) const { return active_[j]; }
  double ActiveMultiplier(int j) const { return u_[j]; }
  // After kInfeasible: the row that entered with no step to meet it.
  int InfeasibleRow() const { return infeasible_row_; }

 private:
  // The Cholesky factor of H and J = L^-T; false when H is not positive definite.
  bool Factorise(const Eigen::MatrixXd& H);
  // The most violated row neither active nor ignored at v (-1: none); fills slack_.
  int MostViolatedRow(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& v,
                      const std::vector<char>* ignore);
  // For entering row p: its normal n_p = -A_p, d = J^T n_p, the primal direction
  // J2 d2 (step_) and the dual one R^-1 d1 (dual_step_).
  void Directions(const Eigen::MatrixXd& A, int p);
  // Adds row p (normal n_p = -A_p, d = J^T n_p) to the active set: rotates J so that d has
  // zeros below entry q, which becomes R's new column.
  void AddRow(int p);
  // Drops active entry l (0 <= l < q) and restores R's triangle by rotations (J alike).
  void DropRow(int l);

  int n_, m_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd d_, step_, dual_step_, slack_, row_norm_, u_, normal_;
  std::vector<int> active_;  // active_[0..q): the rows of R's columns
  std::vector<char> is_active_;
  int q_ = 0;
  int infeasible_row_ = -1;
};

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_DUAL_ACTIVE_SET_QP_H_
