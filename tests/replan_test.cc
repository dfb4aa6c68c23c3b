// Re-planning in flight (generation/replan.h) and the NMPC's hand-over to the new plan.
#include "perchland/generation/replan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "perchland/generation/verification.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/nmpc.h"
#include "perchland/tracking/requirements.h"

namespace perchland {
namespace {

AircraftParams Aerosonde() { return LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml"); }
Scenario Nominal() { return LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml"); }

GenerationOptions QuietGeneration() {
  GenerationOptions o;
  o.log_progress = false;
  return o;
}
ReplanOptions Quiet() {
  ReplanOptions o;
  o.generation.log_progress = false;
  return o;
}

const GenerationResult& NominalLanding() {
  static const GenerationResult* r =
      new GenerationResult(GenerateLanding(Aerosonde(), Nominal(), QuietGeneration()));
  return *r;
}

// The plan's state at node k, moved off it (0.6 m lower, 0.4 m/s slower): a gust's doing.
ReplanStart PerturbedStart(int k, double wind_us = 0.0) {
  const GenerationResult& plan = NominalLanding();
  ReplanStart start;
  start.now = k * plan.trajectory.dt;
  start.state = plan.trajectory.StateAt(k);
  start.state[kZ] += 0.6;
  start.state[kU] -= 0.4;
  start.input = plan.trajectory.InputAt(k);
  start.wind = Wind{wind_us, 0.0, 0.0, 0.0};
  return start;
}

// The re-plan starts at the state and input given, arrives at the same time, and its inputs,
// re-integrated independently from that state, meet every bound of the rest of the landing.
TEST(Replan, FromAPerturbedStateLandsAndVerifiesByReintegration) {
  ASSERT_TRUE(NominalLanding().Feasible()) << NominalLanding().reason;
  const Scenario s = Nominal();
  for (int k : {20, 50, 100, 150}) {
    const ReplanStart start = PerturbedStart(k);
    const GenerationResult r = Replan(Aerosonde(), s, start, NominalLanding(), Quiet());
    ASSERT_EQ(r.status, GenerationStatus::kConverged) << "k = " << k << ": " << r.reason;
    EXPECT_EQ(r.trajectory.StateAt(0), start.state);
    EXPECT_EQ(r.trajectory.InputAt(0), start.input);
    EXPECT_EQ(r.trajectory.tf_index, NominalLanding().trajectory.tf_index - k);
    // The first solve is the primal-dual warm start from the plan's remaining part.
    ASSERT_FALSE(r.stages.empty());
    EXPECT_EQ(r.stages.front().stage, GenerationStage::kWarmStart) << "k = " << k;
    const Scenario rest = ReplanScenario(s, NominalLanding().trajectory.tf_index, start);
    // The recovery's held states, as Replan computes them: the plan's inputs from the state.
    std::vector<State> held;
    State x = start.state;
    for (int j = 0; j < 10; ++j) {
      x = Rk4Step<double>(Aerosonde(), x, NominalLanding().trajectory.InputAt(k + j),
                          rest.SteadyWind(), rest.dt);
      held.push_back(x);
    }
    const VerificationReport v = VerifyLanding(Aerosonde(), rest, start.state, r.trajectory, held);
    EXPECT_TRUE(v.Passed(1e-6)) << "k = " << k << ": max defect " << v.max_defect
                                << ", max violation " << v.max_violation << " ("
                                << v.worst_constraint << ")";
    EXPECT_LE(v.max_reintegration_error, 1e-6);
  }
}

// A wind forecast off by a quarter or half a metre per second, re-planned in flight. A
// tailwind of +0.5 m/s has no landing at the kept arrival time (a free t_f would be needed):
// the re-plan says so with the reason.
TEST(Replan, ToAChangedWindLands) {
  for (double us : {-0.5, -0.25, 0.25}) {
    const GenerationResult r =
        Replan(Aerosonde(), Nominal(), PerturbedStart(50, us), NominalLanding(), Quiet());
    EXPECT_TRUE(r.Feasible()) << "u_s = " << us << ": " << r.reason;
  }
  const GenerationResult tail =
      Replan(Aerosonde(), Nominal(), PerturbedStart(50, 0.5), NominalLanding(), Quiet());
  EXPECT_EQ(tail.status, GenerationStatus::kInfeasible);
  EXPECT_NE(tail.reason.find("no feasible landing"), std::string::npos) << tail.reason;
}

TEST(Replan, RefusesBadInputNamingIt) {
  auto reason = [](const ReplanStart& start) {
    const GenerationResult r = Replan(Aerosonde(), Nominal(), start, NominalLanding(), Quiet());
    EXPECT_EQ(r.status, GenerationStatus::kInvalidInput);
    return r.reason;
  };
  ReplanStart nan = PerturbedStart(50);
  nan.state[kW] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(reason(nan).find("must be finite"), std::string::npos) << reason(nan);
  ReplanStart late = PerturbedStart(50);
  late.now = 30.0;
  EXPECT_NE(reason(late).find("not before the plan's t_f"), std::string::npos) << reason(late);
  ReplanStart off_grid = PerturbedStart(50);
  off_grid.now = 5.03;
  EXPECT_NE(reason(off_grid).find("not on the plan's grid"), std::string::npos);
  ReplanStart past = PerturbedStart(50);
  past.state[kX] = Nominal().net_x + 1.0;
  EXPECT_NE(reason(past).find("not before the net"), std::string::npos) << reason(past);
}

// The NMPC flies the plan, a re-plan from where it is at t = 5 s takes over, and the loop
// lands: the input at the hand-over moves no more than the loop's inputs move from step to
// step anyway.
TEST(NmpcTracker, TakesAReplanInFlightWithoutAnInputJump) {
  const AircraftParams a = Aerosonde();
  const Scenario s = Nominal();
  const GenerationResult& plan = NominalLanding();
  NmpcOptions o;
  o.time_budget = std::numeric_limits<double>::infinity();
  NmpcTracker tracker(a, s, plan.trajectory, o);
  // The plant flies in a steady gust the plan and the NMPC were not told of.
  const Wind plant_wind = s.WindWithGust(-0.3, 0.1);
  const int handover = 50;
  State x = plan.trajectory.StateAt(0);
  Input last = plan.trajectory.InputAt(0);
  double largest_step = 0.0, jump = 0.0;
  for (int k = 0; k < plan.trajectory.tf_index; ++k) {
    if (k == handover) {
      ReplanStart start;
      start.now = k * s.dt;
      start.state = x;
      start.input = last;
      start.wind = s.SteadyWind();
      const GenerationResult r = Replan(a, s, start, plan, Quiet());
      ASSERT_TRUE(r.Feasible()) << r.reason;
      tracker.SetReference(r.trajectory, k);
    }
    const NmpcStepReport rep = tracker.Step(k, x);
    ASSERT_NE(rep.status(), NmpcStepStatus::kFallback) << "step " << k;
    const double change = (rep.input - last).cwiseAbs().maxCoeff();
    if (k == handover) jump = change;
    if (k > 0 && k != handover) largest_step = std::max(largest_step, change);
    last = rep.input;
    x = Rk4Step<double>(a, x, rep.input, plant_wind, s.dt);
  }
  EXPECT_LE(jump, largest_step) << "input change at the hand-over " << jump;
  const RequirementsResult met = CheckRequirements(s, x, s.SteadyWind());
  EXPECT_TRUE(met.met) << met.failed;
}

TEST(NmpcTracker, SetReferenceRefusesAnotherGrid) {
  NmpcTracker tracker(Aerosonde(), Nominal(), NominalLanding().trajectory);
  Trajectory coarse = NominalLanding().trajectory;
  coarse.dt = 0.2;
  EXPECT_THROW(tracker.SetReference(coarse, 10), std::invalid_argument);
  EXPECT_THROW(tracker.SetReference(NominalLanding().trajectory, -1), std::invalid_argument);
}

}  // namespace
}  // namespace perchland
