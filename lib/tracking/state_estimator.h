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
#include <memory>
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
  // The model monitor (off while model_monitor_gate is 0, and for a filter that estimates the
  // scale factors itself): an offset-free filter (OffsetFree()'s settings, this filter's
  // others) runs beside this one on the same inputs and measurements. Once one of its scale
  // factors has been farther than model_monitor_gate from the model's for
  // model_monitor_persistence seconds, no earlier than model_monitor_earliest_time [s] after
  // the first measurement, it judges the model off (model_mismatch_time()). The abort's
  // predicted arrival then flies the aircraft as the monitor estimates it (its model, wind and
  // state) under the NMPC as it is (SimulationOptions' loop); with model_monitor_switch the
  // estimator hands out the monitor's state, wind and model instead for the rest of the run
  // (the NMPC, the re-plans and the abort fly the corrected model). Why a monitor: the
  // offset-free filter sees a coefficient mismatch the default filter cannot (its scale factors
  // stay within 0.048 of 1 from 2 s on in 300 gusty runs at wind errors -1, 0 and +0.5 m/s with
  // the documented noise; a plant 0.8 / 1.2 off is seen 0.21-0.29 off), and lands fewer of a
  // wind error than the default filter. Why not the switch by default: over 17 coefficient
  // points of 100 runs the predicted arrival alone missed 38 runs, the switch (the offset-free
  // filter) 67, the default filter without a monitor 352; the switch lands more at lift 1.1 and
  // moment 0.8 and misses 17 of 100 at drag 1.1 and 1.2 (docs/results.md, 2026-12-25, fourth
  // part). Until the verdict the estimate is the filter's without a monitor, bit for bit.
  double model_monitor_gate = 0.07;
  double model_monitor_earliest_time = 2.0;  // [s]
  double model_monitor_persistence = 0.5;    // [s]
  bool model_monitor_switch = false;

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
  StateWindEstimator(const StateWindEstimator& other);
  StateWindEstimator& operator=(const StateWindEstimator& other);
  StateWindEstimator(StateWindEstimator&&) = default;
  StateWindEstimator& operator=(StateWindEstimator&&) = default;
  ~StateWindEstimator();

  // Propagates the estimate one dt with the input applied over it.
  void Predict(const Input& input);
  // Corrects the estimate with a measurement of the current time. A measurement with a
  // non-finite entry is skipped (returns false).
  bool Update(const Measurement& y);

  // The estimate handed out: this filter's, or the model monitor's once it has switched.
  State state() const { return Active().estimate_.head<kStateSize>(); }
  // Wind changes detected so far (EstimatorOptions::wind_change_window).
  int wind_changes_detected() const { return Active().wind_changes_detected_; }
  Wind wind() const;
  // The model with the estimated scale factors (the model itself while they are not
  // estimated): the one the NMPC and the re-plans predict with.
  AircraftParams model() const;
  const EstimateVector& estimate() const { return Active().estimate_; }
  const EstimateCovariance& covariance() const { return Active().covariance_; }
  // The model monitor (EstimatorOptions::model_monitor_gate): when it judged the model off [s
  // after the first measurement; -1 while it has not], whether the estimate handed out is its
  // own since, and its filter (nullptr without a monitor).
  double model_mismatch_time() const { return mismatch_time_; }
  bool model_switched() const { return switched_; }
  const StateWindEstimator* model_monitor() const { return monitor_.get(); }

 private:
  // EstimatorOptions::wind_change_window: the innovation into the window, the variance raised
  // on a detection.
  void DetectWindChange(double airspeed_innovation);
  // The model monitor's verdict (and switch) after an update.
  void WatchModel();
  const StateWindEstimator& Active() const { return switched_ ? *monitor_ : *this; }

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
  // The model monitor: its filter, the steps since the first measurement, the steps its
  // scale factors have been out of the gate in a row, the verdict and the switch.
  std::unique_ptr<StateWindEstimator> monitor_;
  int steps_ = 0, steps_out_ = 0;
  double mismatch_time_ = -1.0;
  bool switched_ = false;
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_STATE_ESTIMATOR_H_
