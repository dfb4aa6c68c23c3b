// Property tests over the input space, seeded and reproducible: random scenarios within
// documented ranges (start position and airspeed, steady wind), each landing the generator
// returns as converged or feasible verified by this test's own re-integration (in one-second
// windows: docs/method.md, "Verification"), every other one with a reason, none past its time
// limit; random closed loops (plant, sensors, faults) that never send a non-finite or
// out-of-bounds input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "perchland/generation/generation.h"
#include "perchland/tracking/simulation.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;

TEST(Property, EveryReturnedLandingVerifiesEveryFailureHasAReason) {
  std::mt19937_64 rng(20261224);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  constexpr double kMaxSeconds = 5.0;
  int landed = 0;
  for (int i = 0; i < 10; ++i) {
    Scenario s = Nominal();
    s.x0 = std::round(uniform(-300.0, -260.0));
    s.z0 = std::round(uniform(-215.0, -185.0));
    s.airspeed0 = uniform(23.0, 27.0);
    s = WithSteadyWind(s, std::round(uniform(-0.5, 0.3) * 10.0) / 10.0);
    const std::string what = "case " + std::to_string(i) + ": x0 " + std::to_string(s.x0) +
                             ", z0 " + std::to_string(s.z0) + ", Va0 " +
                             std::to_string(s.airspeed0) + ", u_s " + std::to_string(s.wind_us);
    GenerationOptions o;
    o.log_progress = false;
    o.max_seconds = kMaxSeconds;
    const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
    std::printf("%s: %s, J = %.2f, %.2f s\n", what.c_str(), GenerationStatusName(r.status),
                r.objective, r.solve_seconds);
    // The limit stops the solves; the verification of the best landing follows it.
    EXPECT_LT(r.solve_seconds, kMaxSeconds + 5.0) << what;
    if (r.Feasible()) {
      ++landed;
      double gap = 0.0;
      EXPECT_LE(test::ReintegratedViolation(s, r.trajectory, &gap, 10), 1e-6) << what;
      EXPECT_LE(gap, 1e-6) << what;
      EXPECT_TRUE(std::isfinite(r.objective)) << what;
    } else {
      EXPECT_FALSE(r.reason.empty()) << what << ": " << GenerationStatusName(r.status);
    }
  }
  EXPECT_GE(landed, 5) << "the ranges lie around the paper's start grid, which lands";
}

TEST(Property, ClosedLoopsNeverSendANonFiniteOrOutOfBoundsInput) {
  std::mt19937_64 rng(1224);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  for (int i = 0; i < 6; ++i) {
    Scenario s = Nominal();
    s.plant.wind_error_us = uniform(-0.5, 0.5);
    s.plant.mismatch.lift = uniform(0.9, 1.1);
    s.plant.mismatch.drag = uniform(0.9, 1.1);
    s.plant.mismatch.mass = uniform(0.95, 1.05);
    s.plant.sensors.noise = DefaultSensorNoise().Scaled(uniform(0.0, 2.0));
    SimulationOptions o;
    o.seed = 1 + rng() % 1000;
    o.nmpc.time_budget = std::numeric_limits<double>::infinity();
    o.estimate_state = i % 2 == 0;
    o.abort.enabled = i % 3 == 0;
    o.faults.measurement_missing = uniform(0.0, 0.05);
    o.faults.measurement_nan = uniform(0.0, 0.05);
    o.faults.nmpc_failure = uniform(0.0, 0.05);
    o.faults.burst_steps = 1 + static_cast<int>(rng() % 4);
    const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
    for (const SimulationStep& st : log.steps) {
      ASSERT_TRUE(st.input.allFinite()) << "case " << i << ", t = " << st.t;
      ASSERT_TRUE(st.applied_input.allFinite()) << "case " << i << ", t = " << st.t;
      EXPECT_GE(st.input[kDeltaE], s.delta_e.lo);
      EXPECT_LE(st.input[kDeltaE], s.delta_e.hi);
      EXPECT_GE(st.input[kDeltaT], s.delta_t.lo);
      EXPECT_LE(st.input[kDeltaT], s.delta_t.hi);
    }
    EXPECT_TRUE(log.outcome == RunOutcome::kLanded || log.outcome == RunOutcome::kAborted ||
                log.outcome == RunOutcome::kMissed);
  }
}

}  // namespace
}  // namespace perchland
