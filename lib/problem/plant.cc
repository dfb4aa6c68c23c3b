#include "perchland/problem/plant.h"

#include <algorithm>
#include <cmath>

namespace perchland {

SensorNoise SensorNoise::Scaled(double factor) const {
  SensorNoise n = *this;
  n.position *= factor;
  n.velocity *= factor;
  n.airspeed *= factor;
  n.alpha *= factor;
  n.theta *= factor;
  n.omega_y *= factor;
  return n;
}

SensorNoise DefaultSensorNoise() {
  constexpr double kDeg = M_PI / 180.0;
  SensorNoise n;
  n.position = 0.02;     // RTK fix: 1-2 cm
  n.velocity = 0.05;     // GNSS Doppler velocity
  n.airspeed = 0.3;      // differential-pressure pitot, worst at the perch's low speed
  n.alpha = 1.0 * kDeg;  // AoA vane
  n.theta = 0.5 * kDeg;  // AHRS attitude
  n.omega_y = 0.005;     // MEMS rate gyro, filtered to the control rate
  return n;
}

Wind PlantSpec::SteadyWindAt(const Wind& planned, double t) const {
  Wind w{planned.us + wind_error_us, planned.ws + wind_error_ws, 0.0, 0.0};
  for (const WindChange& c : wind_changes) {
    if (t < c.time) continue;
    const double f = c.ramp > 0.0 ? std::min(1.0, (t - c.time) / c.ramp) : 1.0;
    w.us += f * c.us;
    w.ws += f * c.ws;
  }
  return w;
}

bool PlantSpec::IsModel() const {
  const ModelMismatch& m = mismatch;
  const SensorNoise& n = sensors.noise;
  return wind_error_us == 0.0 && wind_error_ws == 0.0 && wind_changes.empty() && m.lift == 1.0 &&
         m.drag == 1.0 && m.moment == 1.0 && m.mass == 1.0 && m.inertia == 1.0 &&
         m.propeller == 1.0 && n.position == 0.0 && n.velocity == 0.0 && n.airspeed == 0.0 &&
         n.alpha == 0.0 && n.theta == 0.0 && n.omega_y == 0.0 && sensors.delay_steps == 0 &&
         actuator.time_constant == 0.0 && actuator.delay_steps == 0;
}

AircraftParams PlantAircraft(const AircraftParams& model, const ModelMismatch& m) {
  AircraftParams p = model;
  p.lift_scale *= m.lift;
  p.drag_scale *= m.drag;
  p.moment_scale *= m.moment;
  p.mass *= m.mass;
  p.Jy *= m.inertia;
  p.C_prop *= m.propeller;
  return p;
}

namespace {

class PlantChecks {
 public:
  bool Finite(const std::string& key, double v) {
    if (!std::isfinite(v)) Add(key, "non-finite value");
    return std::isfinite(v);
  }
  void Positive(const std::string& key, double v) {
    if (Finite(key, v) && !(v > 0.0)) Add(key, "must be positive");
  }
  void NotNegative(const std::string& key, double v) {
    if (Finite(key, v) && v < 0.0) Add(key, "must not be negative");
  }
  void Delay(const std::string& key, int steps) {
    if (steps != 0 && steps != 1) Add(key, "must be 0 or 1 (steps)");
  }
  void Add(const std::string& key, const std::string& what) {
    problems.push_back("plant." + key + ": " + what);
  }
  std::vector<std::string> problems;
};

}  // namespace

std::vector<std::string> ValidatePlant(const PlantSpec& p) {
  PlantChecks c;
  c.Finite("wind_error.us", p.wind_error_us);
  c.Finite("wind_error.ws", p.wind_error_ws);
  for (size_t i = 0; i < p.wind_changes.size(); ++i) {
    const std::string key = "wind_changes[" + std::to_string(i) + "]";
    const WindChange& w = p.wind_changes[i];
    c.NotNegative(key + ".time", w.time);
    c.NotNegative(key + ".ramp", w.ramp);
    c.Finite(key + ".us", w.us);
    c.Finite(key + ".ws", w.ws);
  }
  const ModelMismatch& m = p.mismatch;
  c.Positive("mismatch.lift", m.lift);
  c.Positive("mismatch.drag", m.drag);
  c.Positive("mismatch.moment", m.moment);
  c.Positive("mismatch.mass", m.mass);
  c.Positive("mismatch.inertia", m.inertia);
  c.Positive("mismatch.propeller", m.propeller);
  const SensorNoise& n = p.sensors.noise;
  c.NotNegative("sensors.position", n.position);
  c.NotNegative("sensors.velocity", n.velocity);
  c.NotNegative("sensors.airspeed", n.airspeed);
  c.NotNegative("sensors.alpha_deg", n.alpha);
  c.NotNegative("sensors.theta_deg", n.theta);
  c.NotNegative("sensors.omega_y", n.omega_y);
  c.Delay("sensors.delay_steps", p.sensors.delay_steps);
  c.NotNegative("actuator.time_constant", p.actuator.time_constant);
  c.Delay("actuator.delay_steps", p.actuator.delay_steps);
  return std::move(c.problems);
}

}  // namespace perchland
