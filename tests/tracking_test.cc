#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/gusts.h"
#include "perchland/tracking/nmpc.h"
#include "perchland/tracking/requirements.h"
#include "perchland/tracking/simulation.h"
#include "perchland/tracking/turbulence_study.h"

namespace perchland {
namespace {

AircraftParams Aerosonde() { return LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml"); }
Scenario Nominal() { return LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml"); }

const Trajectory& Reference() {
  static const Trajectory* t = [] {
    GenerationOptions o;
    o.log_progress = false;
    const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
    EXPECT_EQ(r.status, GenerationStatus::kConverged) << r.reason;
    return new Trajectory(r.trajectory);
  }();
  return *t;
}

// Sample variance and the lag [steps] where the autocorrelation first drops below 1/e.
void Statistics(const std::vector<double>& v, double* variance, double* correlation_lag) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  auto cov = [&](size_t lag) {
    double s = 0;
    for (size_t i = 0; i + lag < v.size(); ++i) s += (v[i] - mean) * (v[i + lag] - mean);
    return s / (v.size() - lag);
  };
  *variance = cov(0);
  for (size_t lag = 1; lag < 2000; ++lag) {
    const double r = cov(lag) / *variance;
    if (r < std::exp(-1.0)) {
      const double r_prev = cov(lag - 1) / *variance;
      *correlation_lag = lag - 1 + (r_prev - std::exp(-1.0)) / (r_prev - r);
      return;
    }
  }
  *correlation_lag = -1;
}

TEST(DrydenGust, ReproducesContinuousVarianceAndCorrelationTime) {
  const GustSpec g = Nominal().gusts;
  const double dt = 0.1;
  DrydenGust gust(g, dt, 42);
  std::vector<double> u, w;
  const int n = 1000000;  // 1e5 s, > 1e4 correlation times
  u.reserve(n);
  w.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d s = gust.NextUnclipped();
    u.push_back(s[0]);
    w.push_back(s[1]);
  }
  // The held noise samples have the low-frequency power spectral density q = std^2 dt of
  // continuous white noise; the continuous filters driven by it have these variances.
  const double q = g.noise_std * g.noise_std * dt;
  const double a = g.airspeed / g.L_u, c = g.airspeed / g.L_w;
  const double ku2 = g.sigma_u * g.sigma_u * 2 * g.airspeed / (M_PI * g.L_u);
  const double kw2 = g.sigma_w * g.sigma_w * 3 * g.airspeed / (M_PI * g.L_w);
  const double var_u = q * ku2 / (2 * a);          // k^2 / (s + a)
  const double var_w = q * kw2 / (4 * c * c * c);  // k^2 / (s + c)^2
  double su, lu, sw, lw;
  Statistics(u, &su, &lu);
  Statistics(w, &sw, &lw);
  EXPECT_NEAR(su, var_u, 0.1 * var_u);
  EXPECT_NEAR(sw, var_w, 0.1 * var_w);
  // Correlation times: 1 / a for the first-order filter; (1 + c t) e^{-c t} = 1/e, i.e.
  // c t = 2.1462, for the double pole.
  EXPECT_NEAR(lu * dt, 1.0 / a, 0.1 / a);
  EXPECT_NEAR(lw * dt, 2.1462 / c, 0.21462 / c);
  // The discrete Lyapunov variances agree with the samples too.
  EXPECT_NEAR(su, gust.StationaryVarianceU(), 0.1 * su);
  EXPECT_NEAR(sw, gust.StationaryVarianceW(), 0.1 * sw);
}

TEST(DrydenGust, ClipsAndIsDeterministicPerSeed) {
  GustSpec g = Nominal().gusts;
  g.clip = 0.05;
  DrydenGust a(g, 0.1, 7), b(g, 0.1, 7), c(g, 0.1, 8);
  bool differs = false, clipped = false;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d x = a.Next(), y = b.Next(), z = c.Next();
    ASSERT_LE(x.cwiseAbs().maxCoeff(), 0.05);
    ASSERT_EQ(x, y);
    differs = differs || x != z;
    clipped = clipped || x.cwiseAbs().maxCoeff() == 0.05;
  }
  EXPECT_TRUE(differs);
  EXPECT_TRUE(clipped);
}

TEST(CheckRequirements, EdgeCases) {
  const Scenario s = Nominal();
  const Wind calm;
  // At the net, 7 m/s horizontal at 90 deg pitch: u = 0, w = -7 body... build from air data.
  State x = StateFromAirData(0.0, -3.0, 7.0, M_PI / 2, M_PI / 2, 0.0, calm);
  RequirementsResult r = CheckRequirements(s, x, calm);
  EXPECT_TRUE(r.met) << r.failed;
  EXPECT_NEAR(r.xdot, 7.0, 1e-9);
  x = StateFromAirData(0.0, -3.0, 7.5, M_PI / 2, M_PI / 2, 0.0, calm);  // exactly c1 Va_r
  EXPECT_TRUE(CheckRequirements(s, x, calm).met);
  x = StateFromAirData(0.0, -3.0, 7.51, M_PI / 2, M_PI / 2, 0.0, calm);
  r = CheckRequirements(s, x, calm);
  EXPECT_FALSE(r.met);
  EXPECT_FALSE(r.airspeed_ok);
  EXPECT_NE(r.failed.find("Va"), std::string::npos);
  x = StateFromAirData(0.0, -4.71, 7.0, M_PI / 2, M_PI / 2, 0.0, calm);  // below the net
  EXPECT_FALSE(CheckRequirements(s, x, calm).height_ok);
  x = StateFromAirData(0.0, -1.7, 7.0, M_PI / 2, M_PI / 2, 0.0, calm);  // top edge
  EXPECT_TRUE(CheckRequirements(s, x, calm).height_ok);
  x = StateFromAirData(0.69, -3.0, 7.0, M_PI / 2, M_PI / 2, 0.0, calm);  // |x| <= 0.7
  EXPECT_TRUE(CheckRequirements(s, x, calm).position_ok);
  x = StateFromAirData(-0.71, -3.0, 7.0, M_PI / 2, M_PI / 2, 0.0, calm);
  EXPECT_FALSE(CheckRequirements(s, x, calm).position_ok);
  // A gust counts in the airspeed.
  x = StateFromAirData(0.0, -3.0, 7.4, M_PI / 2, M_PI / 2, 0.0, calm);
  EXPECT_TRUE(CheckRequirements(s, x, calm).airspeed_ok);
  EXPECT_FALSE(CheckRequirements(s, x, Wind{0, 0, 0, -0.2}).airspeed_ok);
}

TEST(SimulateLanding, NoGustsMeetsEveryRequirementAndTracksToFiveCentimetres) {
  SimulationOptions o;
  o.gusts = false;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), Reference(), o);
  ASSERT_TRUE(log.tracked) << log.reason;
  EXPECT_TRUE(log.requirements.met) << log.requirements.failed;
  EXPECT_LT(log.final_position_error, 0.05);
  EXPECT_EQ(log.steps.size(), 241u);
  EXPECT_EQ(log.fallback_steps, 0);
}

