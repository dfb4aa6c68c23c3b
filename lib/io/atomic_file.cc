#include "perchland/io/atomic_file.h"

#include <cstdio>
#include <fstream>

#include "perchland/io/yaml_loader.h"

namespace perchland {

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path + ": cannot write");
    out << text;
    if (!out) throw InputError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path + ": cannot rename");
}

}  // namespace perchland
