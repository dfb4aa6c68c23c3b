// The perchland Python module (pybind11): the C++ API as a notebook user expects it. The
// solves release the GIL; bad input raises ValueError with the library's message. The thin
// Python layer in python/perchland/__init__.py adds keyword options and defaults.
#include <filesystem>
#include <optional>
#include <string>

#include "bindings.h"
#include "perchland/io/data_files.h"
#include "perchland/io/yaml_loader.h"

PYBIND11_MODULE(_perchland, m) {
  using namespace perchland;            // NOLINT
  using namespace perchland::bindings;  // NOLINT
  m.doc() = "perchland: deep-stall perch landing of a fixed-wing UAV (C++ core).";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  BindData(m);
  BindPlant(m);
  BindContinuation(m);
  BindGeneration(m);
  BindGenerationOptions(m);
  BindGenerate(m);
  BindTracking(m);
  BindTrackResult(m);
  BindClosedLoops(m);
  m.def(
      "load_aircraft",
      [](std::optional<std::string> path) {
        return LoadAircraft(path ? *path : BundledDataFile("aircraft/aerosonde.yaml"));
      },
      py::arg("path") = py::none(),
      "Reads an aircraft YAML (default: the bundled Aerosonde). Raises ValueError on bad data.");
  m.def(
      "load_scenario",
      [](std::optional<std::string> path) {
        return LoadScenario(path ? *path : BundledDataFile("scenarios/nominal.yaml"));
      },
      py::arg("path") = py::none(),
      "Reads a scenario YAML (default: the bundled nominal one). Raises ValueError on bad data.");
  m.def("default_data_dir", []() {
    return std::filesystem::path(BundledDataFile("scenarios/nominal.yaml"))
        .parent_path()
        .parent_path()
        .string();
  });
}
