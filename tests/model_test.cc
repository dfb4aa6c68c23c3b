#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/model/trim.h"

namespace perchland {
namespace {

constexpr double kDeg = M_PI / 180.0;

AircraftParams Aerosonde() { return LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml"); }

TEST(Aerodynamics, CriticalAngleOfAttackIs24Point07Degrees) {
  const double a = CriticalAngleOfAttack(Aerosonde());
  EXPECT_NEAR(a / kDeg, 24.07, 0.01);
  // It is a local maximum of the blended CL.
  const AircraftParams p = Aerosonde();
  EXPECT_GT(LiftCoefficient(p, a), LiftCoefficient(p, a - 1e-3));
  EXPECT_GT(LiftCoefficient(p, a), LiftCoefficient(p, a + 1e-3));
}

TEST(Aerodynamics, BlendGoesFromLinearToFlatPlate) {
  const AircraftParams p = Aerosonde();
  EXPECT_NEAR(LiftCoefficient(p, 0.0), p.CL_0, 1e-8);
  EXPECT_NEAR(LiftCoefficient(p, 90 * kDeg), std::sin(M_PI), 1e-8);
  EXPECT_NEAR(DragCoefficient(p, 90 * kDeg), 2.0, 1e-8);
}

State SomeState() {
  State x;
  x << -100.0, -80.0, 14.0, 6.0, 0.6, 0.3;
  return x;
}

TEST(Dynamics, DoubleAndJetAgree) {
  const AircraftParams p = Aerosonde();
  const Wind wind{-2.0, 0.3, 0.1, -0.05};
  using J = ceres::Jet<double, 8>;
  const State x = SomeState();
  Input u(-0.2, 0.4);
  StateT<J> xj;
  InputT<J> uj;
  for (int i = 0; i < 6; ++i) xj[i] = J(x[i], i);
  for (int i = 0; i < 2; ++i) uj[i] = J(u[i], 6 + i);
  const State fd = Dynamics(p, x, u, wind);
  const StateT<J> fj = Dynamics(p, xj, uj, wind);
  // Not bit-equal: a Jet divides by multiplying with the reciprocal (sin a = wa / Va).
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(fd[i], fj[i].a, 1e-14 * (1 + std::abs(fd[i])));
  const State rd = Rk4Step(p, x, u, wind, 0.1);
  const StateT<J> rj = Rk4Step(p, xj, uj, wind, 0.1);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rd[i], rj[i].a, 1e-13 * (1 + std::abs(rd[i])));
}

TEST(Dynamics, Rk4JacobianMatchesCentralDifferences) {
  const AircraftParams p = Aerosonde();
  const Wind wind{-2.0, 0.0, 0.1, -0.05};
  using J = ceres::Jet<double, 8>;
  // One pre-stall and one deep-stall point.
  State deep;
  deep << -50.0, -40.0, 3.0, 9.0, 0.9, -0.2;
  for (const State& x : {SomeState(), deep}) {
    const Input u(-0.3, 0.2);
    StateT<J> xj;
    InputT<J> uj;
    for (int i = 0; i < 6; ++i) xj[i] = J(x[i], i);
    for (int i = 0; i < 2; ++i) uj[i] = J(u[i], 6 + i);
    const StateT<J> rj = Rk4Step(p, xj, uj, wind, 0.1);
    const double h = 1e-6;
    for (int j = 0; j < 8; ++j) {
      State xp = x, xm = x;
      Input up = u, um = u;
      if (j < 6) {
        xp[j] += h;
        xm[j] -= h;
      } else {
        up[j - 6] += h;
        um[j - 6] -= h;
      }
      const State d = (Rk4Step(p, xp, up, wind, 0.1) - Rk4Step(p, xm, um, wind, 0.1)) / (2 * h);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(rj[i].v[j], d[i], 1e-6 * (1 + std::abs(d[i]))) << "row " << i << " col " << j;
    }
  }
}

double Energy(const AircraftParams& p, const State& x) {
  return 0.5 * p.mass * (x[kU] * x[kU] + x[kW] * x[kW]) - p.mass * p.g * x[kZ];
}

TEST(Dynamics, ZeroInputGlideLosesEnergy) {
  const AircraftParams p = Aerosonde();
  const TrimResult trim = ComputeTrim(p, 25.0, Wind());
  ASSERT_TRUE(trim.success) << trim.message;
  State x = trim.state;
  const Input u = Input::Zero();
  double e = Energy(p, x);
  for (int k = 0; k < 100; ++k) {
    x = Rk4Step(p, x, u, Wind(), 0.05);
    const double e1 = Energy(p, x);
    EXPECT_LT(e1, e) << "step " << k;
    e = e1;
  }
}

TEST(Dynamics, SteadyWindLeavesAirRelativeMotionUnchanged) {
  const AircraftParams p = Aerosonde();
  const Wind calm;
  const Wind wind{-4.0, 0.5, 0.0, 0.0};
  const TrimResult trim = ComputeTrim(p, 25.0, calm);
  ASSERT_TRUE(trim.success);
  // Same airspeed, AoA and pitch; ground velocity shifted by the wind.
  State a = StateFromAirData(0, 0, 25.0, trim.alpha, trim.alpha, 0.0, calm);
  State b = StateFromAirData(0, 0, 25.0, trim.alpha, trim.alpha, 0.0, wind);
  const AirData<double> da = ComputeAirData(a, calm), db = ComputeAirData(b, wind);
  EXPECT_NEAR(da.Va, db.Va, 1e-12);
  EXPECT_NEAR(da.alpha, db.alpha, 1e-12);
  // Fly both with a pitch-up elevator for 3 s: the air-relative motion is identical and the
  // position differs by the wind drift (Galilean invariance).
  const Input u(-0.3, 0.2);
  const double dt = 0.01;
  for (int k = 1; k <= 300; ++k) {
    a = Rk4Step(p, a, u, calm, dt);
    b = Rk4Step(p, b, u, wind, dt);
    const double t = k * dt;
    // RK4 is invariant only up to its own O(dt^5) local error: the body wind rotates with
    // theta inside the stages. 1e-7 is far above that error and far below any frame bug.
    ASSERT_NEAR(b[kX] - a[kX], wind.us * t, 1e-7);
    ASSERT_NEAR(b[kZ] - a[kZ], wind.ws * t, 1e-7);
    ASSERT_NEAR(b[kTheta], a[kTheta], 1e-8);
    ASSERT_NEAR(b[kOmegaY], a[kOmegaY], 1e-8);
    ASSERT_NEAR(ComputeAirData(b, wind).Va, ComputeAirData(a, calm).Va, 1e-7);
    ASSERT_NEAR(ComputeAirData(b, wind).alpha, ComputeAirData(a, calm).alpha, 1e-8);
  }
  EXPECT_GT(a[kTheta], trim.alpha + 0.1);  // the manoeuvre really pitched up
}

TEST(Dynamics, BodyGustShiftsAirspeedOnly) {
  const State x = SomeState();
  const Wind gust{0.0, 0.0, 0.2, -0.1};
  const AirData<double> a = ComputeAirData(x, gust);
  EXPECT_NEAR(a.ua, x[kU] - 0.2, 1e-15);
  EXPECT_NEAR(a.wa, x[kW] + 0.1, 1e-15);
}

}  // namespace
}  // namespace perchland
