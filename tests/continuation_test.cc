// The continuation plan driver on a toy problem with a known basin: find x with
// atan(x - p) = 0, p = a u_s + b t_f, by at most 20 Newton steps from the previous solution.
// Newton on atan converges from |x0 - p| < 1.39 and diverges beyond, so a continuation step
// succeeds exactly when it moves p by less than that: the driver's step rules, L retries,
// fallback paths and totals can be checked against a count done by hand.
#include "perchland/generation/continuation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "perchland/generation/generation.h"

namespace perchland {
namespace {

struct ToyProblem {
  double a = 1.0, b = 0.0;
  bool starts_stop_short = false;
  // J = x + memory * (the strongest headwind on the way here), carried in the landing: a
  // path-dependent objective for the end excursion.
  double memory = 0.0;
  std::vector<ContinuationPoint> calls;  // every solve, in order

  double steep = 0.0;  // extra slope of p in u_s on [-1, 0]: a hard stretch at the leg's start
  double P(const ContinuationPoint& at) const {
    return a * at.wind_us + b * at.tf + steep * std::clamp(at.wind_us, -1.0, 0.0);
  }

  GenerationResult operator()(const ContinuationPoint& at, const Trajectory* guess,
                              ContinuationStartKind = ContinuationStartKind::kColdStart) {
    calls.push_back(at);
    if (!guess && starts_stop_short) {
      // A start that stops short: infeasible, 0.5 from the solution.
      GenerationResult res;
      res.status = GenerationStatus::kInfeasible;
      res.trajectory.states = StateMatrix::Zero(1, kStateSize);
      res.trajectory.states(0, 0) = P(at) + 0.5;
      return res;
    }
    double x = guess ? guess->states(0, 0) : P(at);  // "the guess" solves the start exactly
    int it = 0;
    bool converged = false;
    for (; it < 20 && std::isfinite(x); ++it) {
      const double r = std::atan(x - P(at));
      if (std::abs(r) < 1e-12) {
        converged = true;
        break;
      }
      x -= r * (1 + (x - P(at)) * (x - P(at)));  // r / (d/dx atan)
    }
    GenerationResult res;
    res.status = converged ? GenerationStatus::kConverged : GenerationStatus::kInfeasible;
    res.trajectory.states = StateMatrix::Zero(1, kStateSize);
    res.trajectory.states(0, 0) = x;
    const double strongest = std::min(at.wind_us, guess ? guess->states(0, 1) : at.wind_us);
    res.trajectory.states(0, 1) = strongest;
    res.objective = x + memory * strongest;
    StageReport st;
    st.iterations = it;
    res.stages.push_back(st);
    return res;
  }
};

ContinuationSolve Solver(ToyProblem* toy) {
  return [toy](const ContinuationPoint& at, const Trajectory* guess, ContinuationStartKind k) {
    return (*toy)(at, guess, k);
  };
}

ContinuationLeg Leg(ContinuationQuantity q, double from, double to, double step, double min_step,
                    double max_step = 0.0) {
  ContinuationLeg leg;
  leg.quantity = q;
  leg.from = from;
  leg.to = to;
  leg.rule = {step, min_step, max_step};
  return leg;
}

// An invalid plan is an error naming the problem, not an abort.
TEST(ContinuationPlan, RunningAnInvalidPlanThrows) {
  ToyProblem toy;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 24.0};
  path.legs.push_back(Leg(ContinuationQuantity::kFinalTime, 24.0, 44.0, 0.0, 0.2));  // no step
  plan.paths.push_back(path);
  EXPECT_THROW(
      RunContinuationPlan(plan, Solver(&toy), std::chrono::steady_clock::time_point::max(), false),
      std::invalid_argument);
}

// A guess without a t_f (or a target without one) cannot be stretched: an error, not an abort.
TEST(TimeStretchedGuess, WithoutATfThrows) {
  ShootingTranscription target;
  target.num_arcs = 10;
  target.tf_index = 8;
  Trajectory src;
  src.dt = 0.1;
  src.tf_index = 0;
  src.states = StateMatrix::Zero(11, kStateSize);
  src.inputs = InputMatrix::Zero(10, kInputSize);
  EXPECT_THROW(TimeStretchedGuess(src, target), std::invalid_argument);
  src.tf_index = 8;
  src.states.resize(0, kStateSize);
  src.inputs.resize(0, kInputSize);
  EXPECT_THROW(TimeStretchedGuess(src, target), std::invalid_argument);
}

TEST(ContinuationPlan, SmallStepsAllSucceedAndEveryIterationCounts) {
  ToyProblem toy;
  toy.b = 0.1;  // p moves 0.2 per 2 s of t_f
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 24.0};
  path.legs.push_back(Leg(ContinuationQuantity::kFinalTime, 24.0, 44.0, 2.0, 0.2));
  plan.paths.push_back(path);
  ASSERT_TRUE(plan.Validate());
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached);
  ASSERT_EQ(out.solves, 11);  // the start and ten steps of 2 s
  EXPECT_EQ(toy.calls.back().tf, 44.0);
  EXPECT_NEAR(out.last.objective, toy.P({-2.0, 44.0}), 1e-12);
  int iterations = 0;
  // Re-run the same solves by hand and add up their iterations.
  ToyProblem again = toy;
  again.calls.clear();
  Trajectory landing;
  for (size_t i = 0; i < toy.calls.size(); ++i) {
    const GenerationResult r = again(toy.calls[i], i == 0 ? nullptr : &landing);
    landing = r.trajectory;
    iterations += r.stages[0].iterations;
  }
  EXPECT_GT(iterations, 10);
  EXPECT_EQ(out.totals.iterations, iterations);
  EXPECT_EQ(out.totals.stage, GenerationStage::kHorizonContinuation);
}

