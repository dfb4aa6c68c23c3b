#include "perchland/generation/generation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;
using test::ReintegratedViolation;

constexpr double kDeg = M_PI / 180.0;
// The best verified local optimum of the nominal problem , for comparison.
constexpr double kReferenceObjective = 992.07;

TEST(GenerateLanding, NominalIsFeasibleByIndependentReintegration) {
  const GenerationResult& r = NominalResult();
  ASSERT_EQ(r.status, GenerationStatus::kConverged) << r.FullReport();
  double gap = 0.0;
  const double violation = ReintegratedViolation(Nominal(), r.trajectory, &gap);
  EXPECT_LE(violation, 1e-6);
  EXPECT_LE(gap, 1e-6);  // the returned states are the inputs' own trajectory
  EXPECT_LE(r.verification.max_defect, 1e-6);
  // At t_f the aircraft is at the net, slow, in the perch band.
  const State xf = r.trajectory.StateAt(r.trajectory.tf_index);
  EXPECT_GE(xf[kX], -1e-6);
  EXPECT_LE(xf[kX], 1e-4 + 1e-6);
  EXPECT_LE(ComputeAirData(xf, Wind()).Va, 7.0 + 1e-6);
}

TEST(GenerateLanding, NominalObjectiveAtTheBestKnownOptimum) {
  const GenerationResult& r = NominalResult();
  EXPECT_NEAR(r.objective, kReferenceObjective, 0.1 * kReferenceObjective);
  // At most 910: the lowest optimum known (908.61, reached by the x5.5 thrust-weight
  // homotopy), below the IPOPT anchor's 992.07.
  EXPECT_LE(r.objective, 910.0);
  EXPECT_NEAR(r.objective, 908.61, 0.01);
  // The reported objective is the sum of docs/method.md, recomputed here from the inputs.
  const Scenario s = Nominal();
  double j = 0.0;
  for (int k = 1; k < r.trajectory.NumArcs(); ++k) {
    const Input u = r.trajectory.InputAt(k), up = r.trajectory.InputAt(k - 1);
    j += s.dt * (1000 * u[kDeltaT] * u[kDeltaT] + 4000 * (u - up).squaredNorm());
  }
  EXPECT_NEAR(r.objective, j, 1e-9 * j);
}

TEST(GenerateLanding, SaysWhichStageFoundTheLanding) {
  const GenerationResult& r = NominalResult();
  const StageReport* found = nullptr;
  for (const StageReport& st : r.stages)
    if (st.stage == r.found_by) found = &st;
  ASSERT_NE(found, nullptr) << GenerationStageName(r.found_by);
  EXPECT_NEAR(found->objective, r.objective, 1e-9 * r.objective);
  EXPECT_TRUE(found->converged);
}

TEST(GenerateLanding, NominalIsAKktPoint) {
  const GenerationResult& r = NominalResult();
  // ||grad_p L||_inf against gradient entries of order 1e2-1e3 (dt * 4000 * input rates).
  EXPECT_LE(r.stationarity, 1e-6);
  EXPECT_LE(r.kkt_error, 1e-8);
  for (int i = 0; i < r.multipliers.mu.size(); ++i) ASSERT_GE(r.multipliers.mu[i], 0.0);
}

TEST(GenerateLanding, RestartWithTighterToleranceDoesNotLowerTheObjective) {
  const GenerationResult& r = NominalResult();
  GenerationOptions o;
  o.log_progress = false;
  o.initial_guess = r.trajectory;
  o.warm_start_multipliers = r.multipliers;
  o.solver.tolerance = 1e-11;
  o.solver.constraint_tolerance = 1e-11;
  const GenerationResult again = GenerateLanding(Aerosonde(), Nominal(), o);
  ASSERT_TRUE(again.Feasible()) << again.FullReport();
  EXPECT_GE(again.objective, r.objective * (1 - 1e-6));
}

