// perch_sweep: feasibility studies of the landing generator, and the tracking margin.
//   perch_sweep --study=wind  [--wind_from=2 --wind_to=-6 --wind_step=1] [--tf=free]
//   perch_sweep --study=start [--x_lo=-290 --x_hi=-270 --z_lo=-210 --z_hi=-190 --spacing=2]
//   perch_sweep --study=turbulence [--reference=CSV --runs=200 --seed=1]
//   perch_sweep --study=robustness [--runs=100 --factors=wind_error,lift]
// Writes cases/<label>/reference.csv (feasible cases), study.csv and summary.json (the
// turbulence study: levels.csv and summary.json with its "levels"; the robustness study:
// points.csv and summary.json with its "points"); exit 0 when the study
// ran (its outcome is in the files), 2 on bad input.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <climits>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>

#include "app_common.h"
#include "perchland/io/generation_study.h"
#include "perchland/io/series_study.h"
#include "perchland/io/yaml_loader.h"
#include "progress.h"

DEFINE_string(study, "start", "wind, start, turbulence or robustness");
DEFINE_string(factors, "",
              "robustness study: only the points of these factors, comma-separated (wind_error, "
              "wind_change_at_5, wind_change_at_10, wind_change_at_15, lift, drag, moment, mass, "
              "inertia, propeller, sensor_noise, turbulence; default: every one)");
DEFINE_bool(estimate_scales, false,
            "robustness study: the offset-free filter (the lift, drag and moment scale factors "
            "estimated, the NMPC and the re-plans flying the estimated model)");
DEFINE_bool(model_monitor_switch, false,
            "with the model monitor: once it judges the model off the controller flies its "
            "state, wind and model (false, the default: only the abort's predicted arrival "
            "flies the aircraft it estimates)");
DEFINE_string(model_monitor, "",
              "robustness: GATE[,EARLIEST,PERSISTENCE] of the filter's model monitor, 'off', or "
              "empty: the filter's default (0.07, 2 s, 0.5 s)");
DEFINE_string(wind_change_detection, "",
              "robustness: WINDOW,THRESHOLD [s, m/s] of the filter's wind-change detection, "
              "'off', or empty: the filter's default (2 s, 0.1 m/s)");
DEFINE_string(replan_tf_range, "15,60",
              "robustness study: the re-plans' arrival time, free within lo,hi [s]");
DEFINE_double(replan_wind_threshold, perchland::InFlightReplanOptions().wind_threshold,
              "robustness study: the change of the wind estimate that triggers a re-plan [m/s]");
DEFINE_double(replan_vertical_wind_threshold, 0.0,
              "robustness study: re-plans take the vertical wind estimate only past this change "
              "[m/s] (0: as estimated)");
DEFINE_double(replan_max_seconds,
              perchland::InFlightReplanOptions::DefaultReplanOptions().generation.max_seconds,
              "robustness study: a re-plan's wall-clock limit [s] (one that has not landed by "
              "then is dropped and tried again)");
DEFINE_double(replan_max_wind_step, perchland::InFlightReplanOptions().max_wind_step,
              "robustness study: a re-plan plans for at most this change of the wind [m/s] (the "
              "next re-plan goes on; inf: the whole change)");
DEFINE_double(replan_wind_persistence, perchland::InFlightReplanOptions().wind_persistence,
              "a wind re-plan waits until the estimate has been past the threshold this long [s]");
DEFINE_double(abort_mismatch_margin, perchland::AbortOptions().mismatch_airspeed_margin,
              "robustness: the margin instead once the model monitor has judged the model off "
              "[m/s]");
DEFINE_double(abort_decision_time, perchland::AbortOptions().decision_before_tf,
              "robustness: the decision point, this long before t_f [s]: the arrival is predicted "
              "there, no abort later but at the late decision point");
DEFINE_double(abort_late_decision_time, perchland::AbortOptions().late_decision_before_tf,
              "robustness: the late decision point, this long before t_f [s], taken when the "
              "go-around from it is predicted safe at the decision point (0: none)");
DEFINE_bool(abort_on_either_prediction, perchland::AbortOptions().early_prediction_aborts,
            "robustness: a miss predicted at the decision point aborts even when the late decision "
            "point is taken");
DEFINE_double(abort_airspeed_margin, perchland::AbortOptions().arrival_airspeed_margin,
              "robustness: the predicted arrival misses too within this of the airspeed "
              "limit [m/s]");
DEFINE_double(abort_height_margin, perchland::AbortOptions().arrival_height_margin,
              "robustness: the predicted arrival misses too within this of an edge of the net's "
              "opening [m]");
