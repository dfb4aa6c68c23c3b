#include "app_common.h"

#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "perchland/generation/generation.h"
#include "perchland/io/data_files.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"

namespace perchland {
namespace app {

AircraftParams LoadAircraftOrDefault(const std::string& path) {
  return LoadAircraft(path.empty() ? BundledDataFile("aircraft/aerosonde.yaml") : path);
}

Scenario LoadScenarioOrDefault(const std::string& path) {
  return LoadScenario(path.empty() ? BundledDataFile("scenarios/nominal.yaml") : path);
}

void ParseShard(const std::string& flag, int runs, int* index, int* count) {
  *index = 0;
  *count = 1;
  if (flag.empty()) return;
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(flag.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n)
    throw InputError("--shard: expected i/n with 0 <= i < n (e.g. 0/4), not '" + flag + "'");
  if (n > runs)
    throw InputError("--shard: " + std::to_string(n) + " shards for " + std::to_string(runs) +
                     " runs (at most one shard per run)");
  *index = i;
  *count = n;
}

void RequireFinite(const char* name, double value) {
  if (!std::isfinite(value))
    throw InputError(std::string("--") + name + ": must be a finite number");
}

std::vector<double> ParseNumbers(const char* name, const std::string& value, size_t count) {
  std::vector<double> out;
  std::stringstream in(value);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(v))
      throw InputError(std::string("--") + name + ": '" + item + "' is not a finite number");
    out.push_back(v);
  }
  if (out.size() != count) {
    throw InputError(std::string("--") + name + ": needs " + std::to_string(count) +
                     " comma-separated numbers, got " + std::to_string(out.size()));
  }
  return out;
}

namespace {

std::vector<double> ParseSome(const char* name, const std::string& value, size_t lo, size_t hi) {
  const size_t n = static_cast<size_t>(std::count(value.begin(), value.end(), ',')) + 1;
  if (n < lo || n > hi) {
    throw InputError(std::string("--") + name + ": needs " + std::to_string(lo) + " to " +
                     std::to_string(hi) + " comma-separated numbers, got '" + value + "'");
  }
  return ParseNumbers(name, value, n);
}

int ParseDelay(const char* name, int steps) {
  if (steps != 0 && steps != 1) throw InputError(std::string("--") + name + ": must be 0 or 1");
  return steps;
}

}  // namespace

void ParseNamedValues(const char* flag, const std::string& value,
                      const std::vector<std::pair<std::string, double*>>& keys) {
  std::stringstream in(value);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.first == key; });
    if (eq == std::string::npos || it == keys.end()) {
      std::string names;
      for (const auto& k : keys) names += (names.empty() ? "" : ", ") + k.first;
      throw InputError(std::string("--") + flag + ": '" + item +
                       "' is not name=value with a name of " + names);
    }
    *it->second = ParseNumbers(flag, item.substr(eq + 1), 1)[0];
  }
}

FaultInjection ParseFaults(const std::string& value) {
  FaultInjection f;
  double burst = f.burst_steps;
  ParseNamedValues("faults", value,
                   {{"measurement_missing", &f.measurement_missing},
                    {"measurement_nan", &f.measurement_nan},
                    {"measurement_stale", &f.measurement_stale},
                    {"nmpc_failure", &f.nmpc_failure},
                    {"late_step", &f.late_step},
                    {"replan_failure", &f.replan_failure},
                    {"burst", &burst}});
  if (!(burst >= 1 && burst <= 1e6 && burst == std::floor(burst)))
    throw InputError("--faults: burst must be a whole number of steps >= 1");
  f.burst_steps = static_cast<int>(burst);
  std::string error;
  if (!f.Validate(&error)) throw InputError("--faults: " + error);
  return f;
}

