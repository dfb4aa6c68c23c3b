// Internal to the interior point (and the feasibility restoration) of ocp/: the index layout
// of the primal-dual vector of a ShootingTranscription with a fixed u_0 and the first/second-
// order pieces (defect Jacobians, constraint Jacobians, Lagrangian curvature) at a point.
#ifndef PERCHLAND_SRC_KKT_PIECES_H_
#define PERCHLAND_SRC_KKT_PIECES_H_

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <chrono>
#include <vector>

#include "perchland/internal/worker_team.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/pieces.h"
#include "perchland/ocp/transcription.h"

namespace perchland {
namespace internal {

using Clock = std::chrono::steady_clock;
using Triplet = Eigen::Triplet<double>;
constexpr int kArc = TranscriptionPieces::kArcSize;  // (x_k, u_k) of one arc
constexpr int kMaxNodeRows = ShootingTranscription::kMaxNodeRows;
using ArcJacobian = TranscriptionPieces::ArcJacobian;
using ArcHessian = TranscriptionPieces::ArcHessian;
using NodeJacobian = TranscriptionPieces::NodeJacobian;
using NodeHessian = TranscriptionPieces::NodeHessian;

inline double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Index layout of z = (p, lambda, mu): p holds x_1..x_N then u_1..u_{N-1}.
struct Layout {
  Layout() = default;
  explicit Layout(const ShootingTranscription& ocp)
      : n(ocp.num_arcs),
        np(kStateSize * n + kInputSize * (n - 1)),
        nl(kStateSize * n),
        nm(ocp.NumInequalities()),
        nz(np + nl + nm) {}
  int X(int k) const { return k >= 1 ? kStateSize * (k - 1) : -1; }
  int U(int k) const { return (k >= 1 && k < n) ? kStateSize * n + kInputSize * (k - 1) : -1; }
  int L(int k) const { return np + kStateSize * k; }
  int M(int row) const { return np + nl + row; }
  // Index of entry j of the arc vector (x_k, u_k), or -1 when fixed.
  int Arc(int k, int j) const {
    const int base = j < kStateSize ? X(k) : U(k);
    return base < 0 ? -1 : base + (j < kStateSize ? j : j - kStateSize);
  }
  int n = 0, np = 0, nl = 0, nm = 0, nz = 0;
};

// First (and optionally second) order pieces of the transcription at one point (pieces.h).
using Pieces = TranscriptionPieces;

// Four arcs (x_k, u_k) at once, one per lane of the model's Pack4 arithmetic
// (internal/pack4.h): z[l] points at arc l's kArc entries. The first `lanes` (1..4) values,
// Jacobians and curvatures are written (value[l], jacobian[l], hessian[l]); the other lanes'
// arcs are evaluated and dropped (a caller repeats an arc there). Each lane's numbers depend
// only on its own arc. weights[l] are arc l's w of sum_i w_i d2F_i.
using ArcLanes = const double* const[4];
void EvaluateArcsFirstOrder(const ShootingDefect& d, const ArcLanes& z, int lanes,
                            double (*value)[kStateSize], ArcJacobian* jacobian);
void EvaluateArcsSecondOrder(const ShootingDefect& d, const ArcLanes& z,
                             const double (*weights)[kStateSize], int lanes,
                             double (*value)[kStateSize], ArcJacobian* jacobian,
                             ArcHessian* hessian);

// Value F(x_k, u_k) and Jacobian dF of one arc, z = (x_k, u_k). F is invariant under a shift of
// the position (uniform air, steady wind), so the position columns are unit vectors and the
// Jets run over the other six entries only (the same numbers as Jets over all eight).
void EvaluateArcFirstOrder(const ShootingDefect& d, const double* z, double* value,
                           ArcJacobian* jacobian);

// Value F(x_k, u_k), Jacobian dF and the weighted curvature sum_i w_i d2F_i of one arc, exact.
void EvaluateArcSecondOrder(const ShootingDefect& d, const double* z, const double* weights,
                            double* value, ArcJacobian* jacobian, ArcHessian* hessian);

// The pieces at (t, m); the stages split over `team`'s threads when given.
void EvaluatePieces(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                    const Multipliers& m, bool second_order, Pieces* pc,
                    WorkerTeam* team = nullptr);

// Stationarity grad_p L into r[0..np).
void Stationarity(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                  const Multipliers& m, const Pieces& pc, double* r);
// The entries of x_k and u_k of grad_p L for the nodes k in (begin, end]: each entry is summed
// in the same order whatever the split, so a solve split over threads has the same iterates.
void StationarityOfNodes(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                         const Multipliers& m, const Pieces& pc, int begin, int end, double* r);

// grad_p f (f = J / 2) into r[0..np); the entries of nodes k in (begin, end] (as above).
void ObjectiveGradient(const ShootingTranscription& ocp, const Layout& lay, const Trajectory& t,
                       double* r);
void ObjectiveGradientOfNodes(const ShootingTranscription& ocp, const Layout& lay,
                              const Trajectory& t, int begin, int end, double* r);

// Triplets of the objective Hessian (constant: the cost slot's HessianEntries, in their order,
// the fixed variables dropped).
void ObjectiveHessian(const ShootingTranscription& ocp, const Layout& lay,
                      std::vector<Triplet>* trip);

// Where one stacked inequality row's gradient lives in p. A row on one variable (a state
// bound of node >= 1, an input bound of node 0; local = -1) is sign e at p[p_index] (+1 upper,
// -1 lower); an air-data row of a node is row `local` of pc.G[node], over the state x_node at
// p[p_index .. p_index + 6).
struct InequalityRow {
  int node = 0;
  int local = -1;
  int p_index = 0;
  double sign = 0.0;
};

// The map of every row of g, in stacked order (computed once per solve: the solvers' inner
// loops apply G and G^T through it).
std::vector<InequalityRow> InequalityRows(const ShootingTranscription& ocp, const Layout& lay);
void InequalityRows(const ShootingTranscription& ocp, const Layout& lay,
                    std::vector<InequalityRow>* rows);  // into *rows (its storage reused)

// grad_p L and the exact Hessian of the Lagrangian in p (the interior point's W), dense: for
// tests that check the one against differences of the other.
Eigen::VectorXd LagrangianGradient(const ShootingTranscription& ocp, const Trajectory& t,
                                   const Multipliers& m);
Eigen::MatrixXd LagrangianHessian(const ShootingTranscription& ocp, const Trajectory& t,
                                  const Multipliers& m);

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_KKT_PIECES_H_