// The cold-start paths run on two threads when there are two cores: the landing and the
// stage list must be the same as one after the other.
TEST(GenerateLanding, SameLandingOnOneOrTwoThreads) {
  GenerationOptions o;
  o.log_progress = false;
  o.threads = 1;
  const GenerationResult one = GenerateLanding(Aerosonde(), Nominal(), o);
  o.threads = 2;
  const GenerationResult two = GenerateLanding(Aerosonde(), Nominal(), o);
  ASSERT_EQ(one.status, GenerationStatus::kConverged);
  EXPECT_EQ(one.objective, two.objective);
  EXPECT_EQ((one.trajectory.states - two.trajectory.states).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(one.stages.size(), two.stages.size());
  for (size_t i = 0; i < one.stages.size(); ++i) {
    EXPECT_EQ(one.stages[i].stage, two.stages[i].stage);
    EXPECT_EQ(one.stages[i].iterations, two.stages[i].iterations);
    EXPECT_EQ(one.stages[i].thrust_weight_factor, two.stages[i].thrust_weight_factor);
  }
}

// Every default cold-start path leaves its stages in path order, and the landing kept is the
// lowest converged one among them.
TEST(GenerateLanding, KeepsTheLowestLandingOfTheColdStartPaths) {
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  ASSERT_EQ(r.status, GenerationStatus::kConverged);
  std::vector<double> factors;
  double lowest = std::numeric_limits<double>::infinity();
  for (const StageReport& st : r.stages) {
    if (factors.empty() || factors.back() != st.thrust_weight_factor)
      factors.push_back(st.thrust_weight_factor);
    const bool final_stage =
        st.stage == GenerationStage::kColdStart || st.stage == GenerationStage::kHomotopyWarmStart;
    if (final_stage && st.converged) lowest = std::min(lowest, st.objective);
  }
  std::vector<double> expected;
  for (const ColdStartPath& p : o.cold_start_paths) expected.push_back(p.thrust_weight_factor);
  EXPECT_EQ(factors, expected);
  EXPECT_NEAR(r.objective, lowest, 1e-9 * lowest);
  // One path only: the direct solve, a higher optimum at this start.
  o.cold_start_paths = {ColdStartPath()};
  const GenerationResult direct = GenerateLanding(Aerosonde(), Nominal(), o);
  ASSERT_EQ(direct.status, GenerationStatus::kConverged);
  ASSERT_EQ(direct.stages.size(), 1u);
  EXPECT_EQ(direct.stages[0].stage, GenerationStage::kColdStart);
  EXPECT_GT(direct.objective, r.objective);
  // Up to the first path that lands: the direct solve lands here, so it alone runs, and its
  // landing is the one-path landing, not the lowest of all paths.
  o.cold_start_paths = DefaultColdStartPaths();
  o.cold_start_until_landed = true;
  const GenerationResult first = GenerateLanding(Aerosonde(), Nominal(), o);
  ASSERT_EQ(first.status, GenerationStatus::kConverged);
  ASSERT_EQ(first.stages.size(), 1u);
  EXPECT_EQ(first.stages[0].thrust_weight_factor, 1.0);
  EXPECT_EQ(first.objective, direct.objective);
}

TEST(GenerateLanding, NominalPhasesMatchThePaper) {
  const LandingPhases& p = NominalResult().phases;
  EXPECT_NEAR(p.critical_alpha / kDeg, 24.07, 0.01);
  EXPECT_NEAR(p.stall_entry_time, 0.8, 0.2);           // paper: 0.8 s
  EXPECT_NEAR(p.deep_stall_alpha / kDeg, 49.11, 0.5);  // paper: 49.11 deg
  EXPECT_NEAR(p.deep_stall_end, 18.8, 1.0);            // paper: 18.8 s
  EXPECT_NEAR(p.stall_exit_time, 21.7, 2.0);           // paper: 21.7 s (its optimum is another one)
}

struct Start {
  double x0, z0;
};
class OtherStarts : public ::testing::TestWithParam<Start> {};

TEST_P(OtherStarts, FeasibleByIndependentReintegration) {
  Scenario s = Nominal();
  s.x0 = GetParam().x0;
  s.z0 = GetParam().z0;
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
  ASSERT_EQ(r.status, GenerationStatus::kConverged) << r.FullReport();
  double gap = 0.0;
  EXPECT_LE(ReintegratedViolation(s, r.trajectory, &gap), 1e-6);
  EXPECT_LE(gap, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(PaperGrid, OtherStarts,
                         ::testing::Values(Start{-290, -190}, Start{-270, -210}, Start{-270, -190}),
                         [](const ::testing::TestParamInfo<Start>& info) {
                           return "x" + std::to_string(static_cast<int>(-info.param.x0)) + "_z" +
                                  std::to_string(static_cast<int>(-info.param.z0));
                         });

TEST(GenerateLanding, HeadwindWithStretchedHorizonIsFeasible) {
  // u_s = -2 m/s, t_f = 24 + 10 * 2 = 44 s (docs/method.md): reached by the horizon
  // continuation from the guess alone (measured 18-26 s here).
  const Scenario s = WithSteadyWind(Nominal(), -2.0);
  ASSERT_DOUBLE_EQ(s.tf, 44.0);
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
  ASSERT_TRUE(r.Feasible()) << r.FullReport();
  double gap = 0.0;
  EXPECT_LE(ReintegratedViolation(s, r.trajectory, &gap), 1e-6);
  EXPECT_LE(gap, 1e-6);
  EXPECT_EQ(r.trajectory.tf_index, 440);
  // Within 1 % of the best known optimum (2884.6; the t_f leg alone ends at 3252.31, the
  // end excursion to -2.5 m/s and back at 2907.14).
  EXPECT_LE(r.objective, 1.01 * 2884.6) << r.FullReport();
  // The continuation's stage counts the iterations of every solve it made (5350-7102
  // iterations measured), not only the last one's (360).
  ASSERT_EQ(r.stages.back().stage, GenerationStage::kHorizonContinuation);
  EXPECT_GT(r.stages.back().iterations, 3000) << r.FullReport();
  const std::string& message = r.stages.back().message;
  const size_t at = message.find(" solves");
  ASSERT_NE(at, std::string::npos) << message;
  const size_t first = message.find_last_not_of("0123456789", at - 1) + 1;
  EXPECT_GE(std::stoi(message.substr(first, at - first)), 2) << message;
}

TEST(GenerateLanding, ContinuesFromAStrongerHeadwind) {
  // The direction of docs/method.md, "Choices where the paper is silent": -0.25 m/s (t_f = 26.5 s)
  // from the landing at -0.5 m/s (t_f = 29 s), by the wind continuation alone (no cold start after
  // it).
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult stronger =
      GenerateLanding(Aerosonde(), WithSteadyWind(Nominal(), -0.5), o);
  ASSERT_TRUE(stronger.Feasible()) << stronger.FullReport();
  const Scenario s = WithSteadyWind(Nominal(), -0.25);
  o.continuation_plan = PlanFromLanding(s, stronger.trajectory, -0.5);
  o.cold_start_after_continuation = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
  ASSERT_TRUE(r.Feasible()) << r.FullReport();
  ASSERT_FALSE(r.stages.empty());
  EXPECT_EQ(r.stages.back().stage, GenerationStage::kHorizonContinuation);
  EXPECT_STREQ(GenerationStageName(r.found_by), "horizon_continuation");
  EXPECT_NE(r.stages.back().message.find("from the given landing at u_s = -0.5"), std::string::npos)
      << r.stages.back().message;
  EXPECT_EQ(r.trajectory.tf_index, 265);
  double gap = 0.0;
  EXPECT_LE(ReintegratedViolation(s, r.trajectory, &gap), 1e-6);
  EXPECT_LE(gap, 1e-6);
}

// A plan that leads elsewhere than the scenario is not run, and the reason says so.
TEST(GenerateLanding, RefusesAContinuationPlanThatEndsElsewhere) {
  GenerationOptions o;
  o.log_progress = false;
  o.horizon_continuation = false;
  o.continuation_plan = DefaultHeadwindPlan(WithSteadyWind(Nominal(), -1.0));
  o.cold_start_after_continuation = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kInfeasible);
  EXPECT_NE(r.reason.find("continuation plan not run: it ends at u_s = -1, t_f = 34, not at the "
                          "scenario's u_s = 0, t_f = 24"),
            std::string::npos)
      << r.reason;
}

TEST(GenerateLanding, APlanPointUnderAStepFailsItsStepInsteadOfAborting) {
  // t_f 24 -> 0.04 s from the calm landing (and back): 0.04 rounds to no arc at all; that step
  // fails as invalid input, the halved one (t_f 12.02 s) is solved and fails, then min_step
  // ends the path.
  ContinuationPath path;
  path.start = {0.0, 24.0};
  path.start_kind = ContinuationStartKind::kGivenLanding;
  path.start_landing = NominalResult().trajectory;
  ContinuationLeg leg;
  leg.quantity = ContinuationQuantity::kFinalTime;
  leg.from = 24.0;
  leg.to = 0.04;
  leg.rule = {23.96, 11.0, 0.0};
  path.legs.push_back(leg);
  std::swap(leg.from, leg.to);  // and back: the plan ends at the scenario
  path.legs.push_back(leg);
  ContinuationPlan plan;
  plan.paths.push_back(path);
  plan.max_iterations_per_solve = 5;
  ASSERT_TRUE(plan.Validate());
  GenerationOptions o;
  o.log_progress = false;
  o.continuation_plan = plan;
  o.cold_start_after_continuation = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kInfeasible);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.stages[0].stage, GenerationStage::kHorizonContinuation);
}

