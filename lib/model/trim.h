// Steady level flight trim (docs/method.md, "Model" sanity figures).
#ifndef PERCHLAND_MODEL_TRIM_H_
#define PERCHLAND_MODEL_TRIM_H_

#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"

namespace perchland {

struct TrimOptions {
  // Input limits the trim must respect.
  double delta_e_min = -0.6981317007977318;  // -40 deg
  double delta_e_max = 0.6981317007977318;
  double delta_t_min = 0.0;
  double delta_t_max = 1.0;
  // Search range of the trim AoA [rad]: the pre-stall branch.
  double alpha_min = -0.2;
  double alpha_max = 0.4;
  // Trim is accepted when every acceleration residual is below this.
  double residual_tolerance = 1e-9;
};

struct TrimResult {
  bool success = false;
  std::string message;  // why it failed, when it did
  double alpha = 0.0;   // = theta: zero air-relative flight-path angle
  double theta = 0.0;
  double delta_e = 0.0;
  double delta_t = 0.0;
  double max_residual = 0.0;    // max |udot|, |wdot|, |qdot| at the trim
  State state = State::Zero();  // at position (0, 0); the caller places it
  Input input = Input::Zero();
};

// Trims for wings-level flight with zero air-relative flight-path angle at airspeed Va in
// a steady wind (gust terms of `wind` are ignored). Solved with Ceres over (alpha,
// delta_e, delta_t) with the input limits as bounds; `success` is false, with a reason,
// when no trim exists within those limits.
TrimResult ComputeTrim(const AircraftParams& aircraft, double airspeed, const Wind& wind,
                       const TrimOptions& options = TrimOptions());

}  // namespace perchland

#endif  // PERCHLAND_MODEL_TRIM_H_
