// Longitudinal rigid-body dynamics of the fixed-wing UAV and the RK4 step used by both the
// optimal-control transcription and the plant simulator (docs/method.md, "Model"). One templated
// implementation serves double, ceres::Jet and nested Jets; there is no other copy.
#ifndef PERCHLAND_MODEL_DYNAMICS_H_
#define PERCHLAND_MODEL_DYNAMICS_H_

#include <cmath>

#include "perchland/model/aerodynamics.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"

namespace perchland {

// Air-relative quantities of a state.
template <typename T>
struct AirData {
  T ua;     // body-x airspeed component [m/s]
  T wa;     // body-z airspeed component [m/s]
  T Va;     // airspeed [m/s]
  T alpha;  // angle of attack atan2(wa, ua) [rad] (docs/method.md, "Choices where the paper is
            // silent")
};

// Wind in the body frame: R_BI(theta) [us, ws] + [ug, wg].
// The overloads taking sin and cos of theta let Dynamics compute them once per call.
template <typename T>
void BodyWind(const T& sin_theta, const T& cos_theta, const Wind& wind, T* uw, T* ww) {
  *uw = cos_theta * wind.us - sin_theta * wind.ws + wind.ug;
  *ww = sin_theta * wind.us + cos_theta * wind.ws + wind.wg;
}

template <typename T>
void BodyWind(const T& theta, const Wind& wind, T* uw, T* ww) {
  using std::cos;
  using std::sin;
  BodyWind(sin(theta), cos(theta), wind, uw, ww);
}

template <typename T>
AirData<T> ComputeAirData(const StateT<T>& x, const Wind& wind, const T& sin_theta,
                          const T& cos_theta) {
  using std::atan2;
  using std::sqrt;
  T uw, ww;
  BodyWind(sin_theta, cos_theta, wind, &uw, &ww);
  AirData<T> a;
  a.ua = x[kU] - uw;
  a.wa = x[kW] - ww;
  a.Va = sqrt(a.ua * a.ua + a.wa * a.wa);
  a.alpha = atan2(a.wa, a.ua);
  return a;
}

template <typename T>
AirData<T> ComputeAirData(const StateT<T>& x, const Wind& wind) {
  using std::cos;
  using std::sin;
  return ComputeAirData(x, wind, T(sin(x[kTheta])), T(cos(x[kTheta])));
}

// Body-frame ground velocity (u, w) of a given airspeed, AoA and pitch in a wind
// (docs/method.md, "Generation OCP": u = Va cos a + uw, w = Va sin a + ww).
template <typename T>
void GroundVelocityFromAirData(const T& Va, const T& alpha, const T& theta, const Wind& wind, T* u,
                               T* w) {
  using std::cos;
  using std::sin;
  T uw, ww;
  BodyWind(theta, wind, &uw, &ww);
  *u = Va * cos(alpha) + uw;
  *w = Va * sin(alpha) + ww;
}

// Builds a state from the (x, z, Va, alpha, theta, omega_y) description of docs/method.md,
// "Generation OCP".
inline State StateFromAirData(double x, double z, double Va, double alpha, double theta,
                              double omega_y, const Wind& wind) {
  State s;
  s << x, z, 0.0, 0.0, theta, omega_y;
  GroundVelocityFromAirData(Va, alpha, theta, wind, &s[kU], &s[kW]);
  return s;
}

// Forces and moment acting on the aircraft, body frame.
template <typename T>
struct ForcesAndMoment {
  T lift, drag;  // F_L, F_D [N]
  T fx, fz;      // total body force [N]
  T moment;      // pitching moment M [N m]
};

template <typename T>
ForcesAndMoment<T> ComputeForces(const AircraftParams& p, const StateT<T>& x, const InputT<T>& u,
                                 const Wind& wind, const T& st, const T& ct) {
  const AirData<T> air = ComputeAirData(x, wind, st, ct);
  const T q = x[kOmegaY];
  const T qbar_s = (0.5 * p.rho * p.S) * air.Va * air.Va;
  // c/(2 Va) q, the non-dimensional pitch rate.
  const T q_hat = p.c * q / (2.0 * air.Va);
  // sin a, cos a of alpha = atan2(wa, ua) without trigonometry.
  const T sa = air.wa / air.Va, ca = air.ua / air.Va;
  const BlendedCoefficients<T> cf = LiftAndDrag(p, air.alpha, sa, ca);
  ForcesAndMoment<T> f;
  // The scale factors last: at 1 the products are exact, the model's forces bit for bit.
  f.lift = qbar_s * (cf.CL + p.CL_q * q_hat + p.CL_delta_e * u[kDeltaE]) * p.lift_scale;
  f.drag = qbar_s * (cf.CD + p.CD_q * q_hat + p.CD_delta_e * u[kDeltaE]) * p.drag_scale;
  f.moment = qbar_s * p.c *
             (StaticMomentCoefficient(p, air.alpha) + p.Cm_q * q_hat + p.Cm_delta_e * u[kDeltaE]) *
             p.moment_scale;
  const T km = p.k_motor * u[kDeltaT];
  const T prop = (0.5 * p.rho * p.S_prop * p.C_prop) * (km * km - air.Va * air.Va);
  f.fx = -(p.mass * p.g) * st + sa * f.lift - ca * f.drag + prop;
  f.fz = (p.mass * p.g) * ct - ca * f.lift - sa * f.drag;
  return f;
}

template <typename T>
ForcesAndMoment<T> ComputeForces(const AircraftParams& p, const StateT<T>& x, const InputT<T>& u,
                                 const Wind& wind) {
  using std::cos;
  using std::sin;
  return ComputeForces(p, x, u, wind, T(sin(x[kTheta])), T(cos(x[kTheta])));
}

template <typename T>
StateT<T> Dynamics(const AircraftParams& p, const StateT<T>& x, const InputT<T>& u,
                   const Wind& wind) {
  using std::cos;
  using std::sin;
  const T st = sin(x[kTheta]), ct = cos(x[kTheta]);
  const ForcesAndMoment<T> f = ComputeForces(p, x, u, wind, st, ct);
  const T q = x[kOmegaY];
  StateT<T> xdot;
  xdot[kX] = ct * x[kU] + st * x[kW];
  xdot[kZ] = -st * x[kU] + ct * x[kW];
  xdot[kU] = -q * x[kW] + f.fx / p.mass;
  xdot[kW] = q * x[kU] + f.fz / p.mass;
  xdot[kTheta] = q;
  xdot[kOmegaY] = f.moment / p.Jy;
  return xdot;
}

// x + s y. The solvers' second-order derivative type overloads it with one pass over its
// entries and the same arithmetic (internal/hessian_jet.h): the RK4 stage sums are most of
// that type's copies otherwise.
template <typename T>
T AddScaled(const T& x, double s, const T& y) {
  return x + s * y;
}

// One classical Runge-Kutta 4 step of length dt with the input held (zero-order hold). The
// stage sums are written per component with double coefficients (no T(dt) products):
// x + dt/2 k1, x + dt/2 k2, x + dt k3, x + dt/6 (((k1 + 2 k2) + 2 k3) + k4).
template <typename T>
StateT<T> Rk4Step(const AircraftParams& p, const StateT<T>& x, const InputT<T>& u, const Wind& wind,
                  double dt) {
  const double half = dt * 0.5, sixth = dt / 6.0;
  StateT<T> y;
  const StateT<T> k1 = Dynamics(p, x, u, wind);
  for (int i = 0; i < kStateSize; ++i) y[i] = AddScaled(x[i], half, k1[i]);
  const StateT<T> k2 = Dynamics(p, y, u, wind);
  for (int i = 0; i < kStateSize; ++i) y[i] = AddScaled(x[i], half, k2[i]);
  const StateT<T> k3 = Dynamics(p, y, u, wind);
  for (int i = 0; i < kStateSize; ++i) y[i] = AddScaled(x[i], dt, k3[i]);
  const StateT<T> k4 = Dynamics(p, y, u, wind);
  for (int i = 0; i < kStateSize; ++i)
    y[i] = AddScaled(x[i], sixth, AddScaled(AddScaled(k1[i], 2.0, k2[i]), 2.0, k3[i]) + k4[i]);
  return y;
}

// Critical AoA [rad]: the first local maximum of the blended CL(alpha) on [lo, hi] (the
// stall peak, before the flat-plate lift rises again towards 45 deg). A scan brackets it,
// golden-section search refines it.
double CriticalAngleOfAttack(const AircraftParams& p, double lo = 0.0, double hi = 0.7);

}  // namespace perchland

#endif  // PERCHLAND_MODEL_DYNAMICS_H_