TEST(ContinuationPlan, AFailedStepIsHalvedAndAGrownStepDoubles) {
  ToyProblem toy;  // p = u_s
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 10.0};
  // 3 fails (|dp| > 1.39), 1.5 fails, 0.75 succeeds (no growth right after a failure), 0.75
  // succeeds and doubles to 1.5 (fails), 0.75 succeeds, and the last 0.75 reaches -3.
  path.legs.push_back(Leg(ContinuationQuantity::kWind, 0.0, -3.0, 3.0, 0.5, 6.0));
  plan.paths.push_back(path);
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached);
  std::vector<double> winds;
  for (const ContinuationPoint& at : toy.calls) winds.push_back(at.wind_us);
  const std::vector<double> expected = {0.0, -3.0, -1.5, -0.75, -1.5, -3.0, -2.25, -3.0};
  EXPECT_EQ(winds, expected);
  EXPECT_EQ(toy.calls.back().tf, 10.0);  // tf_per_wind 0 keeps t_f
}

TEST(ContinuationPlan, ARegrowingStepReturnsToItsFirstLengthPastAHardStretch) {
  ToyProblem toy;  // p = u_s, twice as steep on [-1, 0]
  toy.steep = 1.0;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 10.0};
  // 1 fails (dp = 2), 0.5 succeeds (no growth right after a failure: 1 would fail again,
  // dp = 1.5), 0.5 succeeds and regrows to 1, then steps of 1 to -4. A rule that does not
  // regrow would go on in steps of 0.5.
  path.legs.push_back(Leg(ContinuationQuantity::kWind, 0.0, -4.0, 1.0, 0.25, 1.0));
  plan.paths.push_back(path);
  ASSERT_TRUE(plan.Validate());
  EXPECT_EQ(plan.paths[0].Describe(),
            "from the guess at u_s = 0, t_f = 10; u_s to -4 (step 1, regrowing)");
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached);
  std::vector<double> winds;
  for (const ContinuationPoint& at : toy.calls) winds.push_back(at.wind_us);
  const std::vector<double> expected = {0.0, -1.0, -0.5, -1.0, -2.0, -3.0, -4.0};
  EXPECT_EQ(winds, expected);
}

TEST(ContinuationPlan, AFailedPathGivesWayToTheNextAndMinStepEndsALeg) {
  ToyProblem toy;
  ContinuationPlan plan;
  ContinuationPath far;  // needs a step of 2 and may not go below 1.5: fails
  far.start = {0.0, 10.0};
  far.legs.push_back(Leg(ContinuationQuantity::kWind, 0.0, -2.0, 2.0, 1.5));
  ContinuationPath near;  // from -1.5, steps of 0.5
  near.start = {-1.5, 10.0};
  near.legs.push_back(Leg(ContinuationQuantity::kWind, -1.5, -2.0, 0.5, 0.1));
  plan.paths = {far, near};
  ASSERT_TRUE(plan.Validate());
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached);
  ASSERT_EQ(toy.calls.size(), 4u);  // far: start, -2 (fails: next step 1 < 1.5); near: start, -2
  EXPECT_EQ(toy.calls[1].wind_us, -2.0);
  EXPECT_EQ(toy.calls[2].wind_us, -1.5);
  EXPECT_NE(out.path.find("(stopped); else"), std::string::npos) << out.path;
}

