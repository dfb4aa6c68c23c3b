// Faults injected into the closed loop (tracking/faults.h): the controller never sends a
// non-finite or out-of-bounds input, falls back and recovers, and counts what it met.
#include "perchland/tracking/faults.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "perchland/io/simulation_io.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/simulation.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;
using test::Offline;

// Every command of the run finite and inside U.
void ExpectSafeInputs(const Scenario& s, const SimulationLog& log) {
  for (const SimulationStep& st : log.steps) {
    ASSERT_TRUE(st.input.allFinite()) << "t = " << st.t;
    EXPECT_GE(st.input[kDeltaE], s.delta_e.lo);
    EXPECT_LE(st.input[kDeltaE], s.delta_e.hi);
    EXPECT_GE(st.input[kDeltaT], s.delta_t.lo);
    EXPECT_LE(st.input[kDeltaT], s.delta_t.hi);
  }
}

TEST(Faults, FailedNmpcStepsFallBackOnThePreviousPlan) {
  SimulationOptions o = Offline(2);
  o.faults.nmpc_failure = 0.05;
  o.faults.burst_steps = 2;
  const SimulationLog clean =
      SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, Offline(2));
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  ASSERT_EQ(clean.outcome, RunOutcome::kLanded);
  EXPECT_GT(log.faults.nmpc_failures, 5);
  // Each failed step's input replaced, by the plan of the step before (the first step's plan
  // is the reference's).
  EXPECT_EQ(log.faults.fallback_inputs + log.faults.reference_inputs, log.faults.nmpc_failures);
  EXPECT_LE(log.faults.reference_inputs, 1);
  ExpectSafeInputs(Nominal(), log);
  EXPECT_EQ(log.outcome, RunOutcome::kLanded) << log.requirements.failed;
}

TEST(Faults, MissingAndNanMeasurementsArePredictedThrough) {
  SimulationOptions o = Offline(2);
  o.faults.measurement_missing = 0.05;
  o.faults.measurement_nan = 0.05;
  o.faults.burst_steps = 3;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  EXPECT_GT(log.faults.measurements_missing, 5);
  EXPECT_GT(log.faults.measurements_nan, 5);
  int predicted = 0;
  for (const SimulationStep& st : log.steps) {
    ASSERT_TRUE(st.estimate.allFinite()) << "t = " << st.t;
    // Without the measurement the state is the model's prediction: not the plant's, but
    // within the gusts' effect of three steps.
    if (st.estimate != st.state) {
      ++predicted;
      EXPECT_LT(std::hypot(st.estimate[kX] - st.state[kX], st.estimate[kZ] - st.state[kZ]), 0.5);
    }
  }
  EXPECT_EQ(predicted, log.faults.measurements_missing + log.faults.measurements_nan);
  ExpectSafeInputs(Nominal(), log);
  EXPECT_EQ(log.outcome, RunOutcome::kLanded) << log.requirements.failed;

  // On the sensors through the estimator: it skips what did not arrive or is not finite.
  Scenario s = Nominal();
  s.plant.sensors.noise = DefaultSensorNoise();
  o.estimate_state = true;
  const SimulationLog est = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_GT(est.faults.measurements_nan, 5);
  for (const SimulationStep& st : est.steps) ASSERT_TRUE(st.estimate.allFinite()) << st.t;
  ExpectSafeInputs(s, est);
  EXPECT_TRUE(est.tracked) << est.reason;
}

TEST(Faults, StaleMeasurementsAreDetectedAndPredictedThrough) {
  // Every measurement stale: the controller never takes the first state again; it predicts
  // (dead reckoning from the first state through the commands flown).
  SimulationOptions o = Offline(3);
  o.faults.measurement_stale = 1.0;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  ASSERT_GT(log.steps.size(), 3u);
  int observed = 0;  // the steps after the first that the controller ran
  State predicted = log.steps[0].state;
  for (size_t k = 1; k < log.steps.size(); ++k) {
    if (!log.steps[k].status) continue;
    ++observed;
    predicted = Rk4Step<double>(Aerosonde(), predicted, log.steps[k - 1].input,
                                Nominal().SteadyWind(), Nominal().dt);
    EXPECT_EQ(log.steps[k].estimate, predicted) << k;
  }
  // The t_f row is observed too (no NMPC step there) when the run got that far.
  EXPECT_EQ(log.faults.measurements_stale, observed + (log.tracked ? 1 : 0));
  ExpectSafeInputs(Nominal(), log);
}

TEST(Faults, LateStepsHoldTheCommand) {
  SimulationOptions o = Offline(3);
  o.faults.late_step = 1.0;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  for (const SimulationStep& st : log.steps) {
    if (st.status) {
      EXPECT_EQ(st.input, NominalResult().trajectory.InputAt(0)) << st.t;
    }
  }
  EXPECT_GT(log.faults.late_steps, 0);
}

TEST(Faults, ALostReplanIsNotHandedOver) {
  SimulationOptions o = Offline(1);
  o.replanning.enabled = true;
  o.replanning.times = {5.0, 10.0};
  o.faults.replan_failure = 1.0;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  ASSERT_EQ(log.replans.size(), 2u);
  for (const ReplanEvent& e : log.replans) {
    EXPECT_FALSE(e.handed_over);
    EXPECT_NE(e.reason.find("fault injected"), std::string::npos) << e.reason;
  }
  EXPECT_EQ(log.faults.replan_failures, 2);
  // The plan flown stays the reference: a lost result is not adopted anywhere.
  const Trajectory& reference = NominalResult().trajectory;
  for (size_t k = 0; k < log.steps.size(); ++k)
    ASSERT_EQ(log.steps[k].reference_state,
              reference.StateAt(std::min<int>(static_cast<int>(k), reference.NumArcs())))
        << k;
  ExpectSafeInputs(Nominal(), log);
}

TEST(Faults, CountsInTheRunRecordAndSummary) {
  RunRecord r;
  r.seed = 5;
  r.faults.measurements_missing = 3;
  r.faults.nmpc_failures = 2;
  r.faults.fallback_inputs = 2;
  const std::string path = ::testing::TempDir() + "/run_faults.json";
  WriteRunRecord(path, r, "fp");
  const std::optional<RunRecord> back = ReadRunRecord(path, "fp");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->faults.measurements_missing, 3);
  EXPECT_EQ(back->faults.nmpc_failures, 2);
  EXPECT_EQ(back->faults.fallback_inputs, 2);
  const MonteCarloSummary sum = SummarizeRuns({r, r}, 2);
  EXPECT_EQ(sum.faults.measurements_missing, 6);
  EXPECT_NE(MonteCarloSummaryJson(sum, Nominal(), "test").find("\"nmpc_failures\": 4"),
            std::string::npos);
}

TEST(Faults, InvalidRatesNamed) {
  SimulationOptions o;
  o.faults.nmpc_failure = 1.5;
  o.faults.burst_steps = 0;
  std::string error;
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_NE(error.find("nmpc_failure"), std::string::npos) << error;
  EXPECT_NE(error.find("burst_steps"), std::string::npos) << error;
}

}  // namespace
}  // namespace perchland
