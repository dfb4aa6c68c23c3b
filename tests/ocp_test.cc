// The transcription and its solver on a small OCP: 20 arcs from trim, inputs bounded,
// pitch and AoA boxed; the optimum trades thrust against input rates.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "perchland/internal/hessian_jet.h"
#include "perchland/internal/second_order.h"
#include "perchland/internal/worker_team.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/interior_point.h"
#include "perchland/ocp/internal/kkt_pieces.h"
#include "perchland/ocp/internal/riccati.h"
#include "perchland/ocp/ocp_factory.h"
#include "perchland/ocp/optimality.h"
#include "perchland/ocp/transcription.h"

namespace perchland {
namespace {

ShootingTranscription SmallOcp() {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const TrimResult trim = ComputeTrim(a, 25, Wind());
  ShootingTranscription ocp;
  ocp.dt = 0.1;
  ocp.num_arcs = 20;
  ocp.tf_index = 20;
  ocp.defect = std::make_shared<ShootingDefect>(a, Wind(), 0.1);
  ocp.cost = std::make_shared<InputEffortCost>(std::sqrt(0.1 * 1000), std::sqrt(0.1 * 4000));
  StateConstraintSet set;
  set.theta = {-0.02, 0.3};
  set.alpha = {-0.2, 0.5};
  auto nc = std::make_shared<StateConstraints>(BoundsOf(set), Wind());
  ocp.node_constraints.assign(ocp.num_arcs + 1, nc);
  ocp.node_constraints[0] = nullptr;
  ocp.input_constraints = std::make_shared<InputConstraints>(InputBoundsOf({-0.7, 0.7}, {0, 1}));
  ocp.x0 = trim.state;
  ocp.u0 = trim.input;
  ocp.Finalize();
  return ocp;
}

Trajectory TrimTrajectory(const ShootingTranscription& ocp) {
  InputMatrix in(ocp.num_arcs, kInputSize);
  for (int k = 0; k < ocp.num_arcs; ++k) in.row(k) = ocp.u0.transpose();
  return ocp.Simulate(in);
}

// Bad fields throw std::invalid_argument naming the field (docs/architecture.md, "Errors"),
// a transcription used before Finalize std::logic_error; none aborts.
TEST(ShootingTranscription, BadFieldsThrowNamingTheField) {
  auto expect_throw = [](ShootingTranscription ocp, const std::string& field) {
    try {
      ocp.Finalize();
      ADD_FAILURE() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  using Break = void (*)(ShootingTranscription*);
  const std::pair<const char*, Break> cases[] = {
      {"num_arcs", [](ShootingTranscription* o) { o->num_arcs = 0; }},
      {"tf_index", [](ShootingTranscription* o) { o->tf_index = 21; }},
      {"defect", [](ShootingTranscription* o) { o->defect.reset(); }},
      {"cost", [](ShootingTranscription* o) { o->cost.reset(); }},
      {"node_constraints", [](ShootingTranscription* o) { o->node_constraints.pop_back(); }},
      {"input_constraints", [](ShootingTranscription* o) { o->input_constraints.reset(); }},
  };
  for (const auto& [field, broken] : cases) {
    ShootingTranscription ocp = SmallOcp();
    broken(&ocp);
    expect_throw(ocp, field);
  }
  ShootingTranscription ocp = SmallOcp();
  ocp.num_arcs = 10;  // changed after Finalize
  EXPECT_THROW(ocp.NumInequalities(), std::logic_error);
  std::vector<Bound> on_input = InputBoundsOf({-0.7, 0.7}, {0, 1});
  EXPECT_THROW(StateConstraints(on_input, Wind()), std::invalid_argument);
  StateConstraintSet set;
  set.theta = {0.0, 1.0};
  EXPECT_THROW(InputConstraints(BoundsOf(set)), std::invalid_argument);
}

TEST(ShootingTranscription, SimulatedTrajectoryHasNoDefects) {
  const ShootingTranscription ocp = SmallOcp();
  const Trajectory t = TrimTrajectory(ocp);
  EXPECT_LT(ocp.Defects(t).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(ocp.NumInequalities(), 20 * 4 + 19 * 4);
  EXPECT_NE(ocp.DescribeInequality(0).find("node 1"), std::string::npos);
  EXPECT_NE(ocp.DescribeInequality(80).find("arc 1"), std::string::npos);
}

// F(x_k, u_k) of one arc as a function of the arc vector z = (x_k, u_k).
auto ArcStep(const ShootingDefect& d) {
  return [&d](const auto* z, auto* out) {
    const auto next = d.Propagate(z, z + kStateSize);
    for (int i = 0; i < kStateSize; ++i) out[i] = next[i];
  };
}

// A random arc vector (x_k, u_k) around the landing's range of states and inputs.
std::array<double, 8> RandomArc(std::mt19937* rng) {
  std::uniform_real_distribution<double> ud(-1, 1);
  std::mt19937& r = *rng;
  return {-50 + 40 * ud(r), -40 + 30 * ud(r), 14 + 8 * ud(r), 9 * ud(r),
          0.6 + ud(r),      0.2 * ud(r),      0.5 * ud(r),    0.5 + 0.4 * ud(r)};
}

// The stacked defects integrate four arcs per pass of the model, one per lane (Pack4, with
// libmvec's functions where the build has them). Each arc must get the scalar model's value to
// rounding, the same bits in whichever lane it lands, and the same bits however the arcs are
// split into chunks (the solves' threads split them; their iterates must not depend on it).
TEST(ShootingTranscription, DefectsOfArcsInLanesMatchTheScalarStepAnyLaneAnySplit) {
  ShootingTranscription ocp = SmallOcp();
  ocp.num_arcs = 23;  // not a multiple of four: a last, partial group
  ocp.node_constraints.assign(ocp.num_arcs + 1, ocp.node_constraints[1]);
  ocp.node_constraints[0] = nullptr;
  ocp.Finalize();
  std::mt19937 rng(21);
  Trajectory t = ocp.EmptyTrajectory();
  for (int k = 0; k < ocp.num_arcs; ++k) {
    const std::array<double, 8> arc = RandomArc(&rng);
    for (int j = 0; j < kStateSize; ++j) t.states(k, j) = arc[j];
    for (int j = 0; j < kInputSize; ++j) t.inputs(k, j) = arc[kStateSize + j];
  }
  t.states.row(ocp.num_arcs) = RandomArc(&rng)[0] * Eigen::RowVectorXd::Ones(kStateSize);
  const Eigen::VectorXd c = ocp.Defects(t);
  for (int k = 0; k < ocp.num_arcs; ++k) {
    double scalar[kStateSize];
    (*ocp.defect)(t.states.row(k).data(), t.inputs.row(k).data(), t.states.row(k + 1).data(),
                  scalar);
    for (int i = 0; i < kStateSize; ++i)
      EXPECT_NEAR(c[kStateSize * k + i], scalar[i], 1e-13 * (1 + std::abs(scalar[i])))
          << "arc " << k << " entry " << i;
  }
  // Chunks that cut groups of four anywhere.
  Eigen::VectorXd split = Eigen::VectorXd::Constant(c.size(), -1.0);
  for (const auto& [begin, end] :
       {std::pair{0, 3}, std::pair{3, 9}, std::pair{9, 10}, std::pair{10, 17}, std::pair{17, 23}})
    ocp.DefectsOfArcs(t, begin, end, split.data());
  EXPECT_EQ((split - c).cwiseAbs().maxCoeff(), 0.0);
  // One arc more in front moves every arc to the next lane.
  ShootingTranscription longer = ocp;
  longer.num_arcs = ocp.num_arcs + 1;
  longer.node_constraints.push_back(ocp.node_constraints[1]);
  longer.Finalize();
  Trajectory shifted = longer.EmptyTrajectory();
  shifted.states.bottomRows(ocp.num_arcs + 1) = t.states;
  shifted.inputs.bottomRows(ocp.num_arcs) = t.inputs;
  shifted.states.row(0) = t.states.row(1);
  shifted.inputs.row(0) = t.inputs.row(2);
  const Eigen::VectorXd cs = longer.Defects(shifted);
  EXPECT_EQ((cs.tail(c.size()) - c).cwiseAbs().maxCoeff(), 0.0);
}

// The node inequalities too run four nodes per pass (consecutive nodes with the same
// constraints): the scalar functor's values to rounding, including the AoA past the branch cut
// (AddBelow lane by lane), and the same bits for any split.
TEST(ShootingTranscription, InequalitiesInLanesMatchTheScalarFunctorAnySplit) {
  ShootingTranscription ocp = SmallOcp();
  std::mt19937 rng(22);
  Trajectory t = TrimTrajectory(ocp);
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    const std::array<double, 8> arc = RandomArc(&rng);
    for (int j = 0; j < kStateSize; ++j) t.states(k, j) = arc[j];
  }
  // Flying backwards and sinking: alpha = atan2(w, u) < -90 deg, moved to alpha + 360 deg.
  t.states(5, kU) = -8.0;
  t.states(5, kW) = -3.0;
  ocp.node_constraints[9] = std::make_shared<StateConstraints>(
      BoundsOf(StateConstraintSet{{-1e3, 1e3}, {}, {}, {}, {0.0, 30.0}, {}, {}, {}}), Wind());
  ocp.Finalize();
  const Eigen::VectorXd g = ocp.Inequalities(t);
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    const auto& fn = *ocp.node_constraints[k];
    double scalar[32];
    fn(t.states.row(k).data(), scalar);
    for (int i = 0; i < fn.Size(); ++i) {
      const double v = g[ocp.NodeRowOffset(k) + i];
      EXPECT_NEAR(v, scalar[i], 1e-13 * (1 + std::abs(scalar[i]))) << "node " << k << " row " << i;
    }
  }
  const auto& bounds = ocp.node_constraints[5]->bounds();
  int alpha_upper = 0;
  while (!(bounds[alpha_upper].quantity == Quantity::kAlpha && bounds[alpha_upper].upper))
    ++alpha_upper;
  // alpha = atan2(-3, -8) + 2 pi = 3.50 rad: alpha <= 0.5 broken by 3.0.
  EXPECT_NEAR(g[ocp.NodeRowOffset(5) + alpha_upper], std::atan2(-3.0, -8.0) + 2 * M_PI - 0.5,
              1e-12);
  Eigen::VectorXd split = Eigen::VectorXd::Constant(g.size(), -1.0);
  for (const auto& [begin, end] :
       {std::pair{0, 2}, std::pair{2, 7}, std::pair{7, 8}, std::pair{8, 15}, std::pair{15, 20}})
    ocp.InequalitiesOfStages(t, begin, end, split.data());
  EXPECT_EQ((split - g).cwiseAbs().maxCoeff(), 0.0);
}

TEST(SecondOrder, HessianMatchesDifferencesOfGradients) {
  const ShootingTranscription ocp = SmallOcp();
  const ShootingDefect& d = *ocp.defect;
  const auto f = ArcStep(d);
  double z[8] = {-50, -40, 14, 9, 0.6, 0.2, -0.3, 0.4};
  const double w[6] = {0.3, -1.2, 2.0, 0.5, -0.7, 1.1};
  double v[6];
  Eigen::Matrix<double, 6, 8> J;
  Eigen::Matrix<double, 8, 8> H;
  EvaluateSecondOrder<8, 6>(f, z, 6, w, v, &J, &H);
  // Second differences of the weighted sum, entry by entry.
  auto ws = [&](const double* zz) {
    double out[6];
    Eigen::Matrix<double, 6, 8> jj;
    EvaluateFirstOrder<8, 6>(f, zz, 6, out, &jj);
    double s = 0;
    for (int i = 0; i < 6; ++i) s += w[i] * out[i];
    return s;
  };
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      const double h = 1e-4;
      double zpp[8], zpm[8], zmp[8], zmm[8];
      for (int i = 0; i < 8; ++i) zpp[i] = zpm[i] = zmp[i] = zmm[i] = z[i];
      zpp[a] += h;
      zpp[b] += h;
      zpm[a] += h;
      zpm[b] -= h;
      zmp[a] -= h;
      zmp[b] += h;
      zmm[a] -= h;
      zmm[b] -= h;
      const double fd = (ws(zpp) - ws(zpm) - ws(zmp) + ws(zmm)) / (4 * h * h);
      EXPECT_NEAR(H(a, b), fd, 1e-4 * (1 + std::abs(fd))) << a << "," << b;
    }
  }
}

// HessianJet against closed forms: f(a, b) = atan2(b, a) sqrt(a b) / (1 + exp(a)) sin(b) + cos(a) /
// b.
TEST(HessianJet, MatchesSecondDifferencesOfAClosedForm) {
  using H = internal::HessianJet<2>;
  auto f = [](const auto& a, const auto& b) {
    using std::atan2, std::cos, std::exp, std::sin, std::sqrt;
    return atan2(b, a) * sqrt(a * b) / (1.0 + exp(a)) * sin(b) + cos(a) / b - 2.0 * a;
  };
  for (const auto& [a, b] : {std::pair{0.7, 1.3}, std::pair{-0.4, -2.1}, std::pair{2.5, 0.2}}) {
    const H r = f(H(a, 0), H(b, 1));
    EXPECT_DOUBLE_EQ(r.a, f(a, b));
    // Central differences, error ~1e-9 (gradient) and ~1e-7 (Hessian) relative.
    const double e = 1e-5, e2 = 1e-4;
    auto near = [](double exact, double fd, double tol) {
      EXPECT_NEAR(exact, fd, tol * (1 + std::abs(fd)));
    };
    near(r.v[0], (f(a + e, b) - f(a - e, b)) / (2 * e), 1e-8);
    near(r.v[1], (f(a, b + e) - f(a, b - e)) / (2 * e), 1e-8);
    near(r.Hessian(0, 0), (f(a + e2, b) - 2 * f(a, b) + f(a - e2, b)) / (e2 * e2), 1e-6);
    near(r.Hessian(1, 1), (f(a, b + e2) - 2 * f(a, b) + f(a, b - e2)) / (e2 * e2), 1e-6);
    const double cross =
        (f(a + e2, b + e2) - f(a + e2, b - e2) - f(a - e2, b + e2) + f(a - e2, b - e2)) /
        (4 * e2 * e2);
    near(r.Hessian(0, 1), cross, 1e-6);
    EXPECT_EQ(r.Hessian(0, 1), r.Hessian(1, 0));
  }
}

// The exact arc curvature (one HessianJet pass over the six non-position entries) against
// central differences of exact Jacobians over all eight: this also checks that the step is
// invariant under a shift of the position, which the exact path relies on.
TEST(SecondOrder, ExactArcCurvatureMatchesDifferencesOfJacobians) {
  const ShootingTranscription ocp = SmallOcp();
  const ShootingDefect& d = *ocp.defect;
  const auto f = ArcStep(d);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ud(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    const std::array<double, 8> arc = RandomArc(&rng);
    const double* z = arc.data();
    double w[6];
    for (double& wi : w) wi = 2 * ud(rng);
    double v_fd[6], v_ex[6];
    Eigen::Matrix<double, 6, 8> J_fd, J_ex;
    Eigen::Matrix<double, 8, 8> H_fd, H_ex;
    EvaluateSecondOrder<8, 6>(f, z, 6, w, v_fd, &J_fd, &H_fd);
    internal::EvaluateArcSecondOrder(d, z, w, v_ex, &J_ex, &H_ex);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(v_ex[i], v_fd[i], 1e-12 * (1 + std::abs(v_fd[i])));
    EXPECT_LT((J_ex - J_fd).cwiseAbs().maxCoeff(), 1e-12 * (1 + J_fd.cwiseAbs().maxCoeff()));
    EXPECT_LT((H_ex - H_fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + H_fd.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\n"
        << H_ex - H_fd;
    EXPECT_EQ((H_ex - H_ex.transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The arcs' first- and second-order evaluations run four arcs per pass, one per lane, their
// Jets over the six entries past the position. Against Jets over all eight on the scalar path:
// the same numbers to rounding (libmvec's functions may differ from libm's in the last bit),
// unit position columns; and each arc gets the same bits in any lane next to any other arcs
// (the iterates must not depend on how the stages are grouped or split over threads).
TEST(FirstOrder, ArcJacobiansInLanesMatchTheScalarJetsAndDoNotDependOnTheLane) {
  const ShootingTranscription ocp = SmallOcp();
  const ShootingDefect& d = *ocp.defect;
  const auto f = ArcStep(d);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> ud(-1, 1);
  std::array<std::array<double, 8>, 4> arcs;
  double weights[4][6];
  for (int l = 0; l < 4; ++l) {
    arcs[l] = RandomArc(&rng);
    for (double& w : weights[l]) w = 2 * ud(rng);
  }
  const internal::ArcLanes lanes = {arcs[0].data(), arcs[1].data(), arcs[2].data(), arcs[3].data()};
  double v_lanes[4][6], v2_lanes[4][6];
  internal::ArcJacobian J_lanes[4], J2_lanes[4];
  internal::ArcHessian H_lanes[4];
  internal::EvaluateArcsFirstOrder(d, lanes, 4, v_lanes, J_lanes);
  internal::EvaluateArcsSecondOrder(d, lanes, weights, 4, v2_lanes, J2_lanes, H_lanes);
  for (int l = 0; l < 4; ++l) {
    const double* z = arcs[l].data();
    double v_full[6], v_arc[6], v2_arc[6];
    Eigen::Matrix<double, 6, 8> J_full;
    internal::ArcJacobian J_arc, J2_arc;
    internal::ArcHessian H_arc;
    EvaluateFirstOrder<8, 6>(f, z, 6, v_full, &J_full);
    internal::EvaluateArcFirstOrder(d, z, v_arc, &J_arc);
    internal::EvaluateArcSecondOrder(d, z, weights[l], v2_arc, &J2_arc, &H_arc);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(v_arc[i], v_full[i], 1e-14 * (1 + std::abs(v_full[i]))) << "arc " << l;
      EXPECT_EQ(v_lanes[l][i], v_arc[i]) << "arc " << l;
      EXPECT_EQ(v2_lanes[l][i], v2_arc[i]) << "arc " << l;
    }
    EXPECT_LT((J_arc - J_full).cwiseAbs().maxCoeff(), 1e-14 * (1 + J_full.cwiseAbs().maxCoeff()))
        << "arc " << l << "\n"
        << J_arc - J_full;
    EXPECT_EQ((J_lanes[l] - J_arc).cwiseAbs().maxCoeff(), 0.0) << "arc " << l;
    // The second-order pass has its own division rule (HessianJet's): equal to rounding.
    EXPECT_LT((J2_arc - J_arc).cwiseAbs().maxCoeff(), 1e-14 * (1 + J_arc.cwiseAbs().maxCoeff()));
    EXPECT_EQ((J2_lanes[l] - J2_arc).cwiseAbs().maxCoeff(), 0.0) << "arc " << l;
    EXPECT_EQ((H_lanes[l] - H_arc).cwiseAbs().maxCoeff(), 0.0) << "arc " << l;
    EXPECT_EQ(J_arc(kX, kX), 1.0);
    EXPECT_EQ(J_arc(kZ, kZ), 1.0);
  }
}

// The pieces split a node's rows by curvature (StateConstraints::row_gradients): the state
// rows' gradients sign e_state, the air-data rows differentiated; together the functor's own
// values and Jacobian, every kind of row, on nodes with and without air-data rows.
TEST(EvaluatePieces, NodeRowsSplitByCurvatureMatchTheFunctorsJacobian) {
  ShootingTranscription ocp = SmallOcp();
  StateConstraintSet all;
  all.x = {-1e4, 1e4};
  all.z = {-200, -1};
  all.u = {-40, 40};
  all.w = {-40, 40};
  all.airspeed = {5, 40};
  all.alpha = {-0.3, 1.9};
  all.theta = {-0.5, 1.5};
  all.omega_y = {-1.5, 1.5};
  StateConstraintSet states_only;
  states_only.theta = {-0.5, 1.5};
  states_only.z = {-200, -1};
  const Wind wind{-3.0, 0.5, 0.0, 0.0};
  auto mixed = std::make_shared<StateConstraints>(BoundsOf(all), wind);
  auto linear = std::make_shared<StateConstraints>(BoundsOf(states_only), wind);
  // The NMPC's node: X_MPC's rows and the line-of-sight corridor (curved, piecewise in x).
  auto corridor = std::make_shared<StateConstraints>(BoundsOf(states_only), wind,
                                                     LineOfSightCorridor(NmpcSpec(), wind));
  ASSERT_EQ(mixed->curved_rows().size(), 4u);
  ASSERT_TRUE(linear->curved_rows().empty());
  ASSERT_EQ(corridor->curved_rows().size(), 3u);
  for (int k = 1; k <= ocp.num_arcs; ++k)
    ocp.node_constraints[k] = k % 7 < 4 ? mixed : (k % 7 < 6 ? corridor : linear);
  ocp.Finalize();
  Trajectory t = TrimTrajectory(ocp);
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0, 0.1);
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    for (int j = 0; j < kStateSize; ++j) t.states(k, j) += nd(rng);
    if (k % 2 == 1) t.states(k, kX) -= 40.0;  // both branches of the corridor: x < 0 and x >= 0
  }
  const internal::Layout lay(ocp);
  const Multipliers m{Eigen::VectorXd::Zero(lay.nl), Eigen::VectorXd::Ones(lay.nm)};
  for (bool second_order : {false, true}) {
    internal::Pieces pc;
    internal::EvaluatePieces(ocp, lay, t, m, second_order, &pc);
    for (int k = 1; k <= ocp.num_arcs; ++k) {
      const StateConstraints& fn = *ocp.node_constraints[k];
      using J = ceres::Jet<double, kStateSize>;
      J x[kStateSize], g[internal::kMaxNodeRows];
      for (int j = 0; j < kStateSize; ++j) x[j] = J(t.states(k, j), j);
      fn(x, g);
      for (int i = 0; i < fn.Size(); ++i) {
        // A state row exactly; an air-data or corridor row to rounding (the lanes' atan2 is
        // libmvec's, the HessianJet's quotient its own rule).
        const StateConstraints::RowGradient& r = fn.row_gradients()[i];
        const double tol = r.state >= 0 ? 0.0 : 1e-13;
        EXPECT_NEAR(pc.g[ocp.NodeRowOffset(k) + i], g[i].a, tol * (1 + std::abs(g[i].a)))
            << "node " << k << " row " << i;
        for (int j = 0; j < kStateSize; ++j) {
          const double d =
              r.state >= 0 ? (j == r.state ? r.sign : 0.0) : pc.G[k](r.curved_index, j);
          EXPECT_NEAR(d, g[i].v[j], tol * (1 + std::abs(g[i].v[j])))
              << "node " << k << " row " << i << " column " << j;
        }
      }
    }
  }
}

// The exact Hessian of the Lagrangian the interior point factorises (cost, defect and
// constraint curvature) against central differences of its gradient.
TEST(LagrangianHessian, MatchesFiniteDifferencesOfTheGradient) {
  const ShootingTranscription ocp = SmallOcp();
  Trajectory t = TrimTrajectory(ocp);
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0, 0.05);
  for (int k = 1; k <= ocp.num_arcs; ++k)
    for (int j = 0; j < kStateSize; ++j) t.states(k, j) += nd(rng);
  Multipliers m{Eigen::VectorXd(6 * ocp.num_arcs), Eigen::VectorXd(ocp.NumInequalities())};
  for (int i = 0; i < m.lambda.size(); ++i) m.lambda[i] = 10 * nd(rng);
  for (int i = 0; i < m.mu.size(); ++i) m.mu[i] = std::abs(nd(rng));
  const Eigen::MatrixXd W = internal::LagrangianHessian(ocp, t, m);
  const int n = ocp.num_arcs, np = 6 * n + 2 * (n - 1);
  ASSERT_EQ(W.rows(), np);
  EXPECT_GT(W.cwiseAbs().maxCoeff(), 1.0);  // the curvature terms are there
  for (int j = 0; j < np; ++j) {
    Trajectory tp = t, tm = t;
    const double h = 1e-6;
    auto bump = [&](Trajectory* tt, double d) {
      if (j < 6 * n)
        tt->states(1 + j / 6, j % 6) += d;
      else
        tt->inputs(1 + (j - 6 * n) / 2, (j - 6 * n) % 2) += d;
    };
    bump(&tp, h);
    bump(&tm, -h);
    const Eigen::VectorXd col =
        (internal::LagrangianGradient(ocp, tp, m) - internal::LagrangianGradient(ocp, tm, m)) /
        (2 * h);
    for (int i = 0; i < np; ++i)
      ASSERT_NEAR(W(i, j), col[i], 1e-4 * (1 + std::abs(col[i]))) << i << "," << j;
  }
}

TEST(InteriorPoint, SolvesSmallProblemToKktPoint) {
  const ShootingTranscription ocp = SmallOcp();
  Trajectory t = TrimTrajectory(ocp);
  Multipliers m;
  InteriorPointOptions o;
  o.log_progress = false;
  const InteriorPointSummary s = SolveInteriorPoint(ocp, o, &t, &m);
  ASSERT_TRUE(s.converged) << s.BriefReport();
  EXPECT_LT(s.max_defect, 1e-9);
  EXPECT_LT(s.max_violation, 1e-9);
  EXPECT_LT(LagrangianGradientNorm(ocp, t, m), 1e-6);
  // The optimum cuts thrust (the trim's 0.33 costs more than the rate of cutting it).
  EXPECT_LT(t.inputs(ocp.num_arcs - 1, kDeltaT), 0.01);
  // Tightening the tolerance does not find a lower objective.
  Trajectory t2 = t;
  Multipliers m2 = m;
  InteriorPointOptions tight = o;
  tight.tolerance = 1e-11;
  const InteriorPointSummary s2 =
      SolveInteriorPoint(ocp, tight, &t2, &m2, MultiplierStart::kWarmStart);
  EXPECT_GE(s2.objective, s.objective * (1 - 1e-6));
}

// A stage-structured KKT system with random blocks (W of the Riccati pattern, A_k, B_k), built
// both as stage blocks and as the dense matrix [W J^T; J 0] in the Layout's order.
struct RandomStageSystem {
  internal::Layout lay;
  internal::RiccatiKktSolver riccati;
  Eigen::MatrixXd kkt;
  RandomStageSystem(const ShootingTranscription& ocp, double curvature_shift, unsigned seed)
      : lay(ocp), riccati(lay), kkt(Eigen::MatrixXd::Zero(lay.np + lay.nl, lay.np + lay.nl)) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> nd;
    auto add = [&](int i, int j, double v) {
      riccati.AddHessianEntry(std::max(i, j), std::min(i, j), v);
      kkt(i, j) += v;
      if (i != j) kkt(j, i) += v;
    };
    const int n = lay.n;
    // Symmetric stage blocks over (x_k, u_k) with eigenvalues shifted by curvature_shift,
    // and the input-rate coupling between u_k and u_{k-1}.
    for (int k = 1; k <= n; ++k) {
      const int size = k < n ? internal::kArc : kStateSize;
      Eigen::MatrixXd m(size, size);
      for (int i = 0; i < size; ++i)
        for (int j = 0; j < size; ++j) m(i, j) = nd(rng);
      const Eigen::MatrixXd h =
          0.3 * (m + m.transpose()) + curvature_shift * Eigen::MatrixXd::Identity(size, size);
      for (int a = 0; a < size; ++a)
        for (int b = 0; b <= a; ++b) add(lay.Arc(k, a), lay.Arc(k, b), h(a, b));
      if (k >= 2 && k < n)
        for (int j = 0; j < kInputSize; ++j) add(lay.U(k) + j, lay.U(k - 1) + j, 0.5 * nd(rng));
    }
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < kStateSize; ++i) {
        const int row = lay.L(k) + i;
        kkt(row, lay.X(k + 1) + i) = kkt(lay.X(k + 1) + i, row) = 1.0;
        for (int j = 0; j < internal::kArc; ++j) {
          const double v = (i == j ? 1.0 : 0.0) + 0.2 * nd(rng);
          if (k >= 1 && j < kStateSize) riccati.blocks().A[k](i, j) = v;
          if (k >= 1 && j >= kStateSize) riccati.blocks().B[k](i, j - kStateSize) = v;
          const int col = lay.Arc(k, j);
          if (col >= 0) kkt(row, col) = kkt(col, row) = -v;
        }
      }
    }
  }
  // Positive eigenvalues of the dense KKT matrix: np exactly when W is positive definite on
  // the null space of J.
  int PositiveEigenvalues() const {
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(kkt).eigenvalues();
    return static_cast<int>((ev.array() > 0).count());
  }
};

