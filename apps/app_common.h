// Shared by the apps: default data paths, flag checks, output directories.
#ifndef PERCHLAND_APPS_APP_COMMON_H_
#define PERCHLAND_APPS_APP_COMMON_H_

#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perchland/generation/generation.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/ocp/multipliers.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/faults.h"
#include "perchland/tracking/in_flight_replan.h"
#include "perchland/tracking/simulation.h"
#include "perchland/tracking/state_estimator.h"

namespace perchland {
namespace app {

// The aircraft / scenario file of a flag value, or the bundled default when it is empty.
// Throws InputError.
AircraftParams LoadAircraftOrDefault(const std::string& path);
Scenario LoadScenarioOrDefault(const std::string& path);

// Throws InputError when the flag `name` holds a non-finite value.
void RequireFinite(const char* name, double value);

// A flag holding `count` comma-separated finite numbers ("1.5,-2,0"). Throws InputError naming
// the flag otherwise.
std::vector<double> ParseNumbers(const char* name, const std::string& value, size_t count);

// The plant flags of perch_track and perch_sweep (empty strings and negative numbers leave
// the scenario's plant as it is): --wind_error=us[,ws], --wind_change=time,us[,ws[,ramp]]
// (several separated by ';'), --mismatch=lift=0.9,mass=1.1,... , --sensor_noise=factor of
// the documented default noise, --sensor_delay=0|1, --actuator_lag=seconds,
// --actuator_delay=0|1. Throws InputError naming the flag.
struct PlantFlags {
  std::string wind_error, wind_change, mismatch;
  double sensor_noise = -1.0, actuator_lag = -1.0;
  int sensor_delay = -1, actuator_delay = -1;
};
void ApplyPlantFlags(const PlantFlags& flags, PlantSpec* plant);

// "name=value,name=value": each value (finite) into the double its name points to. Throws
// InputError naming the flag, the item and the names allowed.
void ParseNamedValues(const char* flag, const std::string& value,
                      const std::vector<std::pair<std::string, double*>>& keys);

// --faults: "measurement_missing=0.01,nmpc_failure=0.01,burst=3" (the FaultInjection fields,
// burst for burst_steps). Throws InputError naming the flag.
FaultInjection ParseFaults(const std::string& value);

// --tf and --tf_range: tf "" keeps the scenario's timing; a number fixes t_f (the interval
// dropped); "free" (or a tf_range "lo,hi") makes t_f a decision within tf_range, else the
// scenario's interval, else [15, 90] s. Throws InputError naming the flag.
void ApplyArrivalTimeFlags(const std::string& tf, const std::string& tf_range, Scenario* scenario);

// The re-planning flags perch_track and perch_sweep share: --replan_wind_threshold (the wind
// change that triggers a re-plan, InFlightReplanOptions::wind_threshold, > 0),
// --replan_vertical_wind_threshold (>= 0), --replan_max_seconds (a re-plan's wall-clock limit,
// its GenerationOptions::max_seconds, > 0) and --replan_max_wind_step (the largest wind change
// one re-plan plans for, > 0, inf allowed) and --replan_wind_persistence (how long the estimate
// stays past the threshold before a wind re-plan [s], >= 0). Throws InputError naming the flag.
struct ReplanFlags {
  double wind_threshold = 0.0, vertical_wind_threshold = 0.0, max_seconds = 0.0,
         max_wind_step = 0.0, wind_persistence = 0.0;
};
void ApplyReplanFlags(const ReplanFlags& flags, InFlightReplanOptions* replanning);

// --wind_change_detection: "" keeps the filter's default (EstimatorOptions::wind_change_window,
// wind_change_threshold), "off" turns the detection off, "WINDOW,THRESHOLD" sets both [s, m/s]
// (window > 0, threshold >= 0). Throws InputError naming the flag.
void ApplyWindChangeDetection(const std::string& value, EstimatorOptions* estimator);

// --model_monitor: "" keeps the filter's default (EstimatorOptions::model_monitor_gate, ...),
// "off" turns the monitor off, "GATE[,EARLIEST,PERSISTENCE]" sets them (gate > 0, the others
// >= 0 [s]). Throws InputError naming the flag.
void ApplyModelMonitor(const std::string& value, EstimatorOptions* estimator);

// The abort flags perch_track and perch_sweep share, each finite and >= 0:
// --abort_airspeed_margin and --abort_mismatch_margin [m/s] (AbortOptions::
// arrival_airspeed_margin, mismatch_airspeed_margin), --abort_height_margin [m]
// (arrival_height_margin), --abort_decision_time and
// --abort_late_decision_time [s] (decision_before_tf, late_decision_before_tf), and
// --abort_on_either_prediction (early_prediction_aborts). AbortOptions::enabled is left as it
// is. Throws InputError naming the flag.
struct AbortFlags {
  double airspeed_margin = 0.0, height_margin = 0.0, mismatch_margin = 0.0, decision_time = 0.0,
         late_decision_time = 0.0;
  bool on_either_prediction = false;
};
void ApplyAbortFlags(const AbortFlags& flags, AbortOptions* abort);

// --restoration_after: the direct cold-start path's restoration phase (ColdStartPath), 0 off.
// Throws InputError when negative.
void ApplyRestorationFlag(int restoration_after, GenerationOptions* options);

// --shard: "" is the whole study (0 of 1); "i/n" is shard i (0-based) of n, n <= runs.
// Throws InputError naming the flag otherwise.
void ParseShard(const std::string& flag, int runs, int* index, int* count);

// True when the flag was set on the command line.
bool FlagSet(const char* name);

// Creates the directory (and parents). Throws InputError.
void MakeDirectories(const std::string& path);

// Sets up glog to stderr and parses flags; returns argv's remaining count.
void Init(int* argc, char*** argv, const char* usage);

// The reference to track: read from `path` (checked against the scenario) or, when `path`
// is empty, the scenario's landing generated now; with a free t_f the scenario then takes the
// landing's (a file's t_f must be given: tf_range set with a path is an error). Sets *source
// to what it came from, and *multipliers (when given) to a generated landing's multipliers (a
// file has none). Throws InputError (a bad file, or no feasible landing).
Trajectory LoadOrGenerateReference(const std::string& path, const AircraftParams& aircraft,
                                   Scenario* scenario, std::string* source,
                                   std::optional<Multipliers>* multipliers = nullptr);

// Installs a SIGINT/SIGTERM handler that sets the returned flag (a study then stops after
// the cases in flight); a second signal ends the process at once.
const std::atomic<bool>* StopOnInterrupt();

// True when the final result lines should be printed (--minloglevel below 2).
bool Verbose();

}  // namespace app
}  // namespace perchland

#endif  // PERCHLAND_APPS_APP_COMMON_H_
