#include "perchland/tracking/state_estimator.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "perchland/internal/option_checks.h"
#include "perchland/model/dynamics.h"

namespace perchland {

bool EstimatorOptions::Validate(std::string* error) const {
  const SensorNoise& n = measurement_noise;
  return internal::OptionChecks("EstimatorOptions")
      .Above("measurement_noise.position", n.position, 0.0)
      .Above("measurement_noise.velocity", n.velocity, 0.0)
      .Above("measurement_noise.airspeed", n.airspeed, 0.0)
      .Above("measurement_noise.alpha", n.alpha, 0.0)
      .Above("measurement_noise.theta", n.theta, 0.0)
      .Above("measurement_noise.omega_y", n.omega_y, 0.0)
      .AtLeast("gust_std", gust_std, 0.0)
      .Above("position_noise", position_noise, 0.0)
      .Above("velocity_noise", velocity_noise, 0.0)
      .Above("theta_noise", theta_noise, 0.0)
      .Above("omega_y_noise", omega_y_noise, 0.0)
      .Above("wind_noise", wind_noise, 0.0)
      .Above("vertical_wind_noise", vertical_wind_noise, 0.0)
      .Above("initial_wind_std", initial_wind_std, 0.0)
      .AtLeast("wind_change_window", wind_change_window, 0.0)
      .AtLeast("wind_change_threshold", wind_change_threshold, 0.0)
      .Above("aero_scale_std", aero_scale_std, 0.0)
      .Above("aero_scale_noise", aero_scale_noise, 0.0)
      .AtLeast("model_monitor_gate", model_monitor_gate, 0.0)
      .AtLeast("model_monitor_earliest_time", model_monitor_earliest_time, 0.0)
      .AtLeast("model_monitor_persistence", model_monitor_persistence, 0.0)
      .Done(error);
}

EstimatorOptions EstimatorOptions::OffsetFree() {
  EstimatorOptions o;
  o.estimate_aero_scales = true;
  o.velocity_noise = 0.2;
  o.omega_y_noise = 0.05;
  return o;
}

namespace {

Wind WindOf(const EstimateVector& z) { return Wind{z[kEstWindUs], z[kEstWindWs], 0.0, 0.0}; }

AircraftParams ScaledModel(const AircraftParams& model, const EstimateVector& z) {
  AircraftParams m = model;
  m.lift_scale *= z[kEstLiftScale];
  m.drag_scale *= z[kEstDragScale];
  m.moment_scale *= z[kEstMomentScale];
  return m;
}

EstimateVector Propagate(const AircraftParams& model, const EstimateVector& z, const Input& u,
                         double dt) {
  EstimateVector next = z;
  next.head<kStateSize>() =
      Rk4Step<double>(ScaledModel(model, z), z.head<kStateSize>(), u, WindOf(z), dt);
  return next;
}

Measurement Predicted(const EstimateVector& z) {
  return MeasureExactly(z.head<kStateSize>(), WindOf(z));
}

double Step(double v) { return 1e-6 * std::max(1.0, std::abs(v)); }

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// The measurement noise covariance at the current estimate: the sensors' R plus the gusts'
// share of the air data (a gust g moves Va by up to g and the AoA by g / Va).
Eigen::Matrix<double, kMeasurementSize, 1> MeasurementVariance(const EstimatorOptions& o,
                                                               double airspeed) {
  const SensorNoise& n = o.measurement_noise;
  const double g2 = o.gust_std * o.gust_std;
  const double va = std::max(airspeed, 3.0);
  Eigen::Matrix<double, kMeasurementSize, 1> r;
  r << n.position * n.position, n.position * n.position, n.velocity * n.velocity,
      n.velocity * n.velocity, n.airspeed * n.airspeed + g2, n.alpha * n.alpha + g2 / (va * va),
      n.theta * n.theta, n.omega_y * n.omega_y;
  return r;
}

}  // namespace

StateWindEstimator::StateWindEstimator(const AircraftParams& model, double dt,
                                       const EstimatorOptions& o, const Measurement& first,
                                       const Wind& prior)
    : model_(model), dt_(dt), options_(o) {
  std::string error;
  if (!o.Validate(&error)) throw std::invalid_argument(error);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("StateWindEstimator: dt must be positive");
  if (!first.allFinite())
    throw std::invalid_argument("StateWindEstimator: the first measurement is not finite");
  // The state the first measurement implies: body velocity from the GNSS velocity and pitch.
  const double th = first[kMeasTheta], s = std::sin(th), c = std::cos(th);
  estimate_ << first[kMeasX], first[kMeasZ], c * first[kMeasVx] - s * first[kMeasVz],
      s * first[kMeasVx] + c * first[kMeasVz], th, first[kMeasOmegaY], prior.us, prior.ws, 1.0, 1.0,
      1.0;
  const SensorNoise& n = o.measurement_noise;
  const double v2 = n.velocity * n.velocity + n.theta * n.theta * 625.0;  // 25 m/s rotated
  Eigen::Matrix<double, kEstimateSize, 1> p0;
  // Scale factors not estimated: no variance, no process noise, so they stay at 1.
  const double s2 = o.estimate_aero_scales ? o.aero_scale_std * o.aero_scale_std : 0.0;
  const double sq = o.estimate_aero_scales ? o.aero_scale_noise * o.aero_scale_noise : 0.0;
  p0 << n.position * n.position, n.position * n.position, v2, v2, n.theta * n.theta,
      n.omega_y * n.omega_y, o.initial_wind_std * o.initial_wind_std,
      o.initial_wind_std * o.initial_wind_std, s2, s2, s2;
  covariance_ = p0.asDiagonal();
  Eigen::Matrix<double, kEstimateSize, 1> q;
  q << o.position_noise * o.position_noise, o.position_noise * o.position_noise,
      o.velocity_noise * o.velocity_noise, o.velocity_noise * o.velocity_noise,
      o.theta_noise * o.theta_noise, o.omega_y_noise * o.omega_y_noise, o.wind_noise * o.wind_noise,
      o.vertical_wind_noise * o.vertical_wind_noise, sq, sq, sq;
  process_noise_ = (q * dt).asDiagonal();
  window_size_ = static_cast<int>(std::lround(o.wind_change_window / dt));
  if (o.wind_change_window > 0.0) window_size_ = std::max(window_size_, 1);
  airspeed_innovations_.assign(window_size_, 0.0);
  if (o.model_monitor_gate > 0.0 && !o.estimate_aero_scales) {
    EstimatorOptions m = o;
    const EstimatorOptions offset_free = EstimatorOptions::OffsetFree();
    m.estimate_aero_scales = true;
    m.velocity_noise = offset_free.velocity_noise;
    m.omega_y_noise = offset_free.omega_y_noise;
    m.model_monitor_gate = 0.0;
    monitor_ = std::make_unique<StateWindEstimator>(model, dt, m, first, prior);
  }
}

StateWindEstimator::StateWindEstimator(const StateWindEstimator& other)
    : model_(other.model_),
      dt_(other.dt_),
      options_(other.options_),
      estimate_(other.estimate_),
      covariance_(other.covariance_),
      process_noise_(other.process_noise_),
      airspeed_innovations_(other.airspeed_innovations_),
      window_size_(other.window_size_),
      window_next_(other.window_next_),
      window_count_(other.window_count_),
      wind_changes_detected_(other.wind_changes_detected_),
      monitor_(other.monitor_ ? std::make_unique<StateWindEstimator>(*other.monitor_) : nullptr),
      steps_(other.steps_),
      steps_out_(other.steps_out_),
      mismatch_time_(other.mismatch_time_),
      switched_(other.switched_) {}

StateWindEstimator& StateWindEstimator::operator=(const StateWindEstimator& other) {
  if (this != &other) *this = StateWindEstimator(other);
  return *this;
}

StateWindEstimator::~StateWindEstimator() = default;

Wind StateWindEstimator::wind() const { return WindOf(Active().estimate_); }

void StateWindEstimator::WatchModel() {
  if (!monitor_ || mismatch_time_ >= 0.0) return;
  const double t = steps_ * dt_;
  const bool out = t >= options_.model_monitor_earliest_time - 1e-9 &&
                   ScaleChange(monitor_->model(), model_) > options_.model_monitor_gate;
  steps_out_ = out ? steps_out_ + 1 : 0;
  // The first step out counts as one: persistence p needs round(p / dt) + 1 steps out in a
  // row, i.e. out over p seconds.
  if (out && (steps_out_ - 1) * dt_ >= options_.model_monitor_persistence - 1e-9) {
    mismatch_time_ = t;
    switched_ = options_.model_monitor_switch;
  }
}

void StateWindEstimator::DetectWindChange(double airspeed_innovation) {
  if (window_size_ == 0) return;
  airspeed_innovations_[window_next_] = airspeed_innovation;
  window_next_ = (window_next_ + 1) % window_size_;
  window_count_ = std::min(window_count_ + 1, window_size_);
  if (window_count_ < window_size_) return;
  // The mean, and the noise of its samples from their first differences (a slowly varying
  // part, the change itself or a gust, drops out of those).
  double mean = 0.0, differences = 0.0;
  for (int j = 0; j < window_size_; ++j) {
    const double v = airspeed_innovations_[(window_next_ + j) % window_size_];
    mean += v;
    if (j > 0) {
      const double d = v - airspeed_innovations_[(window_next_ + j - 1) % window_size_];
      differences += d * d;
    }
  }
  mean /= window_size_;
  const double noise = window_size_ > 1 ? std::sqrt(differences / (2.0 * (window_size_ - 1))) : 0.0;
  const double threshold =
      options_.wind_change_threshold + 3.0 * noise / std::sqrt(static_cast<double>(window_size_));
  if (std::abs(mean) <= threshold) return;
  covariance_(kEstWindUs, kEstWindUs) = std::max(covariance_(kEstWindUs, kEstWindUs), mean * mean);
  window_count_ = 0;
  ++wind_changes_detected_;
}

AircraftParams StateWindEstimator::model() const { return ScaledModel(model_, Active().estimate_); }

void StateWindEstimator::Predict(const Input& input) {
  ++steps_;
  if (monitor_) monitor_->Predict(input);
  // The transition's Jacobian by central differences of the model's RK4 step.
  EstimateCovariance f;
  for (int j = 0; j < kEstimateSize; ++j) {
    const double h = Step(estimate_[j]);
    EstimateVector zp = estimate_, zm = estimate_;
    zp[j] += h;
    zm[j] -= h;
    f.col(j) = (Propagate(model_, zp, input, dt_) - Propagate(model_, zm, input, dt_)) / (2 * h);
  }
  estimate_ = Propagate(model_, estimate_, input, dt_);
  covariance_ = f * covariance_ * f.transpose() + process_noise_;
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());
}

