// The closed loop apart from the model (docs/method.md, "The plant apart from the model",
// "State and wind estimation", "Re-planning in flight", "Abort").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "perchland/io/simulation_io.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/tracking/in_flight_replan.h"
#include "perchland/tracking/robustness_study.h"
#include "perchland/tracking/simulation.h"
#include "perchland/tracking/state_estimator.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;
using test::Offline;

TEST(PlantSpec, DefaultIsTheModel) {
  const PlantSpec p;
  EXPECT_TRUE(p.IsModel());
  EXPECT_TRUE(ValidatePlant(p).empty());
  const AircraftParams a = Aerosonde();
  const AircraftParams b = PlantAircraft(a, p.mismatch);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(b.lift_scale, 1.0);
}

TEST(PlantSpec, ScalesTheForcesAsAsked) {
  const AircraftParams a = Aerosonde();
  ModelMismatch m;
  m.lift = 0.8;
  m.drag = 1.2;
  m.moment = 0.9;
  m.mass = 1.1;
  const AircraftParams b = PlantAircraft(a, m);
  State x;
  x << -100, -50, 20, 3, 0.1, 0.05;
  const Input u(0.05, 0.4);
  const ForcesAndMoment<double> fa = ComputeForces(a, x, u, Wind());
  const ForcesAndMoment<double> fb = ComputeForces(b, x, u, Wind());
  EXPECT_NEAR(fb.lift, 0.8 * fa.lift, 1e-12 * std::abs(fa.lift));
  EXPECT_NEAR(fb.drag, 1.2 * fa.drag, 1e-12 * std::abs(fa.drag));
  EXPECT_NEAR(fb.moment, 0.9 * fa.moment, 1e-12 * std::abs(fa.moment));
  EXPECT_DOUBLE_EQ(b.mass, 1.1 * a.mass);
}

TEST(PlantSpec, WindStepAndRamp) {
  PlantSpec p;
  p.wind_error_us = -0.5;
  p.wind_changes.push_back(WindChange{5.0, 0.0, -1.0, 0.0});
  p.wind_changes.push_back(WindChange{10.0, 2.0, 0.4, 0.2});
  const Wind planned{0.3, 0.0, 0.0, 0.0};
  EXPECT_DOUBLE_EQ(p.SteadyWindAt(planned, 4.9).us, -0.2);
  EXPECT_DOUBLE_EQ(p.SteadyWindAt(planned, 5.0).us, -1.2);
  EXPECT_DOUBLE_EQ(p.SteadyWindAt(planned, 11.0).us, -1.0);
  EXPECT_DOUBLE_EQ(p.SteadyWindAt(planned, 11.0).ws, 0.1);
  EXPECT_DOUBLE_EQ(p.SteadyWindAt(planned, 20.0).us, -0.8);
  EXPECT_FALSE(p.IsModel());
}

