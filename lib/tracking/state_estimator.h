// State and steady-wind estimation from the sensors (docs/method.md, "State and wind
// estimation"): an extended Kalman filter on [x, z, u, w, theta, omega_y, us, ws], the six
// states propagated by the model's RK4 step in the estimated wind with the applied input,
// the wind (us, ws) a random walk. The gusts are not states: they enter as the air data's
// extra noise and the velocity's process noise, so the wind estimate is the slowly varying
// part the NMPC and the re-plans predict with.
#ifndef PERCHLAND_TRACKING_STATE_ESTIMATOR_H_
#define PERCHLAND_TRACKING_STATE_ESTIMATOR_H_

#include <Eigen/Core>
#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/plant.h"
#include "perchland/tracking/sensors.h"

namespace perchland {

struct EstimatorOptions {
  // The measurement noise the filter assumes (R); the documented sensor suite by default.
  SensorNoise measurement_noise = DefaultSensorNoise();
  // Gust standard deviation [m/s] added to the air data's noise (the gusts are not states).
  double gust_std = 0.15;
  // Process noise, standard deviation per square root of a second: position [m], body
  // velocity [m/s] (model mismatch, gusts), pitch [rad], pitch rate [rad/s].
  double position_noise = 0.01;
  double velocity_noise = 0.5;
  double theta_noise = 0.005;
  double omega_y_noise = 0.3;
  // Random walk of the steady wind [m/s per sqrt(s)]: how fast a wind change is followed,
  // horizontal and vertical. The vertical one is slower: near the ground a steady vertical
  // wind changes little, and the vertical gusts (L_w = 50 m) would pass into a faster one.
  double wind_noise = 0.05;
  double vertical_wind_noise = 0.01;
  // Standard deviation of the prior wind (the forecast's error) [m/s].
  double initial_wind_std = 1.0;

  // True when every field is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

constexpr int kEstimateSize = kStateSize + 2;
using EstimateVector = Eigen::Matrix<double, kEstimateSize, 1>;
using EstimateCovariance = Eigen::Matrix<double, kEstimateSize, kEstimateSize>;

class StateWindEstimator {
 public:
  // Starts from the first measurement (the state it implies, its variance from R) and the
  // prior steady wind `prior` (its gust terms ignored). `dt` [s]: the step of Predict.
  // Throws std::invalid_argument for invalid options or dt <= 0.
  StateWindEstimator(const AircraftParams& model, double dt, const EstimatorOptions& options,
                     const Measurement& first, const Wind& prior);

  // Propagates the estimate one dt with the input applied over it.
  void Predict(const Input& input);
  // Corrects the estimate with a measurement of the current time. A measurement with a
  // non-finite entry is skipped (returns false).
  bool Update(const Measurement& y);

  State state() const { return estimate_.head<kStateSize>(); }
  Wind wind() const { return Wind{estimate_[kStateSize], estimate_[kStateSize + 1], 0.0, 0.0}; }
  const EstimateVector& estimate() const { return estimate_; }
  const EstimateCovariance& covariance() const { return covariance_; }

 private:
  AircraftParams model_;
  double dt_;
  EstimatorOptions options_;
  EstimateVector estimate_;
  EstimateCovariance covariance_;
  EstimateCovariance process_noise_;
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_STATE_ESTIMATOR_H_
