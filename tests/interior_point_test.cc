// The interior point on the landing OCP: line search and corrections (ocp/interior_point.h).
#include "perchland/ocp/interior_point.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;
using test::ReintegratedViolation;

// The direct solve of a -2 m/s landing (t_f 44 s) from the linear guess with `o`: far from
// feasibility, where most steps backtrack.
InteriorPointSummary SolveMinusTwoFromTheGuess(const InteriorPointOptions& o) {
  const Scenario s = WithSteadyWind(Nominal(), -2.0);
  const TrimResult trim = ComputeTrim(Aerosonde(), s.airspeed0, s.SteadyWind());
  const ShootingTranscription ocp = BuildLandingOcp(Aerosonde(), s, TrimmedStart(s, trim));
  Trajectory t = LinearInitialGuess(ocp, s, trim);
  Multipliers m;
  return SolveInteriorPoint(ocp, o, &t, &m);
}

TEST(InteriorPoint, InterpolatedBacktrackingNeedsFewerTrialPoints) {
  // 300 iterations, Gauss-Newton steps.
  InteriorPointOptions o;
  o.log_progress = false;
  o.max_iterations = 300;
  auto solve = [&](InteriorPointOptions::Backtracking b) {
    InteriorPointOptions ob = o;
    ob.backtracking = b;
    return SolveMinusTwoFromTheGuess(ob);
  };
  const InteriorPointSummary halving = solve(InteriorPointOptions::Backtracking::kHalving);
  const InteriorPointSummary interpolated =
      solve(InteriorPointOptions::Backtracking::kInterpolation);
  const double per_halving = static_cast<double>(halving.trial_points) / halving.iterations;
  const double per_interpolated =
      static_cast<double>(interpolated.trial_points) / interpolated.iterations;
  EXPECT_GT(per_halving, 2.0) << "the steps do not backtrack: no test";
  EXPECT_LT(per_interpolated, 0.8 * per_halving);
  std::printf("trials per iteration: halving %.2f, interpolation %.2f\n", per_halving,
              per_interpolated);
}

TEST(InteriorPoint, GaussNewtonStepsFarFromFeasibilitySkipCorrectionsBelowTheirLimit) {
  // The same direct solve, Gauss-Newton throughout, 150 iterations: far from feasibility the
  // full steps are often rejected. With second_order_correction_infeasibility = 0 (the
  // continuation's steps) no correction is tried in them: with the corrections on or off the
  // solve must be the same, trial for trial; with the default (always) they are tried.
  InteriorPointOptions o;
  o.log_progress = false;
  o.max_iterations = 150;
  o.exact_hessian_after_error = -1.0;
  auto solve = [&](bool corrections, double below = 0.0) {
    InteriorPointOptions oc = o;
    oc.second_order_corrections = corrections;
    oc.second_order_correction_infeasibility = below;
    return SolveMinusTwoFromTheGuess(oc);
  };
  const InteriorPointSummary on = solve(true), off = solve(false);
  EXPECT_GT(on.trial_points, on.iterations + 20) << "the steps do not backtrack: no test";
  EXPECT_EQ(on.trial_points, off.trial_points);
  EXPECT_EQ(on.objective, off.objective);
  EXPECT_EQ(on.second_order_corrections, 0);
  const InteriorPointSummary always =
      solve(true, InteriorPointOptions().second_order_correction_infeasibility);
  EXPECT_GT(always.trial_points, on.trial_points) << "no correction was tried by default";
}

// A start of the wide region nearer the net, (-265, -200) m, that the IPOPT anchor lands from
// the linear guess: the direct solve stalls at infeasibility 0.2 with every step cut to
// nothing (the l1 merit), for any budget; with the restoration phase it leaves that place and
// lands, a landing the re-integration confirms.
TEST(InteriorPoint, RestorationPhaseLandsAStartTheMeritPins) {
  Scenario s = Nominal();
  s.x0 = -265.0;
  s.z0 = -200.0;
  const TrimResult trim = ComputeTrim(Aerosonde(), s.airspeed0, s.SteadyWind());
  const ShootingTranscription ocp = BuildLandingOcp(Aerosonde(), s, TrimmedStart(s, trim));
  auto solve = [&](int restoration_after, Trajectory* t) {
    InteriorPointOptions o;
    o.log_progress = false;
    o.restoration_after = restoration_after;
    *t = LinearInitialGuess(ocp, s, trim);
    Multipliers m;
    return SolveInteriorPoint(ocp, o, t, &m);
  };
  Trajectory off_t, on_t;
  const InteriorPointSummary off = solve(0, &off_t);
  EXPECT_FALSE(off.converged) << "the start lands without a restoration: no test";
  EXPECT_EQ(off.restorations, 0);
  const InteriorPointSummary on = solve(50, &on_t);
  ASSERT_TRUE(on.converged) << on.BriefReport();
  EXPECT_GE(on.restorations, 1);
  EXPECT_GT(on.restoration_seconds, 0.0);
  double gap = 0.0;
  EXPECT_LE(ReintegratedViolation(s, on_t, &gap, 10), 1e-6);  // one-second windows
  EXPECT_LE(gap, 1e-6);
  InteriorPointOptions bad;
  bad.restoration_after = -1;
  EXPECT_FALSE(bad.Validate());
}

}  // namespace
}  // namespace perchland