TEST(PlantSpec, BadValuesNamed) {
  PlantSpec p;
  p.mismatch.lift = -1.0;
  p.sensors.noise.alpha = -0.1;
  p.actuator.delay_steps = 2;
  p.wind_changes.push_back(WindChange{std::nan(""), 0.0, 1.0, 0.0});
  const std::vector<std::string> problems = ValidatePlant(p);
  auto has = [&](const std::string& s) {
    for (const std::string& q : problems)
      if (q.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has("plant.mismatch.lift: must be positive"));
  EXPECT_TRUE(has("plant.sensors.alpha_deg"));
  EXPECT_TRUE(has("plant.actuator.delay_steps: must be 0 or 1"));
  EXPECT_TRUE(has("plant.wind_changes[0].time: non-finite"));
}

std::string ScenarioWithPlant(const std::string& plant) {
  std::ifstream in(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  std::stringstream ss;
  ss << in.rdbuf() << "plant:\n" << plant;
  const std::string path = ::testing::TempDir() + "/plant_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                           ".yaml";
  std::ofstream(path) << ss.str();
  return path;
}

TEST(PlantYaml, ReadsEverySection) {
  const Scenario s = LoadScenario(
      ScenarioWithPlant("  wind_error: {us: -0.5}\n"
                        "  wind_changes:\n    - {time: 10, us: 0.5, ramp: 2}\n"
                        "  mismatch: {lift: 0.9, mass: 1.1}\n"
                        "  sensors: {default_noise_factor: 2, alpha_deg: 3, delay_steps: 1}\n"
                        "  actuator: {time_constant: 0.05}\n"));
  EXPECT_EQ(s.plant.wind_error_us, -0.5);
  ASSERT_EQ(s.plant.wind_changes.size(), 1u);
  EXPECT_EQ(s.plant.wind_changes[0].ramp, 2.0);
  EXPECT_EQ(s.plant.mismatch.lift, 0.9);
  EXPECT_EQ(s.plant.mismatch.drag, 1.0);
  EXPECT_DOUBLE_EQ(s.plant.sensors.noise.position, 2 * DefaultSensorNoise().position);
  EXPECT_DOUBLE_EQ(s.plant.sensors.noise.alpha, 3 * M_PI / 180);
  EXPECT_EQ(s.plant.sensors.delay_steps, 1);
  EXPECT_EQ(s.plant.actuator.time_constant, 0.05);
}

TEST(PlantYaml, BadInputIsAnErrorNamingTheKey) {
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"  mismatch: {lift: -1}\n", "plant.mismatch.lift: must be positive"},
           {"  mismatch: {lifts: 1}\n", "plant.mismatch.lifts: unknown key"},
           {"  sensors: {delay_steps: 3}\n", "plant.sensors.delay_steps: must be 0 or 1"},
           {"  wind_error: {us: .nan}\n", "plant.wind_error.us: non-finite value"},
           {"  wind_changes: {time: 1}\n", "plant.wind_changes: expected a list"},
           {"  actuator: {time_constant: -0.1}\n", "plant.actuator.time_constant"}}) {
    const std::string path = ScenarioWithPlant(text);
    try {
      LoadScenario(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(Sensors, ExactWithoutNoiseAndUnbiasedWithIt) {
  State x;
  x << -100, -50, 20, 3, 0.1, 0.05;
  const Wind air{-1.0, 0.2, 0.1, -0.1};
  const Measurement exact = MeasureExactly(x, air);
  Sensors none(SensorNoise(), 3);
  EXPECT_EQ(none.Sample(x, air), exact);
  EXPECT_DOUBLE_EQ(exact[kMeasTheta], 0.1);
  EXPECT_NEAR(exact[kMeasVx], std::cos(0.1) * 20 + std::sin(0.1) * 3, 1e-12);
  Sensors noisy(DefaultSensorNoise(), 3);
  Measurement mean = Measurement::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) mean += noisy.Sample(x, air) - exact;
  mean /= n;
  EXPECT_LT(std::abs(mean[kMeasAirspeed]), 4 * 0.3 / std::sqrt(n));
}

// A gust-free run with the steady wind 0.5 m/s off the plan's and the documented sensor noise:
// the wind estimate is within 0.1 m/s of the true wind from 3 s on, the position within 0.1 m
// and the body velocity within 0.25 m/s (the GNSS velocity rotated by a pitch known to 0.5 deg).
TEST(StateWindEstimator, ConvergesToAConstantWind) {
  Scenario s = Nominal();
  s.plant.wind_error_us = -0.5;
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(1);
  o.gusts = false;
  o.estimate_state = true;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_GT(log.steps.size(), 200u);
  for (const SimulationStep& st : log.steps) {
    if (st.t < 3.0) continue;
    EXPECT_NEAR(st.wind_estimate.us, -0.5, 0.1) << "t = " << st.t;
    EXPECT_NEAR(st.wind_estimate.ws, 0.0, 0.1) << "t = " << st.t;
    EXPECT_NEAR(st.estimate[kX], st.state[kX], 0.1) << "t = " << st.t;
    EXPECT_NEAR(st.estimate[kZ], st.state[kZ], 0.1) << "t = " << st.t;
    EXPECT_NEAR(st.estimate[kU], st.state[kU], 0.25) << "t = " << st.t;
    EXPECT_NEAR(st.estimate[kW], st.state[kW], 0.25) << "t = " << st.t;
  }
}

// A steady wind change of -1 m/s at 10 s on a gust-free run with the documented noise: the
// random walk alone follows it over seconds (more than 0.3 m/s off at 12.5 s, 0.15 at 13.5 s);
// with the default change detection (2 s window, 0.1 m/s) it is detected once (at 11.2 s) and
// the estimate is within 0.2 m/s from 12.5 s on, 0.12 from 13.5 s on. In gusts without a change
// the detection does not fire on seeds 1-3: their runs are those of the filter without it, bit
// for bit.
TEST(StateWindEstimator, DetectsAWindChange) {
  Scenario s = Nominal();
  s.plant.wind_changes.push_back(WindChange{10.0, 0.0, -1.0, 0.0});
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(1);
  o.gusts = false;
  o.estimate_state = true;
  ASSERT_GT(o.estimator.wind_change_window, 0.0);
  const SimulationLog with = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  o.estimator.wind_change_window = 0.0;
  const SimulationLog without = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_GT(with.steps.size(), 200u);
  ASSERT_GT(without.steps.size(), 200u);
  auto error_at = [](const SimulationLog& log, double t) {
    for (const SimulationStep& st : log.steps)
      if (std::abs(st.t - t) < 1e-9) return std::abs(st.wind_estimate.us - st.true_wind.us);
    ADD_FAILURE() << "no step at t = " << t;
    return 0.0;
  };
  EXPECT_GT(error_at(without, 12.5), 0.3);
  EXPECT_GT(error_at(without, 13.5), 0.15);
  for (const SimulationStep& st : with.steps) {
    const double error = std::abs(st.wind_estimate.us - st.true_wind.us);
    if (st.t < 10.0) {
      EXPECT_EQ(st.wind_changes, 0) << "t = " << st.t;
    } else if (st.t >= 13.5) {
      EXPECT_LT(error, 0.12) << "t = " << st.t;
    } else if (st.t >= 12.5) {
      EXPECT_LT(error, 0.2) << "t = " << st.t;
    }
  }
  EXPECT_EQ(with.steps.back().wind_changes, 1);
  EXPECT_EQ(without.steps.back().wind_changes, 0);

  Scenario calm = Nominal();
  calm.plant.sensors.noise = DefaultSensorNoise();
  for (uint64_t seed : {1, 2, 3}) {
    SimulationOptions g = Offline(seed);
    g.estimate_state = true;
    const SimulationLog on = SimulateLanding(Aerosonde(), calm, NominalResult().trajectory, g);
    g.estimator.wind_change_window = 0.0;
    const SimulationLog off = SimulateLanding(Aerosonde(), calm, NominalResult().trajectory, g);
    ASSERT_EQ(on.steps.size(), off.steps.size()) << "seed " << seed;
    EXPECT_EQ(on.steps.back().wind_changes, 0) << "seed " << seed;
    for (size_t k = 0; k < on.steps.size(); ++k) {
      EXPECT_EQ(on.steps[k].wind_estimate.us, off.steps[k].wind_estimate.us) << "seed " << seed;
      EXPECT_EQ(on.steps[k].state, off.steps[k].state) << "seed " << seed;
    }
  }
}

// The scale factors (EstimatorOptions::OffsetFree) on a gust-free run with the documented
// noise: a plant whose drag is 10 % above the model's and whose pitching moment is 10 % below
// it (the lift as modelled: with less or more lift seed 1 leaves the plan) has them estimated
// within 3 % from 3 s on; on a plant that is the model they stay within 3 % of 1 (with the
// default filter's pitch-rate noise the moment's came out 6 % low). The default filter without
// its model monitor holds them at 1.
TEST(StateWindEstimator, EstimatesTheScaleFactors) {
  Scenario s = Nominal();
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(1);
  o.gusts = false;
  o.estimate_state = true;
  o.estimator = EstimatorOptions::OffsetFree();
  const SimulationLog model = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  s.plant.mismatch.drag = 1.1;
  s.plant.mismatch.moment = 0.9;
  const SimulationLog off = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  o.estimator = EstimatorOptions();
  o.estimator.model_monitor_gate = 0.0;
  const SimulationLog held = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_GT(model.steps.size(), 200u);
  ASSERT_GT(off.steps.size(), 200u);
  for (size_t k = 30; k + 1 < std::min(model.steps.size(), off.steps.size()); ++k) {
    const SimulationStep &m = model.steps[k], &st = off.steps[k];
    EXPECT_NEAR(m.lift_scale_estimate, 1.0, 0.03) << "t = " << m.t;
    EXPECT_NEAR(m.drag_scale_estimate, 1.0, 0.03) << "t = " << m.t;
    EXPECT_NEAR(m.moment_scale_estimate, 1.0, 0.03) << "t = " << m.t;
    EXPECT_NEAR(st.lift_scale_estimate, 1.0, 0.03) << "t = " << st.t;
    EXPECT_NEAR(st.drag_scale_estimate, 1.1, 0.03) << "t = " << st.t;
    EXPECT_NEAR(st.moment_scale_estimate, 0.9, 0.03) << "t = " << st.t;
  }
  for (const SimulationStep& st : held.steps) {
    EXPECT_EQ(st.lift_scale_estimate, 1.0);
    EXPECT_EQ(st.drag_scale_estimate, 1.0);
    EXPECT_EQ(st.moment_scale_estimate, 1.0);
  }
}

// The default filter's model monitor (EstimatorOptions::model_monitor_gate): on gusty runs of a
// plant that is the model (seeds 1-3, the documented noise) it judges nothing, and the runs are
// those of the filter without it, bit for bit. On a gusty run whose plant's pitching moment is 20 %
// above the model's it judges the model off between 2.5 and 3.5 s; by default the estimate handed
// out stays the default filter's (scale factors 1), and with model_monitor_switch the model flown
// from the verdict on has the moment within 0.05 of 1.2 (lift and drag within 0.05 of 1).
TEST(StateWindEstimator, ModelMonitorJudgesAMismatchOnly) {
  Scenario s = Nominal();
  s.plant.sensors.noise = DefaultSensorNoise();
  for (uint64_t seed : {1, 2, 3}) {
    SimulationOptions g = Offline(seed);
    g.estimate_state = true;
    ASSERT_GT(g.estimator.model_monitor_gate, 0.0);
    const SimulationLog on = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, g);
    g.estimator.model_monitor_gate = 0.0;
    const SimulationLog off = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, g);
    EXPECT_EQ(on.model_mismatch_t, -1.0) << "seed " << seed;
    ASSERT_EQ(on.steps.size(), off.steps.size()) << "seed " << seed;
    for (size_t k = 0; k < on.steps.size(); ++k) {
      EXPECT_EQ(on.steps[k].estimate, off.steps[k].estimate) << "seed " << seed;
      EXPECT_EQ(on.steps[k].state, off.steps[k].state) << "seed " << seed;
    }
  }
  s.plant.mismatch.moment = 1.2;
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  ASSERT_FALSE(o.estimator.model_monitor_switch);
  const SimulationLog judged = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_GE(judged.model_mismatch_t, 2.5);
  EXPECT_LE(judged.model_mismatch_t, 3.5);
  for (const SimulationStep& st : judged.steps) EXPECT_EQ(st.moment_scale_estimate, 1.0);
  o.estimator.model_monitor_switch = true;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(log.model_mismatch_t, judged.model_mismatch_t);
  for (const SimulationStep& st : log.steps) {
    if (st.t < log.model_mismatch_t - 1e-9) {
      EXPECT_EQ(st.moment_scale_estimate, 1.0) << "t = " << st.t;
    } else {
      EXPECT_NEAR(st.moment_scale_estimate, 1.2, 0.05) << "t = " << st.t;
      EXPECT_NEAR(st.lift_scale_estimate, 1.0, 0.05) << "t = " << st.t;
      EXPECT_NEAR(st.drag_scale_estimate, 1.0, 0.05) << "t = " << st.t;
    }
  }
  o.estimator.model_monitor_gate = -0.1;
  std::string error;
  EXPECT_FALSE(o.estimator.Validate(&error));
  EXPECT_NE(error.find("model_monitor_gate"), std::string::npos) << error;
}