TEST(ContinuationPlan, AnLShapedRetryReachesWhatTheDiagonalStepMisses) {
  // p = -u_s + t_f / 10 and t_f = t_f(from) - 10 (u_s - from): the diagonal step of -1 m/s
  // moves p by 2 (fails); the L moves it by 1 (the wind at the old t_f), then back by 0.5 per
  // 5 s of t_f.
  ToyProblem toy;
  toy.a = -1.0;
  toy.b = 0.1;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 44.0};
  ContinuationLeg wind = Leg(ContinuationQuantity::kWind, -2.0, -3.0, 1.0, 0.9);
  wind.tf_per_wind = -10.0;
  wind.l_retry = ContinuationStepRule{5.0, 1.0, 0.0};
  path.legs.push_back(wind);
  plan.paths.push_back(path);
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached) << out.path;
  ASSERT_EQ(toy.calls.size(), 5u);  // start, diagonal (fails), L corner, t_f 49, t_f 54
  EXPECT_EQ(toy.calls[1].wind_us, -3.0);
  EXPECT_EQ(toy.calls[1].tf, 54.0);
  EXPECT_EQ(toy.calls[2].tf, 44.0);
  EXPECT_EQ(toy.calls[3].tf, 49.0);
  EXPECT_EQ(toy.calls[4].tf, 54.0);
  EXPECT_NE(out.path.find("L at -3 m/s"), std::string::npos) << out.path;
  EXPECT_NEAR(out.last.objective, toy.P({-3.0, 54.0}), 1e-12);
}

TEST(ContinuationPlan, AnUnconvergedDirectStartStillGuidesTheFirstStep) {
  ToyProblem toy;
  toy.starts_stop_short = true;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 10.0};
  path.legs.push_back(Leg(ContinuationQuantity::kWind, 0.0, -0.5, 0.5, 0.1));
  plan.paths.push_back(path);
  EXPECT_FALSE(RunContinuationPlan(plan, Solver(&toy)).reached);  // a cold start must converge
  plan.paths[0].start_kind = ContinuationStartKind::kDirectSolve;
  toy.calls.clear();
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  EXPECT_TRUE(out.reached) << out.path;
  EXPECT_EQ(out.solves, 2);
}

TEST(ContinuationPlan, StopsAtTheDeadlineBeforeAnySolve) {
  ToyProblem toy;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 10.0};
  path.legs.push_back(Leg(ContinuationQuantity::kWind, 0.0, -1.0, 0.5, 0.1));
  plan.paths.push_back(path);
  const auto past = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy), past);
  EXPECT_FALSE(out.reached);
  EXPECT_EQ(out.solves, 0);
  EXPECT_TRUE(toy.calls.empty());
}

TEST(ContinuationPlan, ValidateNamesALegThatDoesNotChain) {
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 24.0};
  path.legs.push_back(Leg(ContinuationQuantity::kFinalTime, 24.0, 44.0, 2.0, 0.2));
  path.legs.push_back(Leg(ContinuationQuantity::kWind, -1.0, -3.0, 0.5, 0.1));  // at -2
  plan.paths.push_back(path);
  std::string error;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("path 0, leg 1: starts at u_s = -1 but the path is at -2"),
            std::string::npos)
      << error;
  plan.paths.clear();
  plan.stall_iterations_per_step = -1;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("stall_iterations_per_step must be >= 0"), std::string::npos) << error;
  plan.stall_iterations_per_step = 0;
  plan.exact_hessian_after_error_per_step = std::nan("");
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("exact_hessian_after_error_per_step must be finite"), std::string::npos)
      << error;
  plan.exact_hessian_after_error_per_step = 0.1;
  plan.max_iterations_to_exact_per_step = -1;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("max_iterations_to_exact_per_step must be >= 0"), std::string::npos)
      << error;
  plan.max_iterations_to_exact_per_step = 500;
  plan.second_order_correction_infeasibility_per_step = std::nan("");
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("second_order_correction_infeasibility_per_step must be >= 0"),
            std::string::npos)
      << error;
}

// One path from the guess at (-2 m/s, 24 s) over t_f to 26 s in one step: what the end
// excursion and the round trip start from.
ContinuationPlan PlanToTf26() {
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 24.0};
  path.legs.push_back(Leg(ContinuationQuantity::kFinalTime, 24.0, 26.0, 2.0, 0.2));
  plan.paths.push_back(path);
  return plan;
}

