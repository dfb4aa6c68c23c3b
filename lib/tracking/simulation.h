// Closed loop: the plant (the model's dynamics with the scenario's plant mismatch, the true
// steady wind plus Dryden gusts, RK4 with substeps, zero-order-hold input through the
// actuators) flown by the NMPC from t0 to t_f on what the sensors measure, and Monte Carlo
// studies of it (docs/method.md, "NMPC tracking", "Gusts", "The plant apart from the model",
// "Success at t_f").
#ifndef PERCHLAND_SIMULATION_H_
#define PERCHLAND_SIMULATION_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/arrival_prediction.h"
#include "perchland/tracking/faults.h"
#include "perchland/tracking/go_around.h"
#include "perchland/tracking/in_flight_replan.h"
#include "perchland/tracking/nmpc.h"
#include "perchland/tracking/requirements.h"
#include "perchland/tracking/state_estimator.h"

namespace perchland {

// One step of the plant: `substeps` RK4 steps over dt [s], the input held and the
// air (steady wind plus gust) fixed over the step.
State PlantStep(const AircraftParams& aircraft, const State& x, const Input& u, const Wind& air,
                double dt, int substeps);

// The abort of a landing (docs/method.md, "Abort"): a go-around commanded when no landing is
// left, before the decision point.
struct AbortOptions {
  bool enabled = false;
  // The decision point, t_f minus this [s]: the arrival is predicted there (predict_arrival),
  // and no abort is commanded later, but at the late decision point below.
  double decision_before_tf = 2.0;
  // A second, later decision point, t_f minus this [s] (0, or not below decision_before_tf:
  // none): taken when, at the decision point, the go-around from the state predicted for it
  // is predicted safe `late_decision_margin` [m] lower (PredictGoAround, on the aircraft the
  // arrival is predicted on); the arrival is predicted again there, and the other aborts hold
  // until it. Why: the later the arrival is predicted, the less is left of what the prediction
  // does not fly (the gusts, the filter's error): at six robustness points of 100 runs a
  // decision 1 s before t_f missed 41 runs against 64 at 2 s for 450 landings against 447;
  // but fixed at 1 s, 27 go-arounds of the study's 9800 runs failed (lift 0.9, mass 1.1 and
  // 1.2: the aircraft already low), which the prediction of the go-around keeps at 2 s: over
  // the study none failed, 148 misses against 203 (4900 runs with re-planning), 3222 landings
  // against 3211 (docs/results.md, 2026-12-25, fifth part).
  double late_decision_before_tf = 1.0;
  double late_decision_margin = 1.0;
  // Whether a miss predicted at the decision point aborts there even when the late decision
  // point is taken (false: the late point's prediction decides). Aborting on either prediction
  // misses fewer and lands fewer: over the robustness study's 4900 runs with re-planning 123
  // misses and 3157 landings, against 148 and 3222 with the late point's alone (203 and 3211
  // deciding at 2 s only; docs/results.md, 2026-12-25, fifth part).
  bool early_prediction_aborts = false;
  // Abort when the estimated position is farther than this from the plan's [m], or when a
  // re-plan finds no landing while the wind estimate is farther than wind_error [m/s] from
  // the wind of the plan flown (a plan that far off its wind does not land: docs/results.md)
  // or the estimated model's scale factors farther than model_error from the plan's.
  // A re-plan stopped by its time limit is no verdict: it counts at the decision point only.
  double position_error = 5.0;
  double wind_error = 0.3;
  double model_error = 0.1;
  // At the decision point, predict the arrival (arrival_prediction.h: the NMPC flown on the
  // estimated model and wind from the estimated state to t_f) and abort when it misses the
  // net's requirements.
  bool predict_arrival = true;
  // The predicted arrival misses too when its airspeed is within arrival_airspeed_margin of
  // c1 Va_r [m/s], or its height within arrival_height_margin of an edge of the net's opening
  // [m]; 0: the requirement itself. Why: the prediction flies no gusts, and the shadow NMPC's
  // bounds at the net are the requirements, which it rides when it has to: an arrival
  // predicted on the edge is a coin toss in the gusts of the time left. Over the robustness
  // study's 19600 runs (seeds 1-200) the arrivals predicted within 0.01 m/s of the airspeed
  // limit or 0.02 m of the net's edges landed 209 and missed 232 (without the margins 504
  // misses in all); a wider airspeed margin costs more landings a miss: the next 0.01 m/s 1.4,
  // 0.1 m/s 2.2 (docs/results.md, 2026-12-25, sixth part).
  double arrival_airspeed_margin = 0.01;
  double arrival_height_margin = 0.02;
  // The margin instead while the estimator's model monitor has judged the model off
  // (EstimatorOptions::model_monitor_gate) [m/s]: the prediction then flies an aircraft known
  // only as well as its estimated scale factors.
  double mismatch_airspeed_margin = 0.0;
  GoAroundOptions go_around;