// Seed 1 with the pitching moment 20 % above the model's (the default filter, the abort on, no
// re-planning): without the model monitor the arrival predicted on the model lands and the run
// misses (Va(t_f) over the limit); with it the prediction flies the aircraft the monitor
// estimates, misses, and the go-around is commanded at the decision point and flown. Without
// the late decision point: from 1 s before t_f the model's own prediction misses in this run.
TEST(ClosedLoop, ModelMonitorTurnsAMissIntoAnAbort) {
  Scenario s = Nominal();
  s.plant.mismatch.moment = 1.2;
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  o.abort.enabled = true;
  o.abort.late_decision_before_tf = 0.0;
  o.estimator.model_monitor_gate = 0.0;
  const SimulationLog without = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(without.predicted_arrival.has_value());
  EXPECT_TRUE(without.predicted_arrival->requirements.met);
  EXPECT_EQ(without.outcome, RunOutcome::kMissed) << without.requirements.failed;
  o.estimator.model_monitor_gate = EstimatorOptions().model_monitor_gate;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_GE(log.model_mismatch_t, 0.0);
  ASSERT_TRUE(log.predicted_arrival.has_value());
  EXPECT_FALSE(log.predicted_arrival->requirements.met);
  ASSERT_TRUE(log.abort.has_value());
  EXPECT_NE(log.abort->reason.find("predicted arrival"), std::string::npos) << log.abort->reason;
  EXPECT_NEAR(log.abort->t, s.tf - o.abort.decision_before_tf, 1e-9);
  EXPECT_EQ(log.outcome, RunOutcome::kAborted) << log.abort->failure;
  EXPECT_EQ(RecordOf(log).model_mismatch_t, log.model_mismatch_t);
}

TEST(ClosedLoop, DefaultPlantIsTheModelLoop) {
  // The default plant with the estimator off: every step's state is the plant's and every
  // estimate the state itself (the regression of tracking_test holds the numbers).
  const SimulationLog log =
      SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, Offline(2));
  for (const SimulationStep& st : log.steps) {
    EXPECT_EQ(st.estimate, st.state);
    EXPECT_EQ(st.applied_input, st.input);
  }
  EXPECT_EQ(log.outcome, log.requirements.met ? RunOutcome::kLanded : RunOutcome::kMissed);
}

