#include "perchland/io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "perchland/io/yaml_loader.h"

namespace perchland {

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path + ": cannot write: " + std::strerror(errno));
  // Every byte written and flushed to the file system before the rename: a full disk (or a
  // file size limit) fails here, and the file at `path` is left as it was.
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    const int e = !written ? write_errno : errno;
    std::remove(tmp.c_str());
    throw InputError(path + ": write failed: " + std::strerror(e));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot rename: " + std::strerror(e));
  }
}

}  // namespace perchland
