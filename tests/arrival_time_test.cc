// A free arrival time (generation/arrival_time.h): the search on model functions of t_f, and
// GenerateLanding with Scenario::tf_range against fixed-t_f landings.
#include "perchland/generation/arrival_time.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "perchland/generation/generation.h"
#include "perchland/generation/replan.h"
#include "perchland/generation/verification.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;

GenerationOptions Quiet() {
  GenerationOptions o;
  o.log_progress = false;
  return o;
}

// A model J*(t_f): lands (kConverged) inside `window` with J = 100 + 50 (t - best)^2, else
// infeasible with an infeasibility that grows with the distance from the window. Records
// every t_f solved.
struct ModelProblem {
  ModelProblem(Interval w, double b) : window(w), best(b) {}
  Interval window;
  double best = 0.0;
  std::vector<double> solved;
  int certified = 0;
  GenerationResult operator()(double tf, FixedArrivalStart how, const GenerationResult* warm) {
    solved.push_back(tf);
    if (how == FixedArrivalStart::kWarm) {
      EXPECT_NE(warm, nullptr);
    }
    if (how == FixedArrivalStart::kCertify) ++certified;
    GenerationResult r;
    const double d = std::max(window.lo - tf, tf - window.hi);
    if (d <= 1e-9) {
      r.status = GenerationStatus::kConverged;
      r.objective = 100.0 + 50.0 * (tf - best) * (tf - best);
    } else {
      r.status = GenerationStatus::kInfeasible;
      r.objective = 1e4;
      r.verification.max_violation = 0.01 * d;
      if (how == FixedArrivalStart::kCertify) {
        InfeasibilityReport rep;
        rep.violation = 0.001 * d;
        r.infeasibility = rep;
      }
    }
    return r;
  }
};

GenerationResult Search(ModelProblem* p, const Interval& range, double start, bool later,
                        const ArrivalTimeOptions& options = ArrivalTimeOptions()) {
  auto solve = [p](double tf, FixedArrivalStart how, const GenerationResult* warm) {
    return (*p)(tf, how, warm);
  };
  return SearchArrivalTime(range, 0.1, start, later, solve, options);
}

TEST(ArrivalTimeSearch, FindsTheGridMinimumOfASmoothJ) {
  ModelProblem p{{20.0, 35.0}, 26.33};
  const GenerationResult r = Search(&p, {15.0, 90.0}, 24.0, true);
  ASSERT_TRUE(r.Feasible());
  ASSERT_TRUE(r.arrival_time.has_value());
  EXPECT_NEAR(r.arrival_time->tf, 26.3, 1e-9);
  EXPECT_EQ(r.arrival_time->samples.size(), p.solved.size());
  EXPECT_FALSE(r.arrival_time->infeasible_over_range);
  EXPECT_LT(p.solved.size(), 25u);
  for (double t : p.solved) {
    EXPECT_GE(t, 15.0 - 1e-9);
    EXPECT_LE(t, 90.0 + 1e-9);
    EXPECT_NEAR(t / 0.1, std::round(t / 0.1), 1e-6) << t << " is not on the grid";
  }
}