TEST(GenerateLanding, RefusesAGuessOnAnotherHorizon) {
  // The calm landing's 24.5 s for a -0.5 m/s scenario of 29.5 s: an input error, no solve.
  GenerationOptions o;
  o.log_progress = false;
  Trajectory calm;
  calm.states = StateMatrix::Zero(246, kStateSize);
  calm.inputs = InputMatrix::Zero(245, kInputSize);
  calm.tf_index = 240;
  o.initial_guess = calm;
  const GenerationResult r = GenerateLanding(Aerosonde(), WithSteadyWind(Nominal(), -0.5), o);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_EQ(r.reason,
            "GenerationOptions::initial_guess spans 24.5 s; this scenario's t_f + T_p is 29.5 s");
  EXPECT_TRUE(r.stages.empty());
}

// Fewer iterations, not less wall-clock time: a timed comparison in a unit test fails on a
// busy machine (speed is bench/'s).
TEST(GenerateLanding, WarmStartFromNeighbourTakesFewerIterationsThanCold) {
  const GenerationResult& nominal = NominalResult();
  Scenario s = Nominal();
  s.x0 += 5.0;
  GenerationOptions cold;
  cold.log_progress = false;
  const GenerationResult c = GenerateLanding(Aerosonde(), s, cold);
  GenerationOptions warm = cold;
  warm.initial_guess = nominal.trajectory;
  warm.warm_start_multipliers = nominal.multipliers;
  const GenerationResult w = GenerateLanding(Aerosonde(), s, warm);
  ASSERT_EQ(w.status, GenerationStatus::kConverged) << w.FullReport();
  ASSERT_EQ(w.stages.size(), 1u) << "the warm start fell back to a cold start";
  EXPECT_EQ(w.stages[0].stage, GenerationStage::kWarmStart);
  int cold_iterations = 0;
  for (const StageReport& st : c.stages) cold_iterations += st.iterations;
  EXPECT_LT(w.stages[0].iterations, cold_iterations);
}

