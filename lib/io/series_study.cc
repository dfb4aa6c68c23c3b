#include "perchland/io/series_study.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "perchland/io/atomic_file.h"
#include "perchland/io/internal/study_directory.h"
#include "perchland/io/monte_carlo_study.h"
#include "perchland/io/simulation_io.h"

namespace perchland {
namespace {

// The run records of a series under out_dir/<sub>/<case>/run_NNN.json: copied from the shards
// with merge_from, read back with resume (when their fingerprint is the case's), written as
// each run ends.
class CaseRecords {
 public:
  // Throws std::invalid_argument (a shard with merge_from), std::runtime_error (a shard
  // without a run, a directory that cannot be made).
  CaseRecords(std::string sub, const std::vector<MonteCarloCase>& cases,
              const Trajectory& reference, const SeriesStudyOptions& options)
      : sub_(std::move(sub)),
        out_dir_(options.directory.out_dir),
        done_(cases.size()),
        fingerprints_(cases.size()) {
    const MonteCarloOptions& mo = options.monte_carlo;
    const bool merging = !options.directory.merge_from.empty();
    if (merging && mo.shard_count > 1)
      throw std::invalid_argument(
          "--merge_from: joins shards into an unsharded study; drop --shard");
    const RunRange range = ShardRange(mo.runs, mo.shard_index, mo.shard_count);
    for (size_t c = 0; c < cases.size(); ++c) {
      const std::string case_sub = sub_ + "/" + std::to_string(c);
      if (merging) internal::CopyShardRecords(options.directory, case_sub);
      internal::MakeDirectories(out_dir_ + "/" + case_sub);
      MonteCarloOptions o = mo;
      o.simulation = cases[c].simulation;
      fingerprints_[c] = MonteCarloFingerprint(o, cases[c].scenario, reference);
      if (!options.directory.resume && !merging) continue;
      done_[c].resize(mo.runs);
      for (int i = range.first; i < range.end; ++i) {
        done_[c][i] = ReadRunRecord(RunPath(static_cast<int>(c), i), fingerprints_[c]);
        resumed_ += done_[c][i].has_value();
        if (merging && !done_[c][i])
          throw std::runtime_error("--merge_from: " + sub_ + " " + std::to_string(c) + " run " +
                                   std::to_string(i) +
                                   " is in none of the shards (or of another study)");
      }
    }
    std::error_code ec;
    std::filesystem::remove(out_dir_ + "/summary.json", ec);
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
    return RunFilePath(out_dir_ + "/" + sub_ + "/" + std::to_string(c), i, "json");
  }

