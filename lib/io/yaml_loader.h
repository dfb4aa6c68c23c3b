// Loading the aircraft and scenario data files, with validation. Every error names the file,
// the key and what is wrong; nothing is returned from a half-read file.
#ifndef PERCHLAND_IO_YAML_LOADER_H_
#define PERCHLAND_IO_YAML_LOADER_H_

#include <stdexcept>
#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// A data file (or a value set from a flag) that cannot be used.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads data/aircraft/*.yaml and validates it (ValidateAircraft, model/aircraft_params.h).
// Throws InputError.
AircraftParams LoadAircraft(const std::string& path);

// Reads data/scenarios/*.yaml and validates it (ValidateScenario, problem/scenario.h).
// Throws InputError.
Scenario LoadScenario(const std::string& path);

// Throws InputError listing every problem, prefixed by `where`, when a list is non-empty.
void ThrowIfProblems(const std::string& where, const std::vector<std::string>& problems);

}  // namespace perchland

#endif  // PERCHLAND_IO_YAML_LOADER_H_
