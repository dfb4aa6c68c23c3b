// The perchland Python module: the data layer (aircraft, scenario, trajectories) and the plant
// apart from the model.
#include <sstream>
#include <string>

#include "bindings.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/problem/plant.h"

namespace perchland {
namespace bindings {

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

}  // namespace bindings
}  // namespace perchland