void ApplyPlantFlags(const PlantFlags& f, PlantSpec* p) {
  if (!f.wind_error.empty()) {
    const std::vector<double> v = ParseSome("wind_error", f.wind_error, 1, 2);
    p->wind_error_us = v[0];
    p->wind_error_ws = v.size() > 1 ? v[1] : 0.0;
  }
  if (!f.wind_change.empty()) {
    p->wind_changes.clear();
    std::stringstream in(f.wind_change);
    std::string item;
    while (std::getline(in, item, ';')) {
      const std::vector<double> v = ParseSome("wind_change", item, 2, 4);
      WindChange c;
      c.time = v[0];
      c.us = v[1];
      c.ws = v.size() > 2 ? v[2] : 0.0;
      c.ramp = v.size() > 3 ? v[3] : 0.0;
      p->wind_changes.push_back(c);
    }
  }
  if (!f.mismatch.empty()) {
    ModelMismatch& m = p->mismatch;
    ParseNamedValues("mismatch", f.mismatch,
                     {{"lift", &m.lift},
                      {"drag", &m.drag},
                      {"moment", &m.moment},
                      {"mass", &m.mass},
                      {"inertia", &m.inertia},
                      {"propeller", &m.propeller}});
  }
  if (f.sensor_noise >= 0.0) p->sensors.noise = DefaultSensorNoise().Scaled(f.sensor_noise);
  if (f.sensor_delay >= 0) p->sensors.delay_steps = ParseDelay("sensor_delay", f.sensor_delay);
  if (f.actuator_lag >= 0.0) p->actuator.time_constant = f.actuator_lag;
  if (f.actuator_delay >= 0)
    p->actuator.delay_steps = ParseDelay("actuator_delay", f.actuator_delay);
}

void ApplyRestorationFlag(int restoration_after, GenerationOptions* options) {
  if (restoration_after < 0) throw InputError("--restoration_after: must not be negative");
  for (ColdStartPath& path : options->cold_start_paths)
    if (path.thrust_weight_factor <= 1.0) path.restoration_after = restoration_after;
}

void ApplyReplanFlags(const ReplanFlags& flags, InFlightReplanOptions* replanning) {
  RequireFinite("replan_wind_threshold", flags.wind_threshold);
  if (!(flags.wind_threshold > 0)) throw InputError("--replan_wind_threshold: must be positive");
  RequireFinite("replan_vertical_wind_threshold", flags.vertical_wind_threshold);
  if (flags.vertical_wind_threshold < 0)
    throw InputError("--replan_vertical_wind_threshold: must not be negative");
  RequireFinite("replan_max_seconds", flags.max_seconds);
  if (!(flags.max_seconds > 0)) throw InputError("--replan_max_seconds: must be positive");
  if (!(flags.max_wind_step > 0))
    throw InputError("--replan_max_wind_step: must be positive (inf: the whole change)");
  RequireFinite("replan_wind_persistence", flags.wind_persistence);
  if (flags.wind_persistence < 0)
    throw InputError("--replan_wind_persistence: must not be negative");
  replanning->wind_threshold = flags.wind_threshold;
  replanning->vertical_wind_threshold = flags.vertical_wind_threshold;
  replanning->replan.generation.max_seconds = flags.max_seconds;
  replanning->max_wind_step = flags.max_wind_step;
  replanning->wind_persistence = flags.wind_persistence;
}

void ApplyWindChangeDetection(const std::string& value, EstimatorOptions* estimator) {
  if (value.empty()) return;
  if (value == "off") {
    estimator->wind_change_window = 0.0;
    return;
  }
  const std::vector<double> v = ParseNumbers("wind_change_detection", value, 2);
  if (!(v[0] > 0) || v[1] < 0)
    throw InputError(
        "--wind_change_detection: WINDOW must be positive and THRESHOLD >= 0 (or 'off')");
  estimator->wind_change_window = v[0];
  estimator->wind_change_threshold = v[1];
}

void ApplyModelMonitor(const std::string& value, EstimatorOptions* estimator) {
  if (value.empty()) return;
  if (value == "off") {
    estimator->model_monitor_gate = 0.0;
    return;
  }
  const std::vector<double> v = ParseSome("model_monitor", value, 1, 3);
  if (!(v[0] > 0) || (v.size() > 1 && v[1] < 0) || (v.size() > 2 && v[2] < 0))
    throw InputError(
        "--model_monitor: GATE must be positive, EARLIEST and PERSISTENCE >= 0 (or 'off')");
  estimator->model_monitor_gate = v[0];
  if (v.size() > 1) estimator->model_monitor_earliest_time = v[1];
  if (v.size() > 2) estimator->model_monitor_persistence = v[2];
}

