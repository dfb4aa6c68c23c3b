// Internal to the NMPC: sequential quadratic programming on a multiple-shooting problem
// (ocp/transcription.h) with a free u_0, the NMPC's of docs/method.md, "NMPC tracking"
// (ocp/ocp_factory.h, BuildTrackingOcp), its functors differentiated by ceres::Jet:
//
//   min  J(x, u)  (the problem's cost slot)
//   s.t. x_{j+1} - F(x_j, u_j) = 0,  g_X(x_j) <= 0 (j = 1..N),  g_U(u_j) <= 0,  x_0 fixed.
//
// Each iteration linearises the defects and constraints, condenses the states out of the
// QP (dx = S du + s, so the QP has the 2N inputs only), solves it with a dense interior
// point (dense_qp.h) and takes a step along it with an l1-merit backtracking line search.
// The state rows are soft with an exact l1 penalty of weight soft_weight, so the QP is
// always solvable; when the hard problem is feasible the solution is the hard one.
// The loop stops at a KKT point: stationarity of the Lagrangian (the x-multipliers follow
// exactly from the x-rows, so the test is on the input rows), defects, violation and
// complementarity, all tested at the iterate.
// The solver owns its workspace, sized at construction: a solve allocates nothing.
#ifndef PERCHLAND_SRC_TRACKING_SQP_H_
#define PERCHLAND_SRC_TRACKING_SQP_H_

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "perchland/ocp/transcription.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/internal/dense_qp.h"

namespace perchland {
namespace internal {

struct TrackingSqpOptions {
  int max_iterations = 20;
  // KKT test: stationarity <= tolerance * (1 + |grad f|_inf), max |defect| and max
  // violation <= constraint_tolerance, complementarity <= tolerance * (1 + |grad f|_inf).
  double tolerance = 1e-7;
  double constraint_tolerance = 1e-8;
  bool exact_hessian = true;    // else Gauss-Newton: the cost Hessian only
  double min_curvature = 1e-3;  // eigenvalue floor of the condensed Hessian (exact mode)
  double soft_weight = 1e5;     // l1 weight of the state rows
  double time_limit = 1e30;     // [s], checked between iterations
  // The curvature (exact mode) is the costliest piece of an iteration, and two of them need
  // none of it fresh:
  // - a warm-started solve's first QP takes the last solve's final curvature shifted by one
  //   arc (ShiftMultipliers), with first-order pieces at the new point;
  // - after a full step from an iterate whose stationarity was at most
  //   first_order_check * (1 + |grad f|_inf), Newton's convergence makes the next iterate
  //   likely a KKT point: it is linearised to first order for the test, the curvature
  //   evaluated only when the test fails (<= 0: never).
  bool shift_curvature = true;
  double first_order_check = 1e-4;
  DenseQpOptions qp;
};

struct TrackingSqpSummary {
  bool converged = false;  // KKT point found
  bool softened = false;   // converged with a state row violated (the hard problem is not)
  int iterations = 0;      // QP solves
  int qp_iterations = 0;   // interior-point iterations over all QPs
  int line_search_backtracks = 0;
  int second_order_corrections = 0;
  int curvature_evaluations = 0;  // second-order linearisations (exact mode)
  int first_order_checks = 0;     // iterates linearised to first order for the KKT test first
  double objective = 0.0;
  double stationarity = 0.0;
  double max_defect = 0.0;
  double max_violation = 0.0;
  double complementarity = 0.0;
};

class TrackingSqp {
 public:
  // `ocp`: a problem with a free u_0 and the same number of constraint rows (at most
  // kMaxNodeRows) at every node 1..N, every input row linear (InputConstraints). Throws
  // std::invalid_argument otherwise. The cost's reference (a TrackingErrorCost's window) may
  // change between solves; nothing else may.
  explicit TrackingSqp(ShootingTranscription ocp);
  ~TrackingSqp();
  TrackingSqp(const TrackingSqp&) = delete;
  TrackingSqp& operator=(const TrackingSqp&) = delete;

  static constexpr int kMaxNodeRows = 16;
  int NumNodeRows() const { return nr_; }   // rows of g_X per node
  int NumInputRows() const { return ni_; }  // rows of g_U per arc

  // Solves from (x, u) (in/out; N + 1 and N rows; x row 0 is the measured state and stays).
  // The multipliers held by the solver are the start (see ShiftMultipliers / ResetMultipliers).
  TrackingSqpSummary Solve(const TrackingSqpOptions& options, StateMatrix* x, InputMatrix* u);

  // Moves the multipliers one arc forward (the warm start of the next control step), and the
  // last solve's curvature with them (TrackingSqpOptions::shift_curvature).
  void ShiftMultipliers();
  void ResetMultipliers();

  const Eigen::VectorXd& DefectMultipliers() const { return lambda_; }  // 6N
  const Eigen::VectorXd& InequalityMultipliers() const { return z_; }   // node rows, inputs

 private:
  struct Linearisation;
  struct Workspace;
  // Offsets in w = (du_0..du_{N-1}, dx_1..dx_N) of du_j and of dx_j (j >= 1).
  int U(int j) const { return kInputSize * j; }
  int X(int j) const { return kInputSize * n_ + kStateSize * (j - 1); }
  // The tracking cost at (x, u) and its gradient over w.
  double CostAndGradient(const StateMatrix& x, const InputMatrix& u, Eigen::VectorXd* grad) const;
  // The KKT test at the iterate (fills the summary's residuals; updates the defect
  // multipliers); true at a KKT point.
  bool KktPoint(const TrackingSqpOptions& o, TrackingSqpSummary* sum);
  // The condensed QP in du of the linearisation in ws (Hc, hc, A, b, soft; W, T, t0 too).
  void BuildCondensedQp(bool second_order, const TrackingSqpOptions& o);
  // Takes a step along the QP's solution (or its correction), updating x, u and the merit;
  // returns the step length taken (1 for the correction, 0 when no step decreased the merit).
  double LineSearch(const DenseQpResult& qp, const TrackingSqpOptions& o, StateMatrix* x,
                    InputMatrix* u, double* phi, TrackingSqpSummary* sum);
  void Linearise(const StateMatrix& x, const InputMatrix& u, bool second_order,
                 Linearisation* lin) const;
  // The defect multipliers (6N) that zero the x-rows of grad L for the cost gradient `grad`
  // (over w = (du, dx)) and the held inequality multipliers, backward in time.
  void BackwardDefectMultipliers(const Eigen::VectorXd& grad, const Linearisation& lin,
                                 Eigen::VectorXd* lambda) const;
  // Simulates x (rows 1..N) from u and returns f + soft_weight |g_X^+|_1; node_rows gets g_X.
  double SimulateAndMerit(double soft_weight, StateMatrix* x, const InputMatrix& u,
                          Eigen::VectorXd* node_rows) const;
  // The floored eigen-decomposition of the condensed Hessian, in place, without allocating.
  void FloorCurvature(double min_curvature);

  ShootingTranscription ocp_;
  int n_, nr_, ni_;
  Eigen::VectorXd lambda_, z_;
  bool have_multipliers_ = false;
  // The workspace's pieces hold a curvature of the last solve (shifted by ShiftMultipliers).
  bool have_curvature_ = false;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_TRACKING_SQP_H_
