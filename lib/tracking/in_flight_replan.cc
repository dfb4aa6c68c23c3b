#include "perchland/tracking/in_flight_replan.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "perchland/internal/option_checks.h"

namespace perchland {

ReplanOptions InFlightReplanOptions::DefaultReplanOptions() {
  ReplanOptions r;
  r.generation.threads = 1;  // the Monte Carlo runs one run per core
  r.generation.log_progress = false;
  r.generation.max_seconds = 1.5;
  return r;
}

bool InFlightReplanOptions::Validate(std::string* error) const {
  std::string generation_error;
  const bool generation_ok = replan.generation.Validate(&generation_error);
  bool times_ok = true;
  for (double t : times) times_ok = times_ok && std::isfinite(t) && t >= 0.0;
  return internal::OptionChecks("InFlightReplanOptions")
      .Above("wind_threshold", wind_threshold, 0.0)
      .That(std::isfinite(wind_persistence) && wind_persistence >= 0.0, "wind_persistence",
            "must be finite and >= 0")
      .That(vertical_wind_threshold >= 0.0, "vertical_wind_threshold",
            "must be >= 0 (+inf allowed)")
      .Above("max_wind_step", max_wind_step, 0.0, true)
      .Above("model_threshold", model_threshold, 0.0)
      .That(std::isfinite(model_earliest_time) && model_earliest_time >= 0.0, "model_earliest_time",
            "must be finite and >= 0")
      .That(times_ok, "times", "must be finite and >= 0")
      .That(std::isfinite(earliest_time) && earliest_time >= 0.0, "earliest_time",
            "must be finite and >= 0")
      .That(std::isfinite(min_interval) && min_interval >= 0.0, "min_interval",
            "must be finite and >= 0")
      .That(std::isfinite(latest_before_tf) && latest_before_tf >= 0.0, "latest_before_tf",
            "must be finite and >= 0")
      .AtLeast("handover_steps", handover_steps, 1)
      .That(
          !arrival_range || (std::isfinite(arrival_range->lo) && std::isfinite(arrival_range->hi) &&
                             arrival_range->lo <= arrival_range->hi),
          "arrival_range", "must be finite with lo <= hi")
      .That(std::isfinite(replan.recovery_time) && replan.recovery_time >= 0.0,
            "replan.recovery_time", "must be finite and >= 0")
      .Nested(generation_ok, "InFlightReplanOptions::replan.generation: " + generation_error)
      .Done(error);
}

InFlightReplanner::InFlightReplanner(const AircraftParams& model, const Scenario& scenario,
                                     const Trajectory& reference,
                                     const InFlightReplanOptions& options)
    : plan_model_(model),
      options_(options),
      dt_(scenario.dt),
      plan_scenario_(scenario),
      plan_wind_(scenario.SteadyWind()) {
  plan_.status = GenerationStatus::kConverged;
  plan_.trajectory = reference;
  // The plan's t_f: the scenario's (a reference generated for it, or one read from a file).
  plan_.trajectory.tf_index = scenario.ArcsToTf();
  if (options.reference_multipliers) plan_.multipliers = *options.reference_multipliers;
  plan_scenario_.tf_range = options.arrival_range;
}

InFlightReplanner::~InFlightReplanner() = default;

bool InFlightReplanner::WindPast(const Wind& wind) const {
  const Wind w = ReplanWind(wind);
  return std::hypot(w.us - plan_wind_.us, w.ws - plan_wind_.ws) > options_.wind_threshold;
}

void InFlightReplanner::ObserveWind(int k, const Wind& wind) {
  if (!WindPast(wind)) {
    wind_past_since_.reset();
  } else if (!wind_past_since_) {
    wind_past_since_ = k;
  }
}

std::string InFlightReplanner::Due(int k, const Wind& wind, const AircraftParams& model) const {
  if (!options_.enabled || pending_ || k * dt_ < options_.earliest_time - 1e-9) return "";
  if ((final_step() - k) * dt_ < options_.latest_before_tf - 1e-9) return "";
  if (last_start_ && (k - *last_start_) * dt_ < options_.min_interval - 1e-9) return "";
  const bool persisted =
      options_.wind_persistence <= 0.0 ||
      (wind_past_since_ && (k - *wind_past_since_) * dt_ >= options_.wind_persistence - 1e-9);
  if (WindPast(wind) && persisted) return "wind";
  if (k * dt_ >= options_.model_earliest_time - 1e-9 &&
      ScaleChange(model, plan_model_) > options_.model_threshold)
    return "model";
  const double t = k * dt_;
  for (double time : options_.times) {
    if (t + 1e-9 < time) continue;
    bool done = false;
    for (double d : times_done_) done = done || d == time;
    if (!done) return "time";
  }
  return "";
}

void InFlightReplanner::Start(int k, const State& predicted, const Input& input, const Wind& wind,
                              const AircraftParams& model, const std::string& trigger) {
  Pending p;
  p.start_step = k;
  p.handover_step = k + options_.handover_steps;
  p.event.t = k * dt_;
  p.event.trigger = trigger;
  p.event.wind = StepWind(wind);
  p.event.lift_scale = model.lift_scale;
  p.event.drag_scale = model.drag_scale;
  p.event.moment_scale = model.moment_scale;
  p.model = model;
  ReplanStart start;
  start.now = (p.handover_step - plan_first_step_) * dt_;
  start.state = predicted;
  start.input = input;
  start.wind = p.event.wind;
  p.scenario = ReplanScenario(plan_scenario_, plan_.trajectory.tf_index, start,
                              options_.replan.arrival_per_wind);
  auto solve = [model, scenario = plan_scenario_, start, previous = plan_,
                options = options_.replan]() {
    return Replan(model, scenario, start, previous, options);
  };
  if (options_.threaded) {
    p.future = std::async(std::launch::async, solve);
  } else {
    p.result = solve();
  }
  for (double time : options_.times)
    if (time <= p.event.t + 1e-9) times_done_.push_back(time);
  last_start_ = k;
  pending_ = std::move(p);
}

Wind InFlightReplanner::ReplanWind(const Wind& estimate) const {
  const bool vertical = std::abs(estimate.ws - plan_wind_.ws) > options_.vertical_wind_threshold;
  return Wind{estimate.us, vertical ? estimate.ws : plan_wind_.ws, 0.0, 0.0};
}

Wind InFlightReplanner::StepWind(const Wind& estimate) const {
  Wind w = ReplanWind(estimate);
  const double step = options_.max_wind_step;
  w.us = std::clamp(w.us, plan_wind_.us - step, plan_wind_.us + step);
  w.ws = std::clamp(w.ws, plan_wind_.ws - step, plan_wind_.ws + step);
  return w;
}

bool InFlightReplanner::Ready(int k) const {
  if (!pending_ || k < pending_->handover_step) return false;
  return pending_->result ||
         pending_->future.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

std::optional<ReplanEvent> InFlightReplanner::Poll(int k, bool lost) {
  if (!pending_ || k < pending_->handover_step) return std::nullopt;
  Pending& p = *pending_;
  if (!p.result) {
    if (p.future.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return std::nullopt;
    p.result = p.future.get();
  }
  const GenerationResult& r = *p.result;
  ReplanEvent e = p.event;
  e.handover_t = k * dt_;
  e.seconds = r.solve_seconds;
  e.late = r.time_limit_reached || r.solve_seconds > options_.handover_steps * dt_;
  e.status = r.status;
  e.objective = r.objective;
  e.time_limit_reached = r.time_limit_reached;
  if (lost) {
    e.reason = "fault injected: the re-plan's result was lost";
  } else if (r.Feasible()) {
    e.handed_over = true;
    plan_ = r;
    plan_first_step_ = p.handover_step;
    plan_scenario_ = p.scenario;
    plan_wind_ = e.wind;
    plan_model_ = p.model;
    e.tf = final_step() * dt_;
  } else {
    e.reason = r.reason.empty() ? GenerationStatusName(r.status) : r.reason;
  }
  pending_.reset();
  return e;
}

}  // namespace perchland