TEST(RiccatiKktSolver, SolvesTheKktSystemAsADenseSolveDoes) {
  const ShootingTranscription ocp = SmallOcp();
  RandomStageSystem sys(ocp, 3.0, 7);
  ASSERT_EQ(sys.PositiveEigenvalues(), sys.lay.np);
  ASSERT_TRUE(sys.riccati.Factorize(0.0));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  Eigen::VectorXd rhs(sys.lay.np + sys.lay.nl);
  for (int i = 0; i < rhs.size(); ++i) rhs[i] = nd(rng);
  Eigen::VectorXd x;
  sys.riccati.Solve(rhs, &x);
  const Eigen::VectorXd dense = sys.kkt.partialPivLu().solve(rhs);
  EXPECT_LT((x - dense).cwiseAbs().maxCoeff(), 1e-9 * (1 + dense.cwiseAbs().maxCoeff()));
  EXPECT_LT((sys.kkt * x - rhs).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(RiccatiKktSolver, ReportsWrongInertiaAndAcceptsTheRegularisedMatrix) {
  const ShootingTranscription ocp = SmallOcp();
  // Strongly indefinite stage blocks: W is not positive definite on the null space of J.
  RandomStageSystem sys(ocp, -2.0, 3);
  ASSERT_NE(sys.PositiveEigenvalues(), sys.lay.np);
  EXPECT_FALSE(sys.riccati.Factorize(0.0));
  // The smallest dw the Riccati accepts gives the dense matrix the right inertia, and a
  // slightly smaller one does not pass either test.
  double lo = 0.0, hi = 100.0;
  ASSERT_TRUE(sys.riccati.Factorize(hi));
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (sys.riccati.Factorize(mid) ? hi : lo) = mid;
  }
  auto inertia_ok = [&](double dw) {
    Eigen::MatrixXd shifted = sys.kkt;
    shifted.topLeftCorner(sys.lay.np, sys.lay.np).diagonal().array() += dw;
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(shifted).eigenvalues();
    return (ev.array() > 0).count() == sys.lay.np;
  };
  EXPECT_TRUE(inertia_ok(hi * 1.001));
  EXPECT_FALSE(inertia_ok(lo * 0.999));
}

// One solve of the small OCP from the trim trajectory.
struct SmallSolve {
  Trajectory t;
  Multipliers m;
  InteriorPointSummary s;
};
SmallSolve SolveSmallOcp(const ShootingTranscription& ocp, const InteriorPointOptions& o) {
  SmallSolve r{TrimTrajectory(ocp), Multipliers(), InteriorPointSummary()};
  r.s = SolveInteriorPoint(ocp, o, &r.t, &r.m);
  return r;
}

InteriorPointOptions QuietSolver() {
  InteriorPointOptions o;
  o.log_progress = false;
  return o;
}

TEST(InteriorPoint, RiccatiAndSparseLdltReachTheSameKktPoint) {
  const ShootingTranscription ocp = SmallOcp();
  InteriorPointOptions o = QuietSolver();
  const SmallSolve a = SolveSmallOcp(ocp, o);
  o.linear_solver = InteriorPointOptions::LinearSolver::kSparseLdlt;
  const SmallSolve b = SolveSmallOcp(ocp, o);
  ASSERT_TRUE(a.s.converged) << a.s.BriefReport();
  ASSERT_TRUE(b.s.converged) << b.s.BriefReport();
  EXPECT_NEAR(a.s.objective, b.s.objective, 1e-7 * b.s.objective);
  EXPECT_LT((a.t.inputs - b.t.inputs).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(InteriorPoint, StopsAtTheAcceptableLevelWhenTheToleranceIsOutOfReach) {
  // A KKT tolerance below rounding is never met; the acceptable level (1e-5, 15 iterations
  // in a row) is, and the solve stops there, feasible, instead of at the iteration limit.
  const ShootingTranscription ocp = SmallOcp();
  InteriorPointOptions o = QuietSolver();
  o.tolerance = 1e-30;
  o.max_iterations = 400;
  const InteriorPointSummary s = SolveSmallOcp(ocp, o).s;
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.acceptable) << s.BriefReport();
  EXPECT_LT(s.iterations, o.max_iterations);
  EXPECT_LE(s.kkt_error, o.acceptable_tolerance);
  EXPECT_LE(s.max_defect, o.constraint_tolerance);
  EXPECT_NE(s.message.find("acceptable level"), std::string::npos) << s.message;
  // Turned off: the solve runs to the limit.
  o.acceptable_iterations = 0;
  const InteriorPointSummary s2 = SolveSmallOcp(ocp, o).s;
  EXPECT_FALSE(s2.acceptable);
  EXPECT_EQ(s2.iterations, o.max_iterations);
  EXPECT_EQ(s2.message, "iteration limit");
}

TEST(InteriorPoint, StallsWhenTheBarrierHasNotDecreasedWithinTheBudget) {
  // A first barrier problem that is never solved (kappa_eps so small that no error meets
  // kappa_eps tau): the solve stops after the budget, at the initial tau, reported stalled.
  const ShootingTranscription ocp = SmallOcp();
  InteriorPointOptions o = QuietSolver();
  o.kappa_eps = 1e-30;
  o.stall_iterations = 5;
  const InteriorPointSummary s = SolveSmallOcp(ocp, o).s;
  EXPECT_TRUE(s.stalled);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(s.tau, o.initial_tau);
  EXPECT_EQ(s.message.rfind("stalled: tau 0.1 for 5 iterations", 0), 0u) << s.message;
  // A budget the solve lowers tau within changes nothing.
  o = QuietSolver();
  const InteriorPointSummary free_run = SolveSmallOcp(ocp, o).s;
  ASSERT_TRUE(free_run.converged) << free_run.BriefReport();
  o.stall_iterations = free_run.iterations;
  const InteriorPointSummary s2 = SolveSmallOcp(ocp, o).s;
  EXPECT_FALSE(s2.stalled);
  EXPECT_TRUE(s2.converged);
  EXPECT_EQ(s2.iterations, free_run.iterations);
  EXPECT_EQ(s2.objective, free_run.objective);
  o.stall_iterations = -1;
  EXPECT_FALSE(o.Validate());
}

TEST(InteriorPoint, StallsWhenTheExactPhaseIsNotReachedWithinTheBudget) {
  const ShootingTranscription ocp = SmallOcp();
  InteriorPointOptions o = QuietSolver();
  o.exact_hessian_after_error = 1e-300;  // out of reach: the exact phase never starts
  o.max_iterations_to_exact = 5;
  const InteriorPointSummary s = SolveSmallOcp(ocp, o).s;
  EXPECT_TRUE(s.stalled);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(s.exact_iterations, 0);
  EXPECT_EQ(s.message.rfind("stalled: infeasibility", 0), 0u) << s.message;
  // With the default switch the solve reaches its exact phase and the budget changes nothing.
  o = QuietSolver();
  const InteriorPointSummary free_run = SolveSmallOcp(ocp, o).s;
  ASSERT_TRUE(free_run.converged) << free_run.BriefReport();
  ASSERT_GT(free_run.exact_iterations, 0);
  o.max_iterations_to_exact = free_run.iterations;
  const InteriorPointSummary s2 = SolveSmallOcp(ocp, o).s;
  EXPECT_FALSE(s2.stalled);
  EXPECT_EQ(s2.iterations, free_run.iterations);
  EXPECT_EQ(s2.objective, free_run.objective);
  o.max_iterations_to_exact = -1;
  EXPECT_FALSE(o.Validate());
}

TEST(InteriorPoint, SameIteratesOnAnyThreadCount) {
  const ShootingTranscription ocp = SmallOcp();
  InteriorPointOptions o = QuietSolver();
  const SmallSolve a = SolveSmallOcp(ocp, o);
  o.threads = 2;
  const SmallSolve b = SolveSmallOcp(ocp, o);
  ASSERT_TRUE(a.s.converged) << a.s.BriefReport();
  EXPECT_EQ(a.s.iterations, b.s.iterations);
  EXPECT_EQ(a.s.trial_points, b.s.trial_points);
  EXPECT_EQ(a.s.objective, b.s.objective);  // bit for bit
  EXPECT_TRUE(a.t.states == b.t.states);
  EXPECT_TRUE(a.t.inputs == b.t.inputs);
  EXPECT_TRUE(a.m.lambda == b.m.lambda && a.m.mu == b.m.mu);
}

}  // namespace
}  // namespace perchland