DEFINE_string(reference, "",
              "turbulence study: reference.csv to track (default: generate the nominal landing)");
DEFINE_int32(runs, 200, "turbulence and robustness studies: runs per level or point");
DEFINE_uint64(seed, 1, "turbulence and robustness studies: seed of the first run of each");
DEFINE_string(aircraft, "", "aircraft YAML (default: data/aircraft/aerosonde.yaml)");
DEFINE_string(scenario, "", "scenario YAML (default: data/scenarios/nominal.yaml)");
DEFINE_string(tf, "",
              "wind and start studies: time at the net [s], or 'free' (a decision within "
              "--tf_range; headwinds are then not stretched) (default: the scenario's)");
DEFINE_string(tf_range, "", "with a free t_f: lo,hi [s] (default 15,90); implies --tf=free");
DEFINE_double(wind_from, 2.0, "wind study: first u_s [m/s]");
DEFINE_double(wind_to, -6.0, "wind study: last u_s [m/s]");
DEFINE_double(wind_step, 1.0, "wind study: step [m/s]");
DEFINE_double(x_lo, -290.0, "start study: lowest x0 [m]");
DEFINE_double(x_hi, -270.0, "start study: highest x0 [m]");
DEFINE_double(z_lo, -210.0, "start study: lowest z0 [m]");
DEFINE_double(z_hi, -190.0, "start study: highest z0 [m]");
DEFINE_double(spacing, 2.0, "start study: grid spacing [m]");
DEFINE_int32(neighbour_rounds, 6,
             "start study: rounds of solves from the neighbouring starts' landings after the "
             "solves from the guess; each start keeps its lowest landing (0: none)");
DEFINE_int32(threads, 0, "worker threads (0: all cores)");
DEFINE_bool(resume, false,
            "keep the solves (turbulence: the runs) an earlier, interrupted study of the same "
            "settings wrote to --out_dir, compute only the missing ones");
DEFINE_double(case_seconds, 0.0,
              "wall-clock limit per case [s] (wind and start studies): a case that has not "
              "converged by then keeps its best feasible landing, or none (0: no limit)");
DEFINE_int32(restoration_after, 0,
             "wind and start studies: the direct cold start's restoration phase after this many "
             "short steps in a row (0: off; docs/results.md has what it lands and costs)");
DEFINE_string(out_dir, "out/sweep", "output directory");
DEFINE_string(shard, "",
              "i/n: only shard i (0-based) of n: start study, a block of the grid's cases; "
              "turbulence study, a block of each level's runs (the wind study's cases chain "
              "and cannot be sharded); join the shards with --merge_from");
DEFINE_string(merge_from, "",
              "comma-separated shard directories of this study (same flags but --shard): "
              "their records are copied to --out_dir, which then gets the files and summary "
              "of the unsharded study; nothing is solved or run again but the start study's "
              "neighbour rounds, which a shard leaves to the merge (they cross the blocks)");