  // True when every field is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

// How a run ended: landed (the requirements met at t_f), aborted (a go-around commanded and
// flown to the safe height) or missed (neither: the failure that matters most).
enum class RunOutcome { kLanded, kAborted, kMissed };
const char* RunOutcomeName(RunOutcome outcome);  // "landed", "aborted", "missed"

struct AbortRecord {
  double t = 0.0;      // commanded [s]
  std::string reason;  // why
  bool safe = false;   // the safe height reached
  double safe_t = 0.0;
  std::string failure;  // why the go-around failed, when it did
};

struct SimulationOptions {
  bool gusts = true;
  std::uint64_t seed = 1;
  int substeps = 10;  // RK4 steps per control period
  NmpcOptions nmpc;
  // What the controller sees (docs/method.md, "State and wind estimation"). false: the
  // plant's state, the sensors' delay kept, and the planned steady wind, as the paper flies
  // it (with sensor noise set, the state the noisy measurement implies). true: the
  // estimator's state and steady wind from the measurements alone; the NMPC predicts with
  // that wind.
  bool estimate_state = false;
  EstimatorOptions estimator;
  // Re-planning from the state the controller knows (off by default).
  InFlightReplanOptions replanning;
  AbortOptions abort;
  // A run whose position leaves the reference by more than this [m], or whose state turns
  // non-finite, is "not tracked" and stops there.
  double envelope_position_error = 10.0;
  // Faults injected into the loop (none by default; faults.h).
  FaultInjection faults;