TEST(ContinuationPlan, EndExcursionKeepsTheLowerLandingAtTheEnd) {
  for (double memory : {1.0, -1.0}) {
    ToyProblem toy;
    toy.b = 0.1;
    toy.memory = memory;  // 1: the way back from the stronger wind lowers J; -1: raises it
    ContinuationPlan plan = PlanToTf26();
    plan.end_excursion_wind = 0.5;
    ASSERT_TRUE(plan.Validate());
    const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
    ASSERT_TRUE(out.reached);
    ASSERT_EQ(toy.calls.size(), 4u);  // start, t_f step, out and back
    EXPECT_DOUBLE_EQ(toy.calls[2].wind_us, -2.5);
    EXPECT_DOUBLE_EQ(toy.calls[2].tf, 26.0);
    EXPECT_DOUBLE_EQ(toy.calls[3].wind_us, -2.0);
    EXPECT_DOUBLE_EQ(toy.calls[3].tf, 26.0);
    const double x = -2.0 + 0.1 * 26.0;
    EXPECT_NEAR(out.last.objective, memory > 0 ? x - 2.5 : x - 2.0 * memory, 1e-9);
    EXPECT_NE(out.path.find(memory > 0 ? "excursion to -2.5 kept" : "excursion to -2.5 not kept"),
              std::string::npos)
        << out.path;
  }
}

TEST(ContinuationPlan, EndRoundTripKeepsTheLowerLandingAtTheEnd) {
  for (double memory : {1.0, -1.0}) {
    ToyProblem toy;
    toy.b = 0.1;
    toy.memory = memory;  // 1: coming back from the stronger wind lowers J; -1: raises it
    ContinuationPlan plan = PlanToTf26();
    plan.end_round_trip = {Leg(ContinuationQuantity::kWind, -2.0, -3.0, 1.0, 0.5),
                           Leg(ContinuationQuantity::kFinalTime, 26.0, 30.0, 4.0, 0.5),
                           Leg(ContinuationQuantity::kWind, -3.0, -2.0, 1.0, 0.5)};
    plan.end_round_trip.back().tf_per_wind = -4.0;  // back with t_f following
    ASSERT_TRUE(plan.Validate());
    const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
    ASSERT_TRUE(out.reached);
    ASSERT_EQ(toy.calls.size(), 5u);  // start, t_f step, the three legs
    EXPECT_DOUBLE_EQ(toy.calls[2].wind_us, -3.0);
    EXPECT_DOUBLE_EQ(toy.calls[2].tf, 26.0);
    EXPECT_DOUBLE_EQ(toy.calls[3].tf, 30.0);
    EXPECT_DOUBLE_EQ(toy.calls[4].wind_us, -2.0);
    EXPECT_DOUBLE_EQ(toy.calls[4].tf, 26.0);
    const double x = -2.0 + 0.1 * 26.0;
    // Kept: J remembers the -3 m/s on the way; not kept: the landing before the trip.
    EXPECT_NEAR(out.last.objective, memory > 0 ? x - 3.0 : x - 2.0 * memory, 1e-9);
    EXPECT_NE(out.path.find(memory > 0 ? "round trip kept" : "round trip not kept"),
              std::string::npos)
        << out.path;
  }
}

TEST(ContinuationPlan, FailedRoundTripKeepsTheLandingBefore) {
  ToyProblem toy;
  toy.b = 0.1;
  toy.memory = 1.0;
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 24.0};
  plan.paths.push_back(path);
  // 2 m/s moves p = u_s + 0.1 t_f by 2, beyond the toy's basin (1.39): the leg fails.
  plan.end_round_trip = {Leg(ContinuationQuantity::kWind, -2.0, -4.0, 2.0, 2.0),
                         Leg(ContinuationQuantity::kWind, -4.0, -2.0, 2.0, 2.0)};
  ASSERT_TRUE(plan.Validate());
  const ContinuationOutcome out = RunContinuationPlan(plan, Solver(&toy));
  ASSERT_TRUE(out.reached);
  EXPECT_EQ(toy.calls.size(), 2u);
  EXPECT_NEAR(out.last.objective, -2.0 + 2.4 - 2.0, 1e-9);
  EXPECT_NE(out.path.find("round trip failed"), std::string::npos) << out.path;
}

