// Internal to io/: the statistics part of a Monte Carlo summary.json (everything computed
// from the run records), shared by MonteCarloSummaryJson and the shard merge.
#ifndef PERCHLAND_IO_INTERNAL_MONTE_CARLO_JSON_H_
#define PERCHLAND_IO_INTERNAL_MONTE_CARLO_JSON_H_

#include <nlohmann/json.hpp>

#include "perchland/tracking/simulation.h"

namespace perchland {
namespace internal {

// runs, runs_done, partial, tracked, met_requirements, final, solve_ms, the step counts and
// per_run.
nlohmann::json MonteCarloStatisticsJson(const MonteCarloSummary& summary);

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_IO_INTERNAL_MONTE_CARLO_JSON_H_