  // True when every field (nmpc's too) is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

struct SimulationStep {
  double t = 0.0;
  State state = State::Zero();
  Input input = Input::Zero();  // commanded on [t, t + dt) (the last row repeats it)
  State reference_state = State::Zero();
  Input reference_input = Input::Zero();
  double gust_u = 0.0, gust_w = 0.0;  // body frame, held on [t, t + dt)
  // The plant's input over [t, t + dt) (the actuators' response to the commands).
  Input applied_input = Input::Zero();
  Wind true_wind;                  // the plant's steady wind at t (its gust terms zero)
  State estimate = State::Zero();  // the state the NMPC was given
  Wind wind_estimate;              // the steady wind the NMPC predicted with
  // The estimator's standard deviation of it (u_s, w_s) [m/s]; 0 without the estimator.
  double wind_us_std = 0.0, wind_ws_std = 0.0;
  // The wind changes the estimator has detected up to t (EstimatorOptions::wind_change_window).
  int wind_changes = 0;
  // The lift, drag and moment scale factors of the model the NMPC predicted with (the
  // estimator's, state_estimator.h; 1 without it).
  double lift_scale_estimate = 1.0, drag_scale_estimate = 1.0, moment_scale_estimate = 1.0;
  double airspeed = 0.0, alpha = 0.0;
  double solve_seconds = 0.0;  // the control step: the state's estimation and the NMPC step
  // The NMPC step taken here; none on the t_f row and on the row where a run left the
  // envelope (no input was computed there).
  std::optional<NmpcStepStatus> status;
};

struct SimulationLog {
  std::uint64_t seed = 0;
  std::vector<SimulationStep> steps;  // t0 .. t_f
  bool tracked = false;
  std::string reason;  // why not tracked
  RequirementsResult requirements;
  int over_budget_steps = 0;
  int fallback_steps = 0;
  int not_converged_steps = 0;      // NMPC steps that stopped short of their test (kSqp: KKT)
  int softened_steps = 0;           // kSqp: converged with a row of X_MPC violated
  double max_position_error = 0.0;  // against the reference [m]
  double final_position_error = 0.0;
  // The steady wind the NMPC predicted with minus the plant's, over the steps [m/s].
  double max_wind_error = 0.0, final_wind_error = 0.0;
  std::vector<ReplanEvent> replans;
  std::optional<AbortRecord> abort;
  // When the estimator's model monitor judged the model off [s] (-1: it did not;
  // EstimatorOptions::model_monitor_gate).
  double model_mismatch_t = -1.0;
  // The arrival predicted at the decision point (AbortOptions::predict_arrival); its time is
  // not in the step's solve_seconds.
  std::optional<ArrivalPrediction> predicted_arrival;
  // Whether the decision moved to the late decision point (AbortOptions::
  // late_decision_before_tf); predicted_arrival is then the one predicted there.
  bool late_decision = false;
  RunOutcome outcome = RunOutcome::kMissed;
  FaultCounts faults;  // injected (SimulationOptions::faults) and the inputs replaced
};

// The closed loop of docs/method.md, "NMPC tracking": the plant (scenario.plant: its aircraft,
// wind, sensors and actuators; PlantAircraft of `aircraft`) flown from the reference's first
// node by the NMPC on the model `aircraft`.
SimulationLog SimulateLanding(const AircraftParams& aircraft, const Scenario& scenario,
                              const Trajectory& reference, const SimulationOptions& options);

// What a study keeps of one run: enough to summarise it, small enough to store per run
// (io/simulation_io.h writes and reads it exactly), so that an interrupted study resumes to
// the summary an uninterrupted one gives.
struct RunRecord {
  std::uint64_t seed = 0;
  bool tracked = false;
  RequirementsResult requirements;
  double max_position_error = 0.0, final_position_error = 0.0;
  int over_budget_steps = 0, fallback_steps = 0, not_converged_steps = 0, softened_steps = 0;
  std::vector<double> solve_ms;  // every NMPC step, in order
  int rows = 0;                  // steps logged (the run CSV's rows)
  RunOutcome outcome = RunOutcome::kMissed;
  double max_wind_error = 0.0, final_wind_error = 0.0;
  int replans = 0, replans_handed_over = 0, replans_late = 0;
  std::vector<double> replan_ms;  // every re-plan, in order
  // Every re-plan, in order (SimulationLog::replans).
  std::vector<ReplanEvent> replan_events;
  double abort_t = -1.0;  // the abort's time [s], -1 without one
  std::string abort_reason;
  double model_mismatch_t = -1.0;  // SimulationLog::model_mismatch_t
  // The arrival predicted at the decision point (SimulationLog::predicted_arrival): when [s]
  // (-1: none was predicted) and its success test (with the abort's margin applied).
  double predicted_arrival_t = -1.0;
  RequirementsResult predicted_arrival;
  bool late_decision = false;  // SimulationLog::late_decision
  FaultCounts faults;
};
RunRecord RecordOf(const SimulationLog& log);

struct MonteCarloOptions {
  int runs = 100;
  std::uint64_t seed = 1;  // runs use seed, seed + 1, ...
  int threads = 0;         // 0: all cores
  SimulationOptions simulation;
  bool keep_logs = true;
  // The NMPC's wall-clock budget makes a step's result depend on the machine's load (on
  // this VM a step now and then stalls for tens of ms). A study is offline: by default it
  // bounds the steps by their iteration counts only, so that a seed always gives the same
  // run. Set false to study the real-time behaviour under the budget.
  bool ignore_time_budget = true;
  std::function<void(int done, int total)> progress;  // called from worker threads, serialised
  // Called as each run finishes (from its worker thread, serialised with `progress`), e.g.
  // to write it to disk at once.
  std::function<void(int index, const SimulationLog& log)> on_run;
  // Runs already done (by index, from an earlier interrupted study): not run again, their
  // records taken as they are. Empty or size `runs`.
  std::vector<std::optional<RunRecord>> done;
  // Set (e.g. by a SIGINT handler) to stop starting runs; those in flight finish.
  const std::atomic<bool>* stop = nullptr;
  // Shard shard_index of shard_count: only the runs of ShardRange(runs, ...) are run. Run i
  // keeps its seed (seed + i) and index whatever the sharding, so the shards of a study are
  // independent and their records together are those of the unsharded study.
  int shard_index = 0;
  int shard_count = 1;