TEST(ArrivalTimeSearch, AReplansSearchStepsOneArc) {
  // At its optimum a re-plan's search solves the start and one arc either side; 0.7 s away it
  // walks there one arc at a time, never solving a t_f twice: the start, the seven arcs and
  // one past, fewer solves than the landing's 2 s steps; grown steps (`grow`) find it too.
  const ArrivalTimeOptions replan = ArrivalTimeOptions::ForReplan();
  ModelProblem at{{10.0, 40.0}, 24.0};
  GenerationResult r = Search(&at, {15.0, 90.0}, 24.0, true, replan);
  ASSERT_TRUE(r.Feasible());
  EXPECT_NEAR(r.arrival_time->tf, 24.0, 1e-9);
  EXPECT_EQ(at.solved.size(), 3u);
  ModelProblem away{{10.0, 40.0}, 24.7};
  r = Search(&away, {15.0, 90.0}, 24.0, true, replan);
  EXPECT_NEAR(r.arrival_time->tf, 24.7, 1e-9);
  std::vector<double> sorted = away.solved;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end(),
                               [](double a, double b) { return std::abs(a - b) < 1e-9; }),
            sorted.end())
      << "a t_f solved twice";
  EXPECT_EQ(away.solved.size(), 9u);
  for (double t : away.solved) EXPECT_LE(t, 24.8 + 1e-9) << "stepped past the optimum to " << t;
  ArrivalTimeOptions grown = replan;
  grown.grow = 2.0;
  ModelProblem doubling{{10.0, 40.0}, 24.7};
  r = Search(&doubling, {15.0, 90.0}, 24.0, true, grown);
  EXPECT_NEAR(r.arrival_time->tf, 24.7, 1e-9);
  ModelProblem wide{{10.0, 40.0}, 24.7};
  Search(&wide, {15.0, 90.0}, 24.0, true);
  EXPECT_LT(away.solved.size(), wide.solved.size());
  ArrivalTimeOptions bad = replan;
  bad.grow = 0.5;
  EXPECT_FALSE(bad.Validate());
}

// A search with grown steps that takes J* as unimodal: with the optimum one arc from the
// start it solves the start, the optimum, two arcs past it and one arc past it, not the t_f
// beyond the start (higher than the optimum) that the grown step back would reach.
TEST(ArrivalTimeSearch, AUnimodalSearchDoesNotStepBackPastAHigherLanding) {
  ArrivalTimeOptions replan = ArrivalTimeOptions::ForReplan();
  ASSERT_TRUE(replan.assume_unimodal);
  replan.grow = 2.0;
  ModelProblem p{{10.0, 40.0}, 24.1};
  GenerationResult r = Search(&p, {15.0, 90.0}, 24.0, true, replan);
  EXPECT_NEAR(r.arrival_time->tf, 24.1, 1e-9);
  ASSERT_EQ(p.solved.size(), 4u);
  for (double t : p.solved) EXPECT_GT(t, 24.0 - 1e-9) << "stepped back past 24.0 s to " << t;
  replan.assume_unimodal = false;
  ModelProblem q{{10.0, 40.0}, 24.1};
  r = Search(&q, {15.0, 90.0}, 24.0, true, replan);
  EXPECT_NEAR(r.arrival_time->tf, 24.1, 1e-9);
  EXPECT_EQ(q.solved.size(), 5u);
}

// A step that stops at its cap lands a lower J that is no KKT point (kFeasible); a re-plan's
// search solves its best on to a KKT point at the end (ArrivalTimeOptions::polish), and keeps
// the converged landing.
TEST(ArrivalTimeSearch, PolishesABestThatIsNoKktPoint) {
  ModelProblem p{{10.0, 40.0}, 24.1};
  int polished = 0;
  auto solve = [&](double tf, FixedArrivalStart how, const GenerationResult* warm) {
    GenerationResult r =
        p(tf, how == FixedArrivalStart::kPolish ? FixedArrivalStart::kWarm : how, warm);
    if (how == FixedArrivalStart::kWarm) {
      r.status = GenerationStatus::kFeasible;  // stopped at its cap: J a little above J*
      r.objective += 0.1;
    }
    if (how == FixedArrivalStart::kPolish) {
      ++polished;
      EXPECT_NE(warm, nullptr);
      EXPECT_NEAR(tf, 24.1, 1e-9);  // the best t_f
    }
    return r;
  };
  ArrivalTimeOptions o = ArrivalTimeOptions::ForReplan();
  ASSERT_TRUE(o.polish);
  GenerationResult r = SearchArrivalTime({15.0, 90.0}, 0.1, 24.0, true, solve, o);
  EXPECT_EQ(polished, 1);
  EXPECT_EQ(r.status, GenerationStatus::kConverged);
  EXPECT_NEAR(r.arrival_time->tf, 24.1, 1e-9);
  EXPECT_NEAR(r.objective, 100.0, 1e-9);
  o.polish = false;
  polished = 0;
  r = SearchArrivalTime({15.0, 90.0}, 0.1, 24.0, true, solve, o);
  EXPECT_EQ(polished, 0);
  EXPECT_EQ(r.status, GenerationStatus::kFeasible);
}

