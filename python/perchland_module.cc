// The perchland Python module (pybind11): the C++ API as a notebook user expects it. The
// solves release the GIL; bad input raises ValueError with the library's message. The thin
// Python layer in python/perchland/__init__.py adds keyword options and defaults.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "perchland/generation/generation.h"
#include "perchland/generation/replan.h"
#include "perchland/io/monte_carlo_study.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/tracking/simulation.h"

namespace py = pybind11;

namespace perchland {
namespace {

std::string DefaultDataFile(const std::string& relative) {
  const std::string source = std::string(PERCHLAND_SOURCE_DATA_DIR) + "/" + relative;
  if (std::filesystem::exists(source)) return source;
  return std::string(PERCHLAND_INSTALL_DATA_DIR) + "/" + relative;
}

// A (rows, cols) float64 array that owns a copy of a row-major Eigen matrix.
template <typename Matrix>
py::array_t<double> ToArray(const Matrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto v = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return a;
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

py::dict PhasesDict(const LandingPhases& p) {
  py::dict d;
  d["critical_alpha"] = p.critical_alpha;
  d["stall_entry_time"] = p.stall_entry_time;
  d["deep_stall_start"] = p.deep_stall_start;
  d["deep_stall_end"] = p.deep_stall_end;
  d["deep_stall_alpha"] = p.deep_stall_alpha;
  d["deep_stall_airspeed"] = p.deep_stall_airspeed;
  d["stall_exit_time"] = p.stall_exit_time;
  return d;
}

py::dict RequirementsDict(const RequirementsResult& r) {
  py::dict d;
  d["met"] = r.met;
  d["airspeed_ok"] = r.airspeed_ok;
  d["height_ok"] = r.height_ok;
  d["position_ok"] = r.position_ok;
  d["x"] = r.x;
  d["z"] = r.z;
  d["airspeed"] = r.airspeed;
  d["xdot"] = r.xdot;
  d["failed"] = r.failed;
  return d;
}

// One closed loop as arrays.
struct TrackResult {
  SimulationLog log;
};

py::array_t<double> Column(const SimulationLog& log, double (*get)(const SimulationStep&)) {
  py::array_t<double> a(static_cast<py::ssize_t>(log.steps.size()));
  auto v = a.mutable_unchecked<1>();
  for (size_t i = 0; i < log.steps.size(); ++i) v(i) = get(log.steps[i]);
  return a;
}

template <int Cols, typename Get>
py::array_t<double> Rows(const SimulationLog& log, Get get) {
  py::array_t<double> a({static_cast<py::ssize_t>(log.steps.size()), py::ssize_t{Cols}});
  auto v = a.mutable_unchecked<2>();
  for (size_t i = 0; i < log.steps.size(); ++i) {
    const auto row = get(log.steps[i]);
    for (int j = 0; j < Cols; ++j) v(i, j) = row[j];
  }
  return a;
}

// What the Python controller keywords set (track, monte_carlo): the controller on its
// sensors, re-planning in flight (from the reference's multipliers when given, free arrival
// within replan_tf_range when given) and the go-around.
struct Controller {
  bool estimate = false, replan = false, abort = false;
  bool offset_free = false;  // the offset-free filter (EstimatorOptions::OffsetFree)
  std::optional<Multipliers> multipliers;
  std::optional<std::pair<double, double>> replan_tf_range;
};

MonteCarloOptions MonteCarloOptionsOf(int runs, std::uint64_t seed, int threads, bool gusts,
                                      const Controller& c = Controller()) {
  MonteCarloOptions mo;
  mo.runs = runs;
  mo.seed = seed;
  mo.threads = threads;
  mo.simulation.gusts = gusts;
  mo.simulation.estimate_state = c.estimate;
  if (c.offset_free) mo.simulation.estimator = EstimatorOptions::OffsetFree();
  mo.simulation.replanning.enabled = c.replan;
  mo.simulation.replanning.reference_multipliers = c.multipliers;
  if (c.replan_tf_range)
    mo.simulation.replanning.arrival_range =
        Interval{c.replan_tf_range->first, c.replan_tf_range->second};
  mo.simulation.abort.enabled = c.abort;
  mo.keep_logs = false;
  std::string error;
  if (!mo.Validate(&error)) throw std::invalid_argument(error);
  return mo;
}

void BindData(py::module_& m) {
  py::class_<AircraftParams>(m, "Aircraft", "Aircraft parameters of the longitudinal model (SI).")
      .def_readwrite("name", &AircraftParams::name)
      .def_readwrite("mass", &AircraftParams::mass, "m [kg]")
      .def_readwrite("Jy", &AircraftParams::Jy, "pitch inertia [kg m^2]")
      .def_readwrite("S", &AircraftParams::S, "wing area [m^2]")
      .def_readwrite("c", &AircraftParams::c, "mean chord [m]")
      .def_readwrite("rho", &AircraftParams::rho, "air density [kg/m^3]")
      .def("__repr__",
           [](const AircraftParams& a) { return "<perchland.Aircraft " + a.name + ">"; });

  py::class_<Interval>(m, "Interval", "A closed interval [lo, hi].")
      .def_readwrite("lo", &Interval::lo)
      .def_readwrite("hi", &Interval::hi)
      .def("__iter__", [](const Interval& i) { return py::iter(py::make_tuple(i.lo, i.hi)); })
      .def("__repr__", [](const Interval& i) {
        std::ostringstream os;
        os << "Interval(" << i.lo << ", " << i.hi << ")";
        return os.str();
      });

  py::class_<GustSpec>(m, "Gusts", "Bounded Dryden gusts of the plant.")
      .def_readwrite("sigma_u", &GustSpec::sigma_u, "[m/s]")
      .def_readwrite("sigma_w", &GustSpec::sigma_w, "[m/s]")
      .def_readwrite("L_u", &GustSpec::L_u, "[m]")
      .def_readwrite("L_w", &GustSpec::L_w, "[m]")
      .def_readwrite("airspeed", &GustSpec::airspeed, "V of the filters [m/s]")
      .def_readwrite("noise_std", &GustSpec::noise_std)
      .def_readwrite("clip", &GustSpec::clip, "|gust| <= clip [m/s]");

  py::class_<Scenario>(m, "Scenario",
                       "A landing scenario: start, net, timing, wind, constraint sets, NMPC "
                       "weights, gusts, success test. SI units, z down.")
      .def_readwrite("name", &Scenario::name)
      .def_readwrite("x0", &Scenario::x0, "start x [m]")
      .def_readwrite("z0", &Scenario::z0, "start z [m] (z down)")
      .def_readwrite("airspeed0", &Scenario::airspeed0, "trimmed start airspeed [m/s]")
      .def_readwrite("net_x", &Scenario::net_x, "net plane x [m]")
      .def_readwrite("net_z", &Scenario::net_z, "net opening in z [m]")
      .def_readwrite("tf", &Scenario::tf,
                     "time at the net [s] (with tf_range set: where the search starts)")
      .def_property(
          "tf_range",
          [](const Scenario& s) -> py::object {
            if (!s.tf_range) return py::none();
            return py::make_tuple(s.tf_range->lo, s.tf_range->hi);
          },
          [](Scenario& s, py::object v) {
            if (v.is_none()) {
              s.tf_range.reset();
              return;
            }
            const auto pair = v.cast<std::pair<double, double>>();
            s.tf_range = Interval{pair.first, pair.second};
          },
          "a free arrival time: (lo, hi) [s], t_f chosen within it; None: t_f = tf fixed")
      .def_readwrite("Tp", &Scenario::Tp, "prediction horizon past t_f [s]")
      .def_readwrite("dt", &Scenario::dt, "shooting step [s]")
      .def_readwrite("wind_us", &Scenario::wind_us, "steady inertial wind, + tailwind [m/s]")
      .def_readwrite("wind_ws", &Scenario::wind_ws, "steady vertical wind [m/s]")
      .def_readwrite("headwind_stretch", &Scenario::headwind_stretch,
                     "s of t_f per m/s of headwind")
      .def_readwrite("gusts", &Scenario::gusts)
      .def_readwrite("plant", &Scenario::plant,
                     "the aircraft and air the closed loop flies (default: the model)")
      .def(
          "with_wind",
          [](const Scenario& s, double us, bool stretch) { return WithSteadyWind(s, us, stretch); },
          py::arg("wind_us"), py::arg("stretch_for_headwind") = true,
          "A copy with the steady wind u_s [m/s]; a headwind stretches t_f unless told not to.")
      .def("validate", &ValidateScenario, "One message per problem (empty when fine).")
      .def("__repr__", [](const Scenario& s) {
        std::ostringstream os;
        os << "<perchland.Scenario " << s.name << ": start (" << s.x0 << ", " << s.z0 << ") m, t_f "
           << s.tf << " s, wind " << s.wind_us << " m/s>";
        return os.str();
      });

  py::class_<Trajectory>(m, "Trajectory", "States x_0..x_N and inputs u_0..u_{N-1} on a grid.")
      .def(py::init(&TrajectoryFromArrays), py::arg("states"), py::arg("inputs"), py::arg("dt"),
           py::arg("tf_index"))
      .def_readonly("dt", &Trajectory::dt)
      .def_readonly("tf_index", &Trajectory::tf_index)
      .def_property_readonly("t", &Times)
      .def_property_readonly(
          "states", [](const Trajectory& t) { return ToArray(t.states); },
          "(N+1, 6): x, z, u, w, theta, omega_y")
      .def_property_readonly(
          "inputs", [](const Trajectory& t) { return ToArray(t.inputs); },
          "(N, 2): delta_e [rad], delta_t");
}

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

void BindPlant(py::module_& m) {
  py::class_<WindChange>(m, "WindChange", "A change of the steady wind in flight.")
      .def(py::init([](double time, double us, double ws, double ramp) {
             return WindChange{time, ramp, us, ws};
           }),
           py::arg("time"), py::arg("us") = 0.0, py::arg("ws") = 0.0, py::arg("ramp") = 0.0)
      .def_readwrite("time", &WindChange::time, "start [s]")
      .def_readwrite("ramp", &WindChange::ramp, "ramp duration [s] (0: a step)")
      .def_readwrite("us", &WindChange::us, "[m/s]")
      .def_readwrite("ws", &WindChange::ws, "[m/s]");
  py::class_<ModelMismatch>(m, "ModelMismatch", "Scale factors of the plant against the model.")
      .def(py::init<>())
      .def_readwrite("lift", &ModelMismatch::lift)
      .def_readwrite("drag", &ModelMismatch::drag)
      .def_readwrite("moment", &ModelMismatch::moment)
      .def_readwrite("mass", &ModelMismatch::mass)
      .def_readwrite("inertia", &ModelMismatch::inertia)
      .def_readwrite("propeller", &ModelMismatch::propeller);
  py::class_<SensorNoise>(m, "SensorNoise", "One standard deviation per sample (SI, radians).")
      .def(py::init<>())
      .def_readwrite("position", &SensorNoise::position, "[m]")
      .def_readwrite("velocity", &SensorNoise::velocity, "[m/s]")
      .def_readwrite("airspeed", &SensorNoise::airspeed, "[m/s]")
      .def_readwrite("alpha", &SensorNoise::alpha, "[rad]")
      .def_readwrite("theta", &SensorNoise::theta, "[rad]")
      .def_readwrite("omega_y", &SensorNoise::omega_y, "[rad/s]")
      .def("scaled", &SensorNoise::Scaled, py::arg("factor"));
  m.def("default_sensor_noise", &DefaultSensorNoise,
        "The documented sensor suite (docs/method.md, Sensors).");
  py::class_<SensorSpec>(m, "Sensors")
      .def(py::init<>())
      .def_readwrite("noise", &SensorSpec::noise)
      .def_readwrite("delay_steps", &SensorSpec::delay_steps, "0 or 1");
  py::class_<ActuatorSpec>(m, "Actuator")
      .def(py::init<>())
      .def_readwrite("time_constant", &ActuatorSpec::time_constant, "first-order lag [s], 0: none")
      .def_readwrite("delay_steps", &ActuatorSpec::delay_steps, "0 or 1");
  py::class_<PlantSpec>(m, "Plant", "The plant apart from the model (scenario.plant).")
      .def(py::init<>())
      .def_readwrite("wind_error_us", &PlantSpec::wind_error_us, "true minus planned [m/s]")
      .def_readwrite("wind_error_ws", &PlantSpec::wind_error_ws, "true minus planned [m/s]")
      .def_property("wind_changes", CopyOf(&PlantSpec::wind_changes),
                    AssignTo(&PlantSpec::wind_changes), kCopyDoc)
      .def_readwrite("mismatch", &PlantSpec::mismatch)
      .def_readwrite("sensors", &PlantSpec::sensors)
      .def_readwrite("actuator", &PlantSpec::actuator)
      .def("is_model", &PlantSpec::IsModel)
      .def("validate", &ValidatePlant, "One message per problem (empty when fine).");
}

void BindContinuation(py::module_& m) {
  py::enum_<ContinuationQuantity>(m, "ContinuationQuantity",
                                  "What a continuation leg moves: t_f or the steady wind u_s.")
      .value("FINAL_TIME", ContinuationQuantity::kFinalTime)
      .value("WIND", ContinuationQuantity::kWind);
  py::enum_<ContinuationStartKind>(m, "ContinuationStartKind", "How a continuation path starts.")
      .value("GIVEN_LANDING", ContinuationStartKind::kGivenLanding)
      .value("COLD_START", ContinuationStartKind::kColdStart)
      .value("DIRECT_SOLVE", ContinuationStartKind::kDirectSolve);

  py::class_<ContinuationPoint>(m, "ContinuationPoint",
                                "A problem of a continuation: the wind u_s [m/s] and t_f [s].")
      .def(py::init([](double wind_us, double tf) {
             return ContinuationPoint{wind_us, tf};
           }),
           py::arg("wind_us") = 0.0, py::arg("tf") = 0.0)
      .def_readwrite("wind_us", &ContinuationPoint::wind_us)
      .def_readwrite("tf", &ContinuationPoint::tf)
      .def("__repr__", [](const ContinuationPoint& p) {
        std::ostringstream os;
        os << "ContinuationPoint(wind_us=" << p.wind_us << ", tf=" << p.tf << ")";
        return os.str();
      });

  py::class_<ContinuationStepRule>(
      m, "ContinuationStepRule",
      "A leg's steps: the first `step`; a failed one halves down to `min_step`; a success "
      "doubles up to `max_step` when max_step >= step.")
      .def(py::init([](double step, double min_step, double max_step) {
             return ContinuationStepRule{step, min_step, max_step};
           }),
           py::arg("step") = 1.0, py::arg("min_step") = 0.1, py::arg("max_step") = 0.0)
      .def_readwrite("step", &ContinuationStepRule::step)
      .def_readwrite("min_step", &ContinuationStepRule::min_step)
      .def_readwrite("max_step", &ContinuationStepRule::max_step);

  py::class_<ContinuationLeg>(m, "ContinuationLeg",
                              "One leg: `quantity` from `from_` to `to` by `rule`; a wind leg "
                              "moves t_f by tf_per_wind [s per m/s] and may retry a failed "
                              "step as an L (l_retry).")
      .def(py::init([](ContinuationQuantity quantity, double from, double to,
                       const ContinuationStepRule& rule, double tf_per_wind,
                       std::optional<ContinuationStepRule> l_retry) {
             ContinuationLeg leg;
             leg.quantity = quantity;
             leg.from = from;
             leg.to = to;
             leg.rule = rule;
             leg.tf_per_wind = tf_per_wind;
             leg.l_retry = l_retry;
             return leg;
           }),
           py::arg("quantity"), py::arg("from_"), py::arg("to"),
           py::arg("rule") = ContinuationStepRule(), py::arg("tf_per_wind") = 0.0,
           py::arg("l_retry") = py::none())
      .def_readwrite("quantity", &ContinuationLeg::quantity)
      .def_readwrite("from_", &ContinuationLeg::from)
      .def_readwrite("to", &ContinuationLeg::to)
      .def_readwrite("rule", &ContinuationLeg::rule)
      .def_readwrite("tf_per_wind", &ContinuationLeg::tf_per_wind)
      .def_property("l_retry", CopyOf(&ContinuationLeg::l_retry),
                    AssignTo(&ContinuationLeg::l_retry), kCopyDoc);

  py::class_<ContinuationPath>(m, "ContinuationPath",
                               "A start and its legs (read as a copy: assign `legs` whole).")
      .def(py::init([](const ContinuationPoint& start, ContinuationStartKind start_kind,
                       std::vector<ContinuationLeg> legs, std::optional<Trajectory> landing) {
             ContinuationPath path;
             path.start = start;
             path.start_kind = start_kind;
             path.legs = std::move(legs);
             path.start_landing = std::move(landing);
             return path;
           }),
           py::arg("start"), py::arg("start_kind") = ContinuationStartKind::kColdStart,
           py::arg("legs") = std::vector<ContinuationLeg>(), py::arg("start_landing") = py::none())
      .def_readwrite("start", &ContinuationPath::start)
      .def_readwrite("start_kind", &ContinuationPath::start_kind)
      .def_property("start_landing", CopyOf(&ContinuationPath::start_landing),
                    AssignTo(&ContinuationPath::start_landing), kCopyDoc)
      .def_property("legs", CopyOf(&ContinuationPath::legs), AssignTo(&ContinuationPath::legs),
                    kCopyDoc)
      .def("end", &ContinuationPath::End, "Where the legs lead.")
      .def("describe", &ContinuationPath::Describe);

  py::class_<ContinuationPlan>(m, "ContinuationPlan",
                               "Paths tried in order (the first that reaches its end wins), the "
                               "budgets of each solve and the end's excursion and round trip. "
                               "`paths` and `end_round_trip` read as copies: assign whole lists.")
      .def(py::init<>())
      .def_property("paths", CopyOf(&ContinuationPlan::paths), AssignTo(&ContinuationPlan::paths),
                    kCopyDoc)
      .def_readwrite("max_iterations_per_solve", &ContinuationPlan::max_iterations_per_solve)
      .def_readwrite("stall_iterations_per_step", &ContinuationPlan::stall_iterations_per_step)
      .def_readwrite("max_iterations_to_exact_per_step",
                     &ContinuationPlan::max_iterations_to_exact_per_step)
      .def_readwrite("exact_hessian_after_error_per_step",
                     &ContinuationPlan::exact_hessian_after_error_per_step)
      .def_readwrite("second_order_correction_infeasibility_per_step",
                     &ContinuationPlan::second_order_correction_infeasibility_per_step)
      .def_readwrite("end_excursion_wind", &ContinuationPlan::end_excursion_wind)
      .def_property("end_round_trip", CopyOf(&ContinuationPlan::end_round_trip),
                    AssignTo(&ContinuationPlan::end_round_trip), kCopyDoc)
      .def("describe", &ContinuationPlan::Describe)
      .def(
          "validate",
          [](const ContinuationPlan& p) {
            std::string error;
            return p.Validate(&error) ? std::string() : error;
          },
          "The first problem (empty when the plan can run).")
      .def("__repr__", [](const ContinuationPlan& p) {
        return "<perchland.ContinuationPlan: " + p.Describe() + ">";
      });

  m.def("default_headwind_plan", &DefaultHeadwindPlan, py::arg("scenario"),
        "The plan GenerateLanding runs for a headwind scenario whose t_f was stretched when "
        "nothing converged from the guess (empty for any other scenario).");
  m.def(
      "_plan_from_landing",
      [](const Scenario& s, Trajectory landing, double from_wind_us) {
        std::string error;
        if (!FitLandingToWind(s, from_wind_us, &landing, &error))
          throw std::invalid_argument("plan_from_landing: " + error);
        return PlanFromLanding(s, landing, from_wind_us);
      },
      py::arg("scenario"), py::arg("landing"), py::arg("from_wind_us"));
  m.def(
      "_read_trajectory_csv", [](const std::string& path) { return ReadTrajectoryCsv(path); },
      py::arg("path"), "A reference.csv as it is, t_f at its last node.");
}

void BindGeneration(py::module_& m) {
  py::class_<GenerationResult>(m, "GenerationResult", "A landing and how it was found.")
      .def_property_readonly("feasible", &GenerationResult::Feasible,
                             "verified by re-integration within the feasibility tolerance")
      .def_property_readonly(
          "status", [](const GenerationResult& r) { return GenerationStatusName(r.status); })
      .def_readonly("reason", &GenerationResult::reason)
      .def_readonly("objective", &GenerationResult::objective)
      .def_readonly("solve_seconds", &GenerationResult::solve_seconds)
      .def_readonly("time_limit_reached", &GenerationResult::time_limit_reached)
      .def_readonly("trajectory", &GenerationResult::trajectory)
      .def_property_readonly("t", [](const GenerationResult& r) { return Times(r.trajectory); })
      .def_property_readonly("states",
                             [](const GenerationResult& r) { return ToArray(r.trajectory.states); })
      .def_property_readonly("inputs",
                             [](const GenerationResult& r) { return ToArray(r.trajectory.inputs); })
      .def_property_readonly("phases",
                             [](const GenerationResult& r) { return PhasesDict(r.phases); })
      .def_property_readonly(
          "arrival_time",
          [](const GenerationResult& r) -> py::object {
            if (!r.arrival_time) return py::none();
            return py::module_::import("json").attr("loads")(ArrivalTimeJson(*r.arrival_time));
          },
          "a free t_f's search (the keys of summary.json's arrival_time: tf, range, samples, "
          "...), or None for a fixed t_f")
      .def_property_readonly(
          "verification",
          [](const GenerationResult& r) {
            py::dict d;
            d["max_defect"] = r.verification.max_defect;
            d["max_violation"] = r.verification.max_violation;
            d["worst_constraint"] = r.verification.worst_constraint;
            d["max_reintegration_error"] = r.verification.max_reintegration_error;
            d["max_window_reintegration_error"] = r.verification.max_window_reintegration_error;
            return d;
          })
      .def_property_readonly("iterations",
                             [](const GenerationResult& r) {
                               int n = 0;
                               for (const StageReport& s : r.stages) n += s.iterations;
                               return n;
                             })
      .def_property_readonly(
          "stages",
          [](const GenerationResult& r) {
            py::list stages;
            for (const StageReport& s : r.stages) {
              py::dict d;  // the keys of summary.json's stages
              d["name"] = GenerationStageName(s.stage);
              d["converged"] = s.converged;
              d["message"] = s.message;
              d["iterations"] = s.iterations;
              d["exact_hessian_iterations"] = s.exact_iterations;
              d["inertia_corrections"] = s.inertia_corrections;
              d["seconds"] = s.seconds;
              d["objective"] = s.objective;
              d["max_defect"] = s.max_defect;
              d["max_violation"] = s.max_violation;
              d["thrust_weight_factor"] = s.thrust_weight_factor;
              stages.append(d);
            }
            return stages;
          },
          "Every stage run, in order, as dicts with the keys of summary.json's stages")
      .def("report", &GenerationResult::FullReport, "The full report (every stage, the checks).")
      .def("brief_report", &GenerationResult::BriefReport)
      .def("__repr__", &GenerationResult::BriefReport);

  py::class_<InteriorPointOptions> ipo(m, "InteriorPointOptions",
                                       "The interior point's options (ocp/interior_point.h); "
                                       "GenerateLanding sets threads and the deadline itself");
  py::enum_<InteriorPointOptions::Backtracking>(ipo, "Backtracking")
      .value("HALVING", InteriorPointOptions::Backtracking::kHalving)
      .value("INTERPOLATION", InteriorPointOptions::Backtracking::kInterpolation);
  py::enum_<InteriorPointOptions::LinearSolver>(ipo, "LinearSolver")
      .value("RICCATI", InteriorPointOptions::LinearSolver::kRiccati)
      .value("SPARSE_LDLT", InteriorPointOptions::LinearSolver::kSparseLdlt);
  ipo.def(py::init<>())
      .def_readwrite("max_iterations", &InteriorPointOptions::max_iterations)
      .def_readwrite("tolerance", &InteriorPointOptions::tolerance, "KKT error at tau = 0")
      .def_readwrite("constraint_tolerance", &InteriorPointOptions::constraint_tolerance)
      .def_readwrite("acceptable_tolerance", &InteriorPointOptions::acceptable_tolerance)
      .def_readwrite("acceptable_iterations", &InteriorPointOptions::acceptable_iterations)
      .def_readwrite("stall_iterations", &InteriorPointOptions::stall_iterations)
      .def_readwrite("max_iterations_to_exact", &InteriorPointOptions::max_iterations_to_exact)
      .def_readwrite("exact_hessian_after_error", &InteriorPointOptions::exact_hessian_after_error,
                     "< 0 Gauss-Newton throughout, 0 exact throughout, > 0 the switch")
      .def_readwrite("initial_tau", &InteriorPointOptions::initial_tau)
      .def_readwrite("warm_start_tau", &InteriorPointOptions::warm_start_tau)
      .def_readwrite("kappa_eps", &InteriorPointOptions::kappa_eps)
      .def_readwrite("kappa_tau", &InteriorPointOptions::kappa_tau)
      .def_readwrite("theta_tau", &InteriorPointOptions::theta_tau)
      .def_readwrite("min_fraction_to_boundary", &InteriorPointOptions::min_fraction_to_boundary)
      .def_readwrite("slack_push", &InteriorPointOptions::slack_push)
      .def_readwrite("initial_bound_multiplier", &InteriorPointOptions::initial_bound_multiplier)
      .def_readwrite("slack_reset", &InteriorPointOptions::slack_reset)
      .def_readwrite("linear_solver", &InteriorPointOptions::linear_solver)
      .def_readwrite("constraint_regularization", &InteriorPointOptions::constraint_regularization)
      .def_readwrite("armijo", &InteriorPointOptions::armijo)
      .def_readwrite("max_backtracks", &InteriorPointOptions::max_backtracks)
      .def_readwrite("backtracking", &InteriorPointOptions::backtracking)
      .def_readwrite("second_order_corrections", &InteriorPointOptions::second_order_corrections)
      .def_readwrite("second_order_correction_infeasibility",
                     &InteriorPointOptions::second_order_correction_infeasibility,
                     "Gauss-Newton iterations try corrections up to this infeasibility "
                     "(inf: always)")
      .def("validate", [](const InteriorPointOptions& o) {
        std::string error;
        return o.Validate(&error) ? std::string() : error;
      });

  py::class_<ColdStartPath>(m, "ColdStartPath",
                            "One cold-start path: thrust_weight_factor 1 is the direct solve, > 1 "
                            "a thrust-weight homotopy; exact_hessian_after_error (None: the "
                            "solver's) and max_iterations (0: the solver's).")
      .def(py::init([](double factor, std::optional<double> exact, int max_iterations) {
             return ColdStartPath{factor, exact, max_iterations};
           }),
           py::arg("thrust_weight_factor") = 1.0, py::arg("exact_hessian_after_error") = py::none(),
           py::arg("max_iterations") = 0)
      .def_readwrite("thrust_weight_factor", &ColdStartPath::thrust_weight_factor)
      .def_readwrite("exact_hessian_after_error", &ColdStartPath::exact_hessian_after_error)
      .def_readwrite("max_iterations", &ColdStartPath::max_iterations)
      .def("__repr__", [](const ColdStartPath& p) {
        return "ColdStartPath(thrust_weight_factor=" + std::to_string(p.thrust_weight_factor) +
               ", exact_hessian_after_error=" +
               (p.exact_hessian_after_error ? std::to_string(*p.exact_hessian_after_error)
                                            : std::string("None")) +
               ", max_iterations=" + std::to_string(p.max_iterations) + ")";
      });

  py::class_<GenerationOptions>(m, "GenerationOptions")
      .def(py::init<>())
      .def_property("cold_start_paths", CopyOf(&GenerationOptions::cold_start_paths),
                    AssignTo(&GenerationOptions::cold_start_paths), kCopyDoc)
      .def_readwrite("threads", &GenerationOptions::threads)
      .def_readwrite("horizon_continuation", &GenerationOptions::horizon_continuation)
      .def_property("continuation_plan", CopyOf(&GenerationOptions::continuation_plan),
                    AssignTo(&GenerationOptions::continuation_plan),
                    "A ContinuationPlan to run before the cold start (None: none). Read as a "
                    "copy: change it and assign it back.")
      .def_readwrite("cold_start_after_continuation",
                     &GenerationOptions::cold_start_after_continuation)
      .def_readwrite("restore_feasibility", &GenerationOptions::restore_feasibility)
      .def_readwrite("feasibility_tolerance", &GenerationOptions::feasibility_tolerance)
      .def_readwrite("max_seconds", &GenerationOptions::max_seconds)
      .def_readwrite("log_progress", &GenerationOptions::log_progress)
      .def_readwrite("solver", &GenerationOptions::solver, "InteriorPointOptions of every solve")
      .def_property(
          "max_iterations", [](const GenerationOptions& o) { return o.solver.max_iterations; },
          [](GenerationOptions& o, int v) { o.solver.max_iterations = v; })
      .def_property(
          "tolerance", [](const GenerationOptions& o) { return o.solver.tolerance; },
          [](GenerationOptions& o, double v) { o.solver.tolerance = v; })
      .def("set_initial_guess",
           [](GenerationOptions& o, const Trajectory& t) { o.initial_guess = t; })
      .def(
          "set_start",
          [](GenerationOptions& o, const std::array<double, kStateSize>& state,
             const std::array<double, kInputSize>& input) {
            LandingStart start;
            for (int i = 0; i < kStateSize; ++i) start.state[i] = state[i];
            for (int i = 0; i < kInputSize; ++i) start.input[i] = input[i];
            o.start = start;
          },
          py::arg("state"), py::arg("input"),
          "Plan from this state (x, z, u, w, theta, omega_y) and input (delta_e, delta_t).")
      .def("validate", [](const GenerationOptions& o) {
        std::string error;
        return o.Validate(&error) ? std::string() : error;
      });

  m.def(
      "_generate",
      [](const AircraftParams& a, const Scenario& s, const GenerationOptions& o) {
        CheckScenario(s);
        std::string error;
        if (!o.Validate(&error)) throw std::invalid_argument(error);
        GenerationResult r;
        {
          py::gil_scoped_release release;
          r = GenerateLanding(a, s, o);
        }
        // Invalid input raises, as the module promises (e.g. a guess on another horizon).
        if (r.status == GenerationStatus::kInvalidInput) throw std::invalid_argument(r.reason);
        return r;
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("options"));

  m.def(
      "_replan",
      [](const AircraftParams& a, const Scenario& s, const GenerationResult& previous, double now,
         const std::array<double, kStateSize>& state, const std::array<double, kInputSize>& input,
         double wind_us, double wind_ws, double recovery_time, const GenerationOptions& o) {
        CheckScenario(s);
        std::string error;
        if (!o.Validate(&error)) throw std::invalid_argument(error);
        ReplanStart start;
        start.now = now;
        for (int i = 0; i < kStateSize; ++i) start.state[i] = state[i];
        for (int i = 0; i < kInputSize; ++i) start.input[i] = input[i];
        start.wind = Wind{wind_us, wind_ws, 0.0, 0.0};
        ReplanOptions ro;
        ro.generation = o;
        ro.recovery_time = recovery_time;
        GenerationResult r;
        {
          py::gil_scoped_release release;
          r = Replan(a, s, start, previous, ro);
        }
        if (r.status == GenerationStatus::kInvalidInput) throw std::invalid_argument(r.reason);
        return r;
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("previous"), py::arg("now"),
      py::arg("state"), py::arg("input"), py::arg("wind_us"), py::arg("wind_ws"),
      py::arg("recovery_time"), py::arg("options"));
}

void BindTracking(py::module_& m) {
  py::class_<Controller>(m, "_Controller")
      .def(py::init<>())
      .def_readwrite("estimate", &Controller::estimate)
      .def_readwrite("offset_free", &Controller::offset_free)
      .def_readwrite("replan", &Controller::replan)
      .def_readwrite("abort", &Controller::abort)
      .def("use_multipliers_of",
           [](Controller& c, const GenerationResult& r) { c.multipliers = r.multipliers; })
      .def_readwrite("replan_tf_range", &Controller::replan_tf_range);
  py::class_<TrackResult>(m, "TrackResult", "One closed loop, t0 to t_f, as arrays.")
      .def_property_readonly("seed", [](const TrackResult& r) { return r.log.seed; })
      .def_property_readonly("tracked", [](const TrackResult& r) { return r.log.tracked; })
      .def_property_readonly("reason", [](const TrackResult& r) { return r.log.reason; })
      .def_property_readonly("met", [](const TrackResult& r) { return r.log.requirements.met; })
      .def_property_readonly(
          "requirements", [](const TrackResult& r) { return RequirementsDict(r.log.requirements); })
      .def_property_readonly("t",
                             [](const TrackResult& r) {
                               return Column(r.log, [](const SimulationStep& s) { return s.t; });
                             })
      .def_property_readonly("states",
                             [](const TrackResult& r) {
                               return Rows<kStateSize>(
                                   r.log, [](const SimulationStep& s) { return s.state; });
                             })
      .def_property_readonly("inputs",
                             [](const TrackResult& r) {
                               return Rows<kInputSize>(
                                   r.log, [](const SimulationStep& s) { return s.input; });
                             })
      .def_property_readonly("reference_states",
                             [](const TrackResult& r) {
                               return Rows<kStateSize>(r.log, [](const SimulationStep& s) {
                                 return s.reference_state;
                               });
                             })
      .def_property_readonly("gusts",
                             [](const TrackResult& r) {
                               return Rows<2>(r.log, [](const SimulationStep& s) {
                                 return std::array<double, 2>{s.gust_u, s.gust_w};
                               });
                             })
      .def_property_readonly("airspeed",
                             [](const TrackResult& r) {
                               return Column(r.log,
                                             [](const SimulationStep& s) { return s.airspeed; });
                             })
      .def_property_readonly("alpha",
                             [](const TrackResult& r) {
                               return Column(r.log,
                                             [](const SimulationStep& s) { return s.alpha; });
                             })
      .def_property_readonly("solve_seconds",
                             [](const TrackResult& r) {
                               return Column(
                                   r.log, [](const SimulationStep& s) { return s.solve_seconds; });
                             })
      .def_property_readonly("outcome",
                             [](const TrackResult& r) { return RunOutcomeName(r.log.outcome); })
      .def_property_readonly("estimates",
                             [](const TrackResult& r) {
                               return Rows<kStateSize>(
                                   r.log, [](const SimulationStep& s) { return s.estimate; });
                             })
      .def_property_readonly(
          "wind",
          [](const TrackResult& r) {
            return Rows<4>(r.log, [](const SimulationStep& s) {
              return std::array<double, 4>{s.true_wind.us, s.true_wind.ws, s.wind_estimate.us,
                                           s.wind_estimate.ws};
            });
          },
          "(K, 4): the plant's steady us, ws and the NMPC's estimate of them [m/s]")
      .def_property_readonly(
          "scale_estimates",
          [](const TrackResult& r) {
            return Rows<3>(r.log, [](const SimulationStep& s) {
              return std::array<double, 3>{s.lift_scale_estimate, s.drag_scale_estimate,
                                           s.moment_scale_estimate};
            });
          },
          "(K, 3): the lift, drag and moment scale factors the NMPC predicted with (the "
          "estimator's; 1 without it)")
      .def_property_readonly("applied_inputs",
                             [](const TrackResult& r) {
                               return Rows<kInputSize>(
                                   r.log, [](const SimulationStep& s) { return s.applied_input; });
                             })
      .def_property_readonly(
          "replans",
          [](const TrackResult& r) {
            py::list out;
            for (const ReplanEvent& e : r.log.replans) {
              py::dict d;
              d["t"] = e.t;
              d["handover_t"] = e.handover_t;
              d["seconds"] = e.seconds;
              d["trigger"] = e.trigger;
              d["wind_us"] = e.wind.us;
              d["wind_ws"] = e.wind.ws;
              d["lift_scale"] = e.lift_scale;
              d["drag_scale"] = e.drag_scale;
              d["moment_scale"] = e.moment_scale;
              d["status"] = GenerationStatusName(e.status);
              d["handed_over"] = e.handed_over;
              d["tf"] = e.tf;
              d["objective"] = e.objective;
              d["reason"] = e.reason;
              out.append(d);
            }
            return out;
          },
          "one dict per re-plan: t, handover_t, seconds, trigger, wind_us, wind_ws, lift_scale, "
          "drag_scale, moment_scale (the model planned with), status, handed_over, tf, "
          "objective, reason")
      .def_property_readonly(
          "abort",
          [](const TrackResult& r) -> py::object {
            if (!r.log.abort) return py::none();
            py::dict d;
            d["t"] = r.log.abort->t;
            d["reason"] = r.log.abort->reason;
            d["safe"] = r.log.abort->safe;
            d["safe_t"] = r.log.abort->safe_t;
            d["failure"] = r.log.abort->failure;
            return std::move(d);
          },
          "None, or the go-around: t, reason, safe, safe_t, failure")
      .def_property_readonly(
          "predicted_arrival",
          [](const TrackResult& r) -> py::object {
            if (!r.log.predicted_arrival) return py::none();
            const ArrivalPrediction& p = *r.log.predicted_arrival;
            py::dict d = RequirementsDict(p.requirements);
            d["state"] = std::vector<double>(p.at_tf.data(), p.at_tf.data() + kStateSize);
            d["steps"] = p.steps;
            d["seconds"] = p.seconds;
            return std::move(d);
          },
          "None, or the arrival predicted at the decision point (with abort): the "
          "requirements' dict of the predicted state at t_f, its state, steps, seconds")
      .def(
          "write_csv",
          [](const TrackResult& r, const std::string& path) { WriteSimulationCsv(path, r.log); },
          "The CSV perch_track writes for a run.")
      .def("__repr__", [](const TrackResult& r) {
        std::ostringstream os;
        os << "<perchland.TrackResult seed " << r.log.seed << ": "
           << (r.log.tracked
                   ? (r.log.requirements.met ? "met" : "missed: " + r.log.requirements.failed)
                   : "not tracked: " + r.log.reason)
           << ">";
        return os.str();
      });

  m.def(
      "_track",
      [](const AircraftParams& a, const Scenario& s, const Trajectory& reference,
         std::uint64_t seed, bool gusts, const Controller& c) {
        CheckScenario(s);
        // The Monte Carlo's settings for its one run, so that track() equals run `seed` of a
        // study (ignore_time_budget: the result does not depend on the machine's load).
        MonteCarloOptions mo = MonteCarloOptionsOf(1, seed, 1, gusts, c);
        mo.keep_logs = true;
        py::gil_scoped_release release;
        MonteCarloSummary sum = RunMonteCarlo(a, s, reference, mo);
        return TrackResult{std::move(sum.logs.at(0))};
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("reference"), py::arg("seed"),
      py::arg("gusts"), py::arg("controller"));

  m.def(
      "read_reference",
      [](const std::string& path, const Scenario& s) {
        Trajectory t = ReadTrajectoryCsv(path, s.tf);
        CheckReferenceFitsScenario(path, t, s);
        return t;
      },
      py::arg("path"), py::arg("scenario"),
      "Reads a reference.csv of perch_generate and checks that it fits the scenario.");

  m.def(
      "_monte_carlo_study",
      [](const AircraftParams& a, const Scenario& s, const Trajectory& reference, int runs,
         std::uint64_t seed, int threads, bool gusts, int shard_index, int shard_count,
         const std::string& out_dir, const std::string& source, const Controller& c) {
        CheckScenario(s);
        MonteCarloOptions mo = MonteCarloOptionsOf(runs, seed, threads, gusts, c);
        mo.shard_index = shard_index;
        mo.shard_count = shard_count;
        MonteCarloStudyOptions study;
        study.out_dir = out_dir;
        study.reference_source = source;
        py::gil_scoped_release release;
        return RunMonteCarloStudy(a, s, reference, mo, study).summary_path;
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("reference"), py::arg("runs"),
      py::arg("seed"), py::arg("threads"), py::arg("gusts"), py::arg("shard_index"),
      py::arg("shard_count"), py::arg("out_dir"), py::arg("reference_source"),
      py::arg("controller"));

  m.def(
      "_merge_shards",
      [](const std::vector<std::string>& dirs, const std::string& out_dir) {
        py::gil_scoped_release release;
        MergeMonteCarloShards(dirs, out_dir);
        return out_dir + "/summary.json";
      },
      py::arg("shard_dirs"), py::arg("out_dir"));

  m.def(
      "_monte_carlo",
      [](const AircraftParams& a, const Scenario& s, const Trajectory& reference, int runs,
         std::uint64_t seed, int threads, bool gusts, const Controller& c) {
        CheckScenario(s);
        const MonteCarloOptions mo = MonteCarloOptionsOf(runs, seed, threads, gusts, c);
        MonteCarloSummary sum;
        {
          py::gil_scoped_release release;
          sum = RunMonteCarlo(a, s, reference, mo);
        }
        py::dict per_run;
        const size_t n = sum.records.size();
        py::array_t<std::uint64_t> seeds(n);
        py::array_t<bool> tracked(n), met(n);
        py::array_t<double> x(n), z(n), va(n), max_err(n);
        py::list outcome;
        for (size_t i = 0; i < n; ++i) {
          const RunRecord& r = sum.records[i];
          seeds.mutable_at(i) = r.seed;
          tracked.mutable_at(i) = r.tracked;
          met.mutable_at(i) = r.tracked && r.requirements.met;
          x.mutable_at(i) = r.requirements.x;
          z.mutable_at(i) = r.requirements.z;
          va.mutable_at(i) = r.requirements.airspeed;
          max_err.mutable_at(i) = r.max_position_error;
          outcome.append(RunOutcomeName(r.outcome));
        }
        per_run["outcome"] = outcome;
        per_run["seed"] = seeds;
        per_run["tracked"] = tracked;
        per_run["met"] = met;
        per_run["x"] = x;
        per_run["z"] = z;
        per_run["airspeed"] = va;
        per_run["max_position_error"] = max_err;
        return py::make_tuple(MonteCarloSummaryJson(sum, s, "python"), per_run);
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("reference"), py::arg("runs"),
      py::arg("seed"), py::arg("threads"), py::arg("gusts"), py::arg("controller"));
}

}  // namespace
}  // namespace perchland

PYBIND11_MODULE(_perchland, m) {
  using namespace perchland;  // NOLINT
  m.doc() = "perchland: deep-stall perch landing of a fixed-wing UAV (C++ core).";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  BindData(m);
  BindPlant(m);
  BindContinuation(m);
  BindGeneration(m);
  BindTracking(m);
  m.def(
      "load_aircraft",
      [](std::optional<std::string> path) {
        return LoadAircraft(path ? *path : DefaultDataFile("aircraft/aerosonde.yaml"));
      },
      py::arg("path") = py::none(),
      "Reads an aircraft YAML (default: the bundled Aerosonde). Raises ValueError on bad data.");
  m.def(
      "load_scenario",
      [](std::optional<std::string> path) {
        return LoadScenario(path ? *path : DefaultDataFile("scenarios/nominal.yaml"));
      },
      py::arg("path") = py::none(),
      "Reads a scenario YAML (default: the bundled nominal one). Raises ValueError on bad data.");
  m.def("default_data_dir", []() {
    return std::filesystem::path(DefaultDataFile("scenarios/nominal.yaml"))
        .parent_path()
        .parent_path()
        .string();
  });
}
