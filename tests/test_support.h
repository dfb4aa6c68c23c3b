// Shared by the tests of the generator and the studies: the bundled aircraft and scenario, the
// nominal landing, and an independent re-integration check.
#ifndef PERCHLAND_TESTS_TEST_SUPPORT_H_
#define PERCHLAND_TESTS_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/simulation.h"

namespace perchland {
namespace test {

inline AircraftParams Aerosonde() {
  return LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
}
inline Scenario Nominal() { return LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml"); }

// The nominal landing of the default options, solved once per test binary.
inline const GenerationResult& NominalResult() {
  static const GenerationResult* r = [] {
    GenerationOptions o;
    o.log_progress = false;
    return new GenerationResult(GenerateLanding(Aerosonde(), Nominal(), o));
  }();
  return *r;
}

// The test's own check, sharing nothing with the solver or verification.cc: integrate the
// returned inputs from the trimmed start with RK4 and test every bound of docs/method.md,
// "Generation OCP", on every node. Returns the largest violation; *max_gap gets the largest
// distance between the returned and the re-integrated states. With `window` > 0 the
// integration restarts from the returned state every `window` arcs (open-loop unstable
// landings drift from round-off over the whole horizon: docs/method.md, "Verification").
inline double ReintegratedViolation(const Scenario& s, const Trajectory& t, double* max_gap,
                                    int window = 0) {
  const AircraftParams p = Aerosonde();
  const Wind wind = s.SteadyWind();
  const TrimResult trim = ComputeTrim(p, s.airspeed0, wind);
  State x = trim.state;
  x[kX] = s.x0;
  x[kZ] = s.z0;
  *max_gap = (t.StateAt(0) - x).cwiseAbs().maxCoeff();
  double worst = 0.0;
  auto check = [&](double v, const Interval& iv) {
    worst = std::max({worst, iv.lo - v, v - iv.hi});
  };
  const int n = t.NumArcs();
  EXPECT_EQ(n, s.TotalArcs());
  for (int k = 0; k < n; ++k) {
    if (window > 0 && k > 0 && k % window == 0) x = t.StateAt(k);
    const Input u = t.InputAt(k);
    check(u[kDeltaE], s.delta_e);
    check(u[kDeltaT], s.delta_t);
    x = Rk4Step(p, x, u, wind, s.dt);
    *max_gap = std::max(*max_gap, (x - t.StateAt(k + 1)).cwiseAbs().maxCoeff());
    const int node = k + 1;
    const StateConstraintSet& set = node < s.ArcsToTf()    ? s.generation.before_tf
                                    : node == s.ArcsToTf() ? s.generation.at_tf
                                                           : s.generation.after_tf;
    const AirData<double> air = ComputeAirData(x, wind);
    check(x[kX], set.x);
    check(x[kZ], set.z);
    check(x[kU], set.u);
    check(x[kW], set.w);
    check(x[kTheta], set.theta);
    check(x[kOmegaY], set.omega_y);
    check(air.Va, set.airspeed);
    check(air.alpha, set.alpha);
  }
  return worst;
}

// Closed-loop options of a study run offline: the steps bounded by their iteration counts,
// not by the wall clock, so that a seed always gives the same run.
inline SimulationOptions Offline(std::uint64_t seed) {
  SimulationOptions o;
  o.seed = seed;
  o.nmpc.time_budget = std::numeric_limits<double>::infinity();
  return o;
}

}  // namespace test
}  // namespace perchland

#endif  // PERCHLAND_TESTS_TEST_SUPPORT_H_
