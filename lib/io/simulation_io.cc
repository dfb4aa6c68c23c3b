#include "perchland/io/simulation_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "perchland/io/internal/json_integer.h"
#include "perchland/io/internal/monte_carlo_json.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/yaml_loader.h"

namespace perchland {

namespace {

nlohmann::json FaultCountsObject(const FaultCounts& f) {
  return {{"measurements_missing", f.measurements_missing},
          {"measurements_nan", f.measurements_nan},
          {"measurements_stale", f.measurements_stale},
          {"nmpc_failures", f.nmpc_failures},
          {"late_steps", f.late_steps},
          {"replan_failures", f.replan_failures},
          {"fallback_inputs", f.fallback_inputs},
          {"reference_inputs", f.reference_inputs}};
}

// A record's "faults" (zeros when it has none: a record of before, of a study without faults).
FaultCounts FaultCountsOf(const nlohmann::json& j) {
  FaultCounts f;
  if (!j.is_object()) return f;
  f.measurements_missing = internal::JsonIntegerOr<int>(j, "measurements_missing", 0);
  f.measurements_nan = internal::JsonIntegerOr<int>(j, "measurements_nan", 0);
  f.measurements_stale = internal::JsonIntegerOr<int>(j, "measurements_stale", 0);
  f.nmpc_failures = internal::JsonIntegerOr<int>(j, "nmpc_failures", 0);
  f.late_steps = internal::JsonIntegerOr<int>(j, "late_steps", 0);
  f.replan_failures = internal::JsonIntegerOr<int>(j, "replan_failures", 0);
  f.fallback_inputs = internal::JsonIntegerOr<int>(j, "fallback_inputs", 0);
  f.reference_inputs = internal::JsonIntegerOr<int>(j, "reference_inputs", 0);
  return f;
}

}  // namespace

void WriteSimulationCsv(const std::string& path, const SimulationLog& log) {
  std::ostringstream out;
  out << "t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha,x_ref,z_ref,u_ref,w_ref,theta_ref,"
         "omega_y_ref,delta_e_ref,delta_t_ref,gust_u,gust_w,wind_us,wind_ws,wind_us_est,"
         "wind_ws_est,wind_us_std,wind_ws_std,wind_changes,x_est,z_est,u_est,w_est,theta_est,"
         "omega_y_est,delta_e_applied,delta_t_applied,lift_scale_est,drag_scale_est,"
         "moment_scale_est,solve_ms,status\n";
  char buf[64];
  auto put = [&](double v, bool first = false) {
    std::snprintf(buf, sizeof(buf), first ? "%.17g" : ",%.17g", v);
    out << buf;
  };
  for (const SimulationStep& s : log.steps) {
    put(s.t, true);
    for (int i = 0; i < kStateSize; ++i) put(s.state[i]);
    put(s.input[kDeltaE]);
    put(s.input[kDeltaT]);
    put(s.airspeed);
    put(s.alpha);
    for (int i = 0; i < kStateSize; ++i) put(s.reference_state[i]);
    put(s.reference_input[kDeltaE]);
    put(s.reference_input[kDeltaT]);
    put(s.gust_u);
    put(s.gust_w);
    put(s.true_wind.us);
    put(s.true_wind.ws);
    put(s.wind_estimate.us);
    put(s.wind_estimate.ws);
    put(s.wind_us_std);
    put(s.wind_ws_std);
    put(s.wind_changes);
    for (int i = 0; i < kStateSize; ++i) put(s.estimate[i]);
    put(s.applied_input[kDeltaE]);
    put(s.applied_input[kDeltaT]);
    put(s.lift_scale_estimate);
    put(s.drag_scale_estimate);
    put(s.moment_scale_estimate);
    put(1e3 * s.solve_seconds);
    // The t_f row says so; a run that left the envelope ends with an empty status.
    const bool final_row = &s == &log.steps.back() && log.tracked;
    out << "," << (s.status ? NmpcStepStatusName(*s.status) : final_row ? "t_f" : "") << "\n";
  }
  WriteTextFileAtomically(path, out.str());
}

namespace internal {

nlohmann::json MonteCarloStatisticsJson(const MonteCarloSummary& m) {
  nlohmann::json j;
  j["runs"] = m.runs;
  j["runs_done"] = m.records.size();
  j["partial"] = m.partial;
  j["tracked"] = m.tracked;
  j["met_requirements"] = m.met_requirements;
  j["final"] = {{"x", {{"mean", m.x.mean}, {"std", m.x.stddev}}},
                {"z", {{"mean", m.z.mean}, {"std", m.z.stddev}}},
                {"Va", {{"mean", m.airspeed.mean}, {"std", m.airspeed.stddev}}}};
  j["solve_ms"] = {{"median", m.solve_ms_median},
                   {"p95", m.solve_ms_p95},
                   {"p99", m.solve_ms_p99},
                   {"p99.9", m.solve_ms_p999},
                   {"max", m.solve_ms_max}};
  j["steps"] = m.steps;
  j["over_budget_steps"] = m.over_budget_steps;
  j["fallback_steps"] = m.fallback_steps;
  j["faults"] = FaultCountsObject(m.faults);
  j["not_converged_steps"] = m.not_converged_steps;
  j["softened_steps"] = m.softened_steps;
  j["outcomes"] = {{"landed", m.landed}, {"aborted", m.aborted}, {"missed", m.missed}};
  j["replans"] = {{"count", m.replans},
                  {"handed_over", m.replans_handed_over},
                  {"late", m.replans_late},
                  {"median_ms", m.replan_ms_median},
                  {"max_ms", m.replan_ms_max}};
  j["max_wind_error"] = m.max_wind_error;
  j["model_mismatches"] = m.model_mismatches;
  nlohmann::json runs = nlohmann::json::array();
  for (const RunRecord& l : m.records) {
    runs.push_back({{"seed", l.seed},
                    {"tracked", l.tracked},
                    {"met_requirements", l.tracked && l.requirements.met},
                    {"failed", l.requirements.failed},
                    {"x", l.requirements.x},
                    {"z", l.requirements.z},
                    {"Va", l.requirements.airspeed},
                    {"max_position_error", l.max_position_error},
                    {"final_position_error", l.final_position_error},
                    {"not_converged_steps", l.not_converged_steps},
                    {"outcome", RunOutcomeName(l.outcome)},
                    {"replans", l.replans},
                    {"abort_t", l.abort_t},
                    {"abort_reason", l.abort_reason},
                    {"max_wind_error", l.max_wind_error},
                    {"final_wind_error", l.final_wind_error},
                    {"model_mismatch_t", l.model_mismatch_t}});
  }
  j["per_run"] = runs;
  return j;
}

}  // namespace internal

std::string PlantJson(const PlantSpec& p, bool estimate_state, const EstimatorOptions& e) {
  const ModelMismatch& m = p.mismatch;
  const SensorNoise& n = p.sensors.noise;
  nlohmann::json changes = nlohmann::json::array();
  for (const WindChange& c : p.wind_changes)
    changes.push_back({{"time", c.time}, {"us", c.us}, {"ws", c.ws}, {"ramp", c.ramp}});
  nlohmann::json j = {
      {"is_model", p.IsModel()},
      {"wind_error", {{"us", p.wind_error_us}, {"ws", p.wind_error_ws}}},
      {"wind_changes", changes},
      {"mismatch",
       {{"lift", m.lift},
        {"drag", m.drag},
        {"moment", m.moment},
        {"mass", m.mass},
        {"inertia", m.inertia},
        {"propeller", m.propeller}}},
      {"sensors",
       {{"position", n.position},
        {"velocity", n.velocity},
        {"airspeed", n.airspeed},
        {"alpha_deg", n.alpha * 180.0 / M_PI},
        {"theta_deg", n.theta * 180.0 / M_PI},
        {"omega_y", n.omega_y},
        {"delay_steps", p.sensors.delay_steps}}},
      {"actuator",
       {{"time_constant", p.actuator.time_constant}, {"delay_steps", p.actuator.delay_steps}}},
      {"controller_sees", estimate_state ? "measurements (EKF state and wind)"
                                         : "the plant's state and the planned wind"}};
  if (estimate_state) {
    j["estimator"] = {{"gust_std", e.gust_std},
                      {"position_noise", e.position_noise},
                      {"velocity_noise", e.velocity_noise},
                      {"theta_noise", e.theta_noise},
                      {"omega_y_noise", e.omega_y_noise},
                      {"wind_noise", e.wind_noise},
                      {"vertical_wind_noise", e.vertical_wind_noise},
                      {"initial_wind_std", e.initial_wind_std}};
    // Only when on, so that the fingerprints of studies from before them stay as they were.
    if (e.estimate_aero_scales) {
      j["estimator"]["aero_scale_std"] = e.aero_scale_std;
      j["estimator"]["aero_scale_noise"] = e.aero_scale_noise;
    }
    if (e.wind_change_window > 0) {
      j["estimator"]["wind_change_window"] = e.wind_change_window;
      j["estimator"]["wind_change_threshold"] = e.wind_change_threshold;
    }
    if (e.model_monitor_gate > 0 && !e.estimate_aero_scales) {
      j["estimator"]["model_monitor"] = {e.model_monitor_gate, e.model_monitor_earliest_time,
                                         e.model_monitor_persistence, e.model_monitor_switch};
    }
  }
  return j.dump();
}

namespace {

// The re-planning and abort settings; null when both are off (the fingerprints of studies
// from before they existed stay as they were).
nlohmann::json ControllerJson(const SimulationOptions& o) {
  const InFlightReplanOptions& r = o.replanning;
  const AbortOptions& a = o.abort;
  if (!r.enabled && !a.enabled) return nlohmann::json();
  nlohmann::json j = {{"replanning", r.enabled}, {"abort", a.enabled}};
  if (r.enabled) {
    j["replan"] = {{"wind_threshold", r.wind_threshold},
                   {"times", r.times},
                   {"earliest_time", r.earliest_time},
                   {"min_interval", r.min_interval},
                   {"latest_before_tf", r.latest_before_tf},
                   {"handover_steps", r.handover_steps},
                   {"threaded", r.threaded},
                   {"max_seconds", r.replan.generation.max_seconds},
                   {"arrival_per_wind", r.replan.arrival_per_wind},
                   {"recovery_time", r.replan.recovery_time},
                   {"model_threshold", r.model_threshold},
                   {"model_earliest_time", r.model_earliest_time}};
    // Only when set, so that the fingerprints of studies from before it stay as they were.
    if (r.vertical_wind_threshold > 0.0)
      j["replan"]["vertical_wind_threshold"] = r.vertical_wind_threshold;
    if (std::isfinite(r.max_wind_step)) j["replan"]["max_wind_step"] = r.max_wind_step;
    if (r.wind_persistence > 0.0) j["replan"]["wind_persistence"] = r.wind_persistence;
    if (r.arrival_range) j["replan"]["arrival_range"] = {r.arrival_range->lo, r.arrival_range->hi};
  }
  if (a.enabled) {
    j["abort_settings"] = {
        {"decision_before_tf", a.decision_before_tf},
        {"late_decision",
         {a.late_decision_before_tf, a.late_decision_margin, a.early_prediction_aborts}},
        {"position_error", a.position_error},
        {"wind_error", a.wind_error},
        {"model_error", a.model_error},
        {"predict_arrival", a.predict_arrival},
        {"go_around_pitch", a.go_around.pitch},
        {"safe_height", a.go_around.safe_height}};
    // Only when set, so that the fingerprints of studies from before it stay as they were.
    if (a.arrival_airspeed_margin > 0.0)
      j["abort_settings"]["arrival_airspeed_margin"] = a.arrival_airspeed_margin;
    if (a.arrival_height_margin > 0.0)
      j["abort_settings"]["arrival_height_margin"] = a.arrival_height_margin;
    if (a.mismatch_airspeed_margin > 0.0)
      j["abort_settings"]["mismatch_airspeed_margin"] = a.mismatch_airspeed_margin;
  }
  return j;
}

}  // namespace

std::string MonteCarloSummaryJson(const MonteCarloSummary& m, const Scenario& s,
                                  const std::string& reference_source) {
  nlohmann::json j = internal::MonteCarloStatisticsJson(m);
  j["seconds"] = m.seconds;
  j["reference"] = reference_source;
  if (m.shard_count > 1) {
    j["shard"] = {{"index", m.shard_index},
                  {"count", m.shard_count},
                  {"first_run", m.first_run},
                  {"total_runs", m.total_runs}};
  }
  const NmpcOptions& n = m.nmpc;
  j["nmpc"] = {{"method", "sqp"},
               {"horizon", s.nmpc.horizon},
               {"sqp_iterations", n.max_sqp_iterations},
               {"kkt_tolerance", n.kkt_tolerance},
               {"exact_hessian", n.exact_hessian},
               {"soft_weight", n.soft_weight},
               {"time_budget_ms", std::isfinite(n.time_budget) ? nlohmann::json(1e3 * n.time_budget)
                                                               : nlohmann::json(nullptr)}};
  j["scenario"] = {
      {"name", s.name}, {"x0", s.x0}, {"z0", s.z0}, {"tf", s.tf}, {"wind_us", s.wind_us}};
  j["plant"] = nlohmann::json::parse(PlantJson(s.plant, m.estimate_state, m.estimator));
  j["corridors"] = {{"z_floor", s.nmpc.corridor_z_floor},
                    {"z_slope", s.nmpc.corridor_z_slope},
                    {"z_ceiling", s.nmpc.corridor_z_ceiling},
                    {"va_max", s.nmpc.corridor_va_max},
                    {"va_slope", s.nmpc.corridor_va_slope},
                    {"success_airspeed", s.success.airspeed_fraction * s.airspeed0},
                    {"net_z", {s.net_z.lo, s.net_z.hi}}};
  return j.dump(2) + "\n";
}

std::string MonteCarloFingerprint(const MonteCarloOptions& o, const Scenario& s,
                                  const Trajectory& reference) {
  // FNV-1a over the reference's bytes: equal values, equal hash.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  mix(reference.states.data(), sizeof(double) * reference.states.size());
  mix(reference.inputs.data(), sizeof(double) * reference.inputs.size());
  const NmpcOptions& n = o.simulation.nmpc;
  nlohmann::json j = {
      {"reference_fnv1a", h},
      {"scenario", {s.name, s.x0, s.z0, s.tf, s.wind_us, s.wind_ws, s.nmpc.horizon}},
      {"gusts",
       {o.simulation.gusts, s.gusts.noise_std, s.gusts.clip, s.gusts.sigma_u, s.gusts.sigma_w}},
      {"seed", o.seed},
      {"substeps", o.simulation.substeps},
      // 0, 1, 10, 1e5: the method (SQP) and the settings of the penalty tracker it replaced,
      // kept so that a study started before that tracker was removed resumes.
      {"nmpc",
       {0, n.max_sqp_iterations, n.kkt_tolerance, n.constraint_tolerance, n.exact_hessian,
        n.soft_weight, 1, 10, 1e5, o.ignore_time_budget ? -1.0 : n.time_budget}}};
  // Keys added only when the loop is not the paper's, so that earlier studies still resume.
  if (!s.plant.IsModel() || o.simulation.estimate_state)
    j["plant"] = nlohmann::json::parse(
        PlantJson(s.plant, o.simulation.estimate_state, o.simulation.estimator));
  const nlohmann::json controller = ControllerJson(o.simulation);
  if (!controller.is_null()) j["controller"] = controller;
  const FaultInjection& f = o.simulation.faults;
  if (f.Any())
    j["faults"] = {f.measurement_missing, f.measurement_nan, f.measurement_stale, f.nmpc_failure,
                   f.late_step,           f.replan_failure,  f.burst_steps};
  return j.dump();
}

namespace {

nlohmann::json RequirementsObject(const RequirementsResult& r) {
  return {{"met", r.met},
          {"failed", r.failed},
          {"x", r.x},
          {"z", r.z},
          {"Va", r.airspeed},
          {"xdot", r.xdot},
          {"airspeed_ok", r.airspeed_ok},
          {"height_ok", r.height_ok},
          {"position_ok", r.position_ok}};
}

// The inverse of RequirementsObject (throws nlohmann::json's exceptions on a missing field).
RequirementsResult RequirementsOf(const nlohmann::json& q) {
  RequirementsResult r;
  r.met = q.at("met").get<bool>();
  r.failed = q.at("failed").get<std::string>();
  r.x = q.at("x").get<double>();
  r.z = q.at("z").get<double>();
  r.airspeed = q.at("Va").get<double>();
  r.xdot = q.at("xdot").get<double>();
  r.airspeed_ok = q.at("airspeed_ok").get<bool>();
  r.height_ok = q.at("height_ok").get<bool>();
  r.position_ok = q.at("position_ok").get<bool>();
  return r;
}

// The re-plans as ReplanEventsJson lists them (run_NNN.json's "replan_events").
nlohmann::json ReplanEventsArray(const std::vector<ReplanEvent>& replans) {
  nlohmann::json a = nlohmann::json::array();
  for (const ReplanEvent& e : replans)
    a.push_back(
        {{"t", e.t},
         {"handover_t", e.handover_t},
         {"seconds", e.seconds},
         {"late", e.late},
         {"trigger", e.trigger},
         {"wind_us", e.wind.us},
         {"wind_ws", e.wind.ws},
         {"lift_scale", e.lift_scale},
         {"drag_scale", e.drag_scale},
         {"moment_scale", e.moment_scale},
         {"status", GenerationStatusName(e.status)},
         {"handed_over", e.handed_over},
         {"time_limit_reached", e.time_limit_reached},
         {"tf", e.tf},
         {"objective", std::isfinite(e.objective) ? nlohmann::json(e.objective) : nlohmann::json()},
         {"reason", e.reason}});
  return a;
}

// run_NNN.json's "replan_events" (ReplanEventsArray) read back.
std::vector<ReplanEvent> ReplanEventsOf(const nlohmann::json& a) {
  std::vector<ReplanEvent> events;
  for (const nlohmann::json& o : a) {
    ReplanEvent e;
    e.t = o.at("t").get<double>();
    e.handover_t = o.at("handover_t").get<double>();
    e.seconds = o.at("seconds").get<double>();
    e.late = o.at("late").get<bool>();
    e.trigger = o.at("trigger").get<std::string>();
    e.wind.us = o.at("wind_us").get<double>();
    e.wind.ws = o.at("wind_ws").get<double>();
    e.lift_scale = o.at("lift_scale").get<double>();
    e.drag_scale = o.at("drag_scale").get<double>();
    e.moment_scale = o.at("moment_scale").get<double>();
    const std::string status = o.at("status").get<std::string>();
    bool known = false;
    for (GenerationStatus s : {GenerationStatus::kConverged, GenerationStatus::kFeasible,
                               GenerationStatus::kInfeasible, GenerationStatus::kInvalidInput})
      if (status == GenerationStatusName(s)) {
        e.status = s;
        known = true;
      }
    if (!known) throw std::invalid_argument("unknown re-plan status " + status);
    e.handed_over = o.at("handed_over").get<bool>();
    e.time_limit_reached = o.at("time_limit_reached").get<bool>();
    e.tf = o.at("tf").get<double>();
    e.objective = o.at("objective").is_null() ? std::nan("") : o.at("objective").get<double>();
    e.reason = o.at("reason").get<std::string>();
    events.push_back(std::move(e));
  }
  return events;
}

}  // namespace

std::string FaultCountsJson(const FaultCounts& counts) { return FaultCountsObject(counts).dump(); }

std::string RequirementsJson(const RequirementsResult& r) { return RequirementsObject(r).dump(); }

std::string ReplanEventsJson(const std::vector<ReplanEvent>& replans) {
  return ReplanEventsArray(replans).dump();
}

std::string AbortJson(const AbortRecord& a) {
  return nlohmann::json{{"t", a.t},
                        {"reason", a.reason},
                        {"safe", a.safe},
                        {"safe_t", a.safe_t},
                        {"failure", a.failure}}
      .dump();
}

std::string ArrivalPredictionJson(const ArrivalPrediction& p) {
  nlohmann::json j = RequirementsObject(p.requirements);
  j["state"] = std::vector<double>(p.at_tf.data(), p.at_tf.data() + kStateSize);
  j["steps"] = p.steps;
  j["seconds"] = p.seconds;
  return j.dump();
}

void WriteRunRecord(const std::string& path, const RunRecord& r, const std::string& fingerprint) {
  nlohmann::json j = {{"fingerprint", fingerprint},
                      {"seed", r.seed},
                      {"tracked", r.tracked},
                      {"requirements", RequirementsObject(r.requirements)},
                      {"max_position_error", r.max_position_error},
                      {"final_position_error", r.final_position_error},
                      {"over_budget_steps", r.over_budget_steps},
                      {"fallback_steps", r.fallback_steps},
                      {"not_converged_steps", r.not_converged_steps},
                      {"softened_steps", r.softened_steps},
                      {"solve_ms", r.solve_ms},
                      {"rows", r.rows},
                      {"outcome", RunOutcomeName(r.outcome)},
                      {"max_wind_error", r.max_wind_error},
                      {"final_wind_error", r.final_wind_error},
                      {"replans", r.replans},
                      {"replans_handed_over", r.replans_handed_over},
                      {"replans_late", r.replans_late},
                      {"replan_ms", r.replan_ms},
                      {"replan_events", ReplanEventsArray(r.replan_events)},
                      {"abort_t", r.abort_t},
                      {"abort_reason", r.abort_reason},
                      {"model_mismatch_t", r.model_mismatch_t},
                      {"faults", FaultCountsObject(r.faults)}};
  if (r.predicted_arrival_t >= 0.0) {
    j["predicted_arrival"] = RequirementsObject(r.predicted_arrival);
    j["predicted_arrival"]["t"] = r.predicted_arrival_t;
    j["predicted_arrival"]["late_decision"] = r.late_decision;
  }
  WriteTextFileAtomically(path, j.dump() + "\n");
}

std::optional<RunRecord> ReadRunRecord(const std::string& path, const std::string& fingerprint,
                                       const std::string& csv_path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("fingerprint").get<std::string>() != fingerprint) return std::nullopt;
    RunRecord r;
    r.seed = internal::JsonInteger<std::uint64_t>(j, "seed");
    r.tracked = j.at("tracked").get<bool>();
    r.requirements = RequirementsOf(j.at("requirements"));
    r.max_position_error = j.at("max_position_error").get<double>();
    r.final_position_error = j.at("final_position_error").get<double>();
    r.over_budget_steps = internal::JsonInteger<int>(j, "over_budget_steps");
    r.fallback_steps = internal::JsonInteger<int>(j, "fallback_steps");
    r.not_converged_steps = internal::JsonInteger<int>(j, "not_converged_steps");
    r.softened_steps = internal::JsonInteger<int>(j, "softened_steps");
    r.solve_ms = j.at("solve_ms").get<std::vector<double>>();
    // Records written before the closed loop had outcomes: the outcome from the requirements.
    r.rows = internal::JsonIntegerOr<int>(j, "rows", static_cast<int>(r.solve_ms.size()) + 1);
    const std::string outcome =
        j.value("outcome", std::string(r.tracked && r.requirements.met ? "landed" : "missed"));
    if (outcome == "landed") {
      r.outcome = RunOutcome::kLanded;
    } else if (outcome == "aborted") {
      r.outcome = RunOutcome::kAborted;
    } else if (outcome == "missed") {
      r.outcome = RunOutcome::kMissed;
    } else {
      return std::nullopt;
    }
    r.max_wind_error = j.value("max_wind_error", 0.0);
    r.final_wind_error = j.value("final_wind_error", 0.0);
    r.replans = internal::JsonIntegerOr<int>(j, "replans", 0);
    r.replans_handed_over = internal::JsonIntegerOr<int>(j, "replans_handed_over", 0);
    r.replans_late = internal::JsonIntegerOr<int>(j, "replans_late", 0);
    r.replan_ms = j.value("replan_ms", std::vector<double>());
    // Records written before the events were kept have none.
    if (j.contains("replan_events")) r.replan_events = ReplanEventsOf(j.at("replan_events"));
    r.abort_t = j.value("abort_t", -1.0);
    r.abort_reason = j.value("abort_reason", std::string());
    r.model_mismatch_t = j.value("model_mismatch_t", -1.0);
    // Records written before the prediction was kept have none.
    if (j.contains("predicted_arrival")) {
      r.predicted_arrival = RequirementsOf(j.at("predicted_arrival"));
      r.predicted_arrival_t = j.at("predicted_arrival").at("t").get<double>();
      r.late_decision = j.at("predicted_arrival").value("late_decision", false);
    }
    if (j.contains("faults")) r.faults = FaultCountsOf(j.at("faults"));
    if (!csv_path.empty()) {
      // The run's CSV: a header and one row per step, the last line ended (not cut short).
      std::ifstream csv(csv_path, std::ios::binary);
      if (!csv) return std::nullopt;
      std::stringstream text;
      text << csv.rdbuf();
      const std::string& s = text.str();
      if (s.empty() || s.back() != '\n') return std::nullopt;
      size_t rows = 0;
      std::string line;
      while (std::getline(text, line))
        if (!line.empty()) ++rows;
      if (rows != static_cast<size_t>(r.rows) + 1) return std::nullopt;
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void CheckReferenceFitsScenario(const std::string& path, const Trajectory& r, const Scenario& s) {
  std::ostringstream os;
  if (std::abs(r.dt - s.dt) > 1e-9) {
    os << path << ": time step " << r.dt << " s does not match the scenario's dt " << s.dt << " s";
  } else if (r.NumArcs() < s.TotalArcs()) {
    os << path << ": " << r.NumArcs() * r.dt
       << " s long, the scenario needs t_f + T_p = " << s.tf + s.Tp << " s";
  } else if (std::abs(r.states(0, kX) - s.x0) > 1e-6 || std::abs(r.states(0, kZ) - s.z0) > 1e-6) {
    os << path << ": starts at (" << r.states(0, kX) << ", " << r.states(0, kZ)
       << "), the scenario at (" << s.x0 << ", " << s.z0 << ")";
  } else {
    return;
  }
  throw InputError(os.str());
}

}  // namespace perchland