TEST(ContinuationPlan, ValidateNamesARoundTripThatDoesNotReturn) {
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {-2.0, 44.0};
  plan.paths.push_back(path);
  plan.end_round_trip = {Leg(ContinuationQuantity::kWind, -2.0, -3.0, 0.5, 0.1)};
  std::string error;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("end_round_trip ends at (u_s = -3, t_f = 44), not at the end (u_s = -2"),
            std::string::npos)
      << error;
  plan.end_round_trip = {Leg(ContinuationQuantity::kWind, -2.5, -3.0, 0.5, 0.1)};
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("end_round_trip, leg 0: starts at u_s = -2.5 but the path is at -2"),
            std::string::npos)
      << error;
}

TEST(ContinuationPlan, ValidateNeedsAPositiveTfAtEveryStartAndLegEnd) {
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 0.0};
  plan.paths.push_back(path);
  std::string error;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("path 0: starts at (u_s = 0, t_f = 0), needs a finite wind and a positive "
                       "t_f"),
            std::string::npos)
      << error;
  // t_f following the wind the wrong way: 24 + 10 * (-3) = -6 s at the leg's end.
  plan.paths[0].start = {0.0, 24.0};
  ContinuationLeg leg = Leg(ContinuationQuantity::kWind, 0.0, -3.0, 0.5, 0.1);
  leg.tf_per_wind = 10.0;
  plan.paths[0].legs.push_back(leg);
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("path 0, leg 0: ends at t_f = -6 s (must be positive)"), std::string::npos)
      << error;
  plan.paths[0].legs[0].tf_per_wind = -10.0;
  EXPECT_TRUE(plan.Validate(&error)) << error;
}

// A landing spanning `seconds` on a 0.1 s grid, its tf_index left at the last node.
Trajectory LandingSpanning(double seconds) {
  Trajectory t;
  const int n = static_cast<int>(std::lround(seconds / t.dt));
  t.states = StateMatrix::Zero(n + 1, kStateSize);
  t.inputs = InputMatrix::Zero(n, kInputSize);
  t.tf_index = n;
  return t;
}

TEST(ContinuationPlan, ValidateNeedsTheStartLandingsTfAtTheStart) {
  ContinuationPlan plan;
  ContinuationPath path;
  path.start = {0.0, 29.0};
  path.start_kind = ContinuationStartKind::kGivenLanding;
  Trajectory landing = LandingSpanning(24.5);
  landing.tf_index = 240;  // 24 s, not the start's 29 s
  path.start_landing = landing;
  plan.paths.push_back(path);
  std::string error;
  EXPECT_FALSE(plan.Validate(&error));
  EXPECT_NE(error.find("path 0: the start_landing needs a grid (dt > 0, N >= 1 arcs, N + 1 states) "
                       "with its t_f node at the start's t_f = 29 s"),
            std::string::npos)
      << error;
  plan.paths[0].start.tf = 24.0;
  EXPECT_TRUE(plan.Validate(&error)) << error;
  plan.paths[0].start_landing->tf_index = 0;  // no t_f node
  EXPECT_FALSE(plan.Validate(&error));
}

TEST(FitLandingToWind, SetsTheTfOfTheLandingsWindAndRefusesWhatDoesNotFit) {
  Scenario s;  // t_f 24 s calm, T_p 0.5 s, 10 s of t_f per m/s of headwind
  s.wind_us = -1.0;
  s.tf = 34.0;
  std::string error;
  Trajectory calm = LandingSpanning(24.5);
  ASSERT_TRUE(FitLandingToWind(s, 0.0, &calm, &error)) << error;
  EXPECT_EQ(calm.tf_index, 240);
  Trajectory half = LandingSpanning(29.5);
  ASSERT_TRUE(FitLandingToWind(s, -0.5, &half, &error)) << error;
  EXPECT_EQ(half.tf_index, 290);
  Trajectory stronger = LandingSpanning(44.5);
  ASSERT_TRUE(FitLandingToWind(s, -2.0, &stronger, &error)) << error;
  EXPECT_EQ(stronger.tf_index, 440);

  Trajectory mislabelled = LandingSpanning(29.5);
  EXPECT_FALSE(FitLandingToWind(s, 0.0, &mislabelled, &error));
  EXPECT_EQ(error, "the landing spans 29.5 s; at 0 m/s it should span t_f + T_p = 24.5 s");
  EXPECT_EQ(mislabelled.tf_index, 295);  // untouched
  EXPECT_FALSE(FitLandingToWind(s, 0.5, &calm, &error));
  EXPECT_NE(error.find("must be headwinds or calm"), std::string::npos) << error;
  EXPECT_FALSE(FitLandingToWind(s, -1.0, &calm, &error));
  EXPECT_NE(error.find("a warm start"), std::string::npos) << error;
  EXPECT_FALSE(FitLandingToWind(s, std::nan(""), &calm, &error));
}

