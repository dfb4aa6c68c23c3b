#include "perchland/tracking/turbulence_study.h"

#include <cmath>

namespace perchland {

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
  std::vector<TurbulenceLevelResult> results;
  options.keep_logs = false;
  options.simulation.gusts = true;
  // A shard runs its block of each level's runs (RunMonteCarlo checks the shard fields).
  const bool shard_ok = options.shard_count >= 1 && options.shard_index >= 0 &&
                        options.shard_index < options.shard_count;
  const RunRange range = shard_ok
                             ? ShardRange(options.runs, options.shard_index, options.shard_count)
                             : RunRange{0, options.runs};
  const int per_level = range.end - range.first;
  const int total = per_level * static_cast<int>(levels.size());
  for (size_t i = 0; i < levels.size(); ++i) {
    Scenario s = scenario;
    s.gusts.noise_std = levels[i].noise_std;
    s.gusts.clip = levels[i].clip;
    const int before = per_level * static_cast<int>(i);
    if (progress)
      options.progress = [&progress, before, total](int done, int) {
        progress(before + done, total);
      };
    TurbulenceLevelResult r;
    r.level = levels[i];
    MonteCarloOptions level_options = options;
    if (configure_level) configure_level(static_cast<int>(i), s, &level_options);
    if (options.stop && options.stop->load()) {
      r.summary = SummarizeRuns({}, per_level);
      results.push_back(std::move(r));
      continue;
    }
    r.summary = RunMonteCarlo(aircraft, s, reference, level_options);
    r.met_fraction = static_cast<double>(r.summary.met_requirements) / r.summary.runs;
    WilsonInterval(r.summary.met_requirements, r.summary.runs, 1.96, &r.met_ci_lo, &r.met_ci_hi);
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace perchland
