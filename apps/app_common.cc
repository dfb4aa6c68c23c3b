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
#include "perchland/io/simulation_io.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"

namespace perchland {
namespace app {

std::string DefaultDataFile(const std::string& relative) {
  const std::string source = std::string(PERCHLAND_SOURCE_DATA_DIR) + "/" + relative;
  if (std::filesystem::exists(source)) return source;
  return std::string(PERCHLAND_INSTALL_DATA_DIR) + "/" + relative;
}

AircraftParams LoadAircraftOrDefault(const std::string& path) {
  return LoadAircraft(path.empty() ? DefaultDataFile("aircraft/aerosonde.yaml") : path);
}

Scenario LoadScenarioOrDefault(const std::string& path) {
  return LoadScenario(path.empty() ? DefaultDataFile("scenarios/nominal.yaml") : path);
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
                                   Scenario* scenario, std::string* source) {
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
  FLAGS_logtostderr = true;
  gflags::SetUsageMessage(usage);
  gflags::ParseCommandLineFlags(argc, argv, true);
  google::InitGoogleLogging((*argv)[0]);
}

}  // namespace app
}  // namespace perchland
