#include <filesystem>
#include <stdexcept>

#include "bindings.h"

namespace perchland {
namespace bindings {

py::object FromJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

py::array_t<double> Times(const Trajectory& t) {
  py::array_t<double> a(t.states.rows());
  auto v = a.mutable_unchecked<1>();
  for (Eigen::Index k = 0; k < t.states.rows(); ++k) v(k) = t.Time(static_cast<int>(k));
  return a;
}

// A trajectory from (N+1, 6) states and (N, 2) inputs on a grid of `dt`.
Trajectory TrajectoryFromArrays(py::array_t<double, py::array::c_style | py::array::forcecast> x,
                                py::array_t<double, py::array::c_style | py::array::forcecast> u,
                                double dt, int tf_index) {
  if (x.ndim() != 2 || x.shape(1) != kStateSize)
    throw std::invalid_argument("states must have shape (N + 1, 6)");
  if (u.ndim() != 2 || u.shape(1) != kInputSize)
    throw std::invalid_argument("inputs must have shape (N, 2)");
  if (x.shape(0) != u.shape(0) + 1 || u.shape(0) < 1)
    throw std::invalid_argument("states need one row more than inputs (N + 1 and N, N >= 1)");
  if (!(dt > 0.0)) throw std::invalid_argument("dt must be positive");
  Trajectory t;
  t.dt = dt;
  t.tf_index = tf_index;
  t.states.resize(x.shape(0), kStateSize);
  t.inputs.resize(u.shape(0), kInputSize);
  auto xv = x.unchecked<2>();
  auto uv = u.unchecked<2>();
  for (py::ssize_t i = 0; i < x.shape(0); ++i)
    for (int j = 0; j < kStateSize; ++j) t.states(i, j) = xv(i, j);
  for (py::ssize_t i = 0; i < u.shape(0); ++i)
    for (int j = 0; j < kInputSize; ++j) t.inputs(i, j) = uv(i, j);
  if (!t.states.allFinite() || !t.inputs.allFinite())
    throw std::invalid_argument("states and inputs must be finite");
  return t;
}

void CheckScenario(const Scenario& s) {
  const std::vector<std::string> problems = ValidateScenario(s);
  if (problems.empty()) return;
  std::string msg = "invalid scenario: " + problems.front();
  for (size_t i = 1; i < problems.size(); ++i) msg += "; " + problems[i];
  throw std::invalid_argument(msg);
}

}  // namespace bindings
}  // namespace perchland
