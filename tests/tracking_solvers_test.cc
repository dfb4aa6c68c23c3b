// The NMPC's inner solvers on problems whose solutions are known in closed form: the dense QP
// (tracking/internal/dense_qp.h) and the SQP (tracking/internal/tracking_sqp.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/costs.h"
#include "perchland/ocp/ocp_factory.h"
#include "perchland/tracking/internal/dense_qp.h"
#include "perchland/tracking/internal/dual_active_set_qp.h"
#include "perchland/tracking/internal/tracking_sqp.h"

namespace perchland {
namespace {

using internal::DenseQpOptions;
using internal::DenseQpResult;
using internal::DenseQpSolver;
using internal::DualActiveSetQp;
using internal::DualActiveSetStatus;
using internal::SolveDenseQp;
constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// min 1/2 |v|^2 - c^T v  s.t.  lo <= v <= hi: v = clamp(c), the multipliers of the active
// sides |c - v|.
TEST(DenseQp, BoxConstrainedQuadraticIsTheClampedMinimum) {
  const int n = 4;
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n);
  const Eigen::Vector4d c(2.0, -3.0, 0.25, 0.9);
  const Eigen::VectorXd h = -c;
  Eigen::MatrixXd A(2 * n, n);
  A << Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b(2 * n);
  b << 1, 1, 1, 1, 1, 1, 1, 1;  // -1 <= v <= 1
  const Eigen::VectorXd hard = Eigen::VectorXd::Constant(2 * n, kUnbounded);
  const DenseQpResult r = SolveDenseQp(H, h, A, b, hard);
  ASSERT_TRUE(r.converged);
  const Eigen::Vector4d expected(1.0, -1.0, 0.25, 0.9);
  EXPECT_LE((r.v - expected).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(r.z[0], 1.0, 1e-7);      // v_0 <= 1 holds c_0 = 2 back by 1
  EXPECT_NEAR(r.z[n + 1], 2.0, 1e-7);  // -v_1 <= 1 holds c_1 = -3 back by 2
  EXPECT_LE(r.z[2], 1e-7);
  EXPECT_LE(r.t.cwiseAbs().maxCoeff(), 0.0);  // hard rows: no elastic slack
}

// A soft row is an exact l1 penalty: with weight w below the multiplier the hard row would
// need, the solution is the unconstrained one moved until the marginal cost equals w.
TEST(DenseQp, SoftRowIsAnExactPenalty) {
  // min 1/2 v^2 - 3 v  s.t.  v <= 1 (soft, weight w): hard solution v = 1 with multiplier 2.
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd h = Eigen::VectorXd::Constant(1, -3.0);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(1);
  for (double w : {5.0, 0.5}) {
    const DenseQpResult r = SolveDenseQp(H, h, A, b, Eigen::VectorXd::Constant(1, w));
    ASSERT_TRUE(r.converged) << "w = " << w;
    // w >= 2: the hard solution; w < 2: v - 3 + w = 0, so v = 3 - w, slack t = v - 1.
    const double v = w >= 2.0 ? 1.0 : 3.0 - w;
    EXPECT_NEAR(r.v[0], v, 1e-8) << "w = " << w;
    EXPECT_NEAR(r.t[0], std::max(0.0, v - 1.0), 1e-8) << "w = " << w;
    EXPECT_LE(r.z[0], w + 1e-9);
  }
}

// A solver sized once solves QPs of its size again and again with the same answers as a
// fresh one.
TEST(DenseQp, TheSolverObjectRepeatsAFreshSolve) {
  const Eigen::MatrixXd H = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd A(3, 2);
  A << 1, 1, -1, 0, 0, -1;
  const Eigen::Vector3d b(1.0, 0.0, 0.0);
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(3, kUnbounded);
  DenseQpSolver solver(2, 3);
  DenseQpResult r = solver.MakeResult();
  for (double c : {1.0, -2.0, 4.0}) {
    const Eigen::VectorXd h = Eigen::Vector2d(-c, -2.0 * c);
    solver.Solve(H, h, A, b, w, DenseQpOptions(), &r);
    const DenseQpResult fresh = SolveDenseQp(H, h, A, b, w);
    EXPECT_EQ(r.v, fresh.v) << "c = " << c;
    EXPECT_EQ(r.iterations, fresh.iterations);
  }
}

// The soft-row test again, by path: the active set solves the hard QP when its multiplier
// (2) is within the weight, and, with the row elastic (its multiplier passed the weight), the
// penalised one when it is not; the interior point alone gives the same.
TEST(DenseQp, TheActiveSetSolvesASoftRowOnBothSidesOfItsWeight) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd h = Eigen::VectorXd::Constant(1, -3.0);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(1);
  DenseQpOptions ip_only;
  ip_only.active_set_first = false;
  for (double w : {5.0, 0.5}) {
    const Eigen::VectorXd weight = Eigen::VectorXd::Constant(1, w);
    const DenseQpResult r = SolveDenseQp(H, h, A, b, weight);
    EXPECT_TRUE(r.by_active_set) << "w = " << w;
    const double v = w >= 2.0 ? 1.0 : 3.0 - w;
    EXPECT_NEAR(r.v[0], v, 1e-14) << "w = " << w;
    EXPECT_NEAR(r.z[0], std::min(w, 2.0), 1e-14) << "w = " << w;
    EXPECT_NEAR(r.t[0], v - 1.0, 1e-14) << "w = " << w;
    const DenseQpResult ip = SolveDenseQp(H, h, A, b, weight, ip_only);
    EXPECT_FALSE(ip.by_active_set);
    EXPECT_NEAR(ip.v[0], v, 1e-8) << "w = " << w;
  }
}

// The KKT conditions of min 1/2 v'Hv + h'v s.t. Av <= b at (v, z), as the largest residual:
// stationarity, primal feasibility, z >= 0 and complementarity.
double KktResidual(const Eigen::MatrixXd& H, const Eigen::VectorXd& h, const Eigen::MatrixXd& A,
                   const Eigen::VectorXd& b, const Eigen::VectorXd& v, const Eigen::VectorXd& z) {
  const Eigen::VectorXd slack = b - A * v;
  double r = (H * v + h + A.transpose() * z).cwiseAbs().maxCoeff();
  r = std::max(r, (-slack).cwiseMax(0.0).maxCoeff());
  r = std::max(r, (-z).cwiseMax(0.0).maxCoeff());
  return std::max(r, z.cwiseProduct(slack).cwiseAbs().maxCoeff());
}

// QPs of the NMPC's size (10 variables, 65 rows) with random data, each feasible by
// construction (b from a strictly feasible point): the dual active set reaches a KKT point in
// every one, the interior point's where that converges, with several rows active.
TEST(DualActiveSetQp, MatchesTheInteriorPointOnRandomQpsOfTheNmpcsSize) {
  const int n = 10, m = 65;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> margin(0.01, 1.0);
  DualActiveSetQp qp(n, m);
  DenseQpSolver ip(n, m);
  DenseQpResult ip_result = ip.MakeResult();
  DenseQpOptions ip_only;
  ip_only.active_set_first = false;
  const Eigen::VectorXd hard = Eigen::VectorXd::Constant(m, kUnbounded);
  int with_active_rows = 0, max_active = 0, ip_converged = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::MatrixXd M(n, n), A(m, n);
    for (int i = 0; i < n * n; ++i) M.data()[i] = normal(rng);
    for (int i = 0; i < m * n; ++i) A.data()[i] = normal(rng);
    const Eigen::MatrixXd H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd h(n), v0(n), b(m);
    for (int i = 0; i < n; ++i) h[i] = 10.0 * normal(rng);
    for (int i = 0; i < n; ++i) v0[i] = normal(rng);
    b = A * v0;
    for (int i = 0; i < m; ++i) b[i] += margin(rng);
    Eigen::VectorXd v(n), z(m);
    int changes = 0;
    ASSERT_EQ(qp.Solve(H, h, A, b, 1000, &v, &z, &changes), DualActiveSetStatus::kSolved)
        << "trial " << trial;
    EXPECT_LE(KktResidual(H, h, A, b, v, z), 1e-9 * (1.0 + h.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    ip.Solve(H, h, A, b, hard, ip_only, &ip_result);
    if (!ip_result.converged) continue;  // its 60 iterations were not enough (a few trials)
    ++ip_converged;
    EXPECT_LE((v - ip_result.v).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + v.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    with_active_rows += qp.ActiveRows() > 0;
    max_active = std::max(max_active, qp.ActiveRows());
  }
  EXPECT_GE(ip_converged, 190);
  EXPECT_GE(with_active_rows, 150);
  EXPECT_GE(max_active, 3);
}

// The l1 QP's objective 1/2 v'Hv + h'v + sum_soft w_i max(0, A_i v - b_i) at v.
double L1Objective(const Eigen::MatrixXd& H, const Eigen::VectorXd& h, const Eigen::MatrixXd& A,
                   const Eigen::VectorXd& b, const Eigen::VectorXd& w, const Eigen::VectorXd& v) {
  double f = 0.5 * v.dot(H * v) + h.dot(v);
  const Eigen::VectorXd g = A * v - b;
  for (int i = 0; i < g.size(); ++i)
    if (std::isfinite(w[i])) f += w[i] * std::max(0.0, g[i]);
  return f;
}

// Soft rows the hard ones push out of reach, as the NMPC's state rows near the net: random
// QPs of the NMPC's size whose soft rows (45, weights 1 ... 100) are partly infeasible with
// the 20 hard box rows, each solved in a sequence of 10 nearby ones (h and b moved by 1e-3, as
// from one SQP iteration to the next) by one solver object, its guess of the violated rows
// carried from QP to QP; the interior point alone solves each again. The l1 QP's KKT
// conditions (the soft rows' slacks the violations, their multipliers within the weights),
// the interior point's optimum where it converges, and after the first of a sequence nearly
// all by the active set.
TEST(DenseQp, SoftRowsOutOfReachAreSolvedByTheActiveSetToTheInteriorPointsOptimum) {
  const int n = 10, m_soft = 45, m = m_soft + 2 * n;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> weight(1.0, 100.0), offset(-0.2, 1.0);
  DenseQpSolver solver(n, m), ip_solver(n, m);
  DenseQpResult r = solver.MakeResult(), ip = ip_solver.MakeResult();
  DenseQpOptions ip_only;
  ip_only.active_set_first = false;
  int later_by_active_set = 0, later = 0, with_violation = 0, compared = 0;
  for (int base = 0; base < 20; ++base) {
    Eigen::MatrixXd M(n, n), A = Eigen::MatrixXd::Zero(m, n);
    for (int i = 0; i < n * n; ++i) M.data()[i] = normal(rng);
    const Eigen::MatrixXd H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd h0(n), b0(m), w(m);
    for (int i = 0; i < n; ++i) h0[i] = 10.0 * normal(rng);
    for (int i = 0; i < m_soft; ++i) {
      for (int k = 0; k < n; ++k) A(i, k) = normal(rng);
      // Offsets below -|A_i|_1 (the box's reach) make a row infeasible within the box.
      b0[i] = offset(rng) * A.row(i).cwiseAbs().sum();
      w[i] = weight(rng);
    }
    A.bottomRows(2 * n) << Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
    b0.tail(2 * n).setOnes();  // -1 <= v <= 1, hard
    w.tail(2 * n).setConstant(kUnbounded);
    for (int step = 0; step < 10; ++step) {
      Eigen::VectorXd h = h0, b = b0;
      for (int i = 0; i < n; ++i) h[i] += 1e-3 * step * normal(rng);
      for (int i = 0; i < m_soft; ++i) b[i] += 1e-3 * step * normal(rng);
      solver.Solve(H, h, A, b, w, DenseQpOptions(), &r);
      ip_solver.Solve(H, h, A, b, w, ip_only, &ip);
      const std::string at = "base " + std::to_string(base) + " step " + std::to_string(step);
      if (step > 0) {
        ++later;
        later_by_active_set += r.by_active_set;
      }
      if (!r.converged) {  // the guesses ran out and the interior point's 60 iterations too
        EXPECT_FALSE(r.by_active_set) << at;
        EXPECT_FALSE(ip.converged) << at;
        continue;
      }
      const Eigen::VectorXd g = A * r.v - b;
      for (int i = 0; i < m_soft; ++i) {
        EXPECT_NEAR(r.t[i], std::max(0.0, g[i]), 1e-9) << at << " row " << i;
        EXPECT_LE(r.z[i], w[i]) << at << " row " << i;
      }
      EXPECT_LE((H * r.v + h + A.transpose() * r.z).cwiseAbs().maxCoeff(),
                1e-8 * (1.0 + w.head(m_soft).maxCoeff()))
          << at;
      if (ip.converged) {
        ++compared;
        const double f = L1Objective(H, h, A, b, w, r.v);
        const double f_ip = L1Objective(H, h, A, b, w, ip.v);
        EXPECT_NEAR(f, f_ip, 1e-7 * (1.0 + std::abs(f_ip))) << at;
        EXPECT_LE((r.v - ip.v).cwiseAbs().maxCoeff(), 1e-5) << at;
      }
      with_violation += r.t.maxCoeff() > 1e-6;
    }
  }
  printf("later QPs by the active set %d of %d; compared %d, with a violated soft row %d\n",
         later_by_active_set, later, compared, with_violation);
  EXPECT_GE(compared, 180);
  EXPECT_GE(with_violation, 80);
  EXPECT_GE(later_by_active_set, 0.9 * later);
}

// Degenerate: at the optimum (0, 0) three rows are active in two variables (one of them the
// sum of the others) and one row is repeated; the multipliers still satisfy the KKT
// conditions.
TEST(DualActiveSetQp, SolvesADegenerateVertex) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd h = Eigen::Vector2d(-1.0, -2.0);  // pulls towards (1, 2)
  Eigen::MatrixXd A(4, 2);
  A << 1, 0, 0, 1, 1, 1, 0, 1;
  const Eigen::VectorXd b = Eigen::VectorXd::Zero(4);
  DualActiveSetQp qp(2, 4);
  Eigen::VectorXd v(2), z(4);
  int changes = 0;
  ASSERT_EQ(qp.Solve(H, h, A, b, 100, &v, &z, &changes), DualActiveSetStatus::kSolved);
  EXPECT_LE(v.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LE(KktResidual(H, h, A, b, v, z), 1e-12);
}

TEST(DualActiveSetQp, NamesAnInfeasibleAndANonConvexQp) {
  // v <= -1 and -v <= -1 (v >= 1): no v.
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd h = Eigen::VectorXd::Zero(1);
  Eigen::MatrixXd A(2, 1);
  A << 1, -1;
  const Eigen::Vector2d b(-1.0, -1.0);
  DualActiveSetQp qp(1, 2);
  Eigen::VectorXd v(1), z(2);
  int changes = 0;
  EXPECT_EQ(qp.Solve(H, h, A, b, 100, &v, &z, &changes), DualActiveSetStatus::kInfeasible);
  EXPECT_EQ(qp.Solve(-H, h, A, b, 100, &v, &z, &changes), DualActiveSetStatus::kNotConvex);
  // The dense QP's soft rows make the infeasible pair solvable: the active set takes it with
  // one row elastic, and the interior point alone finds the same.
  const DenseQpResult r = SolveDenseQp(H, h, A, b, Eigen::VectorXd::Constant(2, 10.0));
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.by_active_set);
  EXPECT_NEAR(r.v[0], 0.0, 1e-12);
  EXPECT_NEAR(r.t[0] + r.t[1], 2.0, 1e-12);
  DenseQpOptions ip_only;
  ip_only.active_set_first = false;
  const DenseQpResult ip = SolveDenseQp(H, h, A, b, Eigen::VectorXd::Constant(2, 10.0), ip_only);
  EXPECT_TRUE(ip.converged);
  EXPECT_NEAR(ip.v[0], 0.0, 1e-8);
  EXPECT_STREQ(internal::DualActiveSetStatusName(DualActiveSetStatus::kInfeasible), "infeasible");
}

// The SQP on the NMPC's problem with a reference the dynamics fly exactly (trimmed flight
// and its trim input, every row of X_MPC and the corridors inactive): the optimum is the
// reference itself, J = 0, reached from inputs off it.
TEST(TrackingSqp, ReachesAReferenceTheDynamicsFly) {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  // Wide corridors and limits: only the dynamics and the cost act.
  s.nmpc.corridor_z_floor = -1e4;
  s.nmpc.corridor_z_slope = 0.0;
  s.nmpc.corridor_z_ceiling = 1e4;
  s.nmpc.corridor_va_max = 1e3;
  s.nmpc.corridor_va_slope = 0.0;
  TrackingOcp t = BuildTrackingOcp(a, s);
  const TrimResult trim = ComputeTrim(a, s.airspeed0, s.SteadyWind());
  ASSERT_TRUE(trim.success);
  const int n = t.ocp.num_arcs;
  StateMatrix xr(n + 1, kStateSize);
  InputMatrix ur(n, kInputSize);
  xr.row(0) = TrimmedStart(s, trim).state.transpose();
  for (int j = 0; j < n; ++j) {
    ur.row(j) = trim.input.transpose();
    xr.row(j + 1) = t.ocp.defect->Propagate(xr.row(j).data(), ur.row(j).data()).transpose();
  }
  t.cost->SetReference(xr, ur);
  internal::TrackingSqp sqp(t.ocp);
  StateMatrix x = xr;
  InputMatrix u = ur;
  u.col(kDeltaE).array() += 0.05;  // off the reference
  u.col(kDeltaT).array() -= 0.1;
  internal::TrackingSqpOptions o;
  const internal::TrackingSqpSummary sum = sqp.Solve(o, &x, &u);
  ASSERT_TRUE(sum.converged);
  EXPECT_LE((u - ur).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE((x - xr).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LE(sum.objective, 1e-9);
  EXPECT_LE(sum.max_defect, 1e-8);
}

TEST(TrackingSqp, RefusesAProblemWithAFixedFirstInput) {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  TrackingOcp t = BuildTrackingOcp(a, s);
  t.ocp.fixed_initial_input = true;
  EXPECT_THROW(internal::TrackingSqp sqp(t.ocp), std::invalid_argument);
}

// The condensing goes stage by stage: a cost that couples two stages (the landing's input-rate
// term couples u_k with u_{k-1}) is refused by name, not condensed wrongly.
TEST(TrackingSqp, RefusesACostThatCouplesStages) {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  TrackingOcp t = BuildTrackingOcp(a, s);
  t.ocp.cost = std::make_shared<InputEffortCost>(1.0, 1.0);
  try {
    internal::TrackingSqp sqp(t.ocp);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("couples the variables of two stages"), std::string::npos)
        << e.what();
  }
  // The stage-wise cost of the same problem is taken.
  t.ocp.cost = std::make_shared<InputEffortCost>(1.0, 0.0);
  EXPECT_NO_THROW(internal::TrackingSqp sqp(t.ocp));
}

}  // namespace
}  // namespace perchland
