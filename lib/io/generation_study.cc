#include "perchland/io/generation_study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "perchland/generation/phases.h"
#include "perchland/io/atomic_file.h"
#include "perchland/io/internal/study_directory.h"
#include "perchland/io/study_io.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/tracking/simulation.h"

namespace perchland {

const char* GenerationStudyName(GenerationStudyKind kind) {
  return kind == GenerationStudyKind::kWind ? "wind" : "start";
}

namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// The study's cases, all of them (the shard takes its block later). Throws
// std::invalid_argument.
std::vector<StudyCase> AllCases(const Scenario& base, const GenerationStudyOptions& o) {
  std::vector<StudyCase> cases;
  if (o.kind == GenerationStudyKind::kWind) {
    const WindRange& w = o.wind;
    Require(std::isfinite(w.from) && std::isfinite(w.to) && std::isfinite(w.step),
            "wind study: from, to and step must be finite");
    Require(std::abs(w.step) > 0, "wind study: the step must not be zero");
    Require(o.shard_count == 1,
            "--shard: the wind study's cases continue from one another; shard the start or the "
            "turbulence study");
    Require(o.directory.merge_from.empty(), "--merge_from: the wind study is not sharded");
    cases = WindStudyCases(base, w.from, w.to, w.step);
  } else {
    const StartGrid& g = o.start;
    for (double v : {g.x_lo, g.x_hi, g.z_lo, g.z_hi, g.spacing})
      Require(std::isfinite(v), "start study: the grid's bounds and spacing must be finite");
    Require(g.spacing > 0, "start study: the spacing must be positive");
    Require(g.x_lo <= g.x_hi && g.z_lo <= g.z_hi, "start study: x_lo/z_lo above x_hi/z_hi");
    cases = StartGridCases(base, g.x_lo, g.x_hi, g.z_lo, g.z_hi, g.spacing);
  }
  Require(o.study.neighbour_rounds >= 0, "neighbour_rounds: must not be negative");
  Require(o.study.threads >= 0, "threads: must not be negative");
  Require(o.shard_count >= 1 && o.shard_index >= 0 && o.shard_index < o.shard_count &&
              o.shard_count <= static_cast<int>(cases.size()),
          "--shard: " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
              " is not a shard of " + std::to_string(cases.size()) + " cases");
  Require(o.shard_count == 1 || o.directory.merge_from.empty(),
          "--merge_from: joins shards into an unsharded study; drop --shard");
  for (const StudyCase& c : cases) {
    std::string problems;
    for (const std::string& p : ValidateScenario(c.scenario)) problems += "; " + p;
    Require(problems.empty(),
            c.label + ": " + problems.substr(std::min<size_t>(2, problems.size())));
  }
  return cases;
}

// Where each solve's record goes, and the fingerprint it is stored with: the case (start, wind,
// t_f and its interval), the key, the case's time limit, a cold start's restoration phase
// and, for the start study, the grid (a neighbour round's solves depend on the starts around).
class SolveRecords {
 public:
  SolveRecords(const GenerationStudyOptions& o, const std::vector<StudyCase>& cases) : o_(o) {
    for (const StudyCase& c : cases) by_label_[c.label] = &c;
  }

  std::string Path(std::string key) const {
    std::replace(key.begin(), key.end(), '/', '.');
    return o_.directory.out_dir + "/solves/" + key + ".json";
  }

  std::string Fingerprint(const std::string& key) const {
    const Scenario& sc = by_label_.at(key.substr(0, key.find('/')))->scenario;
    const StartGrid& g = o_.start;
    const nlohmann::json grid = o_.kind == GenerationStudyKind::kStart
                                    ? nlohmann::json{g.x_lo, g.x_hi, g.z_lo, g.z_hi, g.spacing}
                                    : nlohmann::json();
    const double limit = o_.study.generation.max_seconds;
    nlohmann::json fp{{"study", GenerationStudyName(o_.kind)},
                      {"grid", grid},
                      {"key", key},
                      {"x0", sc.x0},
                      {"z0", sc.z0},
                      {"wind_us", sc.wind_us},
                      {"tf", sc.tf},
                      {"case_seconds", std::isfinite(limit) ? limit : 0.0}};
    if (sc.tf_range) fp["tf_range"] = {sc.tf_range->lo, sc.tf_range->hi};
    // A cold start's restoration phase changes the solves; in the fingerprint only when on,
    // so that the records of studies without it stay valid.
    for (const ColdStartPath& p : o_.study.generation.cold_start_paths)
      if (p.restoration_after.value_or(0) > 0) fp["restoration_after"] = *p.restoration_after;
    return fp.dump();
  }