namespace perchland {
namespace {

// The cost slot's gradient (of J / 2) against central differences of its value, and its
// constant Hessian entries against differences of the gradient, for both costs.
TEST(ShootingCost, GradientAndHessianMatchDifferences) {
  const int n = 6;
  TrackingErrorCost tracking(n, {200, 200, 10, 10, 1, 1}, {2000, 2000, 100, 100, 10, 10}, {20, 20});
  InputEffortCost effort(std::sqrt(0.1 * 1000), std::sqrt(0.1 * 4000));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0, 1);
  StateMatrix x(n + 1, kStateSize), xr(n + 1, kStateSize);
  InputMatrix u(n, kInputSize), ur(n, kInputSize);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = nd(rng), xr.data()[i] = nd(rng);
  for (int i = 0; i < u.size(); ++i) u.data()[i] = nd(rng), ur.data()[i] = nd(rng);
  tracking.SetReference(xr, ur);
  for (const ShootingCost* c :
       {static_cast<const ShootingCost*>(&tracking), static_cast<const ShootingCost*>(&effort)}) {
    // grad and Hessian of J / 2 as dense matrices over (x_0..x_N, u_0..u_{N-1}).
    const int nx = kStateSize * (n + 1), nv = nx + kInputSize * n;
    auto var = [&](const CostVariable& v) {
      return v.input ? nx + kInputSize * v.node + v.index : kStateSize * v.node + v.index;
    };
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nv, nv);
    for (const CostHessianEntry& e : c->HessianEntries(n)) H(var(e.row), var(e.col)) += e.value;
    auto gradient = [&](const StateMatrix& xs, const InputMatrix& us) {
      Eigen::VectorXd g(nv);
      for (int k = 0; k <= n; ++k)
        c->NodeGradient(xs, us, k, g.data() + kStateSize * k,
                        k < n ? g.data() + nx + kInputSize * k : nullptr);
      return g;
    };
    const Eigen::VectorXd g = gradient(x, u);
    for (int v = 0; v < nv; ++v) {
      StateMatrix xp = x, xm = x;
      InputMatrix up = u, um = u;
      const double h = 1e-5;
      if (v < nx) {
        xp.data()[v] += h, xm.data()[v] -= h;
      } else {
        up.data()[v - nx] += h, um.data()[v - nx] -= h;
      }
      if (v < kStateSize) continue;  // x_0 is fixed: no gradient entry is asked of it
      const double fd = 0.5 * (c->Value(xp, up) - c->Value(xm, um)) / (2 * h);
      EXPECT_NEAR(g[v], fd, 1e-6 * (1 + std::abs(fd))) << "variable " << v;
      const Eigen::VectorXd dg = (gradient(xp, up) - gradient(xm, um)) / (2 * h);
      for (int w = kStateSize; w < nv; ++w)
        EXPECT_NEAR(H(w, v), dg[w], 1e-6 * (1 + std::abs(dg[w]))) << "entry " << w << ", " << v;
    }
  }
}