  // True when every field (simulation's too) is usable; else *error names each bad field.
  // RunMonteCarlo throws std::invalid_argument with that message.
  bool Validate(std::string* error = nullptr) const;
};

// The run indices [first, end) of shard `index` of `count` over `runs` runs: contiguous
// blocks whose sizes differ by at most one.
struct RunRange {
  int first = 0, end = 0;
};
RunRange ShardRange(int runs, int index, int count);

struct Statistic {
  double mean = 0.0, stddev = 0.0;
};

struct MonteCarloSummary {
  int runs = 0, tracked = 0, met_requirements = 0;
  int landed = 0, aborted = 0, missed = 0;  // RunOutcome; landed == met_requirements
  int replans = 0, replans_handed_over = 0, replans_late = 0;
  double replan_ms_median = 0.0, replan_ms_max = 0.0;
  double max_wind_error = 0.0;  // over every run [m/s]
  int model_mismatches = 0;     // runs whose model monitor judged the model off
  Statistic x, z, airspeed;     // at t_f, over the runs that met the requirements
  // Over every NMPC step of every run.
  double solve_ms_median = 0.0, solve_ms_p95 = 0.0, solve_ms_p99 = 0.0, solve_ms_p999 = 0.0,
         solve_ms_max = 0.0;
  FaultCounts faults;  // summed over the runs
  int steps = 0, over_budget_steps = 0, fallback_steps = 0, not_converged_steps = 0,
      softened_steps = 0;
  double seconds = 0.0;
  NmpcOptions nmpc;             // as the runs used it (time_budget infinite if ignored)
  bool estimate_state = false;  // as SimulationOptions
  EstimatorOptions estimator;
  bool partial = false;  // stopped before every run was done
  // A shard's summary: runs and records are its own; the study has total_runs runs.
  int shard_index = 0, shard_count = 1, first_run = 0, total_runs = 0;
  std::vector<RunRecord> records;   // by run index: every run done (all of them unless partial)
  std::vector<SimulationLog> logs;  // by run index - first_run, when keep_logs (runs run now)
  std::string BriefReport() const;
};

// Results do not depend on the thread count or the sharding: each run is seeded and
// independent (and, with ignore_time_budget, independent of the clock). With shards, the
// summary covers the shard's runs (MergeMonteCarloShards, io/monte_carlo_study.h, joins them).
MonteCarloSummary RunMonteCarlo(const AircraftParams& aircraft, const Scenario& scenario,
                                const Trajectory& reference, const MonteCarloOptions& options);

// One case of a series of Monte Carlos (a study's level or point): its scenario and the
// simulation options its runs use.
struct MonteCarloCase {
  Scenario scenario;
  SimulationOptions simulation;
};

// RunMonteCarlo of every case with `options` (its runs, seeds, threads, shard; each case's
// own scenario and simulation options), the same seeds at every case. `progress` gets (runs
// done, runs in all) over the series; `configure` may set a case's options before it runs
// (its on_run, done and stop). Once options.stop is set, the case in flight ends partial and
// the later ones get empty summaries (SummarizeRuns of no records).
std::vector<MonteCarloSummary> RunMonteCarloCases(
    const AircraftParams& aircraft, const Trajectory& reference,
    const std::vector<MonteCarloCase>& cases, MonteCarloOptions options,
    const std::function<void(int done, int total)>& progress = nullptr,
    const std::function<void(int index, const Scenario& scenario, MonteCarloOptions* options)>&
        configure = nullptr);

// The statistics of a Monte Carlo from its run records (in index order); RunMonteCarlo's own.
// Fills every field but nmpc, logs and seconds.
MonteCarloSummary SummarizeRuns(std::vector<RunRecord> records, int runs);

}  // namespace perchland

#endif  // PERCHLAND_SIMULATION_H_
