#include "perchland/io/summary_json.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"

namespace perchland {
namespace {
constexpr double kRadToDeg = 180.0 / M_PI;
// JSON has no infinity or NaN: such values are written as null.
nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
}  // namespace

std::string ArrivalTimeJson(const ArrivalTimeReport& a) {
  nlohmann::json samples = nlohmann::json::array();
  for (const ArrivalTimeSample& x : a.samples)
    samples.push_back({{"tf", x.tf},
                       {"from_guess", x.from_guess},
                       {"certified", x.certified},
                       {"found_by", GenerationStageName(x.found_by)},
                       {"status", GenerationStatusName(x.status)},
                       {"objective", Num(x.objective)},
                       {"infeasibility", Num(x.infeasibility)},
                       {"seconds", x.seconds}});
  return nlohmann::json{{"range", {Num(a.range.lo), Num(a.range.hi)}},
                        {"tf", a.tf},
                        {"tf_start", a.tf_start},
                        {"infeasible_over_range", a.infeasible_over_range},
                        {"time_limit_reached", a.time_limit_reached},
                        {"samples", samples}}
      .dump();
}

namespace {

nlohmann::json PhasesObject(const LandingPhases& p) {
  return {{"critical_alpha_deg", p.critical_alpha * kRadToDeg},
          {"stall_entry_s", p.stall_entry_time},
          {"deep_stall_start_s", p.deep_stall_start},
          {"deep_stall_end_s", p.deep_stall_end},
          {"deep_stall_alpha_deg", p.deep_stall_alpha * kRadToDeg},
          {"deep_stall_airspeed", p.deep_stall_airspeed},
          {"stall_exit_s", p.stall_exit_time}};
}

nlohmann::json StagesArray(const std::vector<StageReport>& stages) {
  nlohmann::json a = nlohmann::json::array();
  for (const StageReport& st : stages)
    a.push_back({{"name", GenerationStageName(st.stage)},
                 {"converged", st.converged},
                 {"message", st.message},
                 {"iterations", st.iterations},
                 {"exact_hessian_iterations", st.exact_iterations},
                 {"inertia_corrections", st.inertia_corrections},
                 {"seconds", st.seconds},
                 {"objective", Num(st.objective)},
                 {"max_defect", Num(st.max_defect)},
                 {"max_violation", Num(st.max_violation)},
                 {"thrust_weight_factor", st.thrust_weight_factor}});
  return a;
}

nlohmann::json VerificationObject(const VerificationReport& v) {
  return {{"max_defect", Num(v.max_defect)},
          {"max_violation", Num(v.max_violation)},
          {"worst_constraint", v.worst_constraint},
          {"max_reintegration_error", Num(v.max_reintegration_error)},
          {"max_window_reintegration_error", Num(v.max_window_reintegration_error)},
          {"rk4_vs_10_substeps", Num(v.fine_integration_gap)}};
}

}  // namespace

std::string PhasesJson(const LandingPhases& phases) { return PhasesObject(phases).dump(); }
std::string StagesJson(const std::vector<StageReport>& stages) {
  return StagesArray(stages).dump();
}
std::string VerificationJson(const VerificationReport& verification) {
  return VerificationObject(verification).dump();
}

std::string GenerationSummaryJson(const GenerationResult& r, const Scenario& s) {
  nlohmann::json j;
  j["status"] = GenerationStatusName(r.status);
  j["reason"] = r.reason;
  j["time_limit_reached"] = r.time_limit_reached;
  j["objective"] = Num(r.objective);
  j.update(VerificationObject(r.verification));
  j["kkt_error"] = Num(r.kkt_error);
  j["lagrangian_gradient_inf_norm"] = Num(r.stationarity);
  j["solve_seconds"] = r.solve_seconds;
  const StageReport totals = r.Totals();
  j["iterations"] = {{"total", totals.iterations},
                     {"gauss_newton", totals.iterations - totals.exact_iterations},
                     {"exact_hessian", totals.exact_iterations},
                     {"inertia_corrections", totals.inertia_corrections}};
  j["stages"] = StagesArray(r.stages);
  j["found_by"] = GenerationStageName(r.found_by);
  if (r.arrival_time) j["arrival_time"] = nlohmann::json::parse(ArrivalTimeJson(*r.arrival_time));
  j["phases"] = PhasesObject(r.phases);
  j["trim"] = {{"airspeed", s.airspeed0},
               {"alpha_deg", r.trim.alpha * kRadToDeg},
               {"delta_e_deg", r.trim.delta_e * kRadToDeg},
               {"delta_t", r.trim.delta_t}};
  auto iv = [](const Interval& i) { return nlohmann::json::array({Num(i.lo), Num(i.hi)}); };
  // With a free t_f the landing's (the scenario's tf is where the search started).
  const double tf = r.arrival_time && r.arrival_time->tf > 0 ? r.arrival_time->tf : s.tf;
  j["scenario"] = {{"name", s.name}, {"x0", s.x0}, {"z0", s.z0},           {"tf", tf},
                   {"Tp", s.Tp},     {"dt", s.dt}, {"wind_us", s.wind_us}, {"wind_ws", s.wind_ws}};
  if (s.tf_range) j["scenario"]["tf_range"] = iv(*s.tf_range);
  const StateConstraintSet& f = s.generation.at_tf;
  j["terminal_set"] = {{"x", iv(f.x)},
                       {"z", iv(f.z)},
                       {"Va", iv(f.airspeed)},
                       {"alpha_rad", iv(f.alpha)},
                       {"theta_rad", iv(f.theta)}};
  const Trajectory& t = r.trajectory;
  if (t.states.rows() > t.tf_index && t.tf_index > 0) {
    const Wind wind = s.SteadyWind();
    const State xf = t.StateAt(t.tf_index);
    const AirData<double> air = ComputeAirData(xf, wind);
    j["at_tf"] = {{"x", xf[kX]},
                  {"z", xf[kZ]},
                  {"Va", air.Va},
                  {"alpha_deg", air.alpha * kRadToDeg},
                  {"theta_deg", xf[kTheta] * kRadToDeg}};
  }
  return j.dump(2) + "\n";
}

}  // namespace perchland
