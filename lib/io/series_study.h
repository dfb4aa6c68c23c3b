// A series of Monte Carlos on disk, as perch_sweep --study=turbulence|robustness runs it: the
// turbulence study (a case a gust level: levels.csv) and the robustness study (a case a point:
// points.csv), each with summary.json. Every run's record goes to <cases>/<case>/run_NNN.json
// as it ends ("levels" or "points"), with the fingerprint of its case's settings: --resume
// reads them back, and the shards of a series (blocks of each case's runs, each in its own
// directory) are joined by copying them into one directory (StudyDirectory::merge_from).
#ifndef PERCHLAND_IO_SERIES_STUDY_H_
#define PERCHLAND_IO_SERIES_STUDY_H_

#include <functional>
#include <string>
#include <vector>

#include "perchland/io/study_directory.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/robustness_study.h"
#include "perchland/tracking/turbulence_study.h"

namespace perchland {

struct SeriesStudyOptions {
  // Runs per case, seed, threads, shard, stop, and the simulation every case starts from. Its
  // on_run and done are this function's own (the records of the directory).
  MonteCarloOptions monte_carlo;
  StudyDirectory directory;
  std::string reference_source;  // summary.json "reference"
  // Once before the first run: the runs taken from the directory and the runs in all (over
  // the cases, of this shard).
  std::function<void(int resumed, int runs)> on_start;
  // After each run: runs done and in all over the series, and the case in flight.
  std::function<void(int done, int total, int case_index)> progress;
};

// Runs the turbulence study at `levels` (RunTurbulenceStudy) into directory.out_dir: the
// records, levels.csv and summary.json ("levels"). Throws std::invalid_argument for bad
// options (a shard with merge_from), std::runtime_error naming the file when one cannot be
// written or a merge's run is in none of the shards. A series stopped early has the partial
// summaries (and summary.json's "partial": true).
std::vector<TurbulenceLevelResult> RunTurbulenceStudyOnDisk(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<TurbulenceLevel>& levels, const SeriesStudyOptions& options);

// The same for the robustness study at `points` (RunRobustnessStudy, re-plans free within
// `arrival_range`): points.csv and summary.json ("points").
std::vector<RobustnessPointResult> RunRobustnessStudyOnDisk(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<RobustnessPoint>& points, const Interval& arrival_range,
    const SeriesStudyOptions& options);

}  // namespace perchland

#endif  // PERCHLAND_IO_SERIES_STUDY_H_
