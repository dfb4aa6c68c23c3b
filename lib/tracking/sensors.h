// What the aircraft measures (docs/method.md, "Sensors"): GNSS position and inertial ground
// velocity, airspeed and angle of attack from the air-data probe, pitch and pitch rate from
// the AHRS, each with white Gaussian noise of the plant's SensorSpec.
#ifndef PERCHLAND_TRACKING_SENSORS_H_
#define PERCHLAND_TRACKING_SENSORS_H_

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "perchland/model/state.h"
#include "perchland/problem/plant.h"

namespace perchland {

// y = [x, z, vx, vz, Va, alpha, theta, omega_y]: position [m] and inertial ground velocity
// [m/s] (z down), airspeed [m/s], AoA [rad], pitch [rad], pitch rate [rad/s].
enum MeasurementIndex {
  kMeasX = 0,
  kMeasZ,
  kMeasVx,
  kMeasVz,
  kMeasAirspeed,
  kMeasAlpha,
  kMeasTheta,
  kMeasOmegaY
};
constexpr int kMeasurementSize = 8;
using Measurement = Eigen::Matrix<double, kMeasurementSize, 1>;

// The exact measurement of state x in the air `air` (steady wind and gust: the air data are
// relative to the air the aircraft flies in).
Measurement MeasureExactly(const State& x, const Wind& air);

// The sensors of one run: exact measurements plus noise from their own random stream (seeded
// apart from the gusts', so that adding noise leaves a run's gusts as they were).
class Sensors {
 public:
  Sensors(const SensorNoise& noise, std::uint64_t seed);
  Measurement Sample(const State& x, const Wind& air);

 private:
  Measurement sigma_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_SENSORS_H_
