// Shared by the binding files of the perchland Python module (one a layer: bind_problem.cc,
// bind_generation.cc, bind_tracking.cc; perchland_module.cc assembles them): array
// conversions, the argument checks, the JSON pieces of io/ turned into Python objects.
#ifndef PERCHLAND_PYTHON_BINDINGS_H_
#define PERCHLAND_PYTHON_BINDINGS_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>

#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {
namespace bindings {

namespace py = pybind11;

// A JSON text (io/'s summary pieces) as Python objects: the module's dicts are parsed from the
// same code that writes summary.json and run_NNN.json, so their keys are the files'.
py::object FromJson(const std::string& text);

// A (rows, cols) float64 array that owns a copy of a row-major Eigen matrix.
template <typename Matrix>
py::array_t<double> ToArray(const Matrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto v = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return a;
}

// The node times of a trajectory, (N + 1,).
py::array_t<double> Times(const Trajectory& t);

// A trajectory from (N+1, 6) states and (N, 2) inputs on a grid of `dt`. Throws
// std::invalid_argument (ValueError) for bad shapes or values.
Trajectory TrajectoryFromArrays(py::array_t<double, py::array::c_style | py::array::forcecast> x,
                                py::array_t<double, py::array::c_style | py::array::forcecast> u,
                                double dt, int tf_index);

// Throws std::invalid_argument (ValueError) listing the scenario's problems.
void CheckScenario(const Scenario& s);

// A std::vector or std::optional member read as a copy and assigned whole. pybind11's
// def_readwrite would hand out references into the member's elements, which the next
// assignment of the member frees; with copies `plan.paths.append(path)` changes a copy, so
// the docstrings say to assign whole lists.
constexpr const char* kCopyDoc =
    "Read as a copy: change it (append, set a field of an element) and assign it back.";
template <typename C, typename M>
auto CopyOf(M C::*member) {
  return [member](const C& o) { return o.*member; };
}
template <typename C, typename M>
auto AssignTo(M C::*member) {
  return [member](C& o, M value) { o.*member = std::move(value); };
}

// One function a layer.
void BindData(py::module_& m);  // the aircraft, the scenario, trajectories
void BindPlant(py::module_& m);
void BindContinuation(py::module_& m);
void BindGeneration(py::module_& m);  // the result
void BindGenerationOptions(py::module_& m);
void BindGenerate(py::module_& m);
void BindTracking(py::module_& m);  // the controller's keywords
void BindTrackResult(py::module_& m);
void BindClosedLoops(py::module_& m);

}  // namespace bindings
}  // namespace perchland

#endif  // PERCHLAND_PYTHON_BINDINGS_H_
