#include "perchland/tracking/sensors.h"

#include <cmath>

#include "perchland/model/dynamics.h"

namespace perchland {

Measurement MeasureExactly(const State& x, const Wind& air) {
  const double s = std::sin(x[kTheta]), c = std::cos(x[kTheta]);
  const AirData<double> a = ComputeAirData<double>(x, air, s, c);
  Measurement y;
  y << x[kX], x[kZ], c * x[kU] + s * x[kW], -s * x[kU] + c * x[kW], a.Va, a.alpha, x[kTheta],
      x[kOmegaY];
  return y;
}

Sensors::Sensors(const SensorNoise& n, std::uint64_t seed)
    // A stream apart from the gusts' (seeded with the run's seed): the golden-ratio offset.
    : rng_(seed ^ 0x9e3779b97f4a7c15ULL) {
  sigma_ << n.position, n.position, n.velocity, n.velocity, n.airspeed, n.alpha, n.theta, n.omega_y;
}

Measurement Sensors::Sample(const State& x, const Wind& air) {
  Measurement y = MeasureExactly(x, air);
  for (int i = 0; i < kMeasurementSize; ++i)
    if (sigma_[i] > 0.0) y[i] += sigma_[i] * normal_(rng_);
  return y;
}

}  // namespace perchland