// The factory's NMPC problem: u_0 free, X_MPC and the corridor at every node; the interior
// point, which solves problems with a fixed u_0, refuses it and says why.
TEST(OcpFactory, BuildsTheNmpcProblemWhichTheInteriorPointRefuses) {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  const TrackingOcp t = BuildTrackingOcp(a, s);
  EXPECT_EQ(t.ocp.num_arcs, s.nmpc.horizon);
  EXPECT_FALSE(t.ocp.fixed_initial_input);
  EXPECT_EQ(t.ocp.cost.get(), t.cost.get());
  ASSERT_TRUE(t.ocp.node_constraints[1]);
  EXPECT_TRUE(t.ocp.node_constraints[1]->has_corridor());
  EXPECT_EQ(
      t.ocp.node_constraints[1]->Size(),
      static_cast<int>(BoundsOf(StateConstraintSet{
                                    {}, {}, {}, {}, {}, s.nmpc.alpha, s.nmpc.theta, s.nmpc.omega_y})
                           .size()) +
          3);
  EXPECT_EQ(t.ocp.NumInequalities(), t.ocp.node_constraints[1]->Size() * s.nmpc.horizon +
                                         t.ocp.input_constraints->Size() * s.nmpc.horizon);
  Trajectory traj = t.ocp.EmptyTrajectory();
  Multipliers m;
  const InteriorPointSummary r = SolveInteriorPoint(t.ocp, InteriorPointOptions(), &traj, &m);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("u_0 is free"), std::string::npos) << r.message;
}

// A landing from a state in flight (a re-plan): the problem starts at that state and input.
TEST(OcpFactory, LandingFromAnyStartKeepsItsStateAndInput) {
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  LandingStart start;
  start.state << -150, -120, 22, 3, 0.2, 0.05;
  start.input << -0.2, 0.4;
  const ShootingTranscription ocp = BuildLandingOcp(a, s, start);
  EXPECT_EQ(ocp.x0, start.state);
  EXPECT_EQ(ocp.u0, start.input);
  EXPECT_TRUE(ocp.fixed_initial_input);
  EXPECT_EQ(ocp.tf_index, s.ArcsToTf());
  const Trajectory t = ocp.EmptyTrajectory();
  EXPECT_EQ(t.StateAt(0), start.state);
  EXPECT_EQ(t.InputAt(0), start.input);
}

}  // namespace
}  // namespace perchland