// The default plans, as data: what a -1 and a -6 m/s scenario get.
TEST(ContinuationPlan, DefaultHeadwindPlans) {
  Scenario s;
  s.tf = 24.0;
  s.dt = 0.1;
  EXPECT_TRUE(DefaultHeadwindPlan(s).paths.empty());  // calm: nothing stretched
  s.wind_us = -1.0;
  s.tf = 34.0;
  const ContinuationPlan weak = DefaultHeadwindPlan(s);
  ASSERT_EQ(weak.paths.size(), 4u);
  EXPECT_TRUE(weak.Validate());
  // From half the anchor's wind on, the anchor's landing first, then the t_f leg at the wind.
  EXPECT_EQ(
      weak.paths[0].Describe(),
      "from the direct solve at u_s = -2, t_f = 24; t_f to 44 (step 2, regrowing); u_s to -2.5 "
      "(step 0.5); u_s to -2 (step 0.5); u_s to -1 (step 0.5, t_f -10 s per m/s, "
      "L retries)");
  EXPECT_EQ(weak.paths[1].Describe(),
            "from the direct solve at u_s = -1, t_f = 24; t_f to 34 (step 2, regrowing)");
  EXPECT_EQ(weak.paths[2].Describe(),
            "from the guess at u_s = -0.5, t_f = 29; u_s to -1 (step 0.125, t_f -10 s per m/s, "
            "L retries)");
  EXPECT_EQ(weak.paths[3].Describe(),
            "from the guess at u_s = 0, t_f = 24; u_s to -1 (step 0.25, t_f -10 s per m/s, "
            "L retries)");
  EXPECT_TRUE(weak.end_round_trip.empty());  // only past the anchor
  s.wind_us = -0.5;
  s.tf = 29.0;
  const ContinuationPlan weaker = DefaultHeadwindPlan(s);
  ASSERT_EQ(weaker.paths.size(), 4u);
  EXPECT_EQ(weaker.paths[0].Describe(),
            "from the direct solve at u_s = -0.5, t_f = 24; t_f to 29 (step 2, regrowing)");
  s.wind_us = -2.0;
  s.tf = 44.0;
  EXPECT_EQ(DefaultHeadwindPlan(s).paths.size(), 3u);  // at the anchor
  EXPECT_TRUE(DefaultHeadwindPlan(s).end_round_trip.empty());
  s.wind_us = -6.0;
  s.tf = 84.0;
  const ContinuationPlan strong = DefaultHeadwindPlan(s);
  ASSERT_EQ(strong.paths.size(), 3u);
  EXPECT_TRUE(strong.Validate());
  // L steps: each 0.5 m/s of wind at a fixed t_f, then t_f over to the new wind's.
  EXPECT_EQ(strong.paths[0].Describe(),
            "from the direct solve at u_s = -2, t_f = 24; t_f to 44 (step 2, regrowing); "
            "u_s to -2.5 (step 0.5); t_f to 49 (step 1 up to 8); u_s to -3 (step 0.5); "
            "t_f to 54 (step 1 up to 8); u_s to -3.5 (step 0.5); t_f to 59 (step 1 up to 8); "
            "u_s to -4 (step 0.5); t_f to 64 (step 1 up to 8); u_s to -4.5 (step 0.5); "
            "t_f to 69 (step 1 up to 8); u_s to -5 (step 0.5); t_f to 74 (step 1 up to 8); "
            "u_s to -5.5 (step 0.5); t_f to 79 (step 1 up to 8); u_s to -6 (step 0.5); "
            "t_f to 84 (step 1 up to 8)");
  EXPECT_EQ(strong.end_excursion_wind, 0.5);
  // The round trip: 1 m/s stronger by L steps, back over the wind with t_f following.
  EXPECT_NE(strong.Describe().find(
                " | then out and back; u_s to -6.5 (step 0.5); t_f to 89 (step 1 up to 8); "
                "u_s to -7 (step 0.5); t_f to 94 (step 1 up to 8); u_s to -6 (step 0.5, t_f -10 "
                "s per m/s, L retries)"),
            std::string::npos)
      << strong.Describe();
  EXPECT_NEAR(strong.paths[1].End().tf, 84.0, 1e-9);
  EXPECT_NEAR(strong.paths[2].End().tf, 84.0, 1e-9);
}

}  // namespace
}  // namespace perchland