  std::string sub_, out_dir_;
  std::vector<std::vector<std::optional<RunRecord>>> done_;
  std::vector<std::string> fingerprints_;
  int resumed_ = 0;
  std::string write_error_;
};

nlohmann::json StatisticJson(const Statistic& s) {
  return nlohmann::json{{"mean", s.mean}, {"std", s.stddev}};
}

// Writes `csv_name` and summary.json ({"study": study, ..., list_key: list}).
void WriteSeriesFiles(const SeriesStudyOptions& options, const std::string& study,
                      const std::string& csv_name, const std::string& csv,
                      const std::string& list_key, const nlohmann::json& list, bool partial) {
  const std::string& dir = options.directory.out_dir;
  const MonteCarloOptions& mo = options.monte_carlo;
  WriteTextFileAtomically(dir + "/" + csv_name, csv);
  nlohmann::json j;
  j["study"] = study;
  j["reference"] = options.reference_source;
  j["runs_per_level"] = mo.runs;
  j["seed"] = mo.seed;
  j["interval"] = "Wilson score, 95 %";
  j["partial"] = partial;
  j[list_key] = list;
  if (mo.shard_count > 1) {
    const RunRange range = ShardRange(mo.runs, mo.shard_index, mo.shard_count);
    j["shard"] = internal::ShardBlock(options.directory, mo.shard_index, mo.shard_count,
                                      "first_run", range.first, "end_run", range.end);
  }
  WriteTextFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
}

void AddLevel(const TurbulenceLevelResult& r, std::ostringstream* csv, nlohmann::json* list) {
  const MonteCarloSummary& m = r.summary;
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
  *csv << row;
  list->push_back({{"std", r.level.noise_std},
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
}

void AddPoint(const RobustnessPointResult& r, std::ostringstream* csv, nlohmann::json* list) {
  const MonteCarloSummary& m = r.summary;
  char row[1024];
  std::snprintf(row, sizeof(row),
                "%s,%.6g,%s,%d,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.10g,%.10g,%.10g,%.10g,"
                "%.10g,%.10g,%d,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n",
                r.point.factor.c_str(), r.point.value, r.point.replanning ? "on" : "off", m.runs,
                m.landed, m.aborted, m.missed, r.landed_ci_lo, r.landed_ci_hi, r.aborted_ci_lo,
                r.aborted_ci_hi, r.missed_ci_lo, r.missed_ci_hi, m.x.mean, m.x.stddev, m.z.mean,
                m.z.stddev, m.airspeed.mean, m.airspeed.stddev, m.replans, m.replans_handed_over,
                m.replans_late, m.replan_ms_median, m.replan_ms_max, m.max_wind_error,
                m.solve_ms_median, m.solve_ms_p999, m.solve_ms_max, m.model_mismatches);
  *csv << row;
  list->push_back(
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
       {"model_mismatches", m.model_mismatches},
       {"step_ms",
        {{"median", m.solve_ms_median}, {"p99.9", m.solve_ms_p999}, {"max", m.solve_ms_max}}}});
}

// Runs `run_series` (RunTurbulenceStudy or RunRobustnessStudy with the progress and configure
// callbacks given) on the records of `cases` under `sub`, then writes `csv_name` (`header`,
// then a row a case by `add`, which also appends the case's summary.json entry) and
// summary.json ({"study": study, ..., sub: the entries}).
template <typename Result, typename RunSeries, typename AddCase>
std::vector<Result> RunSeriesOnDisk(const std::string& study, const std::string& sub,
                                    const std::string& csv_name, const char* header,
                                    const std::vector<MonteCarloCase>& cases,
                                    const Trajectory& reference, const SeriesStudyOptions& options,
                                    const RunSeries& run_series, const AddCase& add) {
  CaseRecords records(sub, cases, reference, options);
  const MonteCarloOptions& mo = options.monte_carlo;
  const RunRange range = ShardRange(mo.runs, mo.shard_index, mo.shard_count);
  if (options.on_start)
    options.on_start(records.resumed(), (range.end - range.first) * static_cast<int>(cases.size()));
  int current = 0;
  const std::vector<Result> results = run_series(
      [&](int done, int total) {
        if (options.progress) options.progress(done, total, current);
      },
      [&](int c, const Scenario&, MonteCarloOptions* o) {
        current = c;
        records.Configure(c, o);
      });
  if (!records.write_error().empty()) throw std::runtime_error(records.write_error());
  std::ostringstream csv;
  csv << header;
  nlohmann::json list = nlohmann::json::array();
  bool partial = false;
  for (const Result& r : results) {
    partial = partial || r.summary.partial;
    add(r, &csv, &list);
  }
  WriteSeriesFiles(options, study, csv_name, csv.str(), sub, list, partial);
  return results;
}

}  // namespace

std::vector<TurbulenceLevelResult> RunTurbulenceStudyOnDisk(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<TurbulenceLevel>& levels, const SeriesStudyOptions& options) {
  std::vector<MonteCarloCase> cases;
  for (const TurbulenceLevel& l : levels)
    cases.push_back(TurbulenceCase(scenario, options.monte_carlo.simulation, l));
  return RunSeriesOnDisk<TurbulenceLevelResult>(
      "turbulence", "levels", "levels.csv",
      "noise_std,clip,runs,tracked,met,met_fraction,met_ci95_lo,met_ci95_hi,x_mean,x_std,"
      "z_mean,z_std,Va_mean,Va_std,not_converged_steps,solve_ms_median,solve_ms_p99\n",
      cases, reference, options,
      [&](const auto& progress, const auto& configure) {
        return RunTurbulenceStudy(aircraft, scenario, reference, levels, options.monte_carlo,
                                  progress, configure);
      },
      AddLevel);
}

std::vector<RobustnessPointResult> RunRobustnessStudyOnDisk(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<RobustnessPoint>& points, const Interval& arrival_range,
    const SeriesStudyOptions& options) {
  std::vector<MonteCarloCase> cases;
  for (const RobustnessPoint& p : points)
    cases.push_back(RobustnessCase(scenario, options.monte_carlo.simulation, p, arrival_range));
  return RunSeriesOnDisk<RobustnessPointResult>(
      "robustness", "points", "points.csv",
      "factor,value,replanning,runs,landed,aborted,missed,landed_ci95_lo,landed_ci95_hi,"
      "aborted_ci95_lo,aborted_ci95_hi,missed_ci95_lo,missed_ci95_hi,x_mean,x_std,z_mean,"
      "z_std,Va_mean,Va_std,replans,replans_handed_over,replans_late,replan_ms_median,"
      "replan_ms_max,max_wind_error,step_ms_median,step_ms_p999,step_ms_max,model_mismatches\n",
      cases, reference, options,
      [&](const auto& progress, const auto& configure) {
        return RunRobustnessStudy(aircraft, scenario, reference, points, arrival_range,
                                  options.monte_carlo, progress, configure);
      },
      AddPoint);
}

}  // namespace perchland
