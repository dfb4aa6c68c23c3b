// A wind or start study of the landing generator on disk, as perch_sweep --study=wind|start
// runs it: each solve's record (solves/<key>.json, as it finishes; what --resume reads back),
// cases/<label>/reference.csv for each feasible case, study.csv (a row a case) and
// summary.json. A start study can be split into shards (blocks of the grid's cases, each in its
// own directory) that a merge joins into the directory the unsharded study writes.
#ifndef PERCHLAND_IO_GENERATION_STUDY_H_
#define PERCHLAND_IO_GENERATION_STUDY_H_

#include <string>
#include <vector>

#include "perchland/io/study_directory.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/studies/studies.h"

namespace perchland {

enum class GenerationStudyKind {
  kWind,   // RunWindStudy over WindStudyCases(from, to, step)
  kStart,  // RunStartStudy over StartGridCases(x_lo, x_hi, z_lo, z_hi, spacing)
};
// "wind", "start".
const char* GenerationStudyName(GenerationStudyKind kind);

struct WindRange {
  double from = 2.0, to = -6.0, step = 1.0;  // u_s [m/s]
};
struct StartGrid {
  double x_lo = -290.0, x_hi = -270.0, z_lo = -210.0, z_hi = -190.0;  // [m]
  double spacing = 2.0;                                               // [m]
};

struct GenerationStudyOptions {
  GenerationStudyKind kind = GenerationStudyKind::kStart;
  WindRange wind;   // kWind
  StartGrid start;  // kStart
  // The solves, the threads, the rounds, the chain back. Its progress and hooks.stop are used
  // as given; hooks.on_solved is called after a solve's record is written; hooks.recall is
  // this function's own (the records of out_dir).
  StudyOptions study;
  // Shard shard_index of shard_count: a block of the start grid's cases. A shard leaves the
  // neighbour rounds (they cross the blocks) to the merge.
  int shard_index = 0, shard_count = 1;
  StudyDirectory directory;
};

struct GenerationStudyResult {
  std::vector<StudyCaseResult> results;  // the shard's cases, in the grid's order
  int cases_total = 0;                   // of the whole study
  int feasible = 0;
  int not_run = 0;  // stopped by study.hooks.stop: summary.json is marked partial
};

// Runs the study on `base` (its t_f, arrival interval, start and wind but what the study
// varies) into directory.out_dir. summary.json is removed first and written last. Throws
// std::invalid_argument for bad options (an invalid case scenario, a sharded wind study, a
// shard with merge_from), std::runtime_error naming the file when one cannot be written or a
// case is in none of merge_from's shards.
GenerationStudyResult RunGenerationStudy(const AircraftParams& aircraft, const Scenario& base,
                                         const GenerationStudyOptions& options);

}  // namespace perchland

#endif  // PERCHLAND_IO_GENERATION_STUDY_H_
