#include "perchland/model/trim.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "perchland/model/dynamics.h"

namespace perchland {
namespace {

// Accelerations udot, wdot, qdot of the state with Va, theta = alpha, q = 0.
struct TrimResidual {
  TrimResidual(const AircraftParams& p, double airspeed, const Wind& wind)
      : p_(p), airspeed_(airspeed), wind_(wind) {}

  template <typename T>
  bool operator()(const T* const v, T* residual) const {
    // v = [alpha, delta_e, delta_t]; level flight relative to the air: theta = alpha.
    StateT<T> x;
    x[kX] = T(0.0);
    x[kZ] = T(0.0);
    x[kTheta] = v[0];
    x[kOmegaY] = T(0.0);
    GroundVelocityFromAirData(T(airspeed_), v[0], v[0], wind_, &x[kU], &x[kW]);
    InputT<T> u;
    u << v[1], v[2];
    const StateT<T> xdot = Dynamics(p_, x, u, wind_);
    // In a steady wind the body wind rotates with theta, so udot - dt(uw) etc. must vanish;
    // with q = 0 that rotation rate is zero and the raw accelerations are the residuals.
    residual[0] = xdot[kU];
    residual[1] = xdot[kW];
    residual[2] = xdot[kOmegaY];
    return true;
  }

  const AircraftParams& p_;
  double airspeed_;
  Wind wind_;
};

}  // namespace

TrimResult ComputeTrim(const AircraftParams& aircraft, double airspeed, const Wind& wind_in,
                       const TrimOptions& options) {
  TrimResult result;
  Wind wind = wind_in;
  wind.ug = wind.wg = 0.0;
  if (!(airspeed > 0.0) || !std::isfinite(airspeed)) {
    result.message = "trim airspeed must be positive and finite";
    return result;
  }
  double v[3] = {0.05, 0.0, 0.5};
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TrimResidual, 3, 3>(
                               new TrimResidual(aircraft, airspeed, wind)),
                           nullptr, v);
  problem.SetParameterLowerBound(v, 0, options.alpha_min);
  problem.SetParameterUpperBound(v, 0, options.alpha_max);
  problem.SetParameterLowerBound(v, 1, options.delta_e_min);
  problem.SetParameterUpperBound(v, 1, options.delta_e_max);
  problem.SetParameterLowerBound(v, 2, options.delta_t_min);
  problem.SetParameterUpperBound(v, 2, options.delta_t_max);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  double r[3];
  TrimResidual(aircraft, airspeed, wind)(v, r);
  result.max_residual = std::max({std::abs(r[0]), std::abs(r[1]), std::abs(r[2])});
  result.alpha = result.theta = v[0];
  result.delta_e = v[1];
  result.delta_t = v[2];
  result.state = StateFromAirData(0.0, 0.0, airspeed, v[0], v[0], 0.0, wind);
  result.input << v[1], v[2];
  if (result.max_residual > options.residual_tolerance) {
    std::ostringstream os;
    os << "no level-flight trim at Va = " << airspeed << " m/s within the input limits "
       << "(best residual " << result.max_residual << " m/s^2 at alpha = " << v[0]
       << " rad, delta_e = " << v[1] << " rad, delta_t = " << v[2] << ")";
    result.message = os.str();
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace perchland
