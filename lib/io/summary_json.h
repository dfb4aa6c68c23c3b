// summary.json of a generation run: status, objective, feasibility figures (from the
// independent re-integration), solver statistics, phases and the scenario it solved.
#ifndef PERCHLAND_IO_SUMMARY_JSON_H_
#define PERCHLAND_IO_SUMMARY_JSON_H_

#include <string>

#include "perchland/generation/generation.h"
#include "perchland/io/atomic_file.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// The summary as a JSON text (pretty-printed).
std::string GenerationSummaryJson(const GenerationResult& result, const Scenario& scenario);

}  // namespace perchland

#endif  // PERCHLAND_IO_SUMMARY_JSON_H_
