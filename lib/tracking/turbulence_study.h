// The tracking margin against gust intensity: the gusty Monte Carlo of docs/method.md, "Gusts",
// "Success at t_f" run at several driving-noise levels, with the gust clip as given or lifted. The
// paper has one level (std 0.5, clip 0.2 m/s); the curve tells how far from the edge that level is.
#ifndef PERCHLAND_TURBULENCE_STUDY_H_
#define PERCHLAND_TURBULENCE_STUDY_H_

#include <functional>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/simulation.h"

namespace perchland {

struct TurbulenceLevel {
  double noise_std = 0.5;  // driving white noise standard deviation (GustSpec::noise_std)
  double clip = 0.2;       // |gust| bound [m/s]; kInf lifts it
};

struct TurbulenceLevelResult {
  TurbulenceLevel level;
  MonteCarloSummary summary;  // without per-run logs
  double met_fraction = 0.0;
  double met_ci_lo = 0.0, met_ci_hi = 0.0;  // Wilson score 95 % interval of met_fraction
};

// The Monte Carlo case of a level: `scenario` with the level's gusts, `simulation` with the
// gusts on.
MonteCarloCase TurbulenceCase(const Scenario& scenario, const SimulationOptions& simulation,
                              const TurbulenceLevel& level);

// Driving-noise std 0.25, 0.5, 0.75, 1.0, each with the scenario's clip and with it lifted.
std::vector<TurbulenceLevel> DefaultTurbulenceLevels(const GustSpec& gusts);

// Wilson score interval of a binomial proportion: `successes` of `trials` at normal
// quantile z (1.96: 95 %). Precondition: trials > 0.
void WilsonInterval(int successes, int trials, double z, double* lo, double* hi);

// Runs options.runs gusty landings per level (seeds options.seed, +1, ... at every level, so
// the levels differ only by the intensity). `progress` gets (runs done, runs in all).
// `configure_level` may set a level's Monte Carlo options before it runs (its on_run, done
// and stop: streaming and resuming per level); it gets the level's scenario.
// A level stopped early (options.stop) has summary.partial set, and the later levels are
// not run (their summaries have no records).
std::vector<TurbulenceLevelResult> RunTurbulenceStudy(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<TurbulenceLevel>& levels, MonteCarloOptions options,
    const std::function<void(int done, int total)>& progress = nullptr,
    const std::function<void(int level, const Scenario& level_scenario,
                             MonteCarloOptions* options)>& configure_level = nullptr);

}  // namespace perchland

#endif  // PERCHLAND_TURBULENCE_STUDY_H_
