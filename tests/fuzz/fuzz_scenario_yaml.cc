// LoadScenario on any bytes: a valid scenario (ValidateScenario finds nothing) or InputError;
// no other exception, no crash, no sanitizer report.
#include <exception>

#include "fuzz_support.h"
#include "perchland/io/yaml_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  const std::string path = fuzz::WriteInput(data, size, "scenario.yaml");
  try {
    const Scenario s = LoadScenario(path);
    if (!ValidateScenario(s).empty()) fuzz::Finding("LoadScenario returned an invalid scenario");
  } catch (const InputError& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      fuzz::Finding(std::string("InputError without the file's name: ") + e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("LoadScenario threw a non-InputError: ") + e.what());
  }
  return 0;
}
