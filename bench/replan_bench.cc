// Re-planning in flight (Release, one thread): the rest of the nominal landing from the states
// of gusty closed-loop runs at t = 2, 5, 10, 15 and 19 s, in the steady wind the plan had or
// changed by range(1) / 10 m/s. Each Replan is timed on its own; the counters give the
// distribution (median, p95, max) and how the re-plans ended; with range(2) = 1, how their J
// compares with the cold multi-start of the same problem; with range(3) = 1 the arrival time is
// free (timing.tf in [15, 90] s: the plan, the re-plans and the cold starts). With
// PERCHLAND_REPLAN_DUMP set, each re-plan's stages and fixed-t_f solves go to stderr (and with
// range(2) = 1 the cold multi-start's J, t_f and stages).
//   build/bench/replan_bench --benchmark_filter=BM_Replan/20/0
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "perchland/generation/replan.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/tracking/simulation.h"

namespace perchland {
namespace {

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

// range(0): closed-loop runs (seeds 1..); range(1): the wind change in tenths of m/s.
void BM_Replan(benchmark::State& state) {
  const AircraftParams aircraft = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  Scenario scenario = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  if (state.range(3) == 1) scenario.tf_range = Interval{15.0, 90.0};
  GenerationOptions go;
  go.log_progress = false;
  go.threads = 1;
  const GenerationResult plan = GenerateLanding(aircraft, scenario, go);
  const int runs = static_cast<int>(state.range(0));
  const double change = 0.1 * static_cast<double>(state.range(1));
  std::vector<ReplanStart> starts;
  for (int seed = 1; seed <= runs; ++seed) {
    SimulationOptions so;
    so.seed = seed;
    so.nmpc.time_budget = 1e30;
    const SimulationLog log = SimulateLanding(aircraft, scenario, plan.trajectory, so);
    for (double t : {2.0, 5.0, 10.0, 15.0, 19.0}) {
      const int k = static_cast<int>(t / scenario.dt + 0.5);
      if (k >= static_cast<int>(log.steps.size())) continue;
      ReplanStart s;
      s.now = k * scenario.dt;
      s.state = log.steps[k].state;
      s.input = log.steps[k].input;
      s.wind = Wind{scenario.wind_us + change, scenario.wind_ws, 0.0, 0.0};
      starts.push_back(s);
    }
  }
  ReplanOptions ro;
  ro.generation.log_progress = false;
  ro.generation.threads = 1;
  std::vector<double> ms, arrival_shift, solves;
  int converged = 0, feasible = 0, infeasible = 0, above_cold = 0, cold_only = 0;
  double worst_gap = 0.0;
  for (auto _ : state) {
    ms.clear();
    arrival_shift.clear();
    solves.clear();
    converged = feasible = infeasible = above_cold = cold_only = 0;
    worst_gap = 0.0;
    for (const ReplanStart& s : starts) {
      const auto t0 = std::chrono::steady_clock::now();
      const GenerationResult r = Replan(aircraft, scenario, s, plan, ro);
      ms.push_back(1e3 *
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (r.status == GenerationStatus::kConverged) ++converged;
      if (r.Feasible()) ++feasible;
      if (!r.Feasible()) ++infeasible;
      if (r.arrival_time) solves.push_back(static_cast<double>(r.arrival_time->samples.size()));
      if (std::getenv("PERCHLAND_REPLAN_DUMP")) {  // each re-plan's solves, on stderr
        std::fprintf(stderr, "replan now=%.1f %s %.0f ms:", s.now, GenerationStatusName(r.status),
                     ms.back());
        for (const StageReport& st : r.stages)
          std::fprintf(stderr, " <%s %d it %.0fms J=%.2f%s>", GenerationStageName(st.stage),
                       st.iterations, 1e3 * st.seconds, st.objective, st.converged ? "" : "!");
        if (r.arrival_time)
          for (const ArrivalTimeSample& a : r.arrival_time->samples)
            std::fprintf(stderr, " [%.1f %s%s J=%.2f %.0fms]", a.tf, a.from_guess ? "g" : "w",
                         a.status == GenerationStatus::kConverged ? "" : "!", a.objective,
                         1e3 * a.seconds);
        std::fprintf(stderr, "\n");
      }
      if (r.Feasible() && r.arrival_time)  // the arrival moved by [s]
        arrival_shift.push_back(s.now + r.arrival_time->tf -
                                plan.trajectory.tf_index * scenario.dt);
      if (state.range(2) == 0) continue;
      // Against the cold multi-start (the default cold-start paths from the linear guess) of
      // the same problem: the same start and recovery, no warm start (not timed).
      state.PauseTiming();
      const int k0 = static_cast<int>(s.now / scenario.dt + 0.5);
      InputMatrix next = plan.trajectory.inputs.bottomRows(plan.trajectory.NumArcs() - k0);
      next.row(0) = s.input.transpose();
      const Scenario rest =
          ReplanScenario(scenario, plan.trajectory.tf_index, s, ro.arrival_per_wind);
      GenerationOptions cold = go;
      cold.start = RecoveringStart(aircraft, rest, s.state, s.input, next, ro.recovery_time);
      const GenerationResult c = GenerateLanding(aircraft, rest, cold);
      if (std::getenv("PERCHLAND_REPLAN_DUMP")) {
        std::fprintf(stderr, "  cold: %s J=%.2f t_f=%.1f\n", GenerationStatusName(c.status),
                     c.objective, c.arrival_time ? c.arrival_time->tf : rest.tf);
        for (const StageReport& st : c.stages)
          std::fprintf(stderr, " <%s %d it %.0fms J=%.2f%s>", GenerationStageName(st.stage),
                       st.iterations, 1e3 * st.seconds, st.objective, st.converged ? "" : "!");
        std::fprintf(stderr, "\n");
      }
      if (c.Feasible() && !r.Feasible()) ++cold_only;
      if (c.Feasible() && r.Feasible()) {
        const double gap = (r.objective - c.objective) / c.objective;
        worst_gap = std::max(worst_gap, gap);
        if (gap > 0.01) ++above_cold;
      }
      state.ResumeTiming();
    }
  }
  state.counters["replans"] = static_cast<double>(starts.size());
  state.counters["converged"] = converged;
  state.counters["feasible"] = feasible;
  state.counters["infeasible"] = infeasible;
  state.counters["median_ms"] = Percentile(ms, 0.5);
  state.counters["p95_ms"] = Percentile(ms, 0.95);
  state.counters["max_ms"] = Percentile(ms, 1.0);
  if (!solves.empty()) {  // fixed-t_f solves per re-plan of the arrival-time search
    state.counters["solves_median"] = Percentile(solves, 0.5);
    state.counters["solves_max"] = Percentile(solves, 1.0);
  }
  if (!arrival_shift.empty()) {
    state.counters["arrival_shift_median_s"] = Percentile(arrival_shift, 0.5);
    state.counters["arrival_shift_max_s"] = Percentile(arrival_shift, 1.0);
  }
  if (state.range(2) == 1) {
    state.counters["above_cold_1pct"] = above_cold;   // landed more than 1 % above the cold J
    state.counters["worst_gap_to_cold"] = worst_gap;  // (J - J_cold) / J_cold, largest
    state.counters["cold_only"] = cold_only;          // the cold start lands, the re-plan not
  }
}
// range(2) = 1 also solves each problem by the cold multi-start, untimed, to compare J;
// range(3) = 1: a free arrival time.
BENCHMARK(BM_Replan)
    ->ArgsProduct({{20}, {0, -10, -5, 5}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace perchland