TEST(ArrivalTimeSearch, KeepsToTheInterval) {
  ModelProblem p{{20.0, 35.0}, 26.33};
  const GenerationResult r = Search(&p, {22.0, 25.0}, 24.0, true);
  ASSERT_TRUE(r.Feasible());
  EXPECT_NEAR(r.arrival_time->tf, 25.0, 1e-9);  // the optimum at 26.3 lies outside
  for (double t : p.solved) EXPECT_LE(t, 25.0 + 1e-9);
}

// A window of 0.3 s between two probes is found by the halving around the least infeasible.
TEST(ArrivalTimeSearch, FindsANarrowWindowAwayFromTheStart) {
  ModelProblem p{{22.7, 23.0}, 22.9};
  const GenerationResult r = Search(&p, {15.0, 90.0}, 24.0, false);
  ASSERT_TRUE(r.Feasible()) << r.reason;
  EXPECT_NEAR(r.arrival_time->tf, 22.9, 1e-9);
  EXPECT_EQ(p.certified, 0);
}

TEST(ArrivalTimeSearch, InfeasibleOverTheWholeIntervalListsEveryProbe) {
  ModelProblem p{{200.0, 201.0}, 200.0};  // nothing lands in [15, 90]
  const GenerationResult r = Search(&p, {15.0, 90.0}, 24.0, false);
  EXPECT_EQ(r.status, GenerationStatus::kInfeasible);
  ASSERT_TRUE(r.arrival_time.has_value());
  EXPECT_TRUE(r.arrival_time->infeasible_over_range);
  EXPECT_EQ(r.arrival_time->tf, 0.0);
  // Every probe of the 2.5 s grid across the interval certified, each > 0.
  std::set<long> certified;
  for (const ArrivalTimeSample& s : r.arrival_time->samples) {
    EXPECT_GT(s.infeasibility, 0.0);
    if (s.certified) certified.insert(std::lround(s.tf * 10));
  }
  EXPECT_EQ(p.certified, 30);  // 24 s and 29 probes, 16.5 ... 89 s
  EXPECT_EQ(certified.size(), 30u);
  EXPECT_TRUE(certified.count(165) && certified.count(890));
  EXPECT_NE(r.reason.find("infeasible at every probe"), std::string::npos) << r.reason;
}

TEST(ArrivalTimeSearch, StopsAtTheDeadline) {
  ModelProblem p{{200.0, 201.0}, 200.0};
  auto solve = [&p](double tf, FixedArrivalStart how, const GenerationResult* warm) {
    return p(tf, how, warm);
  };
  const GenerationResult r =
      SearchArrivalTime({15.0, 90.0}, 0.1, 24.0, false, solve, ArrivalTimeOptions(),
                        std::chrono::steady_clock::now());
  EXPECT_EQ(p.solved.size(), 1u);  // the first t_f only
  EXPECT_TRUE(r.arrival_time->time_limit_reached);
  EXPECT_FALSE(r.arrival_time->infeasible_over_range);
}

