// What the generation studies and the Monte Carlo series share on disk: the shards' records
// copied into a merge, the "shard" block of a shard's summary.json.
#ifndef PERCHLAND_IO_INTERNAL_STUDY_DIRECTORY_H_
#define PERCHLAND_IO_INTERNAL_STUDY_DIRECTORY_H_

#include <nlohmann/json.hpp>
#include <string>

#include "perchland/io/study_directory.h"

namespace perchland {
namespace internal {

// Copies every file of `sub` in each of directory.merge_from into out_dir/sub (the records of
// the shards; their union is the whole study's); creates out_dir/sub. Throws
// std::runtime_error naming a missing directory or a file that cannot be copied.
void CopyShardRecords(const StudyDirectory& directory, const std::string& sub);

// Creates `path` and its parents. Throws std::runtime_error naming it.
void MakeDirectories(const std::string& path);

// A shard's "shard" block: {"index", "count", <first_key>: first, <end_key>: end, "flags"}.
nlohmann::json ShardBlock(const StudyDirectory& directory, int index, int count,
                          const char* first_key, int first, const char* end_key, int end);

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_IO_INTERNAL_STUDY_DIRECTORY_H_