namespace {
// `value` of the flag `flag` as it is: finite and >= 0. Throws InputError naming the flag.
double NonNegativeAbortFlag(double value, const char* flag) {
  RequireFinite(flag, value);
  if (value < 0) throw InputError(std::string("--") + flag + ": must not be negative");
  return value;
}
}  // namespace

void ApplyAbortFlags(const AbortFlags& flags, AbortOptions* abort) {
  abort->arrival_airspeed_margin =
      NonNegativeAbortFlag(flags.airspeed_margin, "abort_airspeed_margin");
  abort->arrival_height_margin = NonNegativeAbortFlag(flags.height_margin, "abort_height_margin");
  abort->mismatch_airspeed_margin =
      NonNegativeAbortFlag(flags.mismatch_margin, "abort_mismatch_margin");
  abort->decision_before_tf = NonNegativeAbortFlag(flags.decision_time, "abort_decision_time");
  abort->late_decision_before_tf =
      NonNegativeAbortFlag(flags.late_decision_time, "abort_late_decision_time");
  abort->early_prediction_aborts = flags.on_either_prediction;
}

void ApplyArrivalTimeFlags(const std::string& tf, const std::string& tf_range, Scenario* s) {
  if (tf.empty() && tf_range.empty()) return;
  if (!tf.empty() && tf != "free") {
    if (!tf_range.empty()) throw InputError("--tf_range: needs --tf=free, not --tf=" + tf);
    s->tf = ParseNumbers("tf", tf, 1)[0];
    s->tf_range.reset();
    return;
  }
  Interval range = s->tf_range.value_or(Interval{15.0, 90.0});
  if (!tf_range.empty()) {
    const std::vector<double> v = ParseNumbers("tf_range", tf_range, 2);
    if (v[0] > v[1]) throw InputError("--tf_range: " + tf_range + " has lo above hi");
    range = Interval{v[0], v[1]};
  }
  s->tf_range = range;
  s->tf = std::clamp(s->tf, range.lo, range.hi);
}

bool FlagSet(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

void MakeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError(path + ": cannot create directory: " + ec.message());
}

Trajectory LoadOrGenerateReference(const std::string& path, const AircraftParams& aircraft,
                                   Scenario* scenario, std::string* source,
                                   std::optional<Multipliers>* multipliers) {
  if (!path.empty()) {
    if (scenario->tf_range)
      throw InputError("--reference: " + path +
                       ": a free t_f cannot be tracked; give the reference's t_f (--tf=T)");
    Trajectory reference = ReadTrajectoryCsv(path, scenario->tf);
    CheckReferenceFitsScenario(path, reference, *scenario);
    *source = path;
    return reference;
  }
  LOG(INFO) << "no --reference: generating one";
  GenerationOptions go;
  go.log_progress = false;
  const GenerationResult g = GenerateLanding(aircraft, *scenario, go);
  if (!g.Feasible()) throw InputError("no reference: " + g.reason);
  if (g.arrival_time) *scenario = scenario->WithArrivalTime(g.arrival_time->tf);
  *source = "generated (" + g.BriefReport() + ")";
  if (multipliers) *multipliers = g.multipliers;
  return g.trajectory;
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnInterrupt(int signal) {
  if (g_stop.exchange(true)) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}
}  // namespace

const std::atomic<bool>* StopOnInterrupt() {
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  return &g_stop;
}

bool Verbose() { return FLAGS_minloglevel < 2; }

void Init(int* argc, char*** argv, const char* usage) {
  // A file size limit (ulimit -f) fails the write with EFBIG, reported with the file's name,
  // instead of killing the process mid-study.
  std::signal(SIGXFSZ, SIG_IGN);
  FLAGS_logtostderr = true;
  gflags::SetUsageMessage(usage);
  gflags::ParseCommandLineFlags(argc, argv, true);
  google::InitGoogleLogging((*argv)[0]);
}

}  // namespace app
}  // namespace perchland
