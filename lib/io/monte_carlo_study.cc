#include "perchland/io/monte_carlo_study.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "perchland/io/atomic_file.h"
#include "perchland/io/internal/json_integer.h"
#include "perchland/io/internal/monte_carlo_json.h"
#include "perchland/io/simulation_io.h"

namespace perchland {

std::string RunFilePath(const std::string& dir, int index, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof(name), "/run_%03d.%s", index, ext);
  return dir + name;
}

MonteCarloStudyResult RunMonteCarloStudy(const AircraftParams& aircraft, const Scenario& scenario,
                                         const Trajectory& reference, MonteCarloOptions options,
                                         const MonteCarloStudyOptions& study) {
  std::string invalid;
  if (!options.Validate(&invalid)) throw std::invalid_argument(invalid);
  std::error_code ec;
  std::filesystem::create_directories(study.out_dir, ec);
  if (ec) throw std::runtime_error(study.out_dir + ": cannot create directory: " + ec.message());
  MonteCarloStudyResult result;
  const std::string fingerprint = MonteCarloFingerprint(options, scenario, reference);
  const RunRange range = ShardRange(options.runs, options.shard_index, options.shard_count);
  if (study.resume) {
    options.done.assign(options.runs, std::nullopt);
    for (int i = range.first; i < range.end; ++i) {
      options.done[i] = ReadRunRecord(RunFilePath(study.out_dir, i, "json"), fingerprint,
                                      RunFilePath(study.out_dir, i, "csv"));
      result.resumed += options.done[i].has_value();
    }
  }
  if (study.on_start) study.on_start(result.resumed, range.end - range.first);
  // A summary from an earlier study must not pass for this one until it is rewritten.
  result.summary_path = study.out_dir + "/summary.json";
  std::filesystem::remove(result.summary_path, ec);
  std::string write_error;  // on_run calls are serialised by RunMonteCarlo
  const auto user_on_run = options.on_run;
  options.keep_logs = false;
  options.on_run = [&](int i, const SimulationLog& log) {
    try {
      WriteSimulationCsv(RunFilePath(study.out_dir, i, "csv"), log);
      WriteRunRecord(RunFilePath(study.out_dir, i, "json"), RecordOf(log), fingerprint);
    } catch (const std::exception& e) {
      if (write_error.empty()) write_error = e.what();
    }
    if (user_on_run) user_on_run(i, log);
  };
  result.summary = RunMonteCarlo(aircraft, scenario, reference, options);
  if (!write_error.empty()) throw std::runtime_error(write_error);
  WriteTextFileAtomically(result.summary_path,
                          MonteCarloSummaryJson(result.summary, scenario, study.reference_source));
  return result;
}

namespace {

struct Shard {
  std::string dir;
  nlohmann::json summary;
  int index = 0, count = 0, first_run = 0, runs = 0, total_runs = 0;
};

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw std::runtime_error("perch merge: " + where + ": " + what);
}

Shard ReadShard(const std::string& dir) {
  Shard s;
  s.dir = dir;
  const std::string path = dir + "/summary.json";
  std::ifstream in(path);
  if (!in) Fail(path, "missing (is this a finished shard of perch_track --shard?)");
  try {
    s.summary = nlohmann::json::parse(in);
    if (s.summary.contains("study"))
      Fail(path,
           "a perch_sweep study, not perch_track's (perch_merge joins those by running "
           "perch_sweep --merge_from)");
    if (!s.summary.contains("shard")) Fail(path, "not a shard's summary (no \"shard\" block)");
    const nlohmann::json& b = s.summary.at("shard");
    s.index = internal::JsonInteger<int>(b, "index");
    s.count = internal::JsonInteger<int>(b, "count");
    s.first_run = internal::JsonInteger<int>(b, "first_run");
    s.total_runs = internal::JsonInteger<int>(b, "total_runs");
    s.runs = internal::JsonInteger<int>(s.summary, "runs");
    if (s.summary.at("partial").get<bool>()) Fail(path, "the shard is partial (--resume it first)");
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("unreadable: ") + e.what());
  } catch (const internal::JsonIntegerError& e) {
    Fail(path, std::string("unreadable: ") + e.what());
  }
  return s;
}

