// One NMPC step (Release), warm-started along gusty closed-loop landings of the nominal
// reference, the 24000 steps of the 100-run study (seeds 1-100) and the 240000 of the 1000-run
// one: only Step() is timed (manual time); the plant runs between steps.
//   build/bench/nmpc_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/gusts.h"
#include "perchland/tracking/nmpc.h"
#include "perchland/tracking/sensors.h"
#include "perchland/tracking/simulation.h"
#include "perchland/tracking/state_estimator.h"

namespace perchland {
namespace {

// The nominal aircraft, scenario and reference, generated once for all benchmarks.
struct Fixture {
  AircraftParams aircraft;
  Scenario scenario;
  Trajectory reference;
};
const Fixture& NominalFixture() {
  static const Fixture f = [] {
    Fixture x;
    x.aircraft = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
    x.scenario = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
    GenerationOptions go;
    go.log_progress = false;
    x.reference = GenerateLanding(x.aircraft, x.scenario, go).trajectory;
    return x;
  }();
  return f;
}

// Steal time of the whole machine so far [s] (the "steal" column of /proc/stat's cpu line:
// time the hypervisor ran something else while this VM wanted the CPU), or -1 if unknown.
double StealSeconds() {
  std::ifstream in("/proc/stat");
  std::string line;
  if (!std::getline(in, line) || line.rfind("cpu ", 0) != 0) return -1.0;
  std::istringstream f(line.substr(4));
  long long v[8] = {0};
  for (long long& x : v)
    if (!(f >> x)) return -1.0;
  return static_cast<double>(v[7]) / sysconf(_SC_CLK_TCK);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

void BM_NmpcStep(benchmark::State& state) {
  const Fixture& f = NominalFixture();
  const AircraftParams& a = f.aircraft;
  const Scenario& s = f.scenario;
  const Trajectory& ref = f.reference;
  NmpcTracker tracker(a, s, ref);
  std::uint64_t seed = 1;
  auto gust = std::make_unique<DrydenGust>(s.gusts, s.dt, seed);
  State x = ref.StateAt(0);
  int k = 0;
  double max_seconds = 0.0, max_cpu_seconds = 0.0;
  std::vector<double> step_ms;
  step_ms.reserve(state.max_iterations);
  int not_converged = 0;
  long long sqp_iterations = 0, qp_iterations = 0;
  const double steal0 = StealSeconds();
  // Thread CPU time next to wall time: on this VM a step's wall time occasionally includes
  // tens of milliseconds the hypervisor gave to someone else.
  auto cpu_now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  for (auto _ : state) {
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    const NmpcStepReport r = tracker.Step(k, x);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    max_cpu_seconds = std::max(max_cpu_seconds, cpu_now() - c0);
    state.SetIterationTime(sec);
    max_seconds = std::max(max_seconds, sec);
    step_ms.push_back(1e3 * sec);
    not_converged += !r.converged;
    sqp_iterations += r.outer_iterations;
    qp_iterations += r.inner_iterations;
    const Eigen::Vector2d g = gust->Next();
    const Wind air = s.WindWithGust(g[0], g[1]);
    x = PlantStep(a, x, r.input, air, s.dt, SimulationOptions().substeps);
    if (++k == s.ArcsToTf()) {  // next landing, next seed
      k = 0;
      x = ref.StateAt(0);
      tracker.Reset();
      gust = std::make_unique<DrydenGust>(s.gusts, s.dt, ++seed);
    }
  }
  state.counters["p50_ms"] = Percentile(step_ms, 0.5);
  state.counters["p99_ms"] = Percentile(step_ms, 0.99);
  state.counters["p999_ms"] = Percentile(step_ms, 0.999);
  state.counters["max_ms"] = 1e3 * max_seconds;
  state.counters["max_cpu_ms"] = 1e3 * max_cpu_seconds;
  state.counters["not_converged"] = not_converged;
  state.counters["sqp_per_step"] = static_cast<double>(sqp_iterations) / step_ms.size();
  state.counters["qp_ip_per_step"] = static_cast<double>(qp_iterations) / step_ms.size();
  const double steal1 = StealSeconds();
  if (steal0 >= 0 && steal1 >= 0) state.counters["steal_ms"] = 1e3 * (steal1 - steal0);
}
// The steps of the 100-run study (seeds 1-100) and of the 1000-run one (seeds 1-1000).
BENCHMARK(BM_NmpcStep)->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(24000);
BENCHMARK(BM_NmpcStep)->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(240000);

// One step of the controller's estimator (Predict + Update), the default filter with its model
// monitor off (arg 0) and on (arg 1: the offset-free filter beside it), along the 24 s gusty
// closed loops of seeds 1-10 flown on the sensors (the documented noise): each run's plant
// states, gusts and applied inputs are recorded first, then the filter alone is timed on the
// measurements they give.
//   build/bench/nmpc_bench --benchmark_filter=Estimator --benchmark_repetitions=5
void BM_EstimatorStep(benchmark::State& state) {
  const Fixture& f = NominalFixture();
  Scenario s = f.scenario;
  s.plant.sensors.noise = DefaultSensorNoise();
  struct Run {
    std::vector<Measurement> y;
    std::vector<Input> u;
  };
  static const std::vector<Run> runs = [&] {
    std::vector<Run> out;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      SimulationOptions o;
      o.seed = seed;
      o.estimate_state = true;
      const SimulationLog log = SimulateLanding(f.aircraft, s, f.reference, o);
      Sensors sensors(s.plant.sensors.noise, seed);
      Run r;
      for (const SimulationStep& st : log.steps) {
        const Wind air{st.true_wind.us, st.true_wind.ws, st.gust_u, st.gust_w};
        r.y.push_back(sensors.Sample(st.state, air));
        r.u.push_back(st.applied_input);
      }
      out.push_back(r);
    }
    return out;
  }();
  EstimatorOptions eo;
  eo.model_monitor_gate = state.range(0) ? EstimatorOptions().model_monitor_gate : 0.0;
  std::vector<double> step_ms;
  size_t run = 0, k = 1;
  auto filter =
      std::make_unique<StateWindEstimator>(f.aircraft, s.dt, eo, runs[0].y[0], s.SteadyWind());
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    filter->Predict(runs[run].u[k - 1]);
    filter->Update(runs[run].y[k]);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(sec);
    step_ms.push_back(1e3 * sec);
    if (++k == runs[run].y.size()) {  // next run
      run = (run + 1) % runs.size();
      k = 1;
      filter = std::make_unique<StateWindEstimator>(f.aircraft, s.dt, eo, runs[run].y[0],
                                                    s.SteadyWind());
    }
  }
  state.counters["p50_ms"] = Percentile(step_ms, 0.5);
  state.counters["p999_ms"] = Percentile(step_ms, 0.999);
}
BENCHMARK(BM_EstimatorStep)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(2400);

// The paper's study: 100 gusty landings on all cores.
void BM_MonteCarlo100(benchmark::State& state) {
  const Fixture& f = NominalFixture();
  const AircraftParams& a = f.aircraft;
  const Scenario& s = f.scenario;
  const Trajectory& ref = f.reference;
  MonteCarloOptions mo;
  mo.runs = 100;
  mo.keep_logs = false;
  int met = 0;
  for (auto _ : state) met = RunMonteCarlo(a, s, ref, mo).met_requirements;
  state.counters["met_requirements"] = met;
}
BENCHMARK(BM_MonteCarlo100)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace perchland
