#include "perchland/io/data_files.h"

#include <filesystem>

namespace perchland {

std::string BundledDataFile(const std::string& relative) {
  const std::string source = std::string(PERCHLAND_SOURCE_DATA_DIR) + "/" + relative;
  if (std::filesystem::exists(source)) return source;
  return std::string(PERCHLAND_INSTALL_DATA_DIR) + "/" + relative;
}

}  // namespace perchland