bool StateWindEstimator::Update(const Measurement& y) {
  if (!y.allFinite()) return false;
  if (monitor_) {
    monitor_->Update(y);
    WatchModel();
  }
  Eigen::Matrix<double, kMeasurementSize, kEstimateSize> h;
  for (int j = 0; j < kEstimateSize; ++j) {
    const double step = Step(estimate_[j]);
    EstimateVector zp = estimate_, zm = estimate_;
    zp[j] += step;
    zm[j] -= step;
    Measurement d = Predicted(zp) - Predicted(zm);
    d[kMeasAlpha] = WrapAngle(d[kMeasAlpha]);
    h.col(j) = d / (2 * step);
  }
  const Measurement predicted = Predicted(estimate_);
  Measurement innovation = y - predicted;
  innovation[kMeasAlpha] = WrapAngle(innovation[kMeasAlpha]);
  innovation[kMeasTheta] = WrapAngle(innovation[kMeasTheta]);
  DetectWindChange(innovation[kMeasAirspeed]);
  using MeasurementMatrix = Eigen::Matrix<double, kMeasurementSize, kMeasurementSize>;
  const MeasurementMatrix r = MeasurementVariance(options_, predicted[kMeasAirspeed]).asDiagonal();
  const Eigen::LDLT<MeasurementMatrix> ldlt(h * covariance_ * h.transpose() + r);
  // K = P H^T S^-1; the Joseph form keeps P symmetric positive definite.
  const Eigen::Matrix<double, kEstimateSize, kMeasurementSize> k =
      ldlt.solve(h * covariance_).transpose();
  estimate_ += k * innovation;
  const EstimateCovariance a = EstimateCovariance::Identity() - k * h;
  covariance_ = a * covariance_ * a.transpose() + k * r * k.transpose();
  return true;
}

}  // namespace perchland
