// summary.json of a generation run: status, objective, feasibility figures (from the
// independent re-integration), solver statistics, phases and the scenario it solved.
#ifndef PERCHLAND_IO_SUMMARY_JSON_H_
#define PERCHLAND_IO_SUMMARY_JSON_H_

#include <string>
#include <vector>

#include "perchland/generation/generation.h"
#include "perchland/io/atomic_file.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// The summary as a JSON text (pretty-printed).
std::string GenerationSummaryJson(const GenerationResult& result, const Scenario& scenario);

// Pieces of the summary as compact JSON texts, each what summary.json holds (the Python
// module's dicts are parsed from them): "phases"; the "stages" array; the verification figures
// (max_defect, max_violation, worst_constraint, max_reintegration_error,
// max_window_reintegration_error, rk4_vs_10_substeps: top-level keys of summary.json).
std::string PhasesJson(const LandingPhases& phases);
std::string StagesJson(const std::vector<StageReport>& stages);
std::string VerificationJson(const VerificationReport& verification);

// Its "arrival_time" object (a free t_f's search: range, tf, tf_start, infeasible_over_range,
// time_limit_reached, samples), compact; the Python module's dict is parsed from it.
std::string ArrivalTimeJson(const ArrivalTimeReport& report);

}  // namespace perchland

#endif  // PERCHLAND_IO_SUMMARY_JSON_H_