namespace perchland {
namespace {

// The flags this study was started with (those set on the command line and defined in this
// file), but the ones a shard or a merge sets itself: what perch_merge passes back to
// perch_sweep --merge_from to join the shards.
std::vector<std::string> StudyFlags() {
  std::vector<std::string> flags;
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  for (const gflags::CommandLineFlagInfo& f : all) {
    if (f.is_default || f.filename.find("perch_sweep") == std::string::npos) continue;
    if (f.name == "shard" || f.name == "out_dir" || f.name == "resume" || f.name == "threads" ||
        f.name == "merge_from")
      continue;
    flags.push_back("--" + f.name + "=" + f.current_value);
  }
  return flags;
}

StudyDirectory DirectoryOfFlags() {
  StudyDirectory d;
  d.out_dir = FLAGS_out_dir;
  d.resume = FLAGS_resume;
  std::stringstream in(FLAGS_merge_from);
  for (std::string dir; std::getline(in, dir, ',');)
    if (!dir.empty()) d.merge_from.push_back(dir);
  d.flags = StudyFlags();
  return d;
}

// The exit code of a study that ran: 0, or 130 (and a message) when it was interrupted.
int Finished(bool partial, const std::string& what) {
  if (partial) {
    std::cerr << "perch_sweep: interrupted; " << FLAGS_out_dir
              << "/summary.json is marked partial (--resume completes the study)\n";
    return 130;
  }
  if (app::Verbose()) std::cout << what << "; wrote " << FLAGS_out_dir << "\n";
  return 0;
}

// The wind and start studies (RunGenerationStudy). Throws InputError and the study's errors.
int RunGeneration() {
  GenerationStudyOptions o;
  if (FLAGS_study == "wind")
    o.kind = GenerationStudyKind::kWind;
  else if (FLAGS_study != "start")
    throw InputError("--study: expected wind, start, turbulence or robustness, got '" +
                     FLAGS_study + "'");
  const AircraftParams aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
  Scenario base = app::LoadScenarioOrDefault(FLAGS_scenario);
  app::ApplyArrivalTimeFlags(FLAGS_tf, FLAGS_tf_range, &base);
  const std::pair<const char*, double> numeric[] = {{"wind_from", FLAGS_wind_from},
                                                    {"wind_to", FLAGS_wind_to},
                                                    {"wind_step", FLAGS_wind_step},
                                                    {"x_lo", FLAGS_x_lo},
                                                    {"x_hi", FLAGS_x_hi},
                                                    {"z_lo", FLAGS_z_lo},
                                                    {"z_hi", FLAGS_z_hi},
                                                    {"spacing", FLAGS_spacing},
                                                    {"case_seconds", FLAGS_case_seconds}};
  for (const auto& [name, value] : numeric) app::RequireFinite(name, value);
  if (FLAGS_case_seconds < 0) throw InputError("--case_seconds: must not be negative");
  o.wind = {FLAGS_wind_from, FLAGS_wind_to, FLAGS_wind_step};
  o.start = {FLAGS_x_lo, FLAGS_x_hi, FLAGS_z_lo, FLAGS_z_hi, FLAGS_spacing};
  o.study.generation.log_progress = false;
  if (FLAGS_case_seconds > 0) o.study.generation.max_seconds = FLAGS_case_seconds;
  app::ApplyRestorationFlag(FLAGS_restoration_after, &o.study.generation);
  o.study.threads = FLAGS_threads;
  o.study.neighbour_rounds = FLAGS_neighbour_rounds;
  o.study.hooks.stop = app::StopOnInterrupt();
  app::ParseShard(FLAGS_shard, INT_MAX, &o.shard_index, &o.shard_count);
  o.directory = DirectoryOfFlags();
  std::string last_solved;  // the progress line's current case
  std::mutex last_solved_mutex;
  o.study.hooks.on_solved = [&](const std::string& key, const StudyCaseResult& r) {
    std::lock_guard<std::mutex> lock(last_solved_mutex);
    last_solved = key + ": " + GenerationStatusName(r.status);
  };
  std::unique_ptr<app::ProgressLine> line;
  const auto study_start = app::ProgressLine::Clock::now();
  o.study.progress = [&](int done, int total) {
    // Made at the first report: the wind study's total counts its chain back.
    if (!line) line = std::make_unique<app::ProgressLine>(total, "cases", 0, study_start);
    line->SetTotal(total);  // the start study's neighbour rounds add to it
    std::lock_guard<std::mutex> lock(last_solved_mutex);
    line->Update(done, last_solved);
  };
  const GenerationStudyResult r = RunGenerationStudy(aircraft, base, o);
  return Finished(r.not_run > 0, FLAGS_study + " study: " + std::to_string(r.feasible) + " of " +
                                     std::to_string(r.results.size()) + " feasible");
}

// What the turbulence and robustness studies run on: the aircraft, the scenario, the reference
// (given or generated) and the series' options. Throws InputError.
struct Series {
  AircraftParams aircraft;
  Scenario scenario;
  Trajectory reference;
  SeriesStudyOptions options;
};

Series SeriesOfFlags() {
  Series x;
  x.aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
  x.scenario = app::LoadScenarioOrDefault(FLAGS_scenario);
  if (FLAGS_runs < 1) throw InputError("--runs: must be at least 1");
  if (FLAGS_threads < 0) throw InputError("--threads: must not be negative");
  MonteCarloOptions& mo = x.options.monte_carlo;
  app::ParseShard(FLAGS_shard, FLAGS_runs, &mo.shard_index, &mo.shard_count);
  app::MakeDirectories(FLAGS_out_dir);
  std::optional<Multipliers> multipliers;  // a generated reference's
  x.reference = app::LoadOrGenerateReference(FLAGS_reference, x.aircraft, &x.scenario,
                                             &x.options.reference_source, &multipliers);
  mo.runs = FLAGS_runs;
  mo.seed = FLAGS_seed;
  mo.threads = FLAGS_threads;
  mo.stop = app::StopOnInterrupt();
  mo.simulation.replanning.reference_multipliers = multipliers;
  x.options.directory = DirectoryOfFlags();
  return x;
}

// A progress line over the series' runs, labelled by the case in flight.
void ShowProgress(SeriesStudyOptions* o, std::unique_ptr<app::ProgressLine>* line,
                  std::function<std::string(int)> label) {
  o->on_start = [line](int resumed, int runs) {
    *line = std::make_unique<app::ProgressLine>(runs, "runs", resumed);
  };
  o->progress = [line, label](int done, int, int c) { (*line)->Update(done, label(c)); };
}

// The turbulence study: the Monte Carlo of perch_track at each level of
// DefaultTurbulenceLevels, on the given or the generated nominal reference.
int RunTurbulence() {
  Series x = SeriesOfFlags();
  const std::vector<TurbulenceLevel> levels = DefaultTurbulenceLevels(x.scenario.gusts);
  std::unique_ptr<app::ProgressLine> line;
  ShowProgress(&x.options, &line, [&](int c) {
    return "level " + std::to_string(c + 1) + "/" + std::to_string(levels.size());
  });
  const auto results =
      RunTurbulenceStudyOnDisk(x.aircraft, x.scenario, x.reference, levels, x.options);
  bool partial = false;
  for (const TurbulenceLevelResult& r : results) {
    partial = partial || r.summary.partial;
    if (app::Verbose())
      std::cout << "std " << r.level.noise_std << ", clip "
                << (std::isfinite(r.level.clip) ? std::to_string(r.level.clip) : "none") << ": "
                << r.summary.met_requirements << "/" << r.summary.runs << " met\n";
  }
  return Finished(partial, "turbulence study: " + std::to_string(results.size()) + " levels");
}

// The robustness study: at each point of DefaultRobustnessPoints (those of --factors), the
// closed loop on its sensors with re-planning off and on (docs/method.md, "Robustness study").
int RunRobustness() {
  Series x = SeriesOfFlags();
  const std::vector<double> r = app::ParseNumbers("replan_tf_range", FLAGS_replan_tf_range, 2);
  if (r[0] > r[1]) throw InputError("--replan_tf_range: lo above hi");
  std::vector<RobustnessPoint> points;
  for (const RobustnessPoint& p : DefaultRobustnessPoints())
    if (FLAGS_factors.empty() ||
        ("," + FLAGS_factors + ",").find("," + p.factor + ",") != std::string::npos)
      points.push_back(p);
  if (points.empty()) throw InputError("--factors: no point has any of '" + FLAGS_factors + "'");
  if (FLAGS_estimate_scales)
    x.options.monte_carlo.simulation.estimator = EstimatorOptions::OffsetFree();
  app::ApplyWindChangeDetection(FLAGS_wind_change_detection,
                                &x.options.monte_carlo.simulation.estimator);
  app::ApplyModelMonitor(FLAGS_model_monitor, &x.options.monte_carlo.simulation.estimator);
  x.options.monte_carlo.simulation.estimator.model_monitor_switch = FLAGS_model_monitor_switch;
  app::ApplyReplanFlags(
      {FLAGS_replan_wind_threshold, FLAGS_replan_vertical_wind_threshold, FLAGS_replan_max_seconds,
       FLAGS_replan_max_wind_step, FLAGS_replan_wind_persistence},
      &x.options.monte_carlo.simulation.replanning);
  app::ApplyAbortFlags(
      {FLAGS_abort_airspeed_margin, FLAGS_abort_height_margin, FLAGS_abort_mismatch_margin,
       FLAGS_abort_decision_time, FLAGS_abort_late_decision_time, FLAGS_abort_on_either_prediction},
      &x.options.monte_carlo.simulation.abort);
  std::unique_ptr<app::ProgressLine> line;
  ShowProgress(&x.options, &line, [&](int c) { return points[c].Label(); });
  const auto results = RunRobustnessStudyOnDisk(x.aircraft, x.scenario, x.reference, points,
                                                Interval{r[0], r[1]}, x.options);
  bool partial = false;
  for (const RobustnessPointResult& p : results) {
    partial = partial || p.summary.partial;
    if (app::Verbose())
      std::cout << p.point.Label() << ": landed " << p.summary.landed << ", aborted "
                << p.summary.aborted << ", missed " << p.summary.missed << " of " << p.summary.runs
                << "\n";
  }
  return Finished(partial, "robustness study: " + std::to_string(results.size()) + " points");
}

}  // namespace
}  // namespace perchland

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_sweep: wind and start-position feasibility studies, turbulence");
  try {
    if (FLAGS_study == "turbulence") return RunTurbulence();
    if (FLAGS_study == "robustness") return RunRobustness();
    return RunGeneration();
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
}
