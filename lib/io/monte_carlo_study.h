// A Monte Carlo study on disk, as perch_track and the Python module run it: one directory
// with run_NNN.csv and run_NNN.json per run (written as each run finishes) and summary.json.
// A study can resume after an interruption, and can be split into shards (runs assigned by
// index, each shard in its own directory, on any machine) that MergeMonteCarloShards joins
// into the directory an unsharded study writes.
#ifndef PERCHLAND_IO_MONTE_CARLO_STUDY_H_
#define PERCHLAND_IO_MONTE_CARLO_STUDY_H_

#include <functional>
#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/simulation.h"

namespace perchland {

struct MonteCarloStudyOptions {
  std::string out_dir;           // created if missing
  std::string reference_source;  // recorded in summary.json ("reference")
  // Keep the complete, valid runs of an earlier study of the same settings in out_dir (same
  // fingerprint, CSV complete) and run the rest.
  bool resume = false;
  // Called once before the first run starts: the runs taken from out_dir and the runs of this
  // study (or shard) in all, e.g. to start a progress line.
  std::function<void(int resumed, int runs)> on_start;
};

struct MonteCarloStudyResult {
  MonteCarloSummary summary;  // of the shard when options.shard_count > 1
  int resumed = 0;            // runs taken from out_dir
  std::string summary_path;
};

// Runs `options` (its shard, when shard_count > 1) into study.out_dir. options.on_run, if set,
// is called after a run's files are written. summary.json is removed first and written last,
// so that it never describes another study; a shard's summary.json holds a "shard" block.
// Throws std::runtime_error (the path and the cause) when a file cannot be written, and
// std::invalid_argument for bad options.
MonteCarloStudyResult RunMonteCarloStudy(const AircraftParams& aircraft, const Scenario& scenario,
                                         const Trajectory& reference, MonteCarloOptions options,
                                         const MonteCarloStudyOptions& study);

// Joins the shard directories of one study into out_dir: checks that they are the shards
// 0..n-1 of the same study (count, total runs, fingerprint), none partial, every run
// complete; copies the run files; writes the summary.json the unsharded study writes (its
// "seconds" is the sum of the shards'). Throws std::runtime_error naming the directory and
// the problem. Returns the merged summary.
MonteCarloSummary MergeMonteCarloShards(const std::vector<std::string>& shard_dirs,
                                        const std::string& out_dir);

// run_NNN.<ext> in `dir` for run index i.
std::string RunFilePath(const std::string& dir, int index, const char* ext);

}  // namespace perchland

#endif  // PERCHLAND_IO_MONTE_CARLO_STUDY_H_
