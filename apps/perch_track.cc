// perch_track: NMPC tracking of a landing reference under Dryden gusts, one run or a
// Monte Carlo study.
//   perch_track --reference=out/generate/reference.csv --runs=100 --out_dir=out/track
// Writes run_NNN.csv and run_NNN.json (its record) per run as each finishes, then
// summary.json. --resume keeps the runs of an earlier, interrupted study of the same
// settings and computes the rest; SIGINT stops after the runs in flight and writes a summary
// marked partial. Exit 0 when the study ran (its outcome is in the summary), 2 on bad input,
// 130 when interrupted.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "app_common.h"
#include "perchland/generation/generation.h"
#include "perchland/io/monte_carlo_study.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/tracking/simulation.h"
#include "progress.h"

DEFINE_string(reference, "", "reference.csv from perch_generate (default: generate it now)");
DEFINE_string(aircraft, "", "aircraft YAML (default: data/aircraft/aerosonde.yaml)");
DEFINE_string(scenario, "", "scenario YAML (default: data/scenarios/nominal.yaml)");
DEFINE_double(wind, 0.0,
              "steady inertial wind u_s [m/s] (default: the scenario's); a headwind stretches "
              "t_f unless --tf is given");
DEFINE_string(tf, "",
              "time at the net [s]: the reference's (e.g. a free-t_f landing's); 'free' "
              "generates the reference with a free t_f (no --reference) (default: the "
              "scenario's)");
DEFINE_int32(runs, 1, "Monte Carlo runs (100 is the paper's study)");
DEFINE_uint64(seed, 1, "seed of the first run; run i uses seed + i");
DEFINE_bool(gusts, true, "Dryden gusts on");
DEFINE_int32(threads, 0, "worker threads (0: all cores)");
DEFINE_string(out_dir, "out/track", "output directory");
DEFINE_double(time_budget_ms, 50.0, "NMPC wall-clock budget per step [ms]");
DEFINE_int32(horizon, 0, "NMPC horizon N' in arcs (0: the scenario's, 5)");
DEFINE_int32(sqp_iterations, 0,
             "NMPC SQP iterations per step at most (0: the library default, 20)");
DEFINE_double(kkt_tolerance, 0.0, "NMPC relative KKT tolerance (0: the library default, 1e-7)");
DEFINE_bool(resume, false,
            "keep the complete runs of an earlier study in --out_dir with the same settings "
            "(run_NNN.json and run_NNN.csv), compute only the missing ones");
DEFINE_string(shard, "",
              "i/n: run only shard i (0-based) of n of the --runs runs (contiguous blocks by run "
              "index; seeds as in the whole study); perch_merge joins the shard directories");
DEFINE_bool(realtime, false,
            "enforce the time budget (results then depend on the machine's load); by default "
            "steps are bounded by iteration counts only, so a seed always gives the same run");

DEFINE_string(wind_error, "",
              "the plant's steady wind minus the planned one, us[,ws] m/s (the NMPC is not told)");
DEFINE_string(wind_change, "",
              "wind changes in flight: time,us[,ws[,ramp]] (s, m/s, m/s, s), several by ';'");
DEFINE_string(mismatch, "",
              "plant against model scale factors, e.g. lift=0.9,drag=1.1 (lift, drag, moment, "
              "mass, inertia, propeller)");
DEFINE_double(sensor_noise, -1.0,
              "sensor noise as a factor of the documented default (docs/method.md, Sensors); "
              "negative: the scenario's (none by default)");
DEFINE_int32(sensor_delay, -1, "measurement delay, 0 or 1 steps (negative: the scenario's)");
DEFINE_double(actuator_lag, -1.0, "first-order actuator lag [s] (negative: the scenario's)");
DEFINE_int32(actuator_delay, -1, "input delay, 0 or 1 steps (negative: the scenario's)");
DEFINE_bool(estimate, false,
            "the controller sees the sensors only: an EKF estimates the state and steady wind "
            "and the NMPC predicts with that wind");