// Largest excess of the closed loop over X_MPC (alpha, theta, omega_y [rad, rad/s], the
// position corridor [m], the airspeed corridor [m/s]) and the inputs over U.
struct Excess {
  double angles = 0, position = 0, airspeed = 0, inputs = 0;
};
Excess XmpcExcess(const Scenario& s, const SimulationLog& log) {
  const NmpcSpec& m = s.nmpc;
  Excess e;
  auto over = [](double v, const Interval& iv) { return std::max({0.0, iv.lo - v, v - iv.hi}); };
  for (const SimulationStep& st : log.steps) {
    const State& x = st.state;
    const AirData<double> air = ComputeAirData(x, s.SteadyWind());
    e.angles = std::max({e.angles, over(air.alpha, m.alpha), over(x[kTheta], m.theta),
                         over(x[kOmegaY], m.omega_y)});
    const double floor =
        x[kX] < 0 ? m.corridor_z_floor + m.corridor_z_slope * x[kX] : m.corridor_z_floor;
    e.position = std::max({e.position, floor - x[kZ], x[kZ] - m.corridor_z_ceiling});
    const double va_max =
        x[kX] < 0 ? m.corridor_va_max + m.corridor_va_slope * x[kX] : m.corridor_va_max;
    e.airspeed = std::max(e.airspeed, air.Va - va_max);
    e.inputs = std::max(
        {e.inputs, over(st.input[kDeltaE], s.delta_e), over(st.input[kDeltaT], s.delta_t)});
  }
  return e;
}

