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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_common.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/study_io.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/studies/studies.h"
#include "perchland/tracking/robustness_study.h"
#include "perchland/tracking/turbulence_study.h"
#include "progress.h"

DEFINE_string(study, "start", "wind, start, turbulence or robustness");
DEFINE_string(factors, "",
              "robustness study: only the points of these factors, comma-separated (wind_error, "
              "wind_change_at_5, wind_change_at_10, wind_change_at_15, lift, drag, moment, mass, "
              "inertia, propeller, sensor_noise, turbulence; default: every one)");
DEFINE_bool(estimate_scales, false,
            "robustness study: the offset-free filter (the lift, drag and moment scale factors "
            "estimated, the NMPC and the re-plans flying the estimated model)");
DEFINE_string(replan_tf_range, "15,60",
              "robustness study: the re-plans' arrival time, free within lo,hi [s]");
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
nlohmann::json StudyFlags() {
  nlohmann::json flags = nlohmann::json::array();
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

std::vector<std::string> MergeSources() {
  std::vector<std::string> dirs;
  std::stringstream in(FLAGS_merge_from);
  for (std::string d; std::getline(in, d, ',');)
    if (!d.empty()) dirs.push_back(d);
  return dirs;
}

// Copies every file of `sub` in each shard directory into out_dir/sub (the records of the
// shards; the union is the whole study's). Throws InputError naming a missing directory.
void CopyShardRecords(const std::vector<std::string>& dirs, const std::string& sub) {
  namespace fs = std::filesystem;
  app::MakeDirectories(FLAGS_out_dir + "/" + sub);
  for (const std::string& d : dirs) {
    const fs::path from = fs::path(d) / sub;
    if (!fs::is_directory(from))
      throw InputError("--merge_from: " + from.string() + ": no such directory");
    for (const fs::directory_entry& e : fs::directory_iterator(from)) {
      if (!e.is_regular_file()) continue;
      const fs::path to = fs::path(FLAGS_out_dir) / sub / e.path().filename();
      std::error_code ec;
      if (fs::exists(to) && fs::equivalent(e.path(), to, ec)) continue;
      fs::copy_file(e.path(), to, fs::copy_options::overwrite_existing, ec);
      if (ec) throw InputError(to.string() + ": cannot copy: " + ec.message());
    }
  }
}

// What a Monte Carlo series (the turbulence study's levels, the robustness study's points)
// runs on: the aircraft, the scenario, the reference (given or generated) and the options.
struct Series {
  AircraftParams aircraft;
  Scenario scenario;
  Trajectory reference;
  std::optional<Multipliers> multipliers;  // a generated reference's
  std::string source;
  MonteCarloOptions mo;
  RunRange range;
  int shard_index = 0, shard_count = 1;
};

// Loads and checks what a series needs; throws InputError.
Series SetUpSeries() {
  Series x;
  x.aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
  x.scenario = app::LoadScenarioOrDefault(FLAGS_scenario);
  if (FLAGS_runs < 1) throw InputError("--runs: must be at least 1");
  if (FLAGS_threads < 0) throw InputError("--threads: must not be negative");
  app::ParseShard(FLAGS_shard, FLAGS_runs, &x.shard_index, &x.shard_count);
  if (x.shard_count > 1 && !FLAGS_merge_from.empty())
    throw InputError("--merge_from: joins shards into an unsharded study; drop --shard");
  app::MakeDirectories(FLAGS_out_dir);
  x.reference = app::LoadOrGenerateReference(FLAGS_reference, x.aircraft, &x.scenario, &x.source,
                                             &x.multipliers);
  x.mo.runs = FLAGS_runs;
  x.mo.seed = FLAGS_seed;
  x.mo.threads = FLAGS_threads;
  x.mo.shard_index = x.shard_index;
  x.mo.shard_count = x.shard_count;
  x.mo.stop = app::StopOnInterrupt();
  x.mo.simulation.replanning.reference_multipliers = x.multipliers;
  x.range = ShardRange(FLAGS_runs, x.shard_index, x.shard_count);
  return x;
}

// The run records of a series under out_dir/<dir>/<case>/run_NNN.json: copied from the shards
// with --merge_from, read back with --resume (when their fingerprint is the case's), written as
// each run ends.
class CaseRecords {
 public:
  // Throws InputError (a shard without a run, a directory that cannot be made).
  CaseRecords(std::string dir, const std::vector<MonteCarloCase>& cases, const Series& x)
      : dir_(std::move(dir)), done_(cases.size()), fingerprints_(cases.size()) {
    const bool merging = !FLAGS_merge_from.empty();
    for (size_t c = 0; c < cases.size(); ++c) {
      const std::string sub = dir_ + "/" + std::to_string(c);
      if (merging) CopyShardRecords(MergeSources(), sub);
      app::MakeDirectories(FLAGS_out_dir + "/" + sub);
      MonteCarloOptions o = x.mo;
      o.simulation = cases[c].simulation;
      fingerprints_[c] = MonteCarloFingerprint(o, cases[c].scenario, x.reference);
      if (!FLAGS_resume && !merging) continue;
      done_[c].resize(FLAGS_runs);
      for (int i = x.range.first; i < x.range.end; ++i) {
        done_[c][i] = ReadRunRecord(RunPath(static_cast<int>(c), i), fingerprints_[c]);
        resumed_ += done_[c][i].has_value();
        if (merging && !done_[c][i])
          throw InputError("--merge_from: " + dir_ + " " + std::to_string(c) + " run " +
                           std::to_string(i) + " is in none of the shards (or of another study)");
      }
    }
    std::filesystem::remove(FLAGS_out_dir + "/summary.json");
  }

  int resumed() const { return resumed_; }
  const std::string& write_error() const { return write_error_; }

  // The case's options: its records done, each run written as it ends.
  void Configure(int c, MonteCarloOptions* o) {
    o->done = done_[c];
    o->on_run = [this, c](int i, const SimulationLog& log) {
      try {
        WriteRunRecord(RunPath(c, i), RecordOf(log), fingerprints_[c]);
      } catch (const std::exception& e) {
        if (write_error_.empty()) write_error_ = e.what();
      }
    };
  }

 private:
  std::string RunPath(int c, int i) const {
    char name[32];
    std::snprintf(name, sizeof(name), "/run_%03d.json", i);
    return FLAGS_out_dir + "/" + dir_ + "/" + std::to_string(c) + name;
  }

  std::string dir_;
  std::vector<std::vector<std::optional<RunRecord>>> done_;
  std::vector<std::string> fingerprints_;
  int resumed_ = 0;
  std::string write_error_;
};

nlohmann::json StatisticJson(const Statistic& s) {
  return nlohmann::json{{"mean", s.mean}, {"std", s.stddev}};
}

// Writes `csv_name` and summary.json ({"study": study, ..., list_key: list}); the exit code
// (0, 2 on a write error, 130 when the series was interrupted).
int FinishSeries(const Series& x, const std::string& study, const std::string& csv_name,
                 const std::string& csv, const std::string& list_key, const nlohmann::json& list,
                 bool partial, const std::string& write_error) {
  try {
    if (!write_error.empty()) throw InputError(write_error);
    WriteTextFileAtomically(FLAGS_out_dir + "/" + csv_name, csv);
    nlohmann::json j;
    j["study"] = study;
    j["reference"] = x.source;
    j["runs_per_level"] = FLAGS_runs;
    j["seed"] = FLAGS_seed;
    j["interval"] = "Wilson score, 95 %";
    j["partial"] = partial;
    j[list_key] = list;
    if (x.shard_count > 1)
      j["shard"] = {{"index", x.shard_index},
                    {"count", x.shard_count},
                    {"first_run", x.range.first},
                    {"end_run", x.range.end},
                    {"flags", StudyFlags()}};
    WriteTextFileAtomically(FLAGS_out_dir + "/summary.json", j.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  if (partial) {
    std::cerr << "perch_sweep: interrupted; " << FLAGS_out_dir
              << "/summary.json is marked partial (--resume completes the study)\n";
    return 130;
  }
  if (app::Verbose())
    std::cout << study << " study: " << list.size() << " " << list_key << "; wrote "
              << FLAGS_out_dir << "/" << csv_name << " and summary.json\n";
  return 0;
}

// The turbulence study: the Monte Carlo of perch_track at each level of
// DefaultTurbulenceLevels, on the given or the generated nominal reference.
int RunTurbulence() {
  Series x;
  std::vector<TurbulenceLevel> levels;
  std::vector<MonteCarloCase> cases;
  std::optional<CaseRecords> records;
  try {
    x = SetUpSeries();
    levels = DefaultTurbulenceLevels(x.scenario.gusts);
    for (const TurbulenceLevel& l : levels)
      cases.push_back(TurbulenceCase(x.scenario, x.mo.simulation, l));
    records.emplace("levels", cases, x);
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  app::ProgressLine line((x.range.end - x.range.first) * static_cast<int>(levels.size()), "runs",
                         records->resumed());
  int current = 0;
  const auto results = RunTurbulenceStudy(
      x.aircraft, x.scenario, x.reference, levels, x.mo,
      [&](int done_runs, int) {
        char what[64];
        std::snprintf(what, sizeof(what), "level %d/%zu", current + 1, levels.size());
        line.Update(done_runs, what);
      },
      [&](int level, const Scenario&, MonteCarloOptions* o) {
        current = level;
        records->Configure(level, o);
      });
  bool partial = false;
  std::ostringstream csv;
  csv << "noise_std,clip,runs,tracked,met,met_fraction,met_ci95_lo,met_ci95_hi,x_mean,x_std,"
         "z_mean,z_std,Va_mean,Va_std,not_converged_steps,solve_ms_median,solve_ms_p99\n";
  nlohmann::json list = nlohmann::json::array();
  for (const TurbulenceLevelResult& r : results) {
    const MonteCarloSummary& m = r.summary;
    partial = partial || m.partial;
    const bool clipped = std::isfinite(r.level.clip);
    char clip[32] = "none";
    if (clipped) std::snprintf(clip, sizeof(clip), "%.6g", r.level.clip);
    char row[512];
    std::snprintf(
        row, sizeof(row),
        "%.6g,%s,%d,%d,%d,%.6g,%.6g,%.6g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.6g,%.6g\n",
        r.level.noise_std, clip, m.runs, m.tracked, m.met_requirements, r.met_fraction, r.met_ci_lo,
        r.met_ci_hi, m.x.mean, m.x.stddev, m.z.mean, m.z.stddev, m.airspeed.mean, m.airspeed.stddev,
        m.not_converged_steps, m.solve_ms_median, m.solve_ms_p99);
    csv << row;
    list.push_back({{"std", r.level.noise_std},
                    {"clip", clipped ? nlohmann::json(r.level.clip) : nlohmann::json(nullptr)},
                    {"runs", m.runs},
                    {"tracked", m.tracked},
                    {"met", m.met_requirements},
                    {"met_fraction", r.met_fraction},
                    {"met_ci95", {r.met_ci_lo, r.met_ci_hi}},
                    {"x", StatisticJson(m.x)},
                    {"z", StatisticJson(m.z)},
                    {"Va", StatisticJson(m.airspeed)},
                    {"not_converged_steps", m.not_converged_steps},
                    {"solve_ms", {{"median", m.solve_ms_median}, {"p99", m.solve_ms_p99}}}});
    if (app::Verbose())
      std::cout << "std " << r.level.noise_std << ", clip " << clip << ": " << m.met_requirements
                << "/" << m.runs << " met\n";
  }
  return FinishSeries(x, "turbulence", "levels.csv", csv.str(), "levels", list, partial,
                      records->write_error());
}

// The robustness study: at each point of DefaultRobustnessPoints, the closed loop on its
// sensors with re-planning off and on (docs/method.md, "Robustness study").
int RunRobustness() {
  Series x;
  std::vector<RobustnessPoint> points;
  std::vector<MonteCarloCase> cases;
  std::optional<CaseRecords> records;
  Interval arrival;
  try {
    x = SetUpSeries();
    const std::vector<double> r = app::ParseNumbers("replan_tf_range", FLAGS_replan_tf_range, 2);
    if (r[0] > r[1]) throw InputError("--replan_tf_range: lo above hi");
    arrival = Interval{r[0], r[1]};
    points = DefaultRobustnessPoints();
    if (!FLAGS_factors.empty()) {
      std::vector<RobustnessPoint> kept;
      for (const RobustnessPoint& p : points)
        if (("," + FLAGS_factors + ",").find("," + p.factor + ",") != std::string::npos)
          kept.push_back(p);
      if (kept.empty()) throw InputError("--factors: no point has any of '" + FLAGS_factors + "'");
      points = kept;
    }
    if (FLAGS_estimate_scales) x.mo.simulation.estimator = EstimatorOptions::OffsetFree();
    for (const RobustnessPoint& p : points)
      cases.push_back(RobustnessCase(x.scenario, x.mo.simulation, p, arrival));
    records.emplace("points", cases, x);
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  app::ProgressLine line((x.range.end - x.range.first) * static_cast<int>(points.size()), "runs",
                         records->resumed());
  int current = 0;
  const auto results = RunRobustnessStudy(
      x.aircraft, x.scenario, x.reference, points, arrival, x.mo,
      [&](int done_runs, int) { line.Update(done_runs, points[current].Label()); },
      [&](int point, const Scenario&, MonteCarloOptions* o) {
        current = point;
        records->Configure(point, o);
      });
  bool partial = false;
  std::ostringstream csv;
  csv << "factor,value,replanning,runs,landed,aborted,missed,landed_ci95_lo,landed_ci95_hi,"
         "aborted_ci95_lo,aborted_ci95_hi,missed_ci95_lo,missed_ci95_hi,x_mean,x_std,z_mean,"
         "z_std,Va_mean,Va_std,replans,replans_handed_over,replans_late,replan_ms_median,"
         "replan_ms_max,max_wind_error,step_ms_median,step_ms_p999,step_ms_max\n";
  nlohmann::json list = nlohmann::json::array();
  for (const RobustnessPointResult& r : results) {
    const MonteCarloSummary& m = r.summary;
    partial = partial || m.partial;
    char row[1024];
    std::snprintf(row, sizeof(row),
                  "%s,%.6g,%s,%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.10g,%.10g,%.10g,%.10g,"
                  "%.10g,%.10g,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                  r.point.factor.c_str(), r.point.value, r.point.replanning ? "on" : "off", m.runs,
                  m.landed, m.aborted, m.missed, r.landed_ci_lo, r.landed_ci_hi, r.aborted_ci_lo,
                  r.aborted_ci_hi, r.missed_ci_lo, r.missed_ci_hi, m.x.mean, m.x.stddev, m.z.mean,
                  m.z.stddev, m.airspeed.mean, m.airspeed.stddev, m.replans, m.replans_handed_over,
                  m.replans_late, m.replan_ms_median, m.replan_ms_max, m.max_wind_error,
                  m.solve_ms_median, m.solve_ms_p999, m.solve_ms_max);
    csv << row;
    list.push_back(
        {{"factor", r.point.factor},
         {"value", r.point.value},
         {"replanning", r.point.replanning},
         {"runs", m.runs},
         {"landed", m.landed},
         {"aborted", m.aborted},
         {"missed", m.missed},
         {"landed_ci95", {r.landed_ci_lo, r.landed_ci_hi}},
         {"aborted_ci95", {r.aborted_ci_lo, r.aborted_ci_hi}},
         {"missed_ci95", {r.missed_ci_lo, r.missed_ci_hi}},
         {"x", StatisticJson(m.x)},
         {"z", StatisticJson(m.z)},
         {"Va", StatisticJson(m.airspeed)},
         {"replans",
          {{"count", m.replans},
           {"handed_over", m.replans_handed_over},
           {"late", m.replans_late},
           {"median_ms", m.replan_ms_median},
           {"max_ms", m.replan_ms_max}}},
         {"max_wind_error", m.max_wind_error},
         {"step_ms",
          {{"median", m.solve_ms_median}, {"p99.9", m.solve_ms_p999}, {"max", m.solve_ms_max}}}});
    if (app::Verbose())
      std::cout << r.point.Label() << ": landed " << m.landed << ", aborted " << m.aborted
                << ", missed " << m.missed << " of " << m.runs << "\n";
  }
  return FinishSeries(x, "robustness", "points.csv", csv.str(), "points", list, partial,
                      records->write_error());
}

}  // namespace
}  // namespace perchland

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_sweep: wind and start-position feasibility studies, turbulence");
  if (FLAGS_study == "turbulence") return RunTurbulence();
  if (FLAGS_study == "robustness") return RunRobustness();
  AircraftParams aircraft;
  std::vector<StudyCase> cases;
  int total_cases = 0, shard_index = 0, shard_count = 1;
  RunRange shard_range;
  try {
    aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
    Scenario base = app::LoadScenarioOrDefault(FLAGS_scenario);
    app::ApplyArrivalTimeFlags(FLAGS_tf, FLAGS_tf_range, &base);
    const std::pair<const char*, double> numeric[] = {
        {"wind_from", FLAGS_wind_from}, {"wind_to", FLAGS_wind_to}, {"wind_step", FLAGS_wind_step},
        {"x_lo", FLAGS_x_lo},           {"x_hi", FLAGS_x_hi},       {"z_lo", FLAGS_z_lo},
        {"z_hi", FLAGS_z_hi},           {"spacing", FLAGS_spacing}};
    for (const auto& [name, value] : numeric) app::RequireFinite(name, value);
    app::RequireFinite("case_seconds", FLAGS_case_seconds);
    if (FLAGS_neighbour_rounds < 0) throw InputError("--neighbour_rounds: must not be negative");
    if (FLAGS_case_seconds < 0) throw InputError("--case_seconds: must not be negative");
    if (FLAGS_study == "wind") {
      if (!(std::abs(FLAGS_wind_step) > 0)) throw InputError("--wind_step: must not be zero");
      cases = WindStudyCases(base, FLAGS_wind_from, FLAGS_wind_to, FLAGS_wind_step);
    } else if (FLAGS_study == "start") {
      if (!(FLAGS_spacing > 0)) throw InputError("--spacing: must be positive");
      if (FLAGS_x_lo > FLAGS_x_hi || FLAGS_z_lo > FLAGS_z_hi)
        throw InputError("--x_lo/--z_lo: must not exceed --x_hi/--z_hi");
      cases = StartGridCases(base, FLAGS_x_lo, FLAGS_x_hi, FLAGS_z_lo, FLAGS_z_hi, FLAGS_spacing);
    } else {
      throw InputError("--study: expected wind, start, turbulence or robustness, got '" +
                       FLAGS_study + "'");
    }
    for (const StudyCase& c : cases) ThrowIfProblems(c.label, ValidateScenario(c.scenario));
    total_cases = static_cast<int>(cases.size());
    app::ParseShard(FLAGS_shard, total_cases, &shard_index, &shard_count);
    if (shard_count > 1 && FLAGS_study == "wind")
      throw InputError(
          "--shard: the wind study's cases continue from one another; shard the "
          "start or the turbulence study");
    if (shard_count > 1 && !FLAGS_merge_from.empty())
      throw InputError("--merge_from: joins shards into an unsharded study; drop --shard");
    if (!FLAGS_merge_from.empty() && FLAGS_study == "wind")
      throw InputError("--merge_from: the wind study is not sharded");
    shard_range = ShardRange(total_cases, shard_index, shard_count);
    cases =
        std::vector<StudyCase>(cases.begin() + shard_range.first, cases.begin() + shard_range.end);
    app::MakeDirectories(FLAGS_out_dir + "/cases");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  GenerationOptions options;
  options.log_progress = false;
  if (FLAGS_case_seconds > 0) options.max_seconds = FLAGS_case_seconds;
  // Each solve goes to solves/<key>.json as it finishes; --resume recalls them.
  std::map<std::string, const StudyCase*> by_label;
  for (const StudyCase& c : cases) by_label[c.label] = &c;
  auto key_path = [](std::string key) {
    std::replace(key.begin(), key.end(), '/', '.');
    return FLAGS_out_dir + "/solves/" + key + ".json";
  };
  auto fingerprint = [&](const std::string& key) {
    const std::string label = key.substr(0, key.find('/'));
    const Scenario& sc = by_label.at(label)->scenario;
    // A neighbour round's solves depend on the grid around the start.
    const nlohmann::json grid =
        FLAGS_study == "start"
            ? nlohmann::json{FLAGS_x_lo, FLAGS_x_hi, FLAGS_z_lo, FLAGS_z_hi, FLAGS_spacing}
            : nlohmann::json();
    nlohmann::json fp{{"study", FLAGS_study}, {"grid", grid},
                      {"key", key},           {"x0", sc.x0},
                      {"z0", sc.z0},          {"wind_us", sc.wind_us},
                      {"tf", sc.tf},          {"case_seconds", FLAGS_case_seconds}};
    if (sc.tf_range) fp["tf_range"] = {sc.tf_range->lo, sc.tf_range->hi};
    return fp.dump();
  };
  std::string write_error;
  StudyHooks hooks;
  std::string last_solved;  // the progress line's current case
  std::mutex last_solved_mutex;
  hooks.on_solved = [&](const std::string& key, const StudyCaseResult& r) {
    {
      std::lock_guard<std::mutex> lock(last_solved_mutex);
      last_solved = key + ": " + GenerationStatusName(r.status);
    }
    try {
      WriteStudyCaseResult(key_path(key), r, fingerprint(key));
    } catch (const std::exception& e) {
      if (write_error.empty()) write_error = e.what();
    }
  };
  const bool merging = !FLAGS_merge_from.empty();
  if (FLAGS_resume || merging)
    hooks.recall = [&](const std::string& key) {
      return ReadStudyCaseResult(key_path(key), fingerprint(key));
    };
  hooks.stop = app::StopOnInterrupt();
  try {
    if (merging) {
      CopyShardRecords(MergeSources(), "solves");
      for (const StudyCase& c : cases)
        if (!ReadStudyCaseResult(key_path(c.label), fingerprint(c.label)))
          throw InputError("--merge_from: case " + c.label +
                           " is in none of the shards (or of another study)");
    }
    app::MakeDirectories(FLAGS_out_dir + "/solves");
    std::filesystem::remove(FLAGS_out_dir + "/summary.json");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<app::ProgressLine> line;
  const auto study_start = app::ProgressLine::Clock::now();
  const auto progress = [&](int done, int total) {
    // Made at the first report: the wind study's total counts its chain back.
    if (!line) line = std::make_unique<app::ProgressLine>(total, "cases", 0, study_start);
    line->SetTotal(total);  // the start study's neighbour rounds add to it
    std::lock_guard<std::mutex> lock(last_solved_mutex);
    line->Update(done, last_solved);
  };
  const auto results =
      FLAGS_study == "wind"
          ? RunWindStudy(aircraft, cases, options, FLAGS_threads, progress, true, hooks)
          : RunStartStudy(aircraft, cases, options, FLAGS_threads, progress,
                          shard_count > 1 ? 0 : FLAGS_neighbour_rounds, hooks);
  int not_run = 0;
  for (const StudyCaseResult& r : results) not_run += NotRun(r);
  if (!write_error.empty()) {
    std::cerr << "perch_sweep: " << write_error << "\n";
    return 2;
  }

  std::ostringstream csv;
  // tf: the landing's (with a free t_f the one chosen); max_pitch_deg, max_flown_away_m:
  // MeasureExtent of the landing.
  csv << "label,x0,z0,wind_us,tf,status,objective,solve_seconds,iterations,max_defect,"
         "max_violation,deep_stall_alpha_deg,z_tf,Va_tf,found_by,max_pitch_deg,"
         "max_flown_away_m\n";
  nlohmann::json infeasible = nlohmann::json::array();
  int feasible = 0;
  double seconds = 0.0;
  try {
    for (const StudyCaseResult& r : results) {
      if (NotRun(r)) continue;
      const Scenario& s = r.study_case.scenario;
      const double tf = r.Feasible() ? r.trajectory.tf_index * r.trajectory.dt : s.tf;
      const LandingExtent extent = r.Feasible() ? MeasureExtent(r.trajectory) : LandingExtent();
      char line[640];
      std::snprintf(
          line, sizeof(line),
          "%s,%.17g,%.17g,%.17g,%.17g,%s,%.17g,%.6g,%d,%.6g,%.6g,%.10g,%.17g,%.17g,%s,%.6g,%.6g\n",
          r.study_case.label.c_str(), s.x0, s.z0, s.wind_us, tf, GenerationStatusName(r.status),
          r.objective, r.solve_seconds, r.iterations, r.max_defect, r.max_violation,
          r.deep_stall_alpha * 180 / M_PI, r.z_tf, r.airspeed_tf, GenerationStageName(r.found_by),
          extent.max_pitch * 180 / M_PI, extent.max_flown_away);
      csv << line;
      seconds += r.solve_seconds;
      if (r.Feasible()) {
        ++feasible;
        const std::string dir = FLAGS_out_dir + "/cases/" + r.study_case.label;
        app::MakeDirectories(dir);
        WriteTrajectoryCsv(dir + "/reference.csv", r.trajectory, s.SteadyWind(), &aircraft);
      } else {
        infeasible.push_back({{"label", r.study_case.label}, {"reason", r.reason}});
      }
    }
    WriteTextFileAtomically(FLAGS_out_dir + "/study.csv", csv.str());
    nlohmann::json j;
    j["study"] = FLAGS_study;
    j["cases"] = results.size();
    j["cases_done"] = results.size() - not_run;
    j["partial"] = not_run > 0;
    j["feasible"] = feasible;
    j["infeasible"] = infeasible;
    j["solve_seconds_total"] = seconds;
    if (shard_count > 1)
      j["shard"] = {{"index", shard_index},
                    {"count", shard_count},
                    {"first_case", shard_range.first},
                    {"end_case", shard_range.end},
                    {"cases_total", total_cases},
                    {"flags", StudyFlags()}};
    WriteTextFileAtomically(FLAGS_out_dir + "/summary.json", j.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  if (not_run > 0) {
    std::cerr << "perch_sweep: interrupted with " << not_run << " of " << results.size()
              << " cases not solved; " << FLAGS_out_dir
              << "/summary.json is marked partial (--resume completes the study)\n";
    return 130;
  }
  if (app::Verbose())
    std::cout << FLAGS_study << " study: " << feasible << " of " << results.size()
              << " feasible; wrote " << FLAGS_out_dir << "/study.csv and summary.json\n";
  return 0;
}
