// MergeMonteCarloShards of one shard directory whose summary.json is any bytes (beside run 0
// of a real study): a merged summary or std::runtime_error naming the problem;
// no other exception, no crash, no sanitizer report.
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "fuzz_support.h"
#include "perchland/io/monte_carlo_study.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  const std::string dir = fuzz::ScratchDir() + "/shard";
  static const bool seeded = [&] {
    // Run 0 of a 2-run perch_track study (tests/fuzz/shard_seed), beside the fuzzed summary.
    std::filesystem::create_directories(dir);
    for (const char* f : {"run_000.json", "run_000.csv"})
      std::filesystem::copy_file(std::string(PERCHLAND_FUZZ_SHARD_SEED) + "/" + f, dir + "/" + f,
                                 std::filesystem::copy_options::overwrite_existing);
    return true;
  }();
  (void)seeded;
  const std::string summary = fuzz::WriteInput(data, size, "shard/summary.json");
  try {
    MergeMonteCarloShards({dir}, fuzz::ScratchDir() + "/merged");
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("MergeMonteCarloShards threw a non-runtime_error: ") + e.what());
  }
  return 0;
}