DEFINE_bool(estimate_scales, false,
            "with --estimate: the offset-free filter, which estimates the lift, drag and moment "
            "scale factors too; the NMPC and the re-plans fly the estimated model");
DEFINE_bool(model_monitor_switch, false,
            "with the model monitor: once it judges the model off the controller flies its "
            "state, wind and model (false, the default: only the abort's predicted arrival "
            "flies the aircraft it estimates)");
DEFINE_string(model_monitor, "",
              "with --estimate: GATE[,EARLIEST,PERSISTENCE] of the model monitor (an offset-free "
              "filter beside the EKF; once a scale factor has been GATE off for PERSISTENCE s, "
              "from EARLIEST s on, the controller flies its state, wind and model), 'off', or "
              "empty: the filter's default (0.07, 2 s, 0.5 s)");
DEFINE_string(wind_change_detection, "",
              "with --estimate: WINDOW,THRESHOLD [s, m/s] of the filter's wind-change detection "
              "(a mean airspeed innovation past THRESHOLD plus its noise over WINDOW raises the "
              "wind's variance), 'off', or empty: the filter's default (2 s, 0.1 m/s)");

DEFINE_bool(replan, false,
            "re-plan in flight from the controller's state when its wind estimate moves by "
            "--replan_wind_threshold (needs --estimate to see a wind the plan was not made for)");
DEFINE_double(replan_wind_threshold, 0.2, "wind change that triggers a re-plan [m/s]");
DEFINE_string(replan_times, "", "also re-plan at these times [s], comma-separated");
DEFINE_double(replan_vertical_wind_threshold, 0.0,
              "re-plans take the vertical wind estimate only past this change [m/s] (0: as "
              "estimated)");
DEFINE_double(replan_max_seconds,
              perchland::InFlightReplanOptions::DefaultReplanOptions().generation.max_seconds,
              "a re-plan's wall-clock limit [s] (one that has not landed by then is dropped and "
              "tried again)");
DEFINE_double(replan_max_wind_step, perchland::InFlightReplanOptions().max_wind_step,
              "a re-plan plans for at most this change of the wind [m/s] (the next re-plan goes "
              "on from there; inf: the whole change)");
DEFINE_double(replan_wind_persistence, perchland::InFlightReplanOptions().wind_persistence,
              "a wind re-plan waits until the estimate has been past the threshold this long [s]");
DEFINE_string(replan_tf_range, "",
              "lo,hi [s]: re-plans choose the arrival time within it (a free t_f); empty: the "
              "plan's t_f kept");
DEFINE_bool(replan_threaded, false,
            "re-plan on a second thread while the NMPC keeps its rate (real time; the hand-over "
            "step then depends on the machine)");
DEFINE_bool(abort, false,
            "command a go-around when a re-plan finds no landing or the estimate leaves the plan, "
            "before the decision point");
DEFINE_double(abort_mismatch_margin, perchland::AbortOptions().mismatch_airspeed_margin,
              "with --abort: the margin instead once the model monitor has judged the model off "
              "[m/s]");
DEFINE_double(
    abort_decision_time, perchland::AbortOptions().decision_before_tf,
    "with --abort: the decision point, this long before t_f [s]: the arrival is predicted "
    "there, no abort later but at the late decision point");
DEFINE_double(abort_late_decision_time, perchland::AbortOptions().late_decision_before_tf,
              "with --abort: the late decision point, this long before t_f [s], taken when the "
              "go-around from it is predicted safe at the decision point (0: none)");
DEFINE_bool(
    abort_on_either_prediction, perchland::AbortOptions().early_prediction_aborts,
    "with --abort: a miss predicted at the decision point aborts even when the late decision "
    "point is taken");
DEFINE_double(abort_airspeed_margin, perchland::AbortOptions().arrival_airspeed_margin,
              "with --abort: the predicted arrival misses too within this of the airspeed "
              "limit [m/s]");
