#include "perchland/tracking/go_around.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "perchland/internal/option_checks.h"
#include "perchland/model/dynamics.h"

namespace perchland {

bool GoAroundOptions::Validate(std::string* error) const {
  return internal::OptionChecks("GoAroundOptions")
      .That(std::isfinite(pitch), "pitch", "must be finite")
      .Above("pitch_gain", pitch_gain, 0.0)
      .AtLeast("pitch_rate_gain", pitch_rate_gain, 0.0)
      .That(throttle >= 0.0 && throttle <= 1.0, "throttle", "must be in [0, 1]")
      .Above("safe_height", safe_height, 0.0)
      .AtLeast("net_clearance", net_clearance, 0.0)
      .Above("max_time", max_time, 0.0)
      .Done(error);
}

Input GoAroundInput(const Scenario& s, const GoAroundOptions& o, const State& x) {
  // A positive elevator pitches the nose down (Cm_delta_e < 0): below the held pitch it goes up.
  const double de = o.pitch_gain * (x[kTheta] - o.pitch) + o.pitch_rate_gain * x[kOmegaY];
  Input u;
  u << std::clamp(de, s.delta_e.lo, s.delta_e.hi),
      std::clamp(o.throttle, s.delta_t.lo, s.delta_t.hi);
  return u;
}

GoAroundState JudgeGoAround(const Scenario& s, const GoAroundOptions& o, const State& previous,
                            const State& x, double elapsed, std::string* why) {
  std::ostringstream os;
  const double net_top = s.net_z.lo;
  if (!x.allFinite()) {
    os << "the go-around diverged";
  } else if (x[kZ] >= 0.0) {
    os << "the go-around reached the ground at x = " << x[kX] << " m";
  } else if (previous[kX] < s.net_x && x[kX] >= s.net_x && x[kZ] > net_top - o.net_clearance) {
    os << "the go-around crossed the net's plane at z = " << x[kZ] << " m, within "
       << o.net_clearance << " m of its top";
  } else if (x[kZ] <= net_top - o.safe_height) {
    return GoAroundState::kSafe;
  } else if (elapsed >= o.max_time) {
    os << "the go-around did not reach the safe height in " << o.max_time << " s";
  } else {
    return GoAroundState::kFlying;
  }
  *why = os.str();
  return GoAroundState::kFailed;
}

GoAroundPrediction PredictGoAround(const AircraftParams& aircraft, const Scenario& s,
                                   const GoAroundOptions& o, const State& x0, const Wind& wind,
                                   double margin) {
  const Wind steady{wind.us, wind.ws, 0.0, 0.0};
  GoAroundPrediction p;
  p.min_height = std::numeric_limits<double>::infinity();
  State x = x0;
  for (int k = 1;; ++k) {
    const State previous = x;
    x = Rk4Step<double>(aircraft, x, GoAroundInput(s, o, x), steady, s.dt);
    p.min_height = std::min(p.min_height, -x[kZ]);
    // Judged `margin` lower: the ground and the net's top that much higher.
    State lowered = x, lowered_previous = previous;
    lowered[kZ] += margin;
    lowered_previous[kZ] += margin;
    const GoAroundState g = JudgeGoAround(s, o, lowered_previous, lowered, k * s.dt, &p.failure);
    if (g == GoAroundState::kFlying) continue;
    p.safe = g == GoAroundState::kSafe;
    if (p.safe) p.failure.clear();
    return p;
  }
}

}  // namespace perchland
