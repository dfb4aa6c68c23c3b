// The first- and second-order pieces of a ShootingTranscription at a point (trajectory and
// multipliers): what a Newton-type solver on the transcription needs each iteration. The
// Jacobians come from ceres::Jet over the problem's own templated functors, the curvature
// from one exact second-order pass (internal/hessian_jet.h), four arcs or nodes per pass.
// The interior point (interior_point.h) and the NMPC's SQP (tracking/nmpc.h) linearise by it.
#ifndef PERCHLAND_OCP_PIECES_H_
#define PERCHLAND_OCP_PIECES_H_

#include <Eigen/Core>
#include <vector>

#include "perchland/model/state.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct TranscriptionPieces {
  static constexpr int kArcSize = kStateSize + kInputSize;  // (x_k, u_k) of one arc
  using ArcJacobian = Eigen::Matrix<double, kStateSize, kArcSize>;
  using ArcHessian = Eigen::Matrix<double, kArcSize, kArcSize>;
  using NodeJacobian =
      Eigen::Matrix<double, ShootingTranscription::kMaxNodeRows, kStateSize, Eigen::RowMajor>;
  using NodeHessian = Eigen::Matrix<double, kStateSize, kStateSize>;

  std::vector<ArcJacobian> A;  // dF/d(x_k, u_k) of arc k (N)
  std::vector<ArcHessian> HA;  // -sum_i lambda_k,i d2F_i/d(x_k, u_k)^2 (second order only)
  // dg/dx_k of node k's curved rows (N + 1, entry 0 unused): row i is the node's
  // StateConstraints::curved_rows()[i]; its other rows are bounds on one state, gradient
  // sign e_state (StateConstraints::row_gradients()).
  std::vector<NodeJacobian> G;
  std::vector<NodeHessian> HG;  // sum_i mu_i d2g_i/dx_k^2 over node k's rows (second order only)
  Eigen::VectorXd c;            // defects x_{k+1} - F(x_k, u_k), 6 N
  // Stacked inequalities (NumInequalities()): every node row; the input rows of the arcs
  // 1..N-1 (arc 0's too when u_0 is free: its rows are the caller's to evaluate).
  Eigen::VectorXd g;
};

// The pieces of `ocp` (finalized) at trajectory `t` (N + 1 states, N inputs) and, for the
// curvature (second_order), multipliers `m` (lambda 6 N, mu NumInequalities()). Writes into
// *pieces, reusing its storage: a call with the sizes of the last allocates nothing. A
// first-order call leaves HA and HG as they were (a solver may keep an earlier curvature).
void EvaluateTranscriptionPieces(const ShootingTranscription& ocp, const Trajectory& t,
                                 const Multipliers& m, bool second_order,
                                 TranscriptionPieces* pieces);

}  // namespace perchland

#endif  // PERCHLAND_OCP_PIECES_H_
