#include "perchland/tracking/turbulence_study.h"

#include <cmath>

namespace perchland {

MonteCarloCase TurbulenceCase(const Scenario& scenario, const SimulationOptions& simulation,
                              const TurbulenceLevel& level) {
  MonteCarloCase c{scenario, simulation};
  c.scenario.gusts.noise_std = level.noise_std;
  c.scenario.gusts.clip = level.clip;
  c.simulation.gusts = true;
  return c;
}

std::vector<TurbulenceLevel> DefaultTurbulenceLevels(const GustSpec& gusts) {
  std::vector<TurbulenceLevel> levels;
  for (const double clip : {gusts.clip, kInf})
    for (const double std : {0.25, 0.5, 0.75, 1.0}) levels.push_back({std, clip});
  return levels;
}

void WilsonInterval(int successes, int trials, double z, double* lo, double* hi) {
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  *lo = std::max(0.0, centre - half);
  *hi = std::min(1.0, centre + half);
}

std::vector<TurbulenceLevelResult> RunTurbulenceStudy(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<TurbulenceLevel>& levels, MonteCarloOptions options,
    const std::function<void(int done, int total)>& progress,
    const std::function<void(int, const Scenario&, MonteCarloOptions*)>& configure_level) {
  options.keep_logs = false;
  std::vector<MonteCarloCase> cases;
  for (const TurbulenceLevel& level : levels)
    cases.push_back(TurbulenceCase(scenario, options.simulation, level));
  std::vector<MonteCarloSummary> summaries =
      RunMonteCarloCases(aircraft, reference, cases, options, progress, configure_level);
  std::vector<TurbulenceLevelResult> results;
  for (size_t i = 0; i < levels.size(); ++i) {
    TurbulenceLevelResult r;
    r.level = levels[i];
    r.summary = std::move(summaries[i]);
    if (!r.summary.records.empty()) {
      r.met_fraction = static_cast<double>(r.summary.met_requirements) / r.summary.runs;
      WilsonInterval(r.summary.met_requirements, r.summary.runs, 1.96, &r.met_ci_lo, &r.met_ci_hi);
    }
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace perchland