TEST(GenerateLanding, AcceptsAUserGuessOnAnotherGrid) {
  // Another planner's trajectory on a 0.5 s grid: resampled, then solved.
  const Trajectory& fine = NominalResult().trajectory;
  Trajectory coarse;
  coarse.dt = 0.5;
  coarse.tf_index = 48;
  coarse.states.resize(50, kStateSize);
  coarse.inputs.resize(49, kInputSize);
  for (int k = 0; k <= 49; ++k) coarse.states.row(k) = fine.states.row(5 * k);
  for (int k = 0; k < 49; ++k) coarse.inputs.row(k) = fine.inputs.row(5 * k);
  GenerationOptions o;
  o.log_progress = false;
  o.initial_guess = coarse;
  const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kConverged) << r.FullReport();
}

// A tailwind of +1 m/s (the paper: infeasible): the solves end without a feasible landing and
// the infeasibility, minimised from their last iterate, stops at a positive local minimum:
// the status says infeasible and the reason says why, not merely "iteration limit".
TEST(GenerateLanding, TailwindOfOneMetrePerSecondIsLocallyInfeasible) {
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), WithSteadyWind(Nominal(), 1.0), o);
  EXPECT_EQ(r.status, GenerationStatus::kInfeasible) << r.FullReport();
  ASSERT_TRUE(r.infeasibility.has_value()) << r.FullReport();
  EXPECT_TRUE(r.infeasibility->local_minimiser) << r.infeasibility->BriefReport();
  EXPECT_GT(r.infeasibility->violation, 1e-3);
  EXPECT_EQ(r.reason.rfind("locally infeasible: converged to a local minimiser of the "
                           "infeasibility",
                           0),
            0u)
      << r.reason;
  EXPECT_EQ(r.stages.back().stage, GenerationStage::kFeasibilityRestoration);
  EXPECT_STREQ(GenerationStageName(r.stages.back().stage), "feasibility_restoration");
}

// A start outside the paper's grid where the IPOPT anchor lands from the same guess (J =
// 786.71) and the single-shooting verification over the whole horizon declared the solver's
// landing infeasible: its inputs flown from x_0 drift by round-off grown e-fold per second.
// Verified a second at a time it lands at the anchor's J.
TEST(GenerateLanding, OpenLoopUnstableStartNearTheAnchorLands) {
  Scenario s = Nominal();
  s.x0 = -310.0;
  s.z0 = -170.0;
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
  ASSERT_EQ(r.status, GenerationStatus::kConverged) << r.reason;
  EXPECT_NEAR(r.objective, 786.71, 0.01);
  EXPECT_LT(r.verification.max_window_reintegration_error, 1e-6);
  EXPECT_LT(r.verification.max_defect, 1e-9);
}