TEST(SimulateLanding, ClosedLoopStaysInsideXmpc) {
  const Scenario s = Nominal();
  // Without gusts the plant differs from the NMPC model only by RK4 vs 10 substeps.
  SimulationOptions calm;
  calm.gusts = false;
  const SimulationLog a = SimulateLanding(Aerosonde(), s, Reference(), calm);
  ASSERT_TRUE(a.tracked) << a.reason;
  const Excess ea = XmpcExcess(s, a);
  EXPECT_LE(ea.angles, 1e-3);
  EXPECT_LE(ea.position, 1e-3);
  EXPECT_LE(ea.airspeed, 1e-2);
  EXPECT_EQ(ea.inputs, 0.0);
  // With gusts the controller does not know, the airspeed may exceed its corridor by about
  // the gust bound (0.2 m/s); the rest stays inside.
  SimulationOptions gusty;
  gusty.seed = 3;
  const SimulationLog b = SimulateLanding(Aerosonde(), s, Reference(), gusty);
  ASSERT_TRUE(b.tracked) << b.reason;
  const Excess eb = XmpcExcess(s, b);
  EXPECT_LE(eb.angles, 1e-2);
  EXPECT_LE(eb.position, 1e-2);
  EXPECT_LE(eb.airspeed, s.gusts.clip);
  EXPECT_EQ(eb.inputs, 0.0);
}

TEST(NmpcTracker, ConvergesBackFromAnOffsetStart) {
  const AircraftParams a = Aerosonde();
  const Scenario s = Nominal();
  NmpcTracker tracker(a, s, Reference());
  // 1 m low (z down) and 0.5 m behind. From 2 m low and 1 m behind, the NMPC of docs/method.md,
  // "NMPC tracking", solved exactly, does not recover (the IPOPT NMPC of the same formulation
  // neither, measured: the 0.5 s horizon pitches up hard, loses the airspeed and ends 30-90 m
  // off); the earlier penalty tracker did, through the damping of its inexact solves.
  State x = Reference().StateAt(0);
  x[kZ] += 1.0;
  x[kX] -= 0.5;
  const Trajectory& ref = Reference();
  const double e0 = std::hypot(x[kX] - ref.states(0, kX), x[kZ] - ref.states(0, kZ));
  const int steps = s.ArcsToTf();
  for (int k = 0; k < steps; ++k) {
    const NmpcStepReport r = tracker.Step(k, x);
    ASSERT_FALSE(r.fallback);
    x = PlantStep(a, x, r.input, Wind(), s.dt, 10);
  }
  // Measured: the error first grows through the stall entry (the elevator saturates), is
  // held in the deep stall where only the throttle acts, and closes in the perch.
  const double e = std::hypot(x[kX] - ref.states(steps, kX), x[kZ] - ref.states(steps, kZ));
  EXPECT_LT(e, 0.05 * e0);
}

TEST(NmpcTracker, TimeBudgetIsHonouredWithASafeInput) {
  const Scenario s = Nominal();
  NmpcOptions o;
  o.time_budget = 1e-9;
  NmpcTracker tracker(Aerosonde(), s, Reference(), o);
  const NmpcStepReport r = tracker.Step(0, Reference().StateAt(0));
  EXPECT_TRUE(r.over_budget);
  EXPECT_EQ(r.status(), NmpcStepStatus::kOverBudget);
  EXPECT_STREQ(NmpcStepStatusName(r.status()), "over_budget");
  EXPECT_TRUE(r.input.allFinite());
  EXPECT_TRUE(s.delta_e.Contains(r.input[kDeltaE]));
  EXPECT_TRUE(s.delta_t.Contains(r.input[kDeltaT]));
}

