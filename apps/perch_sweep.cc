// perch_sweep: feasibility studies of the landing generator, and the tracking margin.
//   perch_sweep --study=wind  [--wind_from=2 --wind_to=-6 --wind_step=1] [--tf=free]
//   perch_sweep --study=start [--x_lo=-290 --x_hi=-270 --z_lo=-210 --z_hi=-190 --spacing=2]
//   perch_sweep --study=turbulence [--reference=CSV --runs=200 --seed=1]
// Writes cases/<label>/reference.csv (feasible cases), study.csv and summary.json (the
// turbulence study: levels.csv and summary.json with its "levels"); exit 0 when the study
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
#include "perchland/tracking/turbulence_study.h"
#include "progress.h"

DEFINE_string(study, "start", "wind, start or turbulence");
DEFINE_string(reference, "",
              "turbulence study: reference.csv to track (default: generate the nominal landing)");
DEFINE_int32(runs, 200, "turbulence study: gusty runs per level");
DEFINE_uint64(seed, 1, "turbulence study: seed of the first run of each level");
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

// The turbulence study: the Monte Carlo of perch_track at each level of
// DefaultTurbulenceLevels, on the given or the generated nominal reference.
int RunTurbulence() {
  AircraftParams aircraft;
  Scenario scenario;
  Trajectory reference;
  std::string source;
  int shard_index = 0, shard_count = 1;
  try {
    aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
    scenario = app::LoadScenarioOrDefault(FLAGS_scenario);
    if (FLAGS_runs < 1) throw InputError("--runs: must be at least 1");
    if (FLAGS_threads < 0) throw InputError("--threads: must not be negative");
    app::ParseShard(FLAGS_shard, FLAGS_runs, &shard_index, &shard_count);
    if (shard_count > 1 && !FLAGS_merge_from.empty())
      throw InputError("--merge_from: joins shards into an unsharded study; drop --shard");
    app::MakeDirectories(FLAGS_out_dir);
    reference = app::LoadOrGenerateReference(FLAGS_reference, aircraft, &scenario, &source);
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  MonteCarloOptions mo;
  mo.runs = FLAGS_runs;
  mo.seed = FLAGS_seed;
  mo.threads = FLAGS_threads;
  mo.shard_index = shard_index;
  mo.shard_count = shard_count;
  const RunRange range = ShardRange(FLAGS_runs, shard_index, shard_count);
  const bool merging = !FLAGS_merge_from.empty();
  const std::vector<TurbulenceLevel> levels = DefaultTurbulenceLevels(scenario.gusts);
  // Each run's record goes to levels/<level>/run_NNN.json as it finishes; --resume keeps them.
  mo.stop = app::StopOnInterrupt();
  std::string write_error;
  int resumed = 0;
  auto level_dir = [](int level) { return FLAGS_out_dir + "/levels/" + std::to_string(level); };
  auto run_path = [&](int level, int i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/run_%03d.json", i);
    return level_dir(level) + name;
  };
  std::vector<std::vector<std::optional<RunRecord>>> done(levels.size());
  std::vector<std::string> fingerprints(levels.size());
  try {
    for (size_t l = 0; l < levels.size(); ++l) {
      const std::string sub = "levels/" + std::to_string(l);
      if (merging) CopyShardRecords(MergeSources(), sub);
      app::MakeDirectories(level_dir(static_cast<int>(l)));
      Scenario s = scenario;
      s.gusts.noise_std = levels[l].noise_std;
      s.gusts.clip = levels[l].clip;
      fingerprints[l] = MonteCarloFingerprint(mo, s, reference);
      if (!FLAGS_resume && !merging) continue;
      done[l].resize(FLAGS_runs);
      for (int i = range.first; i < range.end; ++i) {
        done[l][i] = ReadRunRecord(run_path(static_cast<int>(l), i), fingerprints[l]);
        resumed += done[l][i].has_value();
        if (merging && !done[l][i])
          throw InputError("--merge_from: level " + std::to_string(l) + " run " +
                           std::to_string(i) + " is in none of the shards (or of another study)");
      }
    }
    std::filesystem::remove(FLAGS_out_dir + "/summary.json");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  app::ProgressLine line((range.end - range.first) * static_cast<int>(levels.size()), "runs",
                         resumed);
  int current_level = 0;
  const auto results = RunTurbulenceStudy(
      aircraft, scenario, reference, levels, mo,
      [&](int done_runs, int) {
        char what[64];
        std::snprintf(what, sizeof(what), "level %d/%zu", current_level + 1, levels.size());
        line.Update(done_runs, what);
      },
      [&](int level, const Scenario&, MonteCarloOptions* o) {
        current_level = level;
        o->done = done[level];
        o->on_run = [&, level](int i, const SimulationLog& log) {
          try {
            WriteRunRecord(run_path(level, i), RecordOf(log), fingerprints[level]);
          } catch (const std::exception& e) {
            if (write_error.empty()) write_error = e.what();
          }
        };
      });
  if (!write_error.empty()) {
    std::cerr << "perch_sweep: " << write_error << "\n";
    return 2;
  }
  bool partial = false;
  for (const TurbulenceLevelResult& r : results) partial = partial || r.summary.partial;
  std::ostringstream csv;
  csv << "noise_std,clip,runs,tracked,met,met_fraction,met_ci95_lo,met_ci95_hi,x_mean,x_std,"
         "z_mean,z_std,Va_mean,Va_std,not_converged_steps,solve_ms_median,solve_ms_p99\n";
  nlohmann::json list = nlohmann::json::array();
  auto stat = [](const Statistic& s) {
    return nlohmann::json{{"mean", s.mean}, {"std", s.stddev}};
  };
  for (const TurbulenceLevelResult& r : results) {
    const MonteCarloSummary& m = r.summary;
    const bool clipped = std::isfinite(r.level.clip);
    char clip[32] = "none";
    if (clipped) std::snprintf(clip, sizeof(clip), "%.6g", r.level.clip);
    char line[512];
    std::snprintf(
        line, sizeof(line),
        "%.6g,%s,%d,%d,%d,%.6g,%.6g,%.6g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%.6g,%.6g\n",
        r.level.noise_std, clip, m.runs, m.tracked, m.met_requirements, r.met_fraction, r.met_ci_lo,
        r.met_ci_hi, m.x.mean, m.x.stddev, m.z.mean, m.z.stddev, m.airspeed.mean, m.airspeed.stddev,
        m.not_converged_steps, m.solve_ms_median, m.solve_ms_p99);
    csv << line;
    list.push_back({{"std", r.level.noise_std},
                    {"clip", clipped ? nlohmann::json(r.level.clip) : nlohmann::json(nullptr)},
                    {"runs", m.runs},
                    {"tracked", m.tracked},
                    {"met", m.met_requirements},
                    {"met_fraction", r.met_fraction},
                    {"met_ci95", {r.met_ci_lo, r.met_ci_hi}},
                    {"x", stat(m.x)},
                    {"z", stat(m.z)},
                    {"Va", stat(m.airspeed)},
                    {"not_converged_steps", m.not_converged_steps},
                    {"solve_ms", {{"median", m.solve_ms_median}, {"p99", m.solve_ms_p99}}}});
    if (app::Verbose())
      std::cout << "std " << r.level.noise_std << ", clip " << clip << ": " << m.met_requirements
                << "/" << m.runs << " met\n";
  }
  try {
    WriteTextFileAtomically(FLAGS_out_dir + "/levels.csv", csv.str());
    nlohmann::json j;
    j["study"] = "turbulence";
    j["reference"] = source;
    j["runs_per_level"] = FLAGS_runs;
    j["seed"] = FLAGS_seed;
    j["interval"] = "Wilson score, 95 %";
    j["partial"] = partial;
    j["levels"] = list;
    if (shard_count > 1)
      j["shard"] = {{"index", shard_index},
                    {"count", shard_count},
                    {"first_run", range.first},
                    {"end_run", range.end},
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
    std::cout << "turbulence study: " << results.size() << " levels; wrote " << FLAGS_out_dir
              << "/levels.csv and summary.json\n";
  return 0;
}

}  // namespace
}  // namespace perchland

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_sweep: wind and start-position feasibility studies, turbulence");
  if (FLAGS_study == "turbulence") return RunTurbulence();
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
      throw InputError("--study: expected wind, start or turbulence, got '" + FLAGS_study + "'");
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
