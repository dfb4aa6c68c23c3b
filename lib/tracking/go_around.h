// The abort of a landing (docs/method.md, "Abort"): a go-around at full throttle with the pitch
// held by a PD law on the elevator, climbing away over the net to a safe height.
#ifndef PERCHLAND_TRACKING_GO_AROUND_H_
#define PERCHLAND_TRACKING_GO_AROUND_H_

#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"

namespace perchland {

struct GoAroundOptions {
  double pitch = 0.7853981633974483;  // held pitch [rad] (45 deg)
  double pitch_gain = 1.5;            // elevator per pitch error [rad/rad]
  double pitch_rate_gain = 0.5;       // elevator per pitch rate [rad/(rad/s)]
  double throttle = 1.0;              // [0, 1]
  // Reached the safe height: z <= net top - safe_height [m] (z down).
  double safe_height = 20.0;
  // Clearance above the net's top [m] when it crosses the net's plane.
  double net_clearance = 2.0;
  double max_time = 20.0;  // [s] to reach the safe height

  // True when every field is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

// The go-around's command at state x: the pitch PD law on the elevator, clamped to the
// scenario's input box, and the throttle.
Input GoAroundInput(const Scenario& scenario, const GoAroundOptions& options, const State& x);

// Where a go-around stands: flying, safe (the safe height reached) or failed (the ground, the
// net or the time limit).
enum class GoAroundState { kFlying, kSafe, kFailed };
// The state after one more step at time `elapsed` [s] since the abort; *why says a failure.
GoAroundState JudgeGoAround(const Scenario& scenario, const GoAroundOptions& options,
                            const State& previous, const State& x, double elapsed,
                            std::string* why);

// A go-around flown ahead on a model: from `x` the command of GoAroundInput on the exact state,
// RK4 over the scenario's dt in the steady wind `wind` (its gust terms ignored), judged by
// JudgeGoAround as if it flew `margin` [m] lower (the ground and the net's top that much
// higher).
struct GoAroundPrediction {
  bool safe = false;
  std::string failure;      // why not, when not safe
  double min_height = 0.0;  // the lowest height above the ground after the first step [m]
};
GoAroundPrediction PredictGoAround(const AircraftParams& aircraft, const Scenario& scenario,
                                   const GoAroundOptions& options, const State& x, const Wind& wind,
                                   double margin);

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_GO_AROUND_H_