DEFINE_double(abort_height_margin, perchland::AbortOptions().arrival_height_margin,
              "with --abort: the predicted arrival misses too within this of an edge of the net's "
              "opening [m]");
DEFINE_string(faults, "",
              "faults injected into every run: name=rate per step,... of measurement_missing, "
              "measurement_nan, measurement_stale, nmpc_failure, late_step, replan_failure "
              "(per re-plan), and burst=steps a fault lasts (default 1); the counts go to "
              "run_NNN.json and summary.json (\"faults\")");

namespace perchland {
namespace {

// The scenario of --scenario with the flags applied (wind, t_f, plant, horizon). Throws
// InputError.
Scenario ScenarioOfFlags() {
  Scenario scenario = app::LoadScenarioOrDefault(FLAGS_scenario);
  app::RequireFinite("wind", FLAGS_wind);
  app::ApplyArrivalTimeFlags(FLAGS_tf, "", &scenario);
  if (app::FlagSet("wind")) scenario = WithSteadyWind(scenario, FLAGS_wind, !app::FlagSet("tf"));
  app::ApplyPlantFlags({FLAGS_wind_error, FLAGS_wind_change, FLAGS_mismatch, FLAGS_sensor_noise,
                        FLAGS_actuator_lag, FLAGS_sensor_delay, FLAGS_actuator_delay},
                       &scenario.plant);
  if (FLAGS_horizon < 0) throw InputError("--horizon: must not be negative");
  if (FLAGS_horizon > 0) scenario.nmpc.horizon = FLAGS_horizon;
  ThrowIfProblems("scenario after flags", ValidateScenario(scenario));
  return scenario;
}

// The re-planning settings of the flags. Throws InputError.
void ApplyReplanFlags(InFlightReplanOptions* replanning) {
  app::ApplyReplanFlags(
      {FLAGS_replan_wind_threshold, FLAGS_replan_vertical_wind_threshold, FLAGS_replan_max_seconds,
       FLAGS_replan_max_wind_step, FLAGS_replan_wind_persistence},
      replanning);
  replanning->enabled = FLAGS_replan;
  replanning->threaded = FLAGS_replan_threaded;
  if (!FLAGS_replan_times.empty()) {
    const size_t count =
        static_cast<size_t>(std::count(FLAGS_replan_times.begin(), FLAGS_replan_times.end(), ','));
    replanning->times = app::ParseNumbers("replan_times", FLAGS_replan_times, count + 1);
  }
  if (!FLAGS_replan_tf_range.empty()) {
    const std::vector<double> r = app::ParseNumbers("replan_tf_range", FLAGS_replan_tf_range, 2);
    if (r[0] > r[1]) throw InputError("--replan_tf_range: lo above hi");
    replanning->arrival_range = Interval{r[0], r[1]};
  }
}

// The Monte Carlo of the flags: runs, shard, the closed loop's settings. Throws InputError.
MonteCarloOptions MonteCarloOfFlags() {
  if (FLAGS_runs < 1) throw InputError("--runs: must be at least 1");
  app::RequireFinite("time_budget_ms", FLAGS_time_budget_ms);
  if (!(FLAGS_time_budget_ms > 0)) throw InputError("--time_budget_ms: must be positive");
  if (FLAGS_threads < 0) throw InputError("--threads: must not be negative");
  if (FLAGS_sqp_iterations < 0) throw InputError("--sqp_iterations: must not be negative");
  app::RequireFinite("kkt_tolerance", FLAGS_kkt_tolerance);
  if (FLAGS_kkt_tolerance < 0) throw InputError("--kkt_tolerance: must not be negative");
  MonteCarloOptions mo;
  app::ParseShard(FLAGS_shard, FLAGS_runs, &mo.shard_index, &mo.shard_count);
  mo.runs = FLAGS_runs;
  mo.seed = FLAGS_seed;
  mo.threads = FLAGS_threads;
  mo.ignore_time_budget = !FLAGS_realtime;
  SimulationOptions& sim = mo.simulation;
  sim.gusts = FLAGS_gusts;
  sim.estimate_state = FLAGS_estimate;
  if (FLAGS_estimate_scales) sim.estimator = EstimatorOptions::OffsetFree();
  app::ApplyWindChangeDetection(FLAGS_wind_change_detection, &sim.estimator);
  app::ApplyModelMonitor(FLAGS_model_monitor, &sim.estimator);
  sim.estimator.model_monitor_switch = FLAGS_model_monitor_switch;
  ApplyReplanFlags(&sim.replanning);
  sim.abort.enabled = FLAGS_abort;
  app::ApplyAbortFlags(
      {FLAGS_abort_airspeed_margin, FLAGS_abort_height_margin, FLAGS_abort_mismatch_margin,
       FLAGS_abort_decision_time, FLAGS_abort_late_decision_time, FLAGS_abort_on_either_prediction},
      &sim.abort);
  if (!FLAGS_faults.empty()) sim.faults = app::ParseFaults(FLAGS_faults);
  sim.nmpc.time_budget = 1e-3 * FLAGS_time_budget_ms;
  if (FLAGS_sqp_iterations > 0) sim.nmpc.max_sqp_iterations = FLAGS_sqp_iterations;
  if (FLAGS_kkt_tolerance > 0) sim.nmpc.kkt_tolerance = FLAGS_kkt_tolerance;
  mo.stop = app::StopOnInterrupt();
  return mo;
}

}  // namespace
}  // namespace perchland

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_track: NMPC tracking of a landing reference under gusts");
  AircraftParams aircraft;
  Scenario scenario;
  Trajectory reference;
  MonteCarloOptions mo;
  MonteCarloStudyOptions study;
  try {
    aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
    scenario = ScenarioOfFlags();
    mo = MonteCarloOfFlags();
    app::MakeDirectories(FLAGS_out_dir);
    reference =
        app::LoadOrGenerateReference(FLAGS_reference, aircraft, &scenario, &study.reference_source,
                                     &mo.simulation.replanning.reference_multipliers);
  } catch (const std::exception& e) {
    std::cerr << "perch_track: " << e.what() << "\n";
    return 2;
  }
  const RunRange range = ShardRange(FLAGS_runs, mo.shard_index, mo.shard_count);
  std::optional<app::ProgressLine> progress;  // started once the resumed runs are known
  std::uint64_t last_seed = 0;  // on_run and progress are called one after the other, locked
  mo.on_run = [&](int, const SimulationLog& log) { last_seed = log.seed; };
  mo.progress = [&](int done, int) {
    if (range.end - range.first > 1)
      progress->Update(done, "seed " + std::to_string(last_seed) + " done");
  };
  study.out_dir = FLAGS_out_dir;
  study.resume = FLAGS_resume;
  study.on_start = [&](int resumed, int runs) {
    if (FLAGS_resume)
      LOG(INFO) << "resume: " << resumed << " of " << runs << " runs already complete";
    progress.emplace(runs, "runs", resumed);
  };
  MonteCarloSummary sum;
  try {
    sum = RunMonteCarloStudy(aircraft, scenario, reference, mo, study).summary;
  } catch (const std::exception& e) {
    std::cerr << "perch_track: " << e.what() << "\n";
    return 2;
  }
  if (sum.partial) {
    std::cerr << "perch_track: interrupted after " << sum.records.size() << " of " << sum.runs
              << " runs; " << FLAGS_out_dir
              << "/summary.json is marked partial (--resume completes the study)\n";
    return 130;
  }
  if (app::Verbose())
    std::cout << sum.BriefReport() << "\nwrote " << FLAGS_out_dir << "/summary.json and "
              << sum.runs << " run_NNN.csv\n";
  return 0;
}
