// Shared by the tests of the generator and the studies: the bundled aircraft and scenario, the
// nominal landing, and an independent re-integration check.
#ifndef PERCHLAND_TESTS_TEST_SUPPORT_H_
#define PERCHLAND_TESTS_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"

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
// distance between the returned and the re-integrated states.
inline double ReintegratedViolation(const Scenario& s, const Trajectory& t, double* max_gap) {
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

}  // namespace test
}  // namespace perchland

#endif  // PERCHLAND_TESTS_TEST_SUPPORT_H_
