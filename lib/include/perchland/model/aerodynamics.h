// Blended pre/post-stall aerodynamic coefficients (SPEC section 1). Templated on the scalar
// so that double, ceres::Jet and nested Jets share one implementation.
#ifndef PERCHLAND_MODEL_AERODYNAMICS_H_
#define PERCHLAND_MODEL_AERODYNAMICS_H_

#include <cmath>

#include "perchland/model/aircraft_params.h"

namespace perchland {

// sigma(a) = 1 / (1 + exp(-Mt (a - a0))): 0 pre-stall, 1 post-stall.
template <typename T>
T StallBlend(const AircraftParams& p, const T& alpha) {
  using std::exp;
  return T(1.0) / (T(1.0) + exp(-p.M_blend * (alpha - p.alpha0_blend)));
}

// CL(a) = (1 - sigma)(CL0 + CLa a) + sigma sin(2a).
template <typename T>
T LiftCoefficient(const AircraftParams& p, const T& alpha) {
  using std::sin;
  const T sigma = StallBlend(p, alpha);
  return (T(1.0) - sigma) * (p.CL_0 + p.CL_alpha * alpha) + sigma * sin(T(2.0) * alpha);
}

// CD(a) = (1 - sigma)(CDp + (CL0 + CLa a)^2 / (pi e AR)) + sigma 2 sin^2(a).
template <typename T>
T DragCoefficient(const AircraftParams& p, const T& alpha) {
  using std::sin;
  const T sigma = StallBlend(p, alpha);
  const T cl_lin = p.CL_0 + p.CL_alpha * alpha;
  const T sa = sin(alpha);
  return (T(1.0) - sigma) * (p.CD_p + cl_lin * cl_lin / (M_PI * p.e * p.AspectRatio())) +
         sigma * T(2.0) * sa * sa;
}

// Static pitching-moment coefficient Cm0 + Cma a (rate and elevator terms are added in
// the dynamics, where q and Va are known).
template <typename T>
T StaticMomentCoefficient(const AircraftParams& p, const T& alpha) {
  return p.Cm_0 + p.Cm_alpha * alpha;
}

}  // namespace perchland

#endif  // PERCHLAND_MODEL_AERODYNAMICS_H_