// The fingerprint of a shard's runs, read off its first run record.
std::string FingerprintOf(const Shard& s) {
  const std::string path = RunFilePath(s.dir, s.first_run, "json");
  std::ifstream in(path);
  if (!in) Fail(path, "missing");
  try {
    return nlohmann::json::parse(in).at("fingerprint").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("unreadable: ") + e.what());
  }
}

void CopyRunFiles(const std::string& from, const std::string& to, int index) {
  for (const char* ext : {"csv", "json"}) {
    const std::filesystem::path src = RunFilePath(from, index, ext);
    const std::filesystem::path dst = RunFilePath(to, index, ext);
    std::error_code ec;
    if (std::filesystem::exists(dst) && std::filesystem::equivalent(src, dst, ec)) continue;
    std::filesystem::copy_file(src, dst, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) Fail(dst.string(), "cannot copy: " + ec.message());
  }
}

}  // namespace

MonteCarloSummary MergeMonteCarloShards(const std::vector<std::string>& shard_dirs,
                                        const std::string& out_dir) {
  if (shard_dirs.empty()) Fail("arguments", "no shard directories");
  std::vector<Shard> shards;
  for (const std::string& d : shard_dirs) shards.push_back(ReadShard(d));
  const Shard& first = shards.front();
  std::vector<const Shard*> by_index(first.count, nullptr);
  const std::string fingerprint = FingerprintOf(first);
  for (const Shard& s : shards) {
    if (s.count != first.count || s.total_runs != first.total_runs)
      Fail(s.dir, "shard " + std::to_string(s.index) + "/" + std::to_string(s.count) + " of " +
                      std::to_string(s.total_runs) + " runs does not belong with " + first.dir);
    if (s.index < 0 || s.index >= s.count) Fail(s.dir, "shard index out of range");
    if (by_index[s.index]) Fail(s.dir, "shard " + std::to_string(s.index) + " given twice");
    by_index[s.index] = &s;
    const RunRange r = ShardRange(s.total_runs, s.index, s.count);
    if (r.first != s.first_run || r.end - r.first != s.runs)
      Fail(s.dir, "its runs are not those of shard " + std::to_string(s.index));
    if (FingerprintOf(s) != fingerprint) Fail(s.dir, "another study's runs (settings differ)");
  }
  for (int i = 0; i < first.count; ++i)
    if (!by_index[i]) Fail("arguments", "shard " + std::to_string(i) + " is missing");

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) Fail(out_dir, "cannot create directory: " + ec.message());
  std::filesystem::remove(out_dir + "/summary.json", ec);
  std::vector<RunRecord> records;
  double seconds = 0.0;
  for (const Shard* s : by_index) {
    for (int i = s->first_run; i < s->first_run + s->runs; ++i) {
      std::optional<RunRecord> r =
          ReadRunRecord(RunFilePath(s->dir, i, "json"), fingerprint, RunFilePath(s->dir, i, "csv"));
      if (!r) Fail(RunFilePath(s->dir, i, "json"), "missing, truncated or of another study");
      records.push_back(std::move(*r));
      CopyRunFiles(s->dir, out_dir, i);
    }
    seconds += s->summary.at("seconds").get<double>();
  }
  MonteCarloSummary merged = SummarizeRuns(std::move(records), first.total_runs);
  merged.seconds = seconds;
  // The settings (NMPC, scenario, reference) as the shards recorded them; the statistics
  // from every run, in index order, as the unsharded study computes them.
  nlohmann::json j = first.summary;
  j.erase("shard");
  j.update(internal::MonteCarloStatisticsJson(merged));
  j["seconds"] = seconds;
  WriteTextFileAtomically(out_dir + "/summary.json", j.dump(2) + "\n");
  return merged;
}

}  // namespace perchland