// The state where the removed penalty tracker went wrong (docs/nmpc.md): seed 33 at
// t = 19.0 s, 2.7 m below the reference in the pull-up. The SQP stops at a KKT point whose
// plan, re-integrated independently, meets every row of X_MPC and U.
TEST(NmpcTracker, SolvesToAKktPointOnTheHardPullUpState) {
  const AircraftParams a = Aerosonde();
  const Scenario s = Nominal();
  SimulationOptions so;
  so.seed = 33;
  so.nmpc.time_budget = kInf;
  const SimulationLog log = SimulateLanding(a, s, Reference(), so);
  ASSERT_TRUE(log.tracked) << log.reason;
  EXPECT_TRUE(log.requirements.met) << log.requirements.failed;
  const int k = 190;
  const State measured = log.steps[k].state;
  ASSERT_GT(measured[kZ] - Reference().states(k, kZ), 2.0);  // the hard state: > 2 m low

  NmpcOptions o;
  o.time_budget = kInf;
  NmpcTracker sqp(a, s, Reference(), o);
  const NmpcStepReport r = sqp.Step(k, measured);
  ASSERT_TRUE(r.converged) << NmpcStepStatusName(r.status());
  EXPECT_FALSE(r.softened);
  EXPECT_LE(r.max_defect, 1e-8);
  EXPECT_LE(r.max_violation, 1e-8);
  // Independently: the plan's inputs re-integrated from the measured state give its states,
  // and every row of X_MPC and U holds along them.
  const StateMatrix& xs = sqp.PredictedStates();
  const InputMatrix& us = sqp.PredictedInputs();
  const Wind wind = s.SteadyWind();
  State x = measured;
  double cost = 0.0;
  for (int j = 0; j < s.nmpc.horizon; ++j) {
    const Input u = us.row(j).transpose();
    EXPECT_TRUE(s.delta_e.Contains(u[kDeltaE], 1e-9));
    EXPECT_TRUE(s.delta_t.Contains(u[kDeltaT], 1e-9));
    cost += s.nmpc.Qu[0] * std::pow(u[0] - Reference().inputs(k + j, 0), 2) +
            s.nmpc.Qu[1] * std::pow(u[1] - Reference().inputs(k + j, 1), 2);
    x = Rk4Step(a, x, u, wind, s.dt);
    EXPECT_LE((x - xs.row(j + 1).transpose()).cwiseAbs().maxCoeff(), 1e-8) << "node " << j + 1;
    const AirData<double> air = ComputeAirData(x, wind);
    EXPECT_TRUE(s.nmpc.alpha.Contains(air.alpha, 1e-8));
    EXPECT_TRUE(s.nmpc.theta.Contains(x[kTheta], 1e-8));
    EXPECT_TRUE(s.nmpc.omega_y.Contains(x[kOmegaY], 1e-8));
    const double floor = x[kX] < 0 ? s.nmpc.corridor_z_floor + s.nmpc.corridor_z_slope * x[kX]
                                   : s.nmpc.corridor_z_floor;
    EXPECT_GE(x[kZ], floor - 1e-8);
    EXPECT_LE(x[kZ], s.nmpc.corridor_z_ceiling + 1e-8);
    const double w = j + 1 == s.nmpc.horizon ? s.nmpc.terminal_factor : 1.0;
    for (int i = 0; i < kStateSize; ++i)
      cost += w * s.nmpc.Qx[i] * std::pow(x[i] - Reference().states(k + j + 1, i), 2);
  }
  EXPECT_NEAR(cost, r.objective, 1e-6 * r.objective);
}

// A closed-loop regression on a fixed sample: seeds 21-40, on which the interior-point
// (IPOPT) NMPC of the same formulation meets 19 (it misses seed 27).
TEST(RunMonteCarlo, MeetsTheRequirementsOnNineteenOfTwentySeeds) {
  MonteCarloOptions o;
  o.runs = 20;
  o.seed = 21;
  o.keep_logs = false;
  const MonteCarloSummary m = RunMonteCarlo(Aerosonde(), Nominal(), Reference(), o);
  EXPECT_EQ(m.tracked, 20);
  EXPECT_GE(m.met_requirements, 19);
  EXPECT_EQ(m.fallback_steps, 0);
}

