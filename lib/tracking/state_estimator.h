// State, steady-wind and model estimation from the sensors (docs/method.md, "State and wind
// estimation"): an extended Kalman filter on [x, z, u, w, theta, omega_y, us, ws, s_L, s_D,
// s_M], the six states propagated by the model's RK4 step in the estimated wind with the
// applied input, the wind (us, ws) and the scale factors of the lift, drag and pitching moment
// (s_L, s_D, s_M: AircraftParams::lift_scale, ...) random walks. The gusts are not states:
// they enter as the air data's extra noise and the velocity's process noise, so the wind
// estimate is the slowly varying part the NMPC and the re-plans predict with. The scale
// factors make the prediction offset-free: a plant whose lift, drag or moment (or mass,
// inertia) is off the model's is flown by a model corrected to it.
#ifndef PERCHLAND_TRACKING_STATE_ESTIMATOR_H_
#define PERCHLAND_TRACKING_STATE_ESTIMATOR_H_

#include <Eigen/Core>
#include <string>
#include <vector>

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
  // Detection of a change of the horizontal steady wind (off while wind_change_window is 0): a
  // change larger than the gusts shows as airspeed innovations of one sign, which the random
  // walk above follows only over seconds. When the mean airspeed innovation over the last
  // wind_change_window seconds of updates is past wind_change_threshold [m/s] (>= 0: the share
  // of a gust the estimate has not followed) plus three standard deviations of that mean (the
  // samples' noise measured in the window from their first differences, where a slowly varying
  // part drops out: the pitot's true noise, whatever R the filter assumes), the variance of u_s
  // is raised to at least that mean squared (the filter then follows the change as fast as it
  // converges from its prior) and the window starts again. Why 2 s and 0.1 m/s: a -1 m/s change
  // at 10 s is then followed within about 2 s instead of 4-6, and at the documented and twice the
  // documented sensor noise it fires in 2 and 7 of 100 gusty runs without a change; a 1 s window
  // fires in 18 and 44 of them, 0.5 s in 90 and 96 (docs/results.md, 2026-12-25, third part).
  double wind_change_window = 2.0;     // [s]
  double wind_change_threshold = 0.1;  // [m/s]
  // The scale factors of the lift, drag and moment as states (false: held at the model's).
  bool estimate_aero_scales = false;
  // Their prior's standard deviation (the coefficients' uncertainty) and random walk
  // [per sqrt(s)].
  double aero_scale_std = 0.2;
  double aero_scale_noise = 0.01;

  // True when every field is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;

  // The offset-free filter: the scale factors estimated, the velocity and pitch-rate process
  // noise lowered to 0.2 m/s and 0.05 rad/s per sqrt(s) (the scale factors now explain the
  // force errors; at 0.3 rad/s the moment's scale came out 6 % low on a plant that is the
  // model: the pitch's noise passes into the AoA and dilutes the regression). It lands more
  // of a coefficient mismatch and fewer of a wind error than the default (docs/results.md).
  static EstimatorOptions OffsetFree();
};

// The estimate's layout: the state, then these.
enum EstimateIndex {
  kEstWindUs = kStateSize,
  kEstWindWs,
  kEstLiftScale,
  kEstDragScale,
  kEstMomentScale
};
constexpr int kEstimateSize = kStateSize + 5;
using EstimateVector = Eigen::Matrix<double, kEstimateSize, 1>;
using EstimateCovariance = Eigen::Matrix<double, kEstimateSize, kEstimateSize>;

class StateWindEstimator {
 public:
  // Starts from the first measurement (the state it implies, its variance from R), the
  // prior steady wind `prior` (its gust terms ignored) and the model's scale factors.
  // `dt` [s]: the step of Predict.
  // Throws std::invalid_argument for invalid options or dt <= 0.
  StateWindEstimator(const AircraftParams& model, double dt, const EstimatorOptions& options,
                     const Measurement& first, const Wind& prior);

  // Propagates the estimate one dt with the input applied over it.
  void Predict(const Input& input);
  // Corrects the estimate with a measurement of the current time. A measurement with a
  // non-finite entry is skipped (returns false).
  bool Update(const Measurement& y);

  State state() const { return estimate_.head<kStateSize>(); }
  // Wind changes detected so far (EstimatorOptions::wind_change_window).
  int wind_changes_detected() const { return wind_changes_detected_; }
  Wind wind() const { return Wind{estimate_[kEstWindUs], estimate_[kEstWindWs], 0.0, 0.0}; }
  // The model with the estimated scale factors (the model itself while they are not
  // estimated): the one the NMPC and the re-plans predict with.
  AircraftParams model() const;
  const EstimateVector& estimate() const { return estimate_; }
  const EstimateCovariance& covariance() const { return covariance_; }

 private:
  // EstimatorOptions::wind_change_window: the innovation into the window, the variance raised
  // on a detection.
  void DetectWindChange(double airspeed_innovation);

  AircraftParams model_;
  double dt_;
  EstimatorOptions options_;
  EstimateVector estimate_;
  EstimateCovariance covariance_;
  EstimateCovariance process_noise_;
  // The airspeed innovations of the detection's window (a ring of window_size_ entries).
  std::vector<double> airspeed_innovations_;
  int window_size_ = 0, window_next_ = 0, window_count_ = 0;
  int wind_changes_detected_ = 0;
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_STATE_ESTIMATOR_H_
