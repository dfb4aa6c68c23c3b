// The directory of a perch_sweep study (a wind or start study, a turbulence or robustness
// series): where its records go, and how this run relates to others: a fresh run, the rest
// of an interrupted one (resume), one shard of several, or the merge of the shards.
#ifndef PERCHLAND_IO_STUDY_DIRECTORY_H_
#define PERCHLAND_IO_STUDY_DIRECTORY_H_

#include <string>
#include <vector>

namespace perchland {

struct StudyDirectory {
  std::string out_dir = "out/sweep";  // created if missing
  // Keep the records an earlier, interrupted run of the same settings wrote to out_dir (same
  // fingerprint), compute only the missing ones.
  bool resume = false;
  // The shard directories of this study (same settings, each one shard) to join into an
  // unsharded study in out_dir: their records are copied to out_dir and the study's files are
  // written from them; nothing is solved or run again but what a shard leaves to the merge.
  std::vector<std::string> merge_from;
  // What a shard's summary.json records under "shard"/"flags": the command-line flags it was
  // started with, so that perch_merge can join the shards by running perch_sweep --merge_from.
  std::vector<std::string> flags;
};

}  // namespace perchland

#endif  // PERCHLAND_IO_STUDY_DIRECTORY_H_
