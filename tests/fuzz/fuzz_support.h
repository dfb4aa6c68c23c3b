// Shared by the fuzz targets: the input as a file (the readers take paths), and a finding
// reported so that libFuzzer stops and keeps the input.
#ifndef PERCHLAND_TESTS_FUZZ_FUZZ_SUPPORT_H_
#define PERCHLAND_TESTS_FUZZ_FUZZ_SUPPORT_H_

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace perchland {
namespace fuzz {

// A scratch directory of this process (under TMPDIR or /tmp), made once.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const std::string d =
        std::string(tmp ? tmp : "/tmp") + "/perchland_fuzz_" + std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes the input to ScratchDir()/<name> and returns that path.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// A broken contract: printed, then abort() (libFuzzer saves the input as a crash).
[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "perchland fuzz finding: %s\n", what.c_str());
  std::abort();
}

}  // namespace fuzz
}  // namespace perchland

#endif  // PERCHLAND_TESTS_FUZZ_FUZZ_SUPPORT_H_
