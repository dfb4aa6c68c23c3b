#include "perchland/model/trim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"

namespace perchland {
namespace {

constexpr double kDeg = M_PI / 180.0;

AircraftParams Aerosonde() { return LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml"); }

TEST(Trim, LevelFlightAt25MetresPerSecondMatchesSpec) {
  const TrimResult t = ComputeTrim(Aerosonde(), 25.0, Wind());
  ASSERT_TRUE(t.success) << t.message;
  EXPECT_NEAR(t.alpha / kDeg, 4.72, 0.01);
  EXPECT_DOUBLE_EQ(t.theta, t.alpha);
  EXPECT_NEAR(t.delta_e / kDeg, -6.26, 0.01);
  EXPECT_NEAR(t.delta_t, 0.3335, 1e-4);
  EXPECT_LT(t.max_residual, 1e-9);
  // Independently: the trim state does not accelerate.
  const State xdot = Dynamics(Aerosonde(), t.state, t.input, Wind());
  EXPECT_NEAR(xdot[kU], 0.0, 1e-9);
  EXPECT_NEAR(xdot[kW], 0.0, 1e-9);
  EXPECT_NEAR(xdot[kOmegaY], 0.0, 1e-9);
  EXPECT_NEAR(xdot[kZ], 0.0, 1e-9);  // level
}

TEST(Trim, SteadyHorizontalWindKeepsAirRelativeTrim) {
  const TrimResult calm = ComputeTrim(Aerosonde(), 25.0, Wind());
  const TrimResult head = ComputeTrim(Aerosonde(), 25.0, Wind{-6.0, 0.0, 0.0, 0.0});
  ASSERT_TRUE(head.success) << head.message;
  EXPECT_NEAR(head.alpha, calm.alpha, 1e-9);
  EXPECT_NEAR(head.delta_e, calm.delta_e, 1e-9);
  EXPECT_NEAR(head.delta_t, calm.delta_t, 1e-9);
  // Ground speed is airspeed plus the (negative) tailwind.
  const State xdot = Dynamics(Aerosonde(), head.state, head.input, Wind{-6.0, 0, 0, 0});
  EXPECT_NEAR(xdot[kX], 25.0 - 6.0, 1e-9);
}

TEST(Trim, ReportsNoTrimBeyondThrottleLimit) {
  TrimOptions o;
  o.delta_t_max = 0.1;  // far too little thrust for 25 m/s
  const TrimResult t = ComputeTrim(Aerosonde(), 25.0, Wind(), o);
  EXPECT_FALSE(t.success);
  EXPECT_NE(t.message.find("no level-flight trim"), std::string::npos) << t.message;
}

TEST(Trim, RejectsNonPositiveAirspeed) {
  EXPECT_FALSE(ComputeTrim(Aerosonde(), 0.0, Wind()).success);
  EXPECT_FALSE(ComputeTrim(Aerosonde(), std::nan(""), Wind()).success);
}

}  // namespace
}  // namespace perchland
