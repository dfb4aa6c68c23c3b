// Internal to the NMPC: a dense convex QP with linear inequalities, some of them soft,
//
//   min  1/2 v^T H v + h^T v + sum_{i soft} w_i t_i
//   s.t. A v <= b + t,   t >= 0,   t_i = 0 for the hard rows,
//
// solved by the dual active-set method when no soft row needs its slack (dual_active_set_qp.h),
// else by Mehrotra's predictor-corrector interior point (Nocedal & Wright, 2006, 16.6).
// A soft row is an exact l1 penalty: its multiplier is boxed to [0, w_i], so the solution is
// the hard one whenever that is feasible with multipliers below w_i, and the QP always has a
// solution when the hard rows alone are feasible (the NMPC's hard rows are the input box).
// Sized for the condensed tracking QP (10 variables, 65 rows): each iteration forms and
// factorises the n x n matrix H + A^T D^-1 A.
#ifndef PERCHLAND_SRC_DENSE_QP_H_
#define PERCHLAND_SRC_DENSE_QP_H_

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "perchland/tracking/internal/dual_active_set_qp.h"

namespace perchland {
namespace internal {

struct DenseQpOptions {
  int max_iterations = 60;
  double tolerance = 1e-10;  // residuals relative to the data, and the duality measure
  // First the dual active-set method (dual_active_set_qp.h) on a guess of the soft rows the
  // solution violates (elastic: moved into the objective as w_i a_i^T v, the l1 penalty of a
  // row that stays violated; the others hard). Its solution is this QP's when the elastic rows
  // stay violated and every other soft row's multiplier is at most its weight. The guess
  // starts from the last solve's and is corrected row by row (a soft row the hard rows cannot
  // meet, or whose multiplier passes its weight, becomes elastic; an elastic row met becomes
  // hard again), at most max_elastic_guesses times. Otherwise, and with this off, the
  // interior point.
  bool active_set_first = true;
  int max_elastic_guesses = 8;
  int max_active_set_iterations = 100;  // active-set changes before the interior point
};

struct DenseQpResult {
  bool converged = false;
  bool by_active_set = false;  // solved by the dual active-set method (else the interior point)
  int iterations = 0;          // active-set changes, or interior-point iterations
  Eigen::VectorXd v;           // primal solution
  Eigen::VectorXd z;           // multipliers of A v <= b + t (>= 0; <= w_i on soft rows)
  Eigen::VectorXd t;           // elastic slacks (0 on hard rows)
};

// The QP's interior point with its workspace: sized once for n variables and m rows, it solves
// any number of QPs of those sizes without allocating (the NMPC solves two per SQP iteration).
class DenseQpSolver {
 public:
  DenseQpSolver(int num_variables, int num_rows);
  ~DenseQpSolver();
  DenseQpSolver(const DenseQpSolver&) = delete;
  DenseQpSolver& operator=(const DenseQpSolver&) = delete;

  // A result whose vectors have this solver's sizes (Solve writes into it without allocating).
  DenseQpResult MakeResult() const;

  // H (n x n) must be symmetric positive definite. soft_weight[i] = +inf makes row i hard.
  // Every argument has the construction sizes (CHECKed). Writes *result.
  void Solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& h, const Eigen::MatrixXd& A,
             const Eigen::VectorXd& b, const Eigen::VectorXd& soft_weight,
             const DenseQpOptions& options, DenseQpResult* result);

 private:
  class Iterate;
  // The dual active set with the rows elastic_[i] in the objective; true (and *result
  // written) when its solution is the QP's, else *correction is the row whose guess was wrong
  // (-1: none to correct).
  bool SolveByActiveSet(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                        const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                        const Eigen::VectorXd& soft_weight, const DenseQpOptions& options,
                        DenseQpResult* result, int* correction);

  int n_, m_;
  std::unique_ptr<Iterate> ip_;
  DualActiveSetQp active_set_;
  std::vector<char> elastic_;  // the guess: the soft rows the last solution violates
  Eigen::VectorXd h_elastic_;
};

// One QP with a solver of its own (allocates: for tests and one-off solves).
DenseQpResult SolveDenseQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                           const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           const Eigen::VectorXd& soft_weight,
                           const DenseQpOptions& options = DenseQpOptions());

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_DENSE_QP_H_
