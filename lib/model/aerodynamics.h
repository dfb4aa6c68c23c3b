// Blended pre/post-stall aerodynamic coefficients (docs/method.md, "Model"). Templated on the
// scalar so that double, ceres::Jet and nested Jets share one implementation. Constants enter
// as doubles, not as T(c): a product with a constant Jet costs a full Jet product.
#ifndef PERCHLAND_MODEL_AERODYNAMICS_H_
#define PERCHLAND_MODEL_AERODYNAMICS_H_

#include <cmath>

#include "perchland/model/aircraft_params.h"

namespace perchland {

// sigma(a) = 1 / (1 + exp(-Mt (a - a0))): 0 pre-stall, 1 post-stall.
template <typename T>
T StallBlend(const AircraftParams& p, const T& alpha) {
  using std::exp;
  return 1.0 / (1.0 + exp(-p.M_blend * (alpha - p.alpha0_blend)));
}

// CL(a) = (1 - sigma)(CL0 + CLa a) + sigma sin(2a).
// CL and CD of the blend together, from alpha and its sine and cosine: the dynamics pass
// sin a = wa / Va and cos a = ua / Va (alpha = atan2(wa, ua)), so one blend costs one exp and
// no trigonometry (sin 2a = 2 sin a cos a); it is evaluated four times per RK4 arc.
template <typename T>
struct BlendedCoefficients {
  T CL, CD;
};

template <typename T>
BlendedCoefficients<T> LiftAndDrag(const AircraftParams& p, const T& alpha, const T& sin_alpha,
                                   const T& cos_alpha) {
  const T sigma = StallBlend(p, alpha);
  const T cl_lin = p.CL_0 + p.CL_alpha * alpha;
  BlendedCoefficients<T> c;
  c.CL = (1.0 - sigma) * cl_lin + sigma * 2.0 * sin_alpha * cos_alpha;
  c.CD = (1.0 - sigma) * (p.CD_p + cl_lin * cl_lin / (M_PI * p.e * p.AspectRatio())) +
         sigma * 2.0 * sin_alpha * sin_alpha;
  return c;
}

template <typename T>
T LiftCoefficient(const AircraftParams& p, const T& alpha) {
  using std::cos;
  using std::sin;
  return LiftAndDrag(p, alpha, sin(alpha), cos(alpha)).CL;
}

template <typename T>
T DragCoefficient(const AircraftParams& p, const T& alpha) {
  using std::cos;
  using std::sin;
  return LiftAndDrag(p, alpha, sin(alpha), cos(alpha)).CD;
}

template <typename T>
T StaticMomentCoefficient(const AircraftParams& p, const T& alpha) {
  return p.Cm_0 + p.Cm_alpha * alpha;
}

}  // namespace perchland

#endif  // PERCHLAND_MODEL_AERODYNAMICS_H_
