// Generation speed (Release): the nominal landing from the linear guess of docs/method.md, a
// warm-started re-solve from a neighbouring solution, and the model pieces inside every
// iteration.
//   build/bench/generation_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <ceres/jet.h>
#include <glog/logging.h>

#include <string>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/ocp/interior_point.h"

namespace perchland {
namespace {

const AircraftParams& Aircraft() {
  static const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  return a;
}
const Scenario& Nominal() {
  static const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  return s;
}

GenerationOptions Quiet() {
  GenerationOptions o;
  o.log_progress = false;
  return o;
}

// The direct solve's stage (a failed one is followed by the feasibility restoration).
StageReport ColdStartStage(const GenerationResult& r) {
  for (const StageReport& st : r.stages)
    if (st.stage == GenerationStage::kColdStart) return st;
  return StageReport();
}

void BM_GenerateNominalCold(benchmark::State& state) {
  int iterations = 0;
  double objective = 0.0;
  for (auto _ : state) {
    const GenerationResult r = GenerateLanding(Aircraft(), Nominal(), Quiet());
    if (r.status != GenerationStatus::kConverged) state.SkipWithError(r.reason.c_str());
    iterations = r.Totals().iterations;
    objective = r.objective;
  }
  state.counters["ip_iterations"] = iterations;
  state.counters["objective"] = objective;
}
BENCHMARK(BM_GenerateNominalCold)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Start moved 5 m, or the wind changed by 0.5 m/s: re-solve from the nominal solution.
void BM_GenerateWarm(benchmark::State& state) {
  static const GenerationResult nominal = GenerateLanding(Aircraft(), Nominal(), Quiet());
  Scenario s = Nominal();
  if (state.range(0) == 0)
    s.x0 += 5.0;
  else
    s = WithSteadyWind(s, -0.5, false);
  GenerationOptions o = Quiet();
  o.initial_guess = nominal.trajectory;
  o.warm_start_multipliers = nominal.multipliers;
  // range(1) = 1: the caller keeps the interior point's workspace from call to call.
  InteriorPoint kept;
  if (state.range(1) == 1) o.workspace = &kept;
  int iterations = 0;
  for (auto _ : state) {
    const GenerationResult r = GenerateLanding(Aircraft(), s, o);
    if (!r.Feasible()) state.SkipWithError(r.reason.c_str());
    iterations = 0;
    for (const StageReport& st : r.stages) iterations += st.iterations;
  }
  state.counters["ip_iterations"] = iterations;
  state.SetLabel(std::string(state.range(0) == 0 ? "x0 + 5 m" : "wind -0.5 m/s") +
                 (state.range(1) == 1 ? ", kept workspace" : ""));
}
BENCHMARK(BM_GenerateWarm)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Cost against horizon length: the direct solve (no homotopy) of the nominal landing on
// N = 245 / 490 / 735 / 980 arcs over the same 24.5 s (dt = 0.1 / 0.05 / 0.0333 / 0.025 s).
void BM_GenerateHorizon(benchmark::State& state) {
  Scenario s = Nominal();
  s.dt = 0.1 * 245.0 / static_cast<double>(state.range(0));
  GenerationOptions o = Quiet();
  o.cold_start_paths = {ColdStartPath()};  // the direct solve alone
  int iterations = 0;
  for (auto _ : state) {
    const GenerationResult r = GenerateLanding(Aircraft(), s, o);
    if (!r.Feasible()) state.SkipWithError(r.reason.c_str());
    iterations = ColdStartStage(r).iterations;
  }
  state.counters["ip_iterations"] = iterations;
  state.counters["ms_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_GenerateHorizon)
    ->Arg(245)
    ->Arg(490)
    ->Arg(735)
    ->Arg(980)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// Cost of one interior-point iteration against N on the wind cases' own grids (dt = 0.1 s):
// u_s = 0 / -2 / -4 / -6 m/s have N = 245 / 445 / 645 / 845 arcs (t_f = 24 - 10 u_s). The
// first 40 iterations of the interior point from the linear guess, with the exact Hessian
// (range(1) = 1) or Gauss-Newton steps (0), on range(2) threads (the same iterates either
// way); backtracking included. The time per iteration is the benchmark's own.
void BM_IterationCost(benchmark::State& state) {
  constexpr int kIterations = 40;
  const Scenario s = WithSteadyWind(Nominal(), -static_cast<double>(state.range(0)));
  const TrimResult trim = ComputeTrim(Aircraft(), s.airspeed0, s.SteadyWind());
  const ShootingTranscription ocp = BuildLandingOcp(Aircraft(), s, TrimmedStart(s, trim));
  const Trajectory guess = LinearInitialGuess(ocp, s, trim);
  InteriorPointOptions o;
  o.max_iterations = kIterations;
  o.exact_hessian_after_error = state.range(1) == 1 ? 0.0 : -1.0;
  o.log_progress = false;
  o.threads = static_cast<int>(state.range(2));
  InteriorPoint solver;  // its workspace and threads kept from one solve to the next
  for (auto _ : state) {
    Trajectory t = guess;
    Multipliers m;
    const InteriorPointSummary sum = solver.Solve(ocp, o, &t, &m);
    if (sum.iterations != kIterations) state.SkipWithError("the solve stopped early");
  }
  state.counters["arcs"] = ocp.num_arcs;
  state.counters["ms_per_iteration"] = benchmark::Counter(
      kIterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(state.range(1) == 1 ? "exact Hessian" : "Gauss-Newton") + ", " +
                 std::to_string(state.range(2)) + " thread(s)");
}
BENCHMARK(BM_IterationCost)
    ->ArgsProduct({{0, 2, 4, 6}, {1, 0}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);

void BM_Rk4StepDouble(benchmark::State& state) {
  State x;
  x << -100, -80, 14, 9, 0.6, 0.2;
  const Input u(-0.3, 0.4);
  for (auto _ : state) {
    x = Rk4Step(Aircraft(), x, u, Wind(), 0.1);
    x[kX] = -100;
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_Rk4StepDouble);

void BM_Rk4StepJacobian(benchmark::State& state) {
  using J = ceres::Jet<double, 8>;
  StateT<J> x;
  InputT<J> u;
  const double x0[6] = {-100, -80, 14, 9, 0.6, 0.2};
  for (int i = 0; i < 6; ++i) x[i] = J(x0[i], i);
  u[0] = J(-0.3, 6);
  u[1] = J(0.4, 7);
  for (auto _ : state) benchmark::DoNotOptimize(Rk4Step(Aircraft(), x, u, Wind(), 0.1));
}
BENCHMARK(BM_Rk4StepJacobian);

// The defects and inequalities of every stage at N = 845 (one line-search trial point), four
// stages per pass.
void BM_TrialDefects(benchmark::State& state) {
  const Scenario s = WithSteadyWind(Nominal(), -6.0);
  const TrimResult trim = ComputeTrim(Aircraft(), s.airspeed0, s.SteadyWind());
  const ShootingTranscription ocp = BuildLandingOcp(Aircraft(), s, TrimmedStart(s, trim));
  const Trajectory t = LinearInitialGuess(ocp, s, trim);
  Eigen::VectorXd c, g;
  for (auto _ : state) {
    ocp.Defects(t, &c);
    ocp.Inequalities(t, &g);
    benchmark::DoNotOptimize(c.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_TrialDefects)->Unit(benchmark::kMicrosecond);

// The same defects arc by arc through the scalar functor (what BM_TrialDefects' lanes replace).
void BM_TrialDefectsScalar(benchmark::State& state) {
  const Scenario s = WithSteadyWind(Nominal(), -6.0);
  const TrimResult trim = ComputeTrim(Aircraft(), s.airspeed0, s.SteadyWind());
  const ShootingTranscription ocp = BuildLandingOcp(Aircraft(), s, TrimmedStart(s, trim));
  const Trajectory t = LinearInitialGuess(ocp, s, trim);
  Eigen::VectorXd c(kStateSize * ocp.num_arcs);
  for (auto _ : state) {
    for (int k = 0; k < ocp.num_arcs; ++k)
      (*ocp.defect)(t.states.row(k).data(), t.inputs.row(k).data(), t.states.row(k + 1).data(),
                    c.data() + kStateSize * k);
    benchmark::DoNotOptimize(c.data());
  }
}
BENCHMARK(BM_TrialDefectsScalar)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace perchland
