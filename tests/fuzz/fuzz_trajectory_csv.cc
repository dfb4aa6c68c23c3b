// ReadTrajectoryCsv on any bytes, with and without a t_f: a trajectory of consistent shape
// and finite values, or InputError naming the file; nothing else.
#include <cmath>
#include <exception>

#include "fuzz_support.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"

namespace {

void Check(const perchland::Trajectory& t, const std::string& what) {
  using perchland::fuzz::Finding;
  if (!(t.dt > 0) || !std::isfinite(t.dt)) Finding(what + ": dt " + std::to_string(t.dt));
  if (t.inputs.rows() + 1 != t.states.rows()) Finding(what + ": states and inputs out of step");
  if (!t.states.allFinite() || !t.inputs.allFinite()) Finding(what + ": non-finite values");
  if (t.tf_index < 0 || t.tf_index > t.inputs.rows()) Finding(what + ": tf_index out of range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  const std::string path = fuzz::WriteInput(data, size, "reference.csv");
  for (double tf : {-1.0, 24.0}) {
    try {
      Check(ReadTrajectoryCsv(path, tf), "ReadTrajectoryCsv");
    } catch (const InputError& e) {
      if (std::string(e.what()).find(path) == std::string::npos)
        fuzz::Finding(std::string("InputError without the file's name: ") + e.what());
    } catch (const std::exception& e) {
      fuzz::Finding(std::string("ReadTrajectoryCsv threw a non-InputError: ") + e.what());
    }
  }
  return 0;
}
