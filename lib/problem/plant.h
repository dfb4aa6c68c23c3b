// The aircraft and the air the closed loop flies in, apart from the controller's model and
// plan (docs/method.md, "The plant apart from the model"): the true steady wind and its
// changes in flight, the mismatch of the model's coefficients, what the sensors measure and
// how well, and the actuators' response. Every default is "as the model": a default
// PlantSpec flies today's closed loop bit for bit.
#ifndef PERCHLAND_PROBLEM_PLANT_H_
#define PERCHLAND_PROBLEM_PLANT_H_

#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"

namespace perchland {

// A change of the steady wind in flight: from `time` [s] the wind moves by (us, ws) [m/s],
// at once (ramp 0) or linearly over `ramp` [s].
struct WindChange {
  double time = 0.0;
  double ramp = 0.0;
  double us = 0.0, ws = 0.0;
};

// Scale factors of the plant against the model (1: the model's value): the lift, drag and
// pitching-moment coefficients as a whole (pre- and post-stall, damping and control
// derivatives), the mass, the pitch inertia and the propeller coefficient.
struct ModelMismatch {
  double lift = 1.0, drag = 1.0, moment = 1.0;
  double mass = 1.0, inertia = 1.0, propeller = 1.0;
};

// White Gaussian noise of each measured quantity, one standard deviation per sample: GNSS
// position x, z [m] and inertial ground velocity [m/s], airspeed [m/s], angle of attack
// [rad], pitch [rad], pitch rate [rad/s]. Zero: measured exactly.
struct SensorNoise {
  double position = 0.0;
  double velocity = 0.0;
  double airspeed = 0.0;
  double alpha = 0.0;
  double theta = 0.0;
  double omega_y = 0.0;

  SensorNoise Scaled(double factor) const;
};

// The documented sensor suite of docs/method.md, "Sensors": an RTK-grade GNSS receiver, a
// pitot-static probe with an AoA vane, an attitude and heading reference system with a MEMS
// gyro. The robustness study flies 0, 1 and 2 times these.
SensorNoise DefaultSensorNoise();

struct SensorSpec {
  SensorNoise noise;
  // 0: the controller receives step k's measurement at step k; 1: one step late.
  int delay_steps = 0;
};

// The actuators between the commanded and the applied input.
struct ActuatorSpec {
  // First-order lag [s] of both inputs (the step's exact discretisation, the input held over
  // it); 0: none.
  double time_constant = 0.0;
  // 0: the command of step k is applied on [t_k, t_k+1); 1: one step late.
  int delay_steps = 0;
};

struct PlantSpec {
  // The true steady wind minus the planned one (the scenario's wind_us, wind_ws) [m/s].
  double wind_error_us = 0.0, wind_error_ws = 0.0;
  std::vector<WindChange> wind_changes;
  ModelMismatch mismatch;
  SensorSpec sensors;
  ActuatorSpec actuator;

  // The true steady wind at time t [s] of a plan made for the steady wind `planned`.
  Wind SteadyWindAt(const Wind& planned, double t) const;
  // True when the plant is the model: no wind error or change, no mismatch, exact and
  // immediate sensors and actuators.
  bool IsModel() const;
};

// The plant's aircraft: `model` with the mismatch's scale factors applied.
AircraftParams PlantAircraft(const AircraftParams& model, const ModelMismatch& mismatch);

// Consistency of a plant: finite values, positive scale factors, non-negative noise and
// ramps, delays of 0 or 1 step. One message per problem, naming the YAML key under `plant`.
std::vector<std::string> ValidatePlant(const PlantSpec& plant);

}  // namespace perchland

#endif  // PERCHLAND_PROBLEM_PLANT_H_
