// The perchland Python module: the landing generation (continuation plans, GenerateLanding,
// Replan).
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "bindings.h"
#include "perchland/generation/generation.h"
#include "perchland/generation/replan.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"

namespace perchland {
namespace bindings {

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
      .def_property_readonly(
          "phases", [](const GenerationResult& r) { return FromJson(PhasesJson(r.phases)); },
          "the phases (the keys of summary.json's phases)")
      .def_property_readonly(
          "arrival_time",
          [](const GenerationResult& r) -> py::object {
            if (!r.arrival_time) return py::none();
            return FromJson(ArrivalTimeJson(*r.arrival_time));
          },
          "a free t_f's search (the keys of summary.json's arrival_time: tf, range, samples, "
          "...), or None for a fixed t_f")
      .def_property_readonly(
          "verification",
          [](const GenerationResult& r) { return FromJson(VerificationJson(r.verification)); },
          "the independent re-integration (the keys of summary.json: max_defect, "
          "max_violation, worst_constraint, max_reintegration_error, ...)")
      .def_property_readonly("iterations",
                             [](const GenerationResult& r) { return r.Totals().iterations; })
      .def_property_readonly(
          "stages", [](const GenerationResult& r) { return FromJson(StagesJson(r.stages)); },
          "Every stage run, in order, as dicts with the keys of summary.json's stages")
      .def("report", &GenerationResult::FullReport, "The full report (every stage, the checks).")
      .def("brief_report", &GenerationResult::BriefReport)
      .def("__repr__", &GenerationResult::BriefReport);
}

// The interior point's and the generator's options.
void BindGenerationOptions(py::module_& m) {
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
      .def_readwrite("restoration_after", &InteriorPointOptions::restoration_after,
                     "the restoration phase after this many short steps in a row (0: off)")
      .def_readwrite("restoration_step", &InteriorPointOptions::restoration_step)
      .def_readwrite("max_restorations", &InteriorPointOptions::max_restorations)
      .def_readwrite("restoration_max_iterations",
                     &InteriorPointOptions::restoration_max_iterations)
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
                            "solver's), max_iterations (0: the solver's) and restoration_after "
                            "(None: the solver's; the restoration phase after that many short "
                            "steps in a row, 0 off).")
      .def(py::init([](double factor, std::optional<double> exact, int max_iterations,
                       std::optional<int> restoration_after) {
             return ColdStartPath{factor, exact, max_iterations, restoration_after};
           }),
           py::arg("thrust_weight_factor") = 1.0, py::arg("exact_hessian_after_error") = py::none(),
           py::arg("max_iterations") = 0, py::arg("restoration_after") = py::none())
      .def_readwrite("thrust_weight_factor", &ColdStartPath::thrust_weight_factor)
      .def_readwrite("exact_hessian_after_error", &ColdStartPath::exact_hessian_after_error)
      .def_readwrite("max_iterations", &ColdStartPath::max_iterations)
      .def_readwrite("restoration_after", &ColdStartPath::restoration_after)
      .def("__repr__", [](const ColdStartPath& p) {
        return "ColdStartPath(thrust_weight_factor=" + std::to_string(p.thrust_weight_factor) +
               ", exact_hessian_after_error=" +
               (p.exact_hessian_after_error ? std::to_string(*p.exact_hessian_after_error)
                                            : std::string("None")) +
               ", max_iterations=" + std::to_string(p.max_iterations) + ", restoration_after=" +
               (p.restoration_after ? std::to_string(*p.restoration_after) : std::string("None")) +
               ")";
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
}

// GenerateLanding and Replan.
void BindGenerate(py::module_& m) {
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

  m.def("_replan_generation_options", &ReplanOptions::DefaultGeneration,
        "GenerationOptions with a re-plan's arrival-time search (replan.h)");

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

}  // namespace bindings
}  // namespace perchland