TEST(ClosedLoop, ActuatorLagAndDelay) {
  Scenario s = Nominal();
  s.plant.actuator.delay_steps = 1;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, Offline(1));
  ASSERT_GT(log.steps.size(), 10u);
  for (size_t k = 1; k + 1 < log.steps.size(); ++k)
    EXPECT_EQ(log.steps[k].applied_input, log.steps[k - 1].input);
  s.plant.actuator.delay_steps = 0;
  s.plant.actuator.time_constant = 0.2;
  const SimulationLog lag = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, Offline(1));
  // The first-order lag's exact response to commands held over each step: its mean over the
  // step applied, its state at the step's end carried on.
  const double decay = std::exp(-s.dt / 0.2), mean = 0.2 / s.dt * (1.0 - decay);
  Input state = NominalResult().trajectory.InputAt(0);
  for (size_t k = 0; k + 1 < lag.steps.size(); ++k) {
    const Input c = lag.steps[k].input;
    const Input expected = c + mean * (state - c);
    EXPECT_NEAR((lag.steps[k].applied_input - expected).cwiseAbs().maxCoeff(), 0.0, 1e-14);
    state = c + decay * (state - c);
  }
}

// Seed 1 in a steady wind 0.5 m/s stronger than planned: the NMPC alone, even predicting with
// the estimated wind, misses; re-planning from the estimated state lands it.
TEST(ClosedLoop, ReplanLandsWhatTheNmpcAloneMisses) {
  Scenario s = Nominal();
  s.plant.wind_error_us = -0.5;
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  const SimulationLog without = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(without.outcome, RunOutcome::kMissed);
  o.replanning.enabled = true;
  o.replanning.reference_multipliers = NominalResult().multipliers;
  // The re-plan's wall-clock limit far away: the test does not depend on the machine's load.
  o.replanning.replan.generation.max_seconds = 60.0;
  const SimulationLog with = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(with.outcome, RunOutcome::kLanded) << with.requirements.failed;
  ASSERT_FALSE(with.replans.empty());
  EXPECT_TRUE(with.replans.front().handed_over);
  EXPECT_EQ(with.replans.front().trigger, "wind");
  EXPECT_GE(with.replans.front().t, o.replanning.earliest_time);
  const RunRecord r = RecordOf(with);
  EXPECT_EQ(r.replans, static_cast<int>(with.replans.size()));
  EXPECT_EQ(r.outcome, RunOutcome::kLanded);
}

// Seed 1 with the steady wind stepping 0.5 m/s against the aircraft at 5 s: missed without
// re-planning, landed with it (the estimate moves, a re-plan takes over).
TEST(ClosedLoop, ReplanAfterAWindStepLands) {
  Scenario s = Nominal();
  s.plant.wind_changes.push_back(WindChange{5.0, 0.0, -0.5, 0.0});
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  const SimulationLog without = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(without.outcome, RunOutcome::kMissed);
  o.replanning.enabled = true;
  o.replanning.arrival_range = Interval{15.0, 60.0};
  o.replanning.reference_multipliers = NominalResult().multipliers;
  o.replanning.replan.generation.max_seconds = 60.0;
  const SimulationLog with = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(with.outcome, RunOutcome::kLanded) << with.requirements.failed;
  bool after_step = false;
  for (const ReplanEvent& e : with.replans)
    after_step = after_step || (e.t >= 5.0 && e.handed_over);
  EXPECT_TRUE(after_step);
}

