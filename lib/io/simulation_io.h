// Files of the tracking studies: run_NNN.csv (one row per control step) and the
// Monte Carlo summary.json.
#ifndef PERCHLAND_IO_SIMULATION_IO_H_
#define PERCHLAND_IO_SIMULATION_IO_H_

#include <optional>
#include <string>
#include <vector>

#include "perchland/problem/scenario.h"
#include "perchland/tracking/simulation.h"

namespace perchland {

// Header: t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha (the plant's state, the commands,
// the air data), then the reference (x_ref ... delta_t_ref), gust_u, gust_w, the plant's steady
// wind (wind_us, wind_ws), the NMPC's (wind_us_est, wind_ws_est) and the estimator's standard
// deviations of it (wind_us_std, wind_ws_std; 0 without the estimator), the wind changes it has
// detected so far (wind_changes, state_estimator.h), the state the NMPC was
// given (x_est ... omega_y_est), the applied inputs (delta_e_applied, delta_t_applied), the scale
// factors of the model the NMPC predicted with (lift_scale_est, drag_scale_est,
// moment_scale_est), solve_ms (the control step) and status. Written atomically.
void WriteSimulationCsv(const std::string& path, const SimulationLog& log);

// summary.json of a Monte Carlo ("partial": true when it stopped early); per_run from
// summary.records.
std::string MonteCarloSummaryJson(const MonteCarloSummary& summary, const Scenario& scenario,
                                  const std::string& reference_source);

// The plant (scenario.plant) and the controller's view (estimate_state and the estimator's
// settings) as a JSON object.
std::string PlantJson(const PlantSpec& plant, bool estimate_state,
                      const EstimatorOptions& estimator);

// What makes two studies' runs interchangeable: the reference (its values), the scenario,
// the base seed, the gusts and the NMPC settings. Stored with each run record; a record
// with another fingerprint is not resumed from.
std::string MonteCarloFingerprint(const MonteCarloOptions& options, const Scenario& scenario,
                                  const Trajectory& reference);

// run_NNN.json: one run's record, every double exactly (17 significant digits), with the
// fingerprint. Written atomically, after the run's CSV, so that it marks a complete run.
void WriteRunRecord(const std::string& path, const RunRecord& record,
                    const std::string& fingerprint);
// The record at `path` when the file exists, parses, holds `fingerprint` and, when
// `csv_path` is given, that CSV exists with one row per step; nullopt otherwise.
std::optional<RunRecord> ReadRunRecord(const std::string& path, const std::string& fingerprint,
                                       const std::string& csv_path = "");

// One run's events as compact JSON texts (the Python module's dicts are parsed from them):
// the requirements at t_f as run_NNN.json holds them (met, failed, x, z, Va, xdot,
// airspeed_ok, height_ok, position_ok); the re-plans (an array: t, handover_t, seconds, late,
// trigger, wind_us, wind_ws, lift_scale, drag_scale, moment_scale, status, handed_over,
// time_limit_reached, tf, objective, reason); the go-around (t, reason, safe, safe_t,
// failure); the predicted arrival (its requirements' keys, state, steps, seconds).
std::string RequirementsJson(const RequirementsResult& requirements);
std::string ReplanEventsJson(const std::vector<ReplanEvent>& replans);
std::string AbortJson(const AbortRecord& abort);
std::string ArrivalPredictionJson(const ArrivalPrediction& prediction);
// The faults' counts (run_NNN.json's and summary.json's "faults").
std::string FaultCountsJson(const FaultCounts& counts);

// Checks that a reference read from a file fits the scenario: its dt, its length (at least
// t_f + T_p), its start at (x0, z0). Throws InputError naming the file and the mismatch.
void CheckReferenceFitsScenario(const std::string& path, const Trajectory& reference,
                                const Scenario& scenario);

}  // namespace perchland

#endif  // PERCHLAND_IO_SIMULATION_IO_H_