TEST(NmpcTracker, RejectsBadOptionsAndAReferenceOnAnotherGrid) {
  const AircraftParams a = Aerosonde();
  const Scenario s = Nominal();
  NmpcOptions o;
  o.max_sqp_iterations = 0;
  try {
    NmpcTracker t(a, s, Reference(), o);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("NmpcOptions::max_sqp_iterations"), std::string::npos)
        << e.what();
  }
  Trajectory coarse = Reference();
  coarse.dt = 0.2;
  EXPECT_THROW(NmpcTracker(a, s, coarse), std::invalid_argument);
  MonteCarloOptions mo;
  mo.simulation.substeps = 0;
  std::string error;
  EXPECT_FALSE(mo.Validate(&error));
  EXPECT_NE(error.find("MonteCarloOptions::simulation: SimulationOptions::substeps"),
            std::string::npos)
      << error;
  EXPECT_THROW(RunMonteCarlo(a, s, Reference(), mo), std::invalid_argument);
}

TEST(WilsonInterval, MatchesTheScoreFormula) {
  double lo, hi;
  WilsonInterval(96, 100, 1.96, &lo, &hi);  // textbook value: 0.9016 ... 0.9843
  EXPECT_NEAR(lo, 0.9016, 1e-4);
  EXPECT_NEAR(hi, 0.9843, 1e-4);
  WilsonInterval(20, 20, 1.96, &lo, &hi);  // all met: the upper end is 1, the lower below it
  EXPECT_EQ(hi, 1.0);
  EXPECT_NEAR(lo, 0.8389, 1e-4);
  WilsonInterval(0, 10, 1.96, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.2775, 1e-4);
}

TEST(RunTurbulenceStudy, LevelsShareTheSeedsAndDifferOnlyByIntensity) {
  MonteCarloOptions o;
  o.runs = 2;
  o.seed = 5;
  // Zero driving noise is the calm landing; an unclipped strong level is not.
  const std::vector<TurbulenceLevel> levels = {{0.0, 0.2}, {1.0, kInf}};
  int last_done = 0, total = 0;
  const auto r =
      RunTurbulenceStudy(Aerosonde(), Nominal(), Reference(), levels, o, [&](int done, int all) {
        EXPECT_GT(done, last_done);
        last_done = done;
        total = all;
      });
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(last_done, 4);
  EXPECT_EQ(total, 4);
  EXPECT_EQ(r[0].summary.met_requirements, 2);
  EXPECT_EQ(r[0].met_fraction, 1.0);
  EXPECT_EQ(r[0].summary.x.stddev, 0.0);  // both calm runs are the same landing
  EXPECT_NE(r[1].summary.x.mean, r[0].summary.x.mean);
  EXPECT_TRUE(r[0].summary.logs.empty());
  EXPECT_LE(r[1].met_ci_lo, r[1].met_fraction);
  EXPECT_GE(r[1].met_ci_hi, r[1].met_fraction);
}

TEST(RunMonteCarlo, SameResultsWhateverTheThreadCount) {
  MonteCarloOptions o;
  o.runs = 4;
  o.seed = 11;
  o.threads = 1;
  const MonteCarloSummary one = RunMonteCarlo(Aerosonde(), Nominal(), Reference(), o);
  o.threads = 2;
  const MonteCarloSummary two = RunMonteCarlo(Aerosonde(), Nominal(), Reference(), o);
  ASSERT_EQ(one.logs.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(one.logs[i].seed, 11u + i);
    ASSERT_EQ(one.logs[i].steps.size(), two.logs[i].steps.size());
    EXPECT_EQ(one.logs[i].steps.back().state, two.logs[i].steps.back().state);
  }
  EXPECT_EQ(one.met_requirements, two.met_requirements);
  EXPECT_EQ(one.x.mean, two.x.mean);
}

}  // namespace
}  // namespace perchland
