// The command-line values the apps parse themselves (apps/app_common.h): --shard (ParseShard)
// and the number lists (ParseNumbers: --tf_range, --replan_tf_range, --initial_state, ...), on
// any text: a shard i/n with 0 <= i < n <= runs, or `count` finite numbers, else InputError
// naming the flag; nothing else.
#include <cmath>
#include <exception>
#include <string>

#include "app_common.h"
#include "fuzz_support.h"
#include "perchland/io/yaml_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  if (size < 1) return 0;
  const int runs = 1 + data[0] % 64;
  const size_t count = 1 + data[0] % 6;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    int index = -1, shards = -1;
    app::ParseShard(text, runs, &index, &shards);
    if (!(shards >= 1 && shards <= runs && index >= 0 && index < shards))
      fuzz::Finding("ParseShard accepted shard " + std::to_string(index) + "/" +
                    std::to_string(shards) + " of " + std::to_string(runs) + " runs");
  } catch (const InputError& e) {
    if (std::string(e.what()).find("--shard") == std::string::npos)
      fuzz::Finding(std::string("ParseShard's error does not name the flag: ") + e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("ParseShard threw a non-InputError: ") + e.what());
  }
  try {
    const std::vector<double> v = app::ParseNumbers("tf_range", text, count);
    if (v.size() != count) fuzz::Finding("ParseNumbers returned the wrong count");
    for (double x : v)
      if (!std::isfinite(x)) fuzz::Finding("ParseNumbers returned a non-finite number");
  } catch (const InputError& e) {
    if (std::string(e.what()).find("--tf_range") == std::string::npos)
      fuzz::Finding(std::string("ParseNumbers' error does not name the flag: ") + e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("ParseNumbers threw a non-InputError: ") + e.what());
  }
  return 0;
}