// The free optimum on a small case is at most the best of a sweep of fixed t_f across the
// interval, each from the linear guess.
TEST(FreeArrivalTime, AtMostTheBestOfAFixedSweep) {
  Scenario s = WithSteadyWind(Nominal(), -2.0, false);
  s.tf_range = Interval{25.0, 28.0};
  s.tf = 25.0;
  const GenerationResult free = GenerateLanding(Aerosonde(), s, Quiet());
  ASSERT_EQ(free.status, GenerationStatus::kConverged) << free.reason;
  ASSERT_TRUE(free.arrival_time.has_value());
  const double tf = free.arrival_time->tf;
  EXPECT_NEAR(free.trajectory.tf_index * free.trajectory.dt, tf, 1e-9);
  EXPECT_GE(tf, 25.0 - 1e-9);
  EXPECT_LE(tf, 28.0 + 1e-9);
  double best = kInf;
  for (double t = 25.0; t <= 28.0 + 1e-9; t += 0.5) {
    const GenerationResult fixed = GenerateLanding(Aerosonde(), s.WithArrivalTime(t), Quiet());
    if (fixed.Feasible()) best = std::min(best, fixed.objective);
  }
  ASSERT_TRUE(std::isfinite(best));
  EXPECT_LE(free.objective, best + 1e-6);
  // Verified independently at its own t_f.
  const VerificationReport v = VerifyLanding(Aerosonde(), s.WithArrivalTime(tf),
                                             free.trajectory.StateAt(0), free.trajectory);
  EXPECT_TRUE(v.Passed(1e-6)) << v.worst_constraint;
}

// In calm air the paper's t_f = 24 s is a local minimum on the grid: the free landing is the
// fixed one, J = 908.61.
TEST(FreeArrivalTime, NominalKeepsTwentyFourSeconds) {
  Scenario s = Nominal();
  s.tf_range = Interval{15.0, 90.0};
  const GenerationResult r = GenerateLanding(Aerosonde(), s, Quiet());
  ASSERT_EQ(r.status, GenerationStatus::kConverged) << r.reason;
  EXPECT_NEAR(r.arrival_time->tf, 24.0, 1e-9);
  EXPECT_NEAR(r.objective, 908.61, 0.01);
}

TEST(FreeArrivalTime, BadIntervalIsInvalidInput) {
  Scenario s = Nominal();
  s.tf_range = Interval{30.0, 20.0};
  GenerationResult r = GenerateLanding(Aerosonde(), s, Quiet());
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("timing.tf"), std::string::npos) << r.reason;
  s.tf_range = Interval{15.0, kInf};
  r = GenerateLanding(Aerosonde(), s, Quiet());
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("timing.tf (upper end)"), std::string::npos) << r.reason;
  s.tf_range = Interval{0.05, 0.09};
  EXPECT_FALSE(ValidateScenario(s).empty());
  GenerationOptions o = Quiet();
  o.arrival_time.first_step = -1.0;
  s.tf_range = Interval{15.0, 90.0};
  r = GenerateLanding(Aerosonde(), s, o);
  EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
  EXPECT_NE(r.reason.find("first_step"), std::string::npos) << r.reason;
}

// A re-plan with a free t_f in a wind 0.5 m/s stronger than planned: the arrival time moves,
// the interval moved by the time flown, and the landing verifies from the state flown.
TEST(FreeArrivalTime, ReplanInAStrongerHeadwindMovesTheArrival) {
  Scenario s = Nominal();
  s.tf_range = Interval{15.0, 90.0};
  const GenerationResult plan = GenerateLanding(Aerosonde(), s, Quiet());
  ASSERT_TRUE(plan.Feasible()) << plan.reason;
  const int k = 50;
  ReplanStart start;
  start.now = k * s.dt;
  start.state = plan.trajectory.StateAt(k);
  start.input = plan.trajectory.InputAt(k);
  start.wind = Wind{-0.5, 0.0, 0.0, 0.0};
  const Scenario rest =
      ReplanScenario(s, plan.trajectory.tf_index, start, ReplanOptions().arrival_per_wind);
  ASSERT_TRUE(rest.tf_range.has_value());
  // The search starts at the plan's t_f left (19 s) moved 1 s per m/s of headwind gained for
  // the whole landing, times the part left (19 of 24 s): 0.4 s, on the grid.
  EXPECT_NEAR(rest.tf, 19.4, 1e-9);
  EXPECT_NEAR(rest.tf_range->lo, 10.0, 1e-9);
  EXPECT_NEAR(rest.tf_range->hi, 85.0, 1e-9);
  ReplanOptions o;
  o.generation.log_progress = false;
  const GenerationResult r = Replan(Aerosonde(), s, start, plan, o);
  ASSERT_TRUE(r.Feasible()) << r.reason;
  ASSERT_TRUE(r.arrival_time.has_value());
  EXPECT_GE(r.arrival_time->tf, 10.0);
  EXPECT_LE(r.arrival_time->tf, 85.0);
  EXPECT_EQ(r.trajectory.StateAt(0), start.state);
  EXPECT_NEAR(r.arrival_time->samples.front().tf, rest.tf, 1e-9);
  // The first solve is the warm start from the plan stretched onto the moved t_f (it was
  // silently a cold start when the plan's rest did not span the moved horizon).
  EXPECT_EQ(r.arrival_time->samples.front().found_by, GenerationStage::kWarmStart);
  EXPECT_LE(r.verification.max_window_reintegration_error, 1e-6);
}