TEST(GenerateLanding, UnreachableNetIsAStatusNotAnException) {
  Scenario s = Nominal();
  s.tf = 4.0;  // 280 m in 4 s
  GenerationOptions o;
  o.log_progress = false;
  const GenerationResult r = GenerateLanding(Aerosonde(), s, o);
  EXPECT_EQ(r.status, GenerationStatus::kInfeasible);
  EXPECT_NE(r.reason.find("unreachable"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.Feasible());
}

TEST(GenerateLanding, InvalidScenarioIsReported) {
  Scenario s = Nominal();
  s.x0 = std::nan("");
  const GenerationResult r = GenerateLanding(Aerosonde(), s);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("start.x"), std::string::npos) << r.reason;
}

TEST(GenerateLanding, NoTrimIsInvalidInput) {
  Scenario s = Nominal();
  s.airspeed0 = 80.0;  // beyond full throttle
  const GenerationResult r = GenerateLanding(Aerosonde(), s);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("trim"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace perchland

namespace perchland {
namespace {

// A hard case (-3 m/s headwind: minutes of continuation) under a 2 s limit: the call returns
// about then, says why, and whatever it returns as feasible passes the independent check.
TEST(GenerateLanding, StopsAtTheTimeLimitWithTheBestLandingSoFar) {
  GenerationOptions o;
  o.log_progress = false;
  o.max_seconds = 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  const GenerationResult r = GenerateLanding(Aerosonde(), WithSteadyWind(Nominal(), -3.0), o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 4.0);  // one iteration and the re-integration past the limit at most
  EXPECT_TRUE(r.time_limit_reached);
  EXPECT_NE(r.reason.find("time limit reached (2 s)"), std::string::npos) << r.reason;
  EXPECT_NE(r.status, GenerationStatus::kConverged);
  if (r.Feasible()) {
    EXPECT_TRUE(r.verification.Passed(o.feasibility_tolerance));
  }

  o.max_seconds = 0.0;
  EXPECT_EQ(GenerateLanding(Aerosonde(), Nominal(), o).status, GenerationStatus::kInvalidInput);
  // Without a limit reached, nothing says there was one.
  EXPECT_FALSE(NominalResult().time_limit_reached);
}

TEST(GenerateLanding, RefusesTheSolverFieldsItSetsItself) {
  // One knob a setting: threads and max_seconds, not the solver's copies of them.
  GenerationOptions o;
  o.log_progress = false;
  o.solver.threads = 2;
  GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("solver.threads"), std::string::npos) << r.reason;
  o.solver.threads = 1;
  o.solver.deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("max_seconds"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace perchland

namespace perchland {
namespace {

// Options are checked before anything runs, and the message names the field.
TEST(GenerationOptions, ValidateNamesTheBadField) {
  GenerationOptions o;
  std::string error;
  EXPECT_TRUE(o.Validate(&error)) << error;
  Trajectory at_minus_two;  // the grid of a -2 m/s landing (t_f 44 s); its values do not matter
  at_minus_two.states = StateMatrix::Zero(446, kStateSize);
  at_minus_two.inputs = InputMatrix::Zero(445, kInputSize);
  at_minus_two.tf_index = 440;
  o.continuation_plan = PlanFromLanding(WithSteadyWind(Nominal(), -1.0), at_minus_two, -2.0);
  o.continuation_plan->paths[0].legs[0].rule.min_step = 0.0;  // would never end a failing leg
  o.solver.kappa_tau = 1.5;
  o.cold_start_paths.push_back(ColdStartPath{0.5, std::nullopt, 0, std::nullopt});
  o.warm_start_max_iterations = -1;
  o.solve_from_guess_above_warm_cost = -0.1;
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_NE(error.find("cold_start_paths"), std::string::npos) << error;
  EXPECT_NE(error.find("warm_start_max_iterations"), std::string::npos) << error;
  EXPECT_NE(error.find("solve_from_guess_above_warm_cost"), std::string::npos) << error;
  EXPECT_NE(error.find("GenerationOptions::continuation_plan: ContinuationPlan: path 0, leg 0"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("GenerationOptions::solver: InteriorPointOptions::kappa_tau"),
            std::string::npos)
      << error;
  const GenerationResult r = GenerateLanding(Aerosonde(), Nominal(), o);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("min_step"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace perchland
