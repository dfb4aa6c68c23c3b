#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perchland/generation.h"
#include "perchland/gusts.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/nmpc.h"
#include "perchland/requirements.h"
#include "perchland/simulation.h"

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
    const AirData<double> air = ComputeAirData(x, Wind{s.wind_us, s.wind_ws, 0, 0});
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
  State x = Reference().StateAt(0);
  x[kZ] += 2.0;  // 2 m low (z down) and 1 m behind
  x[kX] -= 1.0;
  const Trajectory& ref = Reference();
  const double e0 = std::hypot(x[kX] - ref.states(0, kX), x[kZ] - ref.states(0, kZ));
  const int steps = s.ArcsToTf();
  for (int k = 0; k < steps; ++k) {
    const NmpcStepReport r = tracker.Step(k, x);
    ASSERT_FALSE(r.fallback);
    for (int j = 0; j < 10; ++j) x = Rk4Step(a, x, r.input, Wind(), 0.01);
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
  EXPECT_EQ(r.status, "over_budget");
  EXPECT_TRUE(r.input.allFinite());
  EXPECT_TRUE(s.delta_e.Contains(r.input[kDeltaE]));
  EXPECT_TRUE(s.delta_t.Contains(r.input[kDeltaT]));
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