// With vertical_wind_threshold = 0.5 the vertical wind estimate moves a re-plan's wind only past
// it: a 0.3 m/s updraft estimate neither triggers a re-plan nor goes into one started for the
// horizontal wind; a 0.6 m/s one does both.
TEST(InFlightReplanner, TakesTheVerticalWindOnlyPastItsThreshold) {
  InFlightReplanOptions o;
  o.enabled = true;
  o.vertical_wind_threshold = 0.5;
  const InFlightReplanner planner(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  const int k = 30;
  EXPECT_EQ(planner.Due(k, Wind{0.0, -0.3, 0.0, 0.0}, Aerosonde()), "");
  const Wind horizontal = planner.ReplanWind(Wind{-0.5, -0.3, 0.0, 0.0});
  EXPECT_EQ(horizontal.us, -0.5);
  EXPECT_EQ(horizontal.ws, 0.0);
  EXPECT_EQ(planner.Due(k, Wind{-0.5, -0.3, 0.0, 0.0}, Aerosonde()), "wind");
  EXPECT_EQ(planner.Due(k, Wind{0.0, -0.6, 0.0, 0.0}, Aerosonde()), "wind");
  EXPECT_EQ(planner.ReplanWind(Wind{0.0, -0.6, 0.0, 0.0}).ws, -0.6);
  // The default, 0: the estimate's vertical wind as it is.
  o.vertical_wind_threshold = 0.0;
  const InFlightReplanner every(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  EXPECT_EQ(every.Due(k, Wind{0.0, -0.3, 0.0, 0.0}, Aerosonde()), "wind");
}

// With max_wind_step a re-plan plans for the estimate's change from the plan's wind clamped to it
// in each part; a change within it as it is. The trigger still sees the whole.
TEST(InFlightReplanner, StepsTheWindByAtMostMaxWindStep) {
  InFlightReplanOptions o;
  o.enabled = true;
  EXPECT_EQ(o.max_wind_step, 0.5);  // the default
  const InFlightReplanner planner(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  const Wind tail = planner.StepWind(Wind{1.0, 0.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(tail.us, 0.5);
  EXPECT_DOUBLE_EQ(tail.ws, 0.0);
  const Wind slant = planner.StepWind(Wind{-0.8, 0.6, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(slant.us, -0.5);
  EXPECT_DOUBLE_EQ(slant.ws, 0.5);
  // Within the step in each part: as it is (the vector's length, 0.64, does not matter).
  const Wind small = planner.StepWind(Wind{0.5, -0.4, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(small.us, 0.5);
  EXPECT_DOUBLE_EQ(small.ws, -0.4);
  EXPECT_EQ(planner.ReplanWind(Wind{1.0, 0.0, 0.0, 0.0}).us, 1.0);
  EXPECT_EQ(planner.Due(30, Wind{1.0, 0.0, 0.0, 0.0}, Aerosonde()), "wind");
  // Infinity: the whole change.
  o.max_wind_step = std::numeric_limits<double>::infinity();
  const InFlightReplanner whole(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  EXPECT_EQ(whole.StepWind(Wind{1.0, 0.0, 0.0, 0.0}).us, 1.0);
}

// With wind_persistence a wind re-plan is due only once the estimate has been past the threshold
// at every step of that long; a step back within the threshold starts the count again.
TEST(InFlightReplanner, WaitsForTheWindToPersist) {
  InFlightReplanOptions o;
  o.enabled = true;
  EXPECT_EQ(o.wind_persistence, 0.0);  // the default: at once
  o.wind_persistence = 1.0;
  InFlightReplanner planner(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  const Wind off{-0.3, 0.0, 0.0, 0.0}, near{-0.1, 0.0, 0.0, 0.0};
  for (int k = 20; k < 30; ++k) {
    planner.ObserveWind(k, off);
    EXPECT_EQ(planner.Due(k, off, Aerosonde()), "") << "k = " << k;
  }
  planner.ObserveWind(30, off);
  EXPECT_EQ(planner.Due(30, off, Aerosonde()), "wind");  // 1 s past since step 20
  planner.ObserveWind(31, near);
  EXPECT_EQ(planner.Due(31, near, Aerosonde()), "");
  for (int k = 32; k < 42; ++k) {
    planner.ObserveWind(k, off);
    EXPECT_EQ(planner.Due(k, off, Aerosonde()), "") << "k = " << k;
  }
  planner.ObserveWind(42, off);
  EXPECT_EQ(planner.Due(42, off, Aerosonde()), "wind");
  o.wind_persistence = -1.0;
  std::string error;
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_NE(error.find("wind_persistence"), std::string::npos) << error;
}

// The same re-plan on a second thread while the NMPC keeps its rate: it takes over once both
// the latency budget and the solve have passed, and the run lands.
TEST(ClosedLoop, ThreadedReplanTakesOverAfterItsBudget) {
  Scenario s = Nominal();
  s.plant.wind_error_us = -0.5;
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  o.replanning.enabled = true;
  o.replanning.threaded = true;
  o.replanning.reference_multipliers = NominalResult().multipliers;
  o.replanning.replan.generation.max_seconds = 60.0;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_FALSE(log.replans.empty());
  for (const ReplanEvent& e : log.replans)
    EXPECT_GE(e.handover_t, e.t + o.replanning.handover_steps * s.dt - 1e-9);
  EXPECT_TRUE(log.replans.front().handed_over);
  EXPECT_EQ(log.outcome, RunOutcome::kLanded) << log.requirements.failed;
}

// A re-plan on its own thread at a fixed time, beside the control loop (the ThreadSanitizer
// build runs this one: nothing in it depends on how fast the machine is).
TEST(ClosedLoop, ThreadedReplanRunsBesideTheLoop) {
  SimulationOptions o = Offline(2);
  o.replanning.enabled = true;
  o.replanning.threaded = true;
  o.replanning.times = {3.0};
  o.replanning.reference_multipliers = NominalResult().multipliers;
  o.replanning.replan.generation.max_seconds = 120.0;
  const SimulationLog log = SimulateLanding(Aerosonde(), Nominal(), NominalResult().trajectory, o);
  ASSERT_EQ(log.replans.size(), 1u);
  EXPECT_EQ(log.replans[0].trigger, "time");
  EXPECT_GE(log.replans[0].handover_t, 3.0 + o.replanning.handover_steps * Nominal().dt - 1e-9);
  for (const SimulationStep& st : log.steps) ASSERT_TRUE(st.input.allFinite()) << st.t;
}

// A tailwind 2 m/s stronger than planned (past the last feasible one, docs/results.md): no
// landing is left, the go-around is commanded before the decision point and reaches the
// safe height.
TEST(ClosedLoop, AbortsWhenTheNetIsUnreachable) {
  Scenario s = Nominal();
  s.plant.wind_error_us = 2.0;
  SimulationOptions o = Offline(1);
  o.estimate_state = true;
  o.replanning.enabled = true;
  o.abort.enabled = true;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(log.abort.has_value());
  EXPECT_EQ(log.outcome, RunOutcome::kAborted) << log.abort->failure;
  EXPECT_TRUE(log.abort->safe);
  EXPECT_LE(log.abort->t, s.tf - o.abort.decision_before_tf + 1e-9);
  EXPECT_LE(log.steps.back().state[kZ], s.net_z.lo - o.abort.go_around.safe_height + 1e-9);
  EXPECT_EQ(RecordOf(log).outcome, RunOutcome::kAborted);
}

// AbortOptions::mismatch_airspeed_margin applies once the model monitor has judged the model
// off only: seed 2 with the drag 10 % above the model's is judged and predicted to land (on the
// drag the monitor estimates); with a margin wider than the prediction's distance to the
// airspeed limit it is aborted on the margin at the late decision point. The nominal plant (no
// verdict) with the same margin is predicted and flown as without it.
TEST(ClosedLoop, MismatchMarginAppliesOnceTheModelIsJudgedOff) {
  Scenario s = Nominal();
  s.plant.mismatch.drag = 1.1;
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(2);
  o.estimate_state = true;
  o.abort.enabled = true;
  const SimulationLog judged = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_GE(judged.model_mismatch_t, 0.0);
  ASSERT_TRUE(judged.predicted_arrival.has_value());
  ASSERT_TRUE(judged.predicted_arrival->requirements.met);
  const double limit = s.success.airspeed_fraction * s.airspeed0;
  o.abort.mismatch_airspeed_margin = limit - judged.predicted_arrival->requirements.airspeed + 0.01;
  const SimulationLog margin = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(margin.abort.has_value());
  EXPECT_NE(margin.abort->reason.find("margin"), std::string::npos) << margin.abort->reason;
  // At the late decision point: the go-around from 1 s before t_f is predicted to get away.
  EXPECT_TRUE(margin.late_decision);
  EXPECT_NEAR(margin.abort->t, s.tf - o.abort.late_decision_before_tf, 1e-9);
  s.plant.mismatch.drag = 1.0;
  const SimulationLog nominal = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(nominal.model_mismatch_t, -1.0);
  EXPECT_FALSE(nominal.abort.has_value());
  o.abort.mismatch_airspeed_margin = -0.1;
  std::string error;
  EXPECT_FALSE(o.abort.Validate(&error));
  EXPECT_NE(error.find("mismatch_airspeed_margin"), std::string::npos) << error;
}

// Seed 3 with the drag 10 % above the model's (no re-planning, the default filter): the NMPC
// flies it to t_f above the airspeed limit. The arrival predicted at the decision point (the
// NMPC on the model from the estimate, the model monitor off) misses too, as the one predicted
// again at the late decision point, and the go-around is commanded then and flown to the safe
// height. Without the prediction the run misses.
TEST(ClosedLoop, AbortsWhenThePredictedArrivalMisses) {
  Scenario s = Nominal();
  s.plant.mismatch.drag = 1.1;
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(3);
  o.estimate_state = true;
  o.estimator.model_monitor_gate = 0.0;  // the prediction on the model
  o.abort.enabled = true;
  o.abort.predict_arrival = false;
  const SimulationLog without = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_EQ(without.outcome, RunOutcome::kMissed) << without.requirements.failed;
  EXPECT_FALSE(without.predicted_arrival.has_value());
  o.abort.predict_arrival = true;
  const SimulationLog log = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(log.predicted_arrival.has_value());
  EXPECT_FALSE(log.predicted_arrival->requirements.met);
  // Predicted again and aborted at the late decision point (the go-around from there gets away).
  EXPECT_TRUE(log.late_decision);
  EXPECT_EQ(log.predicted_arrival->steps,
            static_cast<int>(std::lround(o.abort.late_decision_before_tf / s.dt)));
  ASSERT_TRUE(log.abort.has_value());
  EXPECT_NE(log.abort->reason.find("predicted arrival"), std::string::npos) << log.abort->reason;
  EXPECT_NEAR(log.abort->t, s.tf - o.abort.late_decision_before_tf, 1e-9);
  EXPECT_EQ(log.outcome, RunOutcome::kAborted) << log.abort->failure;
  // The nominal scenario with the documented noise: the prediction lands, no abort.
  s.plant.mismatch.drag = 1.0;
  const SimulationLog nominal = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(nominal.predicted_arrival.has_value());
  EXPECT_TRUE(nominal.predicted_arrival->requirements.met);
  EXPECT_EQ(nominal.outcome, RunOutcome::kLanded) << nominal.requirements.failed;
  // With an airspeed margin wider than the prediction's distance to the limit, the same landing
  // is aborted at the decision point on the margin; within it, flown as before.
  const double predicted = nominal.predicted_arrival->requirements.airspeed;
  const double limit = s.success.airspeed_fraction * s.airspeed0;
  ASSERT_LT(predicted, limit);
  o.abort.arrival_airspeed_margin = limit - predicted + 0.01;
  const SimulationLog margin = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(margin.abort.has_value());
  EXPECT_NE(margin.abort->reason.find("within the abort's margin"), std::string::npos)
      << margin.abort->reason;
  EXPECT_EQ(margin.outcome, RunOutcome::kAborted) << margin.abort->failure;
  o.abort.arrival_airspeed_margin = limit - predicted - 0.01;
  const SimulationLog inside = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_FALSE(inside.abort.has_value());
  EXPECT_EQ(inside.outcome, RunOutcome::kLanded) << inside.requirements.failed;
  // The same with a height margin wider than the predicted height's distance to the nearer
  // edge of the net's opening (the default margins keep inside both).
  o.abort.arrival_airspeed_margin = 0.0;
  const double z = nominal.predicted_arrival->requirements.z;
  const double edge = std::min(z - s.success.z.lo, s.success.z.hi - z);
  ASSERT_GT(edge, AbortOptions().arrival_height_margin);
  o.abort.arrival_height_margin = edge + 0.01;
  const SimulationLog high = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(high.abort.has_value());
  EXPECT_NE(high.abort->reason.find("net's edge"), std::string::npos) << high.abort->reason;
  EXPECT_EQ(high.outcome, RunOutcome::kAborted) << high.abort->failure;
  o.abort.arrival_height_margin = edge - 0.01;
  const SimulationLog below = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_FALSE(below.abort.has_value());
  EXPECT_EQ(below.outcome, RunOutcome::kLanded) << below.requirements.failed;
}

// The go-around flown ahead (PredictGoAround): from the nominal landing's state 1 s before t_f
// it gets away; diving 0.3 m above the ground it does not; judged a margin lower than its
// lowest height, the one that got away fails.
TEST(GoAround, PredictedFromAState) {
  const Scenario s = Nominal();
  const Trajectory& ref = NominalResult().trajectory;
  const State x = ref.StateAt(ref.tf_index - 10);
  const GoAroundOptions o;
  const GoAroundPrediction away = PredictGoAround(Aerosonde(), s, o, x, s.SteadyWind(), 0.0);
  EXPECT_TRUE(away.safe) << away.failure;
  EXPECT_TRUE(away.failure.empty());
  EXPECT_GT(away.min_height, 1.0);
  State low = x;  // 0.3 m above the ground, diving at 30 deg
  low << x[kX], -0.3, 15.0, 0.0, -0.5236, 0.0;
  const GoAroundPrediction failed = PredictGoAround(Aerosonde(), s, o, low, s.SteadyWind(), 0.0);
  EXPECT_FALSE(failed.safe);
  EXPECT_FALSE(failed.failure.empty());
  const GoAroundPrediction lower =
      PredictGoAround(Aerosonde(), s, o, x, s.SteadyWind(), away.min_height + 0.01);
  EXPECT_FALSE(lower.safe);
  EXPECT_NE(lower.failure.find("ground"), std::string::npos) << lower.failure;
}

// The late decision point: seed 2 on the nominal with the documented noise (no re-planning) is
// predicted to land at the decision point, the go-around from 1 s before t_f is predicted safe,
// and the arrival is predicted again from there. With a margin no go-around meets (50 m), or
// without the late point, the prediction of the decision point is the last.
TEST(ClosedLoop, LateDecisionPointOnlyWhereTheGoAroundGetsAway) {
  Scenario s = Nominal();
  s.plant.sensors.noise = DefaultSensorNoise();
  SimulationOptions o = Offline(2);
  o.estimate_state = true;
  o.abort.enabled = true;
  const SimulationLog late = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_TRUE(late.late_decision);
  ASSERT_TRUE(late.predicted_arrival.has_value());
  EXPECT_NEAR(late.predicted_arrival->t, s.tf - o.abort.late_decision_before_tf, 1e-9);
  EXPECT_EQ(late.predicted_arrival->steps, 10);
  EXPECT_EQ(late.predicted_arrival->states.size(), 11u);
  EXPECT_EQ(late.outcome, RunOutcome::kLanded) << late.requirements.failed;
  EXPECT_TRUE(RecordOf(late).late_decision);
  o.abort.late_decision_margin = 50.0;
  const SimulationLog kept = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_FALSE(kept.late_decision);
  ASSERT_TRUE(kept.predicted_arrival.has_value());
  EXPECT_NEAR(kept.predicted_arrival->t, s.tf - o.abort.decision_before_tf, 1e-9);
  EXPECT_EQ(kept.predicted_arrival->steps, 20);
  // A miss predicted at the decision point waits for the late one: with an airspeed margin
  // between the two predictions' distances to the limit the run is flown and lands (the late
  // prediction keeps inside it), or, aborting on either prediction, aborted at the decision point.
  const double early = kept.predicted_arrival->requirements.airspeed;
  const double later = late.predicted_arrival->requirements.airspeed;
  const double limit = s.success.airspeed_fraction * s.airspeed0;
  ASSERT_GT(early, later + 0.01);
  o.abort.late_decision_margin = 1.0;
  o.abort.arrival_airspeed_margin = limit - 0.5 * (early + later);
  const SimulationLog waits = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_TRUE(waits.late_decision);
  EXPECT_FALSE(waits.abort.has_value());
  EXPECT_EQ(waits.outcome, RunOutcome::kLanded) << waits.requirements.failed;
  o.abort.early_prediction_aborts = true;
  const SimulationLog either = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  ASSERT_TRUE(either.abort.has_value());
  EXPECT_NEAR(either.abort->t, s.tf - o.abort.decision_before_tf, 1e-9);
  EXPECT_EQ(either.outcome, RunOutcome::kAborted) << either.abort->failure;
  o.abort.early_prediction_aborts = false;
  o.abort.arrival_airspeed_margin = 0.0;
  o.abort.late_decision_before_tf = 0.0;
  const SimulationLog none = SimulateLanding(Aerosonde(), s, NominalResult().trajectory, o);
  EXPECT_FALSE(none.late_decision);
  EXPECT_EQ(none.predicted_arrival->steps, 20);
  o.abort.late_decision_before_tf = -1.0;
  o.abort.late_decision_margin = std::nan("");
  std::string error;
  EXPECT_FALSE(o.abort.Validate(&error));
  EXPECT_NE(error.find("late_decision_before_tf"), std::string::npos) << error;
  EXPECT_NE(error.find("late_decision_margin"), std::string::npos) << error;
}

// A re-plan handed over after the decision point that moves t_f earlier moves the decision
// point before the hand-over: the robustness study's -1 m/s at 15 s, seed 46 (re-planning on)
// hands over t_f = 24.3 s at 22.4 s, where the plan flown arrived at 24.4. The decision not yet
// taken is taken at the hand-over: the arrival is predicted (and, the go-around from 1 s out
// predicted safe, predicted again there), where before no prediction was made and the run
// missed the net at 9.4 m/s.
TEST(ClosedLoop, DecisionMovedIntoThePastByAReplanIsTakenAtOnce) {
  SimulationOptions study = Offline(46);
  study.replanning.replan.generation.max_seconds = 60.0;
  study.replanning.reference_multipliers = NominalResult().multipliers;
  const MonteCarloCase c =
      RobustnessCase(Nominal(), study, {"wind_change_at_15", -1.0, true}, Interval{15.0, 60.0});
  const SimulationLog log =
      SimulateLanding(Aerosonde(), c.scenario, NominalResult().trajectory, c.simulation);
  // A hand-over not after the decision point of the plan it replaces, but after its own.
  const double d = c.simulation.abort.decision_before_tf;
  double tf = c.scenario.tf;
  bool moved_past = false;
  for (const ReplanEvent& e : log.replans) {
    if (!e.handed_over) continue;
    moved_past = moved_past || (e.handover_t <= tf - d + 1e-9 && e.handover_t > e.tf - d + 1e-9);
    tf = e.tf;
  }
  ASSERT_TRUE(moved_past) << "no hand-over moved the decision point into the past";
  ASSERT_TRUE(log.predicted_arrival.has_value());
  EXPECT_NE(log.outcome, RunOutcome::kMissed) << log.requirements.failed;
}

TEST(ClosedLoop, RunRecordKeepsTheOutcome) {
  RunRecord r;
  r.seed = 4;
  r.outcome = RunOutcome::kAborted;
  r.replans = 3;
  r.replans_handed_over = 1;
  r.replan_ms = {12.5, 40.0, 2000.0};
  ReplanEvent e;
  e.t = 3.2;
  e.handover_t = 4.7;
  e.seconds = 0.04;
  e.trigger = "wind";
  e.wind = Wind{-0.5, 0.1, 0.0, 0.0};
  e.status = GenerationStatus::kInfeasible;
  e.objective = std::nan("");
  e.reason = "locally infeasible";
  r.replan_events = {e, e};
  r.replan_events[1].handed_over = true;
  r.replan_events[1].status = GenerationStatus::kConverged;
  r.replan_events[1].objective = 812.5;
  r.replan_events[1].tf = 24.3;
  r.abort_t = 6.2;
  r.abort_reason = "re-plan found no landing";
  r.max_wind_error = 0.3;
  r.predicted_arrival_t = 22.0;
  r.predicted_arrival.airspeed = 7.61;
  r.predicted_arrival.failed = "Va(t_f) above c1 Va_r";
  r.late_decision = true;
  r.rows = 0;
  const std::string path = ::testing::TempDir() + "/run_outcome.json";
  WriteRunRecord(path, r, "fp");
  const std::optional<RunRecord> back = ReadRunRecord(path, "fp");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->predicted_arrival_t, 22.0);
  EXPECT_EQ(back->predicted_arrival.airspeed, 7.61);
  EXPECT_EQ(back->predicted_arrival.failed, r.predicted_arrival.failed);
  EXPECT_FALSE(back->predicted_arrival.met);
  EXPECT_TRUE(back->late_decision);
  RunRecord none = r;
  none.predicted_arrival_t = -1.0;
  WriteRunRecord(path, none, "fp");
  EXPECT_EQ(ReadRunRecord(path, "fp")->predicted_arrival_t, -1.0);
  WriteRunRecord(path, r, "fp");
  ASSERT_TRUE(ReadRunRecord(path, "fp").has_value());
  EXPECT_EQ(back->outcome, RunOutcome::kAborted);
  EXPECT_EQ(back->replans, 3);
  EXPECT_EQ(back->replan_ms, r.replan_ms);
  ASSERT_EQ(back->replan_events.size(), 2u);
  EXPECT_EQ(back->replan_events[0].t, 3.2);
  EXPECT_EQ(back->replan_events[0].wind.us, -0.5);
  EXPECT_EQ(back->replan_events[0].status, GenerationStatus::kInfeasible);
  EXPECT_TRUE(std::isnan(back->replan_events[0].objective));
  EXPECT_EQ(back->replan_events[0].reason, "locally infeasible");
  EXPECT_TRUE(back->replan_events[1].handed_over);
  EXPECT_EQ(back->replan_events[1].status, GenerationStatus::kConverged);
  EXPECT_EQ(back->replan_events[1].objective, 812.5);
  EXPECT_EQ(back->replan_events[1].tf, 24.3);
  EXPECT_EQ(back->abort_t, 6.2);
  EXPECT_EQ(back->abort_reason, r.abort_reason);
  EXPECT_EQ(back->max_wind_error, 0.3);
}

TEST(ClosedLoop, InvalidOptionsNamed) {
  SimulationOptions o;
  o.replanning.handover_steps = 0;
  o.abort.go_around.throttle = 2.0;
  o.estimator.wind_noise = -1.0;
  o.replanning.vertical_wind_threshold = -1.0;
  o.replanning.max_wind_step = 0.0;
  o.replanning.wind_persistence = -0.1;
  o.abort.arrival_airspeed_margin = -0.1;
  o.abort.arrival_height_margin = std::nan("");
  std::string error;
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_NE(error.find("wind_persistence"), std::string::npos) << error;
  EXPECT_NE(error.find("arrival_airspeed_margin"), std::string::npos) << error;
  EXPECT_NE(error.find("arrival_height_margin"), std::string::npos) << error;
  EXPECT_NE(error.find("vertical_wind_threshold"), std::string::npos) << error;
  EXPECT_NE(error.find("max_wind_step"), std::string::npos) << error;
  EXPECT_NE(error.find("handover_steps"), std::string::npos) << error;
  EXPECT_NE(error.find("throttle"), std::string::npos) << error;
  EXPECT_NE(error.find("wind_noise"), std::string::npos) << error;
}

TEST(RobustnessStudy, PointsOfEveryFactorOffAndOn) {
  const std::vector<RobustnessPoint> points = DefaultRobustnessPoints();
  // wind error 9, wind changes 9, coefficients 24, noise 3, turbulence 4; each off and on.
  EXPECT_EQ(points.size(), 2u * (9 + 9 + 24 + 3 + 4));
  for (size_t i = 0; i + 1 < points.size(); i += 2) {
    EXPECT_FALSE(points[i].replanning);
    EXPECT_TRUE(points[i + 1].replanning);
    EXPECT_EQ(points[i].factor, points[i + 1].factor);
    EXPECT_EQ(points[i].value, points[i + 1].value);
  }
}

TEST(RobustnessStudy, ACaseMovesItsFactorOnly) {
  const Scenario base = Nominal();
  const SimulationOptions o;
  const Interval arrival{15, 60};
  const MonteCarloCase wind = RobustnessCase(base, o, {"wind_error", -0.75, true}, arrival);
  EXPECT_EQ(wind.scenario.plant.wind_error_us, -0.75);
  EXPECT_EQ(wind.scenario.plant.mismatch.lift, 1.0);
  EXPECT_DOUBLE_EQ(wind.scenario.plant.sensors.noise.alpha, DefaultSensorNoise().alpha);
  EXPECT_TRUE(wind.simulation.estimate_state && wind.simulation.abort.enabled);
  EXPECT_TRUE(wind.simulation.replanning.enabled);
  EXPECT_EQ(wind.simulation.replanning.arrival_range->hi, 60.0);
  const MonteCarloCase step = RobustnessCase(base, o, {"wind_change_at_10", 0.5, false}, arrival);
  ASSERT_EQ(step.scenario.plant.wind_changes.size(), 1u);
  EXPECT_EQ(step.scenario.plant.wind_changes[0].time, 10.0);
  EXPECT_EQ(step.scenario.plant.wind_changes[0].us, 0.5);
  EXPECT_FALSE(step.simulation.replanning.enabled);
  EXPECT_EQ(
      RobustnessCase(base, o, {"inertia", 1.2, false}, arrival).scenario.plant.mismatch.inertia,
      1.2);
  EXPECT_EQ(RobustnessCase(base, o, {"sensor_noise", 0.0, false}, arrival)
                .scenario.plant.sensors.noise.position,
            0.0);
  EXPECT_EQ(RobustnessCase(base, o, {"turbulence", 0.75, false}, arrival).scenario.gusts.noise_std,
            0.75);
  EXPECT_THROW(RobustnessCase(base, o, {"lifts", 1.0, false}, arrival), std::invalid_argument);
}

}  // namespace
}  // namespace perchland
