// The perchland Python module: the closed loop (track, the Monte Carlo, its shards).
#include <cstdint>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "perchland/io/monte_carlo_study.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/tracking/simulation.h"

namespace perchland {
namespace bindings {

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
// within replan_tf_range when given) and the go-around, with their settings (the library's
// defaults unless set).
struct Controller {
  bool estimate = false, replan = false, abort = false;
  bool offset_free = false;  // the offset-free filter (EstimatorOptions::OffsetFree)
  std::optional<Multipliers> multipliers;
  std::optional<std::pair<double, double>> replan_tf_range;
  FaultInjection faults;  // none by default
  InFlightReplanOptions replanning;
  AbortOptions abort_options;
  // The filter's wind-change detection and model monitor (the rest of the filter is the default's
  // or, with offset_free, the offset-free filter's).
  EstimatorOptions estimator;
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
  mo.simulation.estimator.wind_change_window = c.estimator.wind_change_window;
  mo.simulation.estimator.wind_change_threshold = c.estimator.wind_change_threshold;
  mo.simulation.estimator.model_monitor_gate = c.estimator.model_monitor_gate;
  mo.simulation.estimator.model_monitor_earliest_time = c.estimator.model_monitor_earliest_time;
  mo.simulation.estimator.model_monitor_persistence = c.estimator.model_monitor_persistence;
  mo.simulation.replanning = c.replanning;
  mo.simulation.abort = c.abort_options;
  mo.simulation.replanning.enabled = c.replan;
  mo.simulation.replanning.reference_multipliers = c.multipliers;
  if (c.replan_tf_range)
    mo.simulation.replanning.arrival_range =
        Interval{c.replan_tf_range->first, c.replan_tf_range->second};
  mo.simulation.abort.enabled = c.abort;
  mo.simulation.faults = c.faults;
  mo.keep_logs = false;
  std::string error;
  if (!mo.Validate(&error)) throw std::invalid_argument(error);
  return mo;
}

// A Controller property reading and writing one field of one of its option structs.
template <typename Options, typename T>
void BindSetting(py::class_<Controller>& controller, const char* name, Options Controller::*options,
                 T Options::*field) {
  controller.def_property(
      name, [options, field](const Controller& c) { return (c.*options).*field; },
      [options, field](Controller& c, T v) { (c.*options).*field = v; });
}

void BindTracking(py::module_& m) {
  py::class_<FaultInjection>(m, "Faults",
                             "Faults injected into the closed loop, rates per step "
                             "(tracking/faults.h; none by default)")
      .def(py::init<>())
      .def_readwrite("measurement_missing", &FaultInjection::measurement_missing)
      .def_readwrite("measurement_nan", &FaultInjection::measurement_nan)
      .def_readwrite("measurement_stale", &FaultInjection::measurement_stale)
      .def_readwrite("nmpc_failure", &FaultInjection::nmpc_failure)
      .def_readwrite("late_step", &FaultInjection::late_step)
      .def_readwrite("replan_failure", &FaultInjection::replan_failure, "per re-plan")
      .def_readwrite("burst_steps", &FaultInjection::burst_steps);
  py::class_<Controller> controller(m, "_Controller");
  controller.def(py::init<>())
      .def_readwrite("estimate", &Controller::estimate)
      .def_readwrite("offset_free", &Controller::offset_free)
      .def_readwrite("replan", &Controller::replan)
      .def_readwrite("abort", &Controller::abort)
      .def("use_multipliers_of",
           [](Controller& c, const GenerationResult& r) { c.multipliers = r.multipliers; })
      .def_readwrite("replan_tf_range", &Controller::replan_tf_range)
      .def_readwrite("faults", &Controller::faults)
      // A re-plan's time limit (nested deeper than the settings below).
      .def_property(
          "replan_max_seconds",
          [](const Controller& c) { return c.replanning.replan.generation.max_seconds; },
          [](Controller& c, double v) { c.replanning.replan.generation.max_seconds = v; });
  // The re-planning and abort settings Python's replan_settings / abort_settings set.
  BindSetting(controller, "replan_wind_threshold", &Controller::replanning,
              &InFlightReplanOptions::wind_threshold);
  BindSetting(controller, "replan_vertical_wind_threshold", &Controller::replanning,
              &InFlightReplanOptions::vertical_wind_threshold);
  BindSetting(controller, "replan_max_wind_step", &Controller::replanning,
              &InFlightReplanOptions::max_wind_step);
  BindSetting(controller, "replan_wind_persistence", &Controller::replanning,
              &InFlightReplanOptions::wind_persistence);
  BindSetting(controller, "abort_arrival_airspeed_margin", &Controller::abort_options,
              &AbortOptions::arrival_airspeed_margin);
  BindSetting(controller, "abort_arrival_height_margin", &Controller::abort_options,
              &AbortOptions::arrival_height_margin);
  BindSetting(controller, "abort_decision_before_tf", &Controller::abort_options,
              &AbortOptions::decision_before_tf);
  BindSetting(controller, "abort_late_decision_before_tf", &Controller::abort_options,
              &AbortOptions::late_decision_before_tf);
  BindSetting(controller, "abort_late_decision_margin", &Controller::abort_options,
              &AbortOptions::late_decision_margin);
  BindSetting(controller, "abort_early_prediction_aborts", &Controller::abort_options,
              &AbortOptions::early_prediction_aborts);
  // Python's estimator_settings.
  BindSetting(controller, "estimator_wind_change_window", &Controller::estimator,
              &EstimatorOptions::wind_change_window);
  BindSetting(controller, "estimator_wind_change_threshold", &Controller::estimator,
              &EstimatorOptions::wind_change_threshold);
  BindSetting(controller, "estimator_model_monitor_gate", &Controller::estimator,
              &EstimatorOptions::model_monitor_gate);
  BindSetting(controller, "estimator_model_monitor_earliest_time", &Controller::estimator,
              &EstimatorOptions::model_monitor_earliest_time);
  BindSetting(controller, "estimator_model_monitor_persistence", &Controller::estimator,
              &EstimatorOptions::model_monitor_persistence);
}

// One closed loop as arrays and its events.
void BindTrackResult(py::module_& m) {
  py::class_<TrackResult>(m, "TrackResult", "One closed loop, t0 to t_f, as arrays.")
      .def_property_readonly("seed", [](const TrackResult& r) { return r.log.seed; })
      .def_property_readonly("tracked", [](const TrackResult& r) { return r.log.tracked; })
      .def_property_readonly("reason", [](const TrackResult& r) { return r.log.reason; })
      .def_property_readonly("met", [](const TrackResult& r) { return r.log.requirements.met; })
      .def_property_readonly(
          "requirements",
          [](const TrackResult& r) { return FromJson(RequirementsJson(r.log.requirements)); },
          "the requirements at t_f (the keys of run_NNN.json's requirements)")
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
          "wind_changes",
          [](const TrackResult& r) {
            return Column(
                r.log, [](const SimulationStep& s) { return static_cast<double>(s.wind_changes); });
          },
          "(K,): the wind changes the estimator has detected up to each step")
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
          "replans", [](const TrackResult& r) { return FromJson(ReplanEventsJson(r.log.replans)); },
          "one dict per re-plan: t, handover_t, seconds, late, trigger, wind_us, wind_ws, "
          "lift_scale, drag_scale, moment_scale (the model planned with), status, handed_over, "
          "time_limit_reached, tf, objective, reason")
      .def_property_readonly(
          "model_mismatch_t", [](const TrackResult& r) { return r.log.model_mismatch_t; },
          "when the filter's model monitor switched to the corrected model [s]; -1: it did not")
      .def_property_readonly(
          "abort",
          [](const TrackResult& r) -> py::object {
            if (!r.log.abort) return py::none();
            return FromJson(AbortJson(*r.log.abort));
          },
          "None, or the go-around: t, reason, safe, safe_t, failure")
      .def_property_readonly(
          "predicted_arrival",
          [](const TrackResult& r) -> py::object {
            if (!r.log.predicted_arrival) return py::none();
            return FromJson(ArrivalPredictionJson(*r.log.predicted_arrival));
          },
          "None, or the arrival predicted at the decision point (with abort): the "
          "requirements' keys of the predicted state at t_f, its state, steps, seconds")
      .def_property_readonly(
          "faults", [](const TrackResult& r) { return FromJson(FaultCountsJson(r.log.faults)); },
          "the faults injected and the inputs replaced (the keys of run_NNN.json's faults)")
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
}

// track, the Monte Carlo (in memory or on disk) and the merge of its shards.
void BindClosedLoops(py::module_& m) {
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
        per_run["met_requirements"] = met;
        per_run["x"] = x;
        per_run["z"] = z;
        per_run["Va"] = va;
        per_run["max_position_error"] = max_err;
        return py::make_tuple(MonteCarloSummaryJson(sum, s, "python"), per_run);
      },
      py::arg("aircraft"), py::arg("scenario"), py::arg("reference"), py::arg("runs"),
      py::arg("seed"), py::arg("threads"), py::arg("gusts"), py::arg("controller"));
}

}  // namespace bindings
}  // namespace perchland
