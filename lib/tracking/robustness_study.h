// The robustness study (docs/method.md, "Robustness study"): the closed loop on its sensors,
// in a plant moved from the model one factor at a time (the steady wind error, a wind change
// in flight, each aerodynamic and mass coefficient, the sensor noise, the turbulence), each
// point a Monte Carlo with re-planning off and on.
#ifndef PERCHLAND_TRACKING_ROBUSTNESS_STUDY_H_
#define PERCHLAND_TRACKING_ROBUSTNESS_STUDY_H_

#include <functional>
#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/simulation.h"

namespace perchland {

// One point: `factor` moved to `value`, every other as the base scenario's, with the
// documented sensor noise (DefaultSensorNoise) unless the factor is the noise.
//   wind_error          true minus planned steady wind us [m/s]
//   wind_change_at_T    a step of the steady wind us [m/s] at T s
//   lift, drag, moment, mass, inertia, propeller   a ModelMismatch scale factor
//   sensor_noise        a multiple of DefaultSensorNoise
//   turbulence          the gusts' driving-noise std (GustSpec::noise_std), the clip kept
struct RobustnessPoint {
  std::string factor;
  double value = 0.0;
  bool replanning = false;
  std::string Label() const;  // "wind_error=-0.5 replan=on"
};

// The points of the issue that asked for the study: the wind error -1 ... +1 m/s by 0.25; wind
// changes of -1, -0.5, +0.5 m/s at 5, 10 and 15 s; each coefficient at 0.8, 0.9, 1.1, 1.2;
// the noise at 0, 1 and 2 times the default; the driving-noise levels of the turbulence study
// (0.25 ... 1.0, the clip kept). Each with re-planning off, then on.
std::vector<RobustnessPoint> DefaultRobustnessPoints();

// The Monte Carlo case of a point: `scenario` and `simulation` with the point's factor set,
// the documented sensor noise (unless the factor is the noise), the estimator on, the abort
// on, re-planning as the point says (free arrival within `arrival_range`). Throws
// std::invalid_argument for an unknown factor.
MonteCarloCase RobustnessCase(const Scenario& scenario, const SimulationOptions& simulation,
                              const RobustnessPoint& point, const Interval& arrival_range);

struct RobustnessPointResult {
  RobustnessPoint point;
  MonteCarloSummary summary;  // without per-run logs
  // Wilson score 95 % intervals of the landed, aborted and missed fractions.
  double landed_ci_lo = 0.0, landed_ci_hi = 0.0;
  double aborted_ci_lo = 0.0, aborted_ci_hi = 0.0;
  double missed_ci_lo = 0.0, missed_ci_hi = 0.0;
};

// Runs options.runs closed loops per point (the same seeds at every point). `progress` gets
// (runs done, runs in all); `configure_point` may set a point's Monte Carlo options before it
// runs (on_run, done, stop: streaming and resuming per point). A point stopped early has
// summary.partial set and the later points are not run.
std::vector<RobustnessPointResult> RunRobustnessStudy(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<RobustnessPoint>& points, const Interval& arrival_range,
    MonteCarloOptions options, const std::function<void(int done, int total)>& progress = nullptr,
    const std::function<void(int point, const Scenario& point_scenario,
                             MonteCarloOptions* options)>& configure_point = nullptr);

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_ROBUSTNESS_STUDY_H_
