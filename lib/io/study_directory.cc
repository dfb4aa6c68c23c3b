#include "perchland/io/study_directory.h"

#include <filesystem>
#include <stdexcept>

#include "perchland/io/internal/study_directory.h"

namespace perchland {
namespace internal {

void MakeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create directory: " + ec.message());
}

void CopyShardRecords(const StudyDirectory& directory, const std::string& sub) {
  namespace fs = std::filesystem;
  MakeDirectories(directory.out_dir + "/" + sub);
  for (const std::string& d : directory.merge_from) {
    const fs::path from = fs::path(d) / sub;
    if (!fs::is_directory(from))
      throw std::runtime_error("--merge_from: " + from.string() + ": no such directory");
    for (const fs::directory_entry& e : fs::directory_iterator(from)) {
      if (!e.is_regular_file()) continue;
      const fs::path to = fs::path(directory.out_dir) / sub / e.path().filename();
      std::error_code ec;
      if (fs::exists(to) && fs::equivalent(e.path(), to, ec)) continue;
      fs::copy_file(e.path(), to, fs::copy_options::overwrite_existing, ec);
      if (ec) throw std::runtime_error(to.string() + ": cannot copy: " + ec.message());
    }
  }
}

nlohmann::json ShardBlock(const StudyDirectory& directory, int index, int count,
                          const char* first_key, int first, const char* end_key, int end) {
  return {{"index", index},
          {"count", count},
          {first_key, first},
          {end_key, end},
          {"flags", directory.flags}};
}

}  // namespace internal
}  // namespace perchland