 private:
  const GenerationStudyOptions& o_;
  std::map<std::string, const StudyCase*> by_label_;
};

// study.csv: a row a case solved. tf: the landing's (with a free t_f the one chosen);
// max_pitch_deg, max_flown_away_m: MeasureExtent of the landing.
std::string StudyCsvRow(const StudyCaseResult& r) {
  const Scenario& s = r.study_case.scenario;
  const double tf = r.Feasible() ? r.trajectory.tf_index * r.trajectory.dt : s.tf;
  const LandingExtent extent = r.Feasible() ? MeasureExtent(r.trajectory) : LandingExtent();
  char line[640];
  std::snprintf(
      line, sizeof(line),
      "%s,%.17g,%.17g,%.17g,%.17g,%s,%.17g,%.6g,%d,%.6g,%.6g,%.10g,%.17g,%.17g,%s,%.6g,%.6g\n",
      r.study_case.label.c_str(), s.x0, s.z0, s.wind_us, tf, GenerationStatusName(r.status),
      r.objective, r.solve_seconds, r.iterations, r.max_defect, r.max_violation,
      r.deep_stall_alpha * 180 / M_PI, r.z_tf, r.airspeed_tf, FoundByName(r),
      extent.max_pitch * 180 / M_PI, extent.max_flown_away);
  return line;
}

// study.csv, cases/<label>/reference.csv and summary.json of the results.
void WriteStudyFiles(const AircraftParams& aircraft, const GenerationStudyOptions& o,
                     const RunRange& shard, GenerationStudyResult* result) {
  const std::string& dir = o.directory.out_dir;
  std::ostringstream csv;
  csv << "label,x0,z0,wind_us,tf,status,objective,solve_seconds,iterations,max_defect,"
         "max_violation,deep_stall_alpha_deg,z_tf,Va_tf,found_by,max_pitch_deg,"
         "max_flown_away_m\n";
  nlohmann::json infeasible = nlohmann::json::array();
  double seconds = 0.0;
  for (const StudyCaseResult& r : result->results) {
    if (NotRun(r)) continue;
    csv << StudyCsvRow(r);
    seconds += r.solve_seconds;
    if (r.Feasible()) {
      ++result->feasible;
      const std::string case_dir = dir + "/cases/" + r.study_case.label;
      internal::MakeDirectories(case_dir);
      WriteTrajectoryCsv(case_dir + "/reference.csv", r.trajectory,
                         r.study_case.scenario.SteadyWind(), &aircraft);
    } else {
      infeasible.push_back({{"label", r.study_case.label}, {"reason", r.reason}});
    }
  }
  WriteTextFileAtomically(dir + "/study.csv", csv.str());
  nlohmann::json j;
  j["study"] = GenerationStudyName(o.kind);
  j["cases"] = result->results.size();
  j["cases_done"] = result->results.size() - result->not_run;
  j["partial"] = result->not_run > 0;
  j["feasible"] = result->feasible;
  j["infeasible"] = infeasible;
  j["solve_seconds_total"] = seconds;
  if (o.shard_count > 1) {
    j["shard"] = internal::ShardBlock(o.directory, o.shard_index, o.shard_count, "first_case",
                                      shard.first, "end_case", shard.end);
    j["shard"]["cases_total"] = result->cases_total;
  }
  WriteTextFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
}

}  // namespace

GenerationStudyResult RunGenerationStudy(const AircraftParams& aircraft, const Scenario& base,
                                         const GenerationStudyOptions& o) {
  std::vector<StudyCase> cases = AllCases(base, o);
  GenerationStudyResult result;
  result.cases_total = static_cast<int>(cases.size());
  const RunRange shard = ShardRange(result.cases_total, o.shard_index, o.shard_count);
  cases = std::vector<StudyCase>(cases.begin() + shard.first, cases.begin() + shard.end);
  const std::string& dir = o.directory.out_dir;
  internal::MakeDirectories(dir + "/cases");
  const SolveRecords records(o, cases);
  const bool merging = !o.directory.merge_from.empty();
  if (merging) {
    internal::CopyShardRecords(o.directory, "solves");
    for (const StudyCase& c : cases)
      if (!ReadStudyCaseResult(records.Path(c.label), records.Fingerprint(c.label)))
        throw std::runtime_error("--merge_from: case " + c.label +
                                 " is in none of the shards (or of another study)");
  }
  internal::MakeDirectories(dir + "/solves");
  // A summary from an earlier study must not pass for this one until it is rewritten.
  std::error_code ec;
  std::filesystem::remove(dir + "/summary.json", ec);

  StudyOptions study = o.study;
  std::string write_error;  // on_solved calls are serialised by the study
  const auto user_on_solved = o.study.hooks.on_solved;
  study.hooks.on_solved = [&](const std::string& key, const StudyCaseResult& r) {
    try {
      WriteStudyCaseResult(records.Path(key), r, records.Fingerprint(key));
    } catch (const std::exception& e) {
      if (write_error.empty()) write_error = e.what();
    }
    if (user_on_solved) user_on_solved(key, r);
  };
  study.hooks.recall = nullptr;
  if (o.directory.resume || merging)
    study.hooks.recall = [&](const std::string& key) {
      return ReadStudyCaseResult(records.Path(key), records.Fingerprint(key));
    };
  if (o.shard_count > 1) study.neighbour_rounds = 0;  // the merge runs them
  result.results = o.kind == GenerationStudyKind::kWind ? RunWindStudy(aircraft, cases, study)
                                                        : RunStartStudy(aircraft, cases, study);
  for (const StudyCaseResult& r : result.results) result.not_run += NotRun(r);
  if (!write_error.empty()) throw std::runtime_error(write_error);
  WriteStudyFiles(aircraft, o, shard, &result);
  return result;
}

}  // namespace perchland
