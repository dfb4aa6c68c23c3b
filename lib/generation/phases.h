// Phases of a landing read off its AoA history (paper section IV-A): stall entry when AoA
// first exceeds the critical AoA, the stable deep-stall window where AoA is steady, and the
// stall exit when AoA drops back below the critical value before the perch.
#ifndef PERCHLAND_PHASES_H_
#define PERCHLAND_PHASES_H_

#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct PhaseOptions {
  // Stable deep stall: |d alpha / dt| below this [rad/s] (0.5 deg/s) ...
  double steady_alpha_rate = 0.5 * M_PI / 180.0;
  // ... for at least this long [s].
  double min_steady_duration = 1.0;
};

struct LandingPhases {
  double critical_alpha = 0.0;     // rad
  double stall_entry_time = -1.0;  // s, first alpha > critical (-1: never)
  double deep_stall_start = -1.0;  // s, longest steady-AoA window above critical
  double deep_stall_end = -1.0;
  double deep_stall_alpha = 0.0;  // rad, mean AoA over that window
  double deep_stall_airspeed = 0.0;
  double stall_exit_time = -1.0;  // s, last drop below critical after the deep stall
  std::string Describe() const;
};

// How far a landing strays, nodes 0..t_f: the largest pitch, and the largest distance flown
// back away from the net (the most forward x reached so far minus x; a headwind that the
// plan lets carry the aircraft back).
struct LandingExtent {
  double max_pitch = 0.0;       // rad
  double max_flown_away = 0.0;  // m
};
LandingExtent MeasureExtent(const Trajectory& trajectory);

LandingPhases SegmentPhases(const AircraftParams& aircraft, const Trajectory& trajectory,
                            const Wind& wind, const PhaseOptions& options = PhaseOptions());

}  // namespace perchland

#endif  // PERCHLAND_PHASES_H_