// A re-plan at t = 2 s with a tailwind of 0.5 m/s gained: warm from the plan the landing costs
// far more than the plan's rest (another basin is better in that wind), and the direct solve
// from the linear guess beside it finds the lower landing (GenerationOptions::
// solve_from_guess_above_warm_cost, ReplanOptions' default 10 %).
TEST(FreeArrivalTime, ReplanInAGainedTailwindAlsoSolvesFromTheGuess) {
  Scenario s = Nominal();
  s.tf_range = Interval{15.0, 90.0};
  const GenerationResult plan = GenerateLanding(Aerosonde(), s, Quiet());
  ASSERT_TRUE(plan.Feasible()) << plan.reason;
  ReplanStart start;
  start.now = 2.0;
  start.state = plan.trajectory.StateAt(20);
  start.input = plan.trajectory.InputAt(20);
  start.wind = Wind{0.5, 0.0, 0.0, 0.0};
  ReplanOptions o;
  o.generation.log_progress = false;
  ReplanOptions warm_only = o;
  warm_only.generation.solve_from_guess_above_warm_cost = std::numeric_limits<double>::infinity();
  const GenerationResult both = Replan(Aerosonde(), s, start, plan, o);
  const GenerationResult warm = Replan(Aerosonde(), s, start, plan, warm_only);
  ASSERT_TRUE(both.Feasible()) << both.reason;
  ASSERT_TRUE(warm.Feasible()) << warm.reason;
  // The first solve's stages: the warm start from the plan, then the direct solve beside it.
  ASSERT_FALSE(both.arrival_time->samples.empty());
  EXPECT_EQ(both.arrival_time->samples.front().found_by, GenerationStage::kColdStart);
  EXPECT_EQ(warm.arrival_time->samples.front().found_by, GenerationStage::kWarmStart);
  EXPECT_LT(both.objective, 0.95 * warm.objective)
      << "with the solve from the guess " << both.objective << ", warm only " << warm.objective;
  EXPECT_LE(both.verification.max_window_reintegration_error, 1e-6);
}

// A headwind's landing at the stall is open-loop unstable: flown from x_0 over the whole
// horizon its inputs drift by metres from round-off alone, while re-integrated a second at a
// time they reproduce the landing; the verification tests the bounds on the latter.
TEST(Verification, WindowsKeepAnUnstableLandingVerifiable) {
  const Scenario s = WithSteadyWind(Nominal(), -6.0, false).WithArrivalTime(31.0);
  const GenerationResult r = GenerateLanding(Aerosonde(), s, Quiet());
  ASSERT_EQ(r.status, GenerationStatus::kConverged) << r.reason;
  EXPECT_GT(r.verification.max_reintegration_error, 1.0);
  EXPECT_LT(r.verification.max_window_reintegration_error, 1e-6);
  EXPECT_LT(r.verification.max_defect, 1e-9);
}

}  // namespace
}  // namespace perchland
