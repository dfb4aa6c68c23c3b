// LoadAircraft on any bytes: a valid aircraft (ValidateAircraft finds nothing) or InputError;
// no other exception, no crash, no sanitizer report.
#include <cmath>
#include <exception>

#include "fuzz_support.h"
#include "perchland/io/yaml_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  const std::string path = fuzz::WriteInput(data, size, "aircraft.yaml");
  try {
    const AircraftParams a = LoadAircraft(path);
    if (!ValidateAircraft(a).empty()) fuzz::Finding("LoadAircraft returned an invalid aircraft");
    if (!std::isfinite(a.mass) || !(a.mass > 0))
      fuzz::Finding("LoadAircraft: mass " + std::to_string(a.mass));
  } catch (const InputError& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      fuzz::Finding(std::string("InputError without the file's name: ") + e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("LoadAircraft threw a non-InputError: ") + e.what());
  }
  return 0;
}
