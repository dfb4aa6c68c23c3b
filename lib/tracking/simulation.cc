#include "perchland/tracking/simulation.h"

#include <glog/logging.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "perchland/internal/option_checks.h"
#include "perchland/internal/parallel_for.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/gusts.h"
#include "perchland/tracking/sensors.h"

namespace perchland {

bool SimulationOptions::Validate(std::string* error) const {
  std::string nmpc_error;
  const bool nmpc_ok = nmpc.Validate(&nmpc_error);  // before its message is read
  std::string estimator_error, replanning_error, abort_error;
  const bool estimator_ok = estimator.Validate(&estimator_error);
  const bool replanning_ok = replanning.Validate(&replanning_error);
  const bool abort_ok = abort.Validate(&abort_error);
  std::string faults_error;
  const bool faults_ok = faults.Validate(&faults_error);
  return internal::OptionChecks("SimulationOptions")
      .Nested(faults_ok, "SimulationOptions::faults: " + faults_error)
      .AtLeast("substeps", substeps, 1)
      .Nested(estimator_ok, "SimulationOptions::estimator: " + estimator_error)
      .Nested(replanning_ok, "SimulationOptions::replanning: " + replanning_error)
      .Nested(abort_ok, "SimulationOptions::abort: " + abort_error)
      .Above("envelope_position_error", envelope_position_error, 0.0)
      .Nested(nmpc_ok, "SimulationOptions::nmpc: " + nmpc_error)
      .Done(error);
}

bool MonteCarloOptions::Validate(std::string* error) const {
  std::string simulation_error;
  const bool simulation_ok = simulation.Validate(&simulation_error);
  return internal::OptionChecks("MonteCarloOptions")
      .AtLeast("runs", runs, 1)
      .AtLeast("threads", threads, 0)
      .That(done.empty() || static_cast<int>(done.size()) == runs, "done",
            "must be empty or hold one entry per run")
      .AtLeast("shard_count", shard_count, 1)
      .That(shard_count <= runs, "shard_count", "must not exceed runs")
      .That(shard_index >= 0 && shard_index < shard_count, "shard_index",
            "must be in [0, shard_count)")
      .Nested(simulation_ok, "MonteCarloOptions::simulation: " + simulation_error)
      .Done(error);
}

State PlantStep(const AircraftParams& aircraft, const State& x, const Input& u, const Wind& air,
                double dt, int substeps) {
  CHECK_GT(substeps, 0);
  State next = x;
  for (int j = 0; j < substeps; ++j) next = Rk4Step(aircraft, next, u, air, dt / substeps);
  return next;
}

RequirementsResult CheckRequirements(const Scenario& s, const State& xf, const Wind& wind) {
  RequirementsResult r;
  r.x = xf[kX];
  r.z = xf[kZ];
  r.airspeed = ComputeAirData(xf, wind).Va;
  r.xdot = std::cos(xf[kTheta]) * xf[kU] + std::sin(xf[kTheta]) * xf[kW];
  r.airspeed_ok = r.airspeed <= s.success.airspeed_fraction * s.airspeed0;
  r.height_ok = s.success.z.Contains(r.z);
  r.position_ok = std::abs(r.x) <= std::abs(r.xdot) * s.dt;
  std::vector<std::string> failed;
  if (!r.airspeed_ok) failed.push_back("Va(t_f) above c1 Va_r");
  if (!r.height_ok) failed.push_back("z(t_f) outside the net");
  if (!r.position_ok) failed.push_back("|x(t_f)| above xdot(t_f) dt");
  for (size_t i = 0; i < failed.size(); ++i) r.failed += (i ? "; " : "") + failed[i];
  r.met = failed.empty();
  return r;
}

namespace {

// The actuators between the commands and the plant: a delay of whole steps, then a
// first-order lag whose mean over the step is applied (held) and whose state is advanced
// exactly. The default passes the command through untouched.
class Actuators {
 public:
  Actuators(const ActuatorSpec& spec, double dt, const Input& initial)
      : spec_(spec), pending_(initial), state_(initial) {
    if (spec.time_constant > 0.0) {
      decay_ = std::exp(-dt / spec.time_constant);
      mean_ = spec.time_constant / dt * (1.0 - decay_);
    }
  }
  Input Apply(const Input& command) {
    Input c = command;
    if (spec_.delay_steps > 0) std::swap(c, pending_);
    if (spec_.time_constant <= 0.0) return c;
    const Input applied = c + mean_ * (state_ - c);
    state_ = c + decay_ * (state_ - c);
    return applied;
  }

 private:
  ActuatorSpec spec_;
  Input pending_, state_;
  double decay_ = 0.0, mean_ = 0.0;
};

// The state a measurement implies alone: the body velocity from the GNSS velocity and pitch.
State StateFromMeasurement(const Measurement& y) {
  const double s = std::sin(y[kMeasTheta]), c = std::cos(y[kMeasTheta]);
  State x;
  x << y[kMeasX], y[kMeasZ], c * y[kMeasVx] - s * y[kMeasVz], s * y[kMeasVx] + c * y[kMeasVz],
      y[kMeasTheta], y[kMeasOmegaY];
  return x;
}

// A measurement's fault at one step (FaultInjection).
enum class MeasurementFault { kNone, kMissing, kNan, kStale };

// What the controller knows at each step: the state and steady wind it hands the NMPC, from
// the plant's state (the paper's loop) or from the sensors through the estimator.
class ControllerView {
 public:
  ControllerView(const AircraftParams& model, const Scenario& s, const SimulationOptions& o)
      : model_(model),
        dt_(s.dt),
        estimate_state_(o.estimate_state),
        estimator_options_(o.estimator),
        planned_(s.SteadyWind()),
        delay_(s.plant.sensors.delay_steps),
        exact_(!o.estimate_state && s.plant.sensors.noise.position == 0.0 &&
               s.plant.sensors.noise.velocity == 0.0 && s.plant.sensors.noise.theta == 0.0 &&
               s.plant.sensors.noise.omega_y == 0.0),
        sensors_(s.plant.sensors.noise, o.seed) {}

  // Step k: the plant at `x` in the air `air` (held over the last step); `last_command`
  // the command sent over the last step (ignored at k = 0). `fault`: the measurement of this
  // step does not arrive, arrives with a NaN or arrives stale (FaultInjection; not at k = 0).
  void Observe(int k, const State& x, const Wind& air, const Input& last_command,
               MeasurementFault fault = MeasurementFault::kNone) {
    Measurement y = exact_ ? Measurement::Zero().eval() : sensors_.Sample(x, air);
    State x_seen = exact_ ? x : StateFromMeasurement(y);
    if (k > 0 && fault == MeasurementFault::kStale) {
      y = last_received_y_;
      x_seen = last_received_x_;
    }
    if (k > 0 && fault == MeasurementFault::kNan) {
      y[k % kMeasurementSize] = std::numeric_limits<double>::quiet_NaN();
      x_seen[k % kStateSize] = std::numeric_limits<double>::quiet_NaN();
    }
    // A measurement that is the last one received again is stale (what a real sensor bus's
    // time stamps tell): not used, as one that did not arrive.
    const bool stale = k > 0 && y == last_received_y_ && x_seen == last_received_x_;
    if ((k > 0 && fault == MeasurementFault::kMissing) || stale) {
      y.setConstant(std::numeric_limits<double>::quiet_NaN());
      x_seen.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    if (y.allFinite() && x_seen.allFinite()) {
      last_received_y_ = y;
      last_received_x_ = x_seen;
    }
    const State delayed_x = (delay_ > 0 && k > 0) ? previous_x_ : x_seen;
    const Measurement delayed_y = (delay_ > 0 && k > 0) ? previous_y_ : y;
    previous_x_ = x_seen;
    previous_y_ = y;
    if (!estimate_state_) {
      // A measurement that did not arrive or is not finite is never used: the state is the
      // model's prediction from the last one through the command flown since.
      state_ = delayed_x.allFinite() || k == 0
                   ? delayed_x
                   : Rk4Step<double>(model_, state_, last_command, planned_, dt_);
      wind_ = planned_;
      return;
    }
    // With a delay the filter stands at the measurement's time, one step back, and the
    // state handed on is its prediction through the last command.
    if (!estimator_) {
      estimator_.emplace(model_, dt_, estimator_options_, delayed_y, planned_);
    } else if (delay_ == 0) {
      estimator_->Predict(last_command);
      estimator_->Update(y);
    } else if (k >= 2) {  // at k = 1 the measurement received is the first one, used already
      estimator_->Predict(command_before_last_);
      estimator_->Update(delayed_y);
    }
    state_ = estimator_->state();
    wind_ = estimator_->wind();
    estimated_model_ = estimator_->model();
    if (delay_ > 0 && k > 0)
      state_ = Rk4Step<double>(estimated_model_, state_, last_command, wind_, dt_);
    command_before_last_ = last_command;
  }
  const State& state() const { return state_; }
  const Wind& wind() const { return wind_; }
  // The estimator's standard deviations of the steady wind (u_s, w_s) [m/s]; 0 without it.
  Eigen::Vector2d wind_std() const {
    if (!estimator_) return Eigen::Vector2d::Zero();
    const EstimateCovariance& p = estimator_->covariance();
    return Eigen::Vector2d(std::sqrt(p(kEstWindUs, kEstWindUs)),
                           std::sqrt(p(kEstWindWs, kEstWindWs)));
  }
  // Wind changes the estimator has detected so far (0 without it).
  int wind_changes() const { return estimator_ ? estimator_->wind_changes_detected() : 0; }
  // The model to predict with: the estimator's (its scale factors), else the model.
  const AircraftParams& model() const { return estimator_ ? estimated_model_ : model_; }
  // When the estimator's model monitor judged the model off [s]; -1 while it has not.
  double model_mismatch_time() const {
    return estimator_ ? estimator_->model_mismatch_time() : -1.0;
  }
  // The monitor's filter once it has judged the model off while the estimate handed out is
  // still the default filter's (EstimatorOptions::model_monitor_switch false); else nullptr.
  const StateWindEstimator* mismatched_monitor() const {
    if (!estimator_ || estimator_->model_switched() || estimator_->model_mismatch_time() < 0.0)
      return nullptr;
    return estimator_->model_monitor();
  }

 private:
  AircraftParams model_;
  double dt_;
  bool estimate_state_;
  EstimatorOptions estimator_options_;
  Wind planned_;
  int delay_;
  bool exact_;  // the plant's state as it is (no noise, no estimator)
  Sensors sensors_;
  std::optional<StateWindEstimator> estimator_;
  AircraftParams estimated_model_;
  State state_ = State::Zero(), previous_x_ = State::Zero(), last_received_x_ = State::Zero();
  Measurement previous_y_ = Measurement::Zero(), last_received_y_ = Measurement::Zero();
  Wind wind_;
  Input command_before_last_ = Input::Zero();
};

}  // namespace

namespace {

// One run of the closed loop: the plant, its sensors and actuators, and the controller (the
// view of the state and wind, the NMPC, the re-planner and the abort).
class ClosedLoop {
 public:
  ClosedLoop(const AircraftParams& aircraft, const Scenario& s, const Trajectory& reference,
             const SimulationOptions& o)
      : s_(s),
        o_(o),
        tracker_(aircraft, s, reference, o.nmpc),
        gust_(s.gusts, s.dt, o.seed),
        plant_(PlantAircraft(aircraft, s.plant.mismatch)),
        planned_(s.SteadyWind()),
        view_(aircraft, s, o),
        actuators_(s.plant.actuator, s.dt, reference.InputAt(0)),
        replanner_(aircraft, s, reference, o.replanning),
        reference_(reference),
        x_(reference.StateAt(0)),
        command_(reference.InputAt(0)),
        faults_(o.faults, o.seed) {
    log_.seed = o.seed;
    log_.tracked = true;
  }

  SimulationLog Run() {
    for (int k = 0;; ++k) {
      SimulationStep st;
      if (!Observe(k, &st)) break;
      if (aborting_) {
        if (!GoAroundStep(k, &st)) break;
        continue;
      }
      const int final_step = replanner_.final_step();
      if (k < final_step) HandOver(k);
      if (k < final_step && ShouldAbort(k, st)) {
        GoAroundStep(k, &st);
        continue;
      }
      if (k < final_step) {
        Control(k, &st);
      } else {
        st.input = log_.steps.back().input;
        st.applied_input = log_.steps.back().applied_input;
      }
      const Wind air = AirOver(st);
      log_.steps.push_back(st);
      if (k == final_step) {
        log_.final_position_error = position_error_;
        log_.requirements = CheckRequirements(s_, x_, air);
        log_.outcome = log_.requirements.met ? RunOutcome::kLanded : RunOutcome::kMissed;
        break;
      }
      x_ = PlantStep(plant_, x_, st.applied_input, air, s_.dt, o_.substeps);
    }
    if (!log_.tracked) {
      log_.requirements = RequirementsResult();
      log_.requirements.failed = "not tracked: " + log_.reason;
      log_.outcome = RunOutcome::kMissed;
    }
    return std::move(log_);
  }

 private:
  // The step's time, the plant's wind and state, the reference, the controller's view; false
  // when the run stops here (left the envelope or diverged).
  bool Observe(int k, SimulationStep* st) {
    st->t = k * s_.dt;
    st->state = x_;
    st->true_wind = s_.plant.SteadyWindAt(planned_, st->t);
    const Trajectory& plan = replanner_.plan();
    const int node = k - replanner_.plan_first_step();
    st->reference_state = plan.StateAt(std::clamp(node, 0, plan.NumArcs()));
    st->reference_input = plan.InputAt(std::clamp(node, 0, plan.NumArcs() - 1));
    position_error_ =
        std::hypot(x_[kX] - st->reference_state[kX], x_[kZ] - st->reference_state[kZ]);
    if (!aborting_) log_.max_position_error = std::max(log_.max_position_error, position_error_);
    const bool lost = !aborting_ && position_error_ > o_.envelope_position_error;
    if (!x_.allFinite() || lost) {
      log_.tracked = false;
      std::ostringstream os;
      os << (x_.allFinite() ? "left the envelope" : "diverged") << " at t = " << st->t
         << " s (position error " << position_error_ << " m)";
      log_.reason = os.str();
      if (aborting_) log_.abort->failure = log_.reason;
      log_.steps.push_back(*st);
      return false;
    }
    // The air over the last step (its gust), which the air data saw.
    const auto start = std::chrono::steady_clock::now();
    view_.Observe(k, x_, Wind{st->true_wind.us, st->true_wind.ws, g_[0], g_[1]}, command_,
                  MeasurementFaultAt(k));
    observe_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    st->estimate = view_.state();
    st->wind_estimate = view_.wind();
    st->wind_us_std = view_.wind_std()[0];
    st->wind_ws_std = view_.wind_std()[1];
    st->wind_changes = view_.wind_changes();
    st->lift_scale_estimate = view_.model().lift_scale;
    st->drag_scale_estimate = view_.model().drag_scale;
    st->moment_scale_estimate = view_.model().moment_scale;
    log_.model_mismatch_t = view_.model_mismatch_time();
    const double wind_error = std::hypot(st->wind_estimate.us - st->true_wind.us,
                                         st->wind_estimate.ws - st->true_wind.ws);
    log_.max_wind_error = std::max(log_.max_wind_error, wind_error);
    log_.final_wind_error = wind_error;
    return true;
  }

  // The measurement fault injected at step k (none at k = 0), counted.
  MeasurementFault MeasurementFaultAt(int k) {
    // Every kind draws at every step, so that each kind's faults do not move with the others'.
    const bool missing = faults_.Strikes(FaultKind::kMeasurementMissing);
    const bool nan = faults_.Strikes(FaultKind::kMeasurementNan);
    const bool stale = faults_.Strikes(FaultKind::kMeasurementStale);
    if (k == 0) return MeasurementFault::kNone;
    FaultCounts& n = log_.faults;
    if (missing) return ++n.measurements_missing, MeasurementFault::kMissing;
    if (nan) return ++n.measurements_nan, MeasurementFault::kNan;
    if (stale) return ++n.measurements_stale, MeasurementFault::kStale;
    return MeasurementFault::kNone;
  }

  // A re-plan that ends at step k: handed to the NMPC when it found a landing.
  void HandOver(int k) {
    // A lost result (a fault injected) is drawn once per re-plan that ends, before the
    // re-planner would adopt it.
    const bool lost = replanner_.Ready(k) && faults_.Strikes(FaultKind::kReplanFailure);
    log_.faults.replan_failures += lost;
    if (std::optional<ReplanEvent> e = replanner_.Poll(k, lost)) {
      if (e->handed_over) tracker_.SetReference(replanner_.plan(), replanner_.plan_first_step());
      last_replan_failed_ = !e->handed_over;
      log_.replans.push_back(*std::move(e));
    }
  }

  // The decision point's step; the late decision point's (-1: none).
  int DecisionStep() const {
    return replanner_.final_step() -
           static_cast<int>(std::lround(o_.abort.decision_before_tf / s_.dt));
  }
  int LateDecisionStep() const {
    const int late = replanner_.final_step() -
                     static_cast<int>(std::lround(o_.abort.late_decision_before_tf / s_.dt));
    return o_.abort.late_decision_before_tf > 0.0 && late > DecisionStep() &&
                   late < replanner_.final_step()
               ? late
               : -1;
  }

  // The NMPC step, starting a re-plan when the re-planner's triggers ask for one.
  void Control(int k, SimulationStep* st) {
    // A re-plan on its thread: the loop keeps the control rate in real time meanwhile (the
    // simulated plant runs faster than that), so that the re-plan's wall-clock time becomes
    // steps of flight.
    if (o_.replanning.threaded && replanner_.Busy())
      std::this_thread::sleep_until(busy_since_ +
                                    std::chrono::duration<double>((k - busy_step_) * s_.dt));
    if (o_.estimate_state) {
      tracker_.SetSteadyWind(view_.wind());
      tracker_.SetModel(view_.model());
    }
    // The input to fall back on: the plan of the step before, one step on (the reference's
    // at the first step).
    const InputMatrix& plan = tracker_.PredictedInputs();
    const Input fallback =
        k > 0 && plan.rows() > 1 ? Input(plan.row(1).transpose()) : st->reference_input;
    NmpcStepReport rep = tracker_.Step(k, view_.state());
    if (faults_.Strikes(FaultKind::kNmpcFailure)) {
      ++log_.faults.nmpc_failures;
      rep.input.setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    const bool late = faults_.Strikes(FaultKind::kLateStep);
    log_.faults.late_steps += late;
    command_ = SafeInput(late ? command_ : rep.input, fallback, st->reference_input);
    st->input = command_;
    st->solve_seconds = rep.solve_seconds + observe_seconds_;
    st->status = rep.status();
    log_.over_budget_steps += rep.over_budget;
    log_.fallback_steps += rep.fallback;
    log_.not_converged_steps += !rep.converged;
    log_.softened_steps += rep.softened;
    replanner_.ObserveWind(k, view_.wind());
    const std::string trigger = replanner_.Due(k, view_.wind(), view_.model());
    if (!trigger.empty()) {
      State start;
      Input input;
      PredictAtHandOver(k, &start, &input);
      replanner_.Start(k, start, input, view_.wind(), view_.model(), trigger);
      busy_since_ = std::chrono::steady_clock::now();
      busy_step_ = k;
    }
    if (o_.gusts) g_ = gust_.Next();
    st->applied_input = actuators_.Apply(command_);
  }

  // `u` when it is finite and inside U; else `fallback` (a plan's input, inside U to the
  // solver's tolerance: clamped into it), else `reference` (counted): the controller never
  // sends a non-finite or out-of-bounds input.
  Input SafeInput(const Input& u, const Input& fallback, const Input& reference) {
    auto clamped = [&](Input v) {
      v[kDeltaE] = std::clamp(v[kDeltaE], s_.delta_e.lo, s_.delta_e.hi);
      v[kDeltaT] = std::clamp(v[kDeltaT], s_.delta_t.lo, s_.delta_t.hi);
      return v;
    };
    if (u.allFinite() && clamped(u) == u) return u;
    if (fallback.allFinite()) {
      ++log_.faults.fallback_inputs;
      return clamped(fallback);
    }
    ++log_.faults.reference_inputs;
    return clamped(reference);
  }

  // The state expected at the hand-over step k + handover_steps and the input flown then:
  // the NMPC's prediction over its horizon, then the model in the estimated wind flying the
  // plan's inputs.
  void PredictAtHandOver(int k, State* x, Input* u) const {
    const int d = o_.replanning.handover_steps;
    const int h = std::min(d, s_.nmpc.horizon);
    const InputMatrix& predicted = tracker_.PredictedInputs();
    *x = tracker_.PredictedStates().row(h).transpose();
    const Trajectory& plan = replanner_.plan();
    auto plan_input = [&](int step) {
      return plan.InputAt(std::clamp(step - replanner_.plan_first_step(), 0, plan.NumArcs() - 1));
    };
    for (int j = h; j < d; ++j)
      *x = Rk4Step<double>(view_.model(), *x, plan_input(k + j), view_.wind(), s_.dt);
    *u = h < predicted.rows() && d == h ? Input(predicted.row(h).transpose()) : plan_input(k + d);
  }

  // An abort due at step k: a re-plan that found no landing, or the estimate far from the
  // plan, before the decision point.
  bool ShouldAbort(int k, const SimulationStep& st) {
    if (!o_.abort.enabled) return false;
    const int decision = AbortDecisionStep(k);
    if (k > decision) return false;
    if (k == decision) (late_decision_ ? late_decided_ : decided_) = true;
    std::ostringstream why;
    const double estimated_error = std::hypot(st.estimate[kX] - st.reference_state[kX],
                                              st.estimate[kZ] - st.reference_state[kZ]);
    const Wind& planned = replanner_.plan_wind();
    const Wind seen = replanner_.ReplanWind(view_.wind());  // as a re-plan would take it
    const double wind_off = std::hypot(seen.us - planned.us, seen.ws - planned.ws);
    // A re-plan stopped by its time limit is tried again until the decision point.
    const bool no_landing =
        last_replan_failed_ && (!log_.replans.back().time_limit_reached || k == decision);
    const bool plan_off =
        wind_off > o_.abort.wind_error ||
        ScaleChange(view_.model(), replanner_.plan_model()) > o_.abort.model_error;
    if (no_landing && plan_off) {
      why << "re-plan found no landing: " << log_.replans.back().reason;
    } else if (estimated_error > o_.abort.position_error) {
      why << "estimated position " << estimated_error << " m from the plan";
    } else if (k == decision && o_.abort.predict_arrival && ArrivalMisses(k)) {
      why << "predicted arrival: " << log_.predicted_arrival->requirements.failed;
    } else {
      return false;
    }
    aborting_ = true;
    log_.abort = AbortRecord{st.t, why.str(), false, 0.0, ""};
    abort_step_ = k;
    return true;
  }

  // The arrival predicted from step k (recorded in the log) misses the net, or arrives within
  // the abort's airspeed margin of the limit (recorded as a miss of the prediction).
  // With a model monitor that has judged the model off (and not switched the controller to its
  // own), the aircraft in the prediction is the monitor's: its model and wind, from its state
  // (with a sensor delay, the state at the measurement's time).
  bool PredictedMiss(int k) {
    if (const StateWindEstimator* monitor = view_.mismatched_monitor()) {
      log_.predicted_arrival =
          PredictArrival(view_.model(), view_.wind(), monitor->model(), monitor->wind(), s_,
                         reference_, replanner_.plan(), replanner_.plan_first_step(), o_.nmpc, k,
                         monitor->state(), replanner_.final_step());
    } else {
      log_.predicted_arrival = PredictArrival(view_.model(), s_, reference_, replanner_.plan(),
                                              replanner_.plan_first_step(), o_.nmpc, k,
                                              view_.state(), view_.wind(), replanner_.final_step());
    }
    RequirementsResult& r = log_.predicted_arrival->requirements;
    const double margin =
        view_.model_mismatch_time() >= 0.0
            ? std::max(o_.abort.arrival_airspeed_margin, o_.abort.mismatch_airspeed_margin)
            : o_.abort.arrival_airspeed_margin;
    const double limit = s_.success.airspeed_fraction * s_.airspeed0 - margin;
    const double h = o_.abort.arrival_height_margin;
    if (r.met && r.airspeed > limit) {
      r.met = false;
      r.failed = "Va(t_f) within the abort's margin of c1 Va_r";
    } else if (r.met && (r.z < s_.success.z.lo + h || r.z > s_.success.z.hi - h)) {
      r.met = false;
      r.failed = "z(t_f) within the abort's margin of the net's edge";
    }
    return !r.met;
  }

  // At step k, the last step an abort can be commanded at: the decision point, or the late one
  // once the go-around from it was predicted safe there. A re-plan handed over after the
  // decision point can move t_f, and with it that point, earlier than k before its prediction
  // was made (the robustness study's -1 m/s at 15 s, seed 46: t_f 24.4 -> 24.3 s at 22.4 s, no
  // prediction, a miss at 9.4 m/s): the decision not yet taken is then due at k.
  int AbortDecisionStep(int k) const {
    const int decision = late_decision_ ? LateDecisionStep() : DecisionStep();
    return (late_decision_ ? late_decided_ : decided_) ? decision : std::max(decision, k);
  }

  // At the decision point k (the late one once taken): whether the arrival predicted from k
  // misses and is to be aborted now. At the decision point the decision moves to the late one
  // when the go-around from there is predicted safe; a miss predicted at the decision point
  // then waits for the late point's prediction (AbortOptions::early_prediction_aborts: not).
  bool ArrivalMisses(int k) {
    const bool miss = PredictedMiss(k);
    if (late_decision_) return miss;  // the late decision point's prediction
    TakeLateDecision(k);
    return miss && (!late_decision_ || o_.abort.early_prediction_aborts);
  }

  // At the decision point k: whether the decision moves to the late decision point (the
  // go-around from the state predicted there predicted safe, on the aircraft and in the wind
  // the arrival was predicted on).
  void TakeLateDecision(int k) {
    const int late = LateDecisionStep();
    const ArrivalPrediction& p = *log_.predicted_arrival;
    if (late < 0 || late - k >= static_cast<int>(p.states.size())) return;
    const StateWindEstimator* monitor = view_.mismatched_monitor();
    const GoAroundPrediction g = PredictGoAround(
        monitor ? monitor->model() : view_.model(), s_, o_.abort.go_around, p.states[late - k],
        monitor ? monitor->wind() : view_.wind(), o_.abort.late_decision_margin);
    late_decision_ = g.safe;
    log_.late_decision = g.safe;
  }

  // One go-around step (the run's last when it is judged); false when the run ends.
  bool GoAroundStep(int k, SimulationStep* st) {
    command_ = GoAroundInput(s_, o_.abort.go_around, view_.state());
    st->input = command_;
    if (o_.gusts) g_ = gust_.Next();
    st->applied_input = actuators_.Apply(command_);
    const Wind air = AirOver(*st);
    log_.steps.push_back(*st);
    const State previous = x_;
    x_ = PlantStep(plant_, x_, st->applied_input, air, s_.dt, o_.substeps);
    std::string why;
    const GoAroundState g =
        JudgeGoAround(s_, o_.abort.go_around, previous, x_, (k + 1 - abort_step_) * s_.dt, &why);
    if (g == GoAroundState::kFlying) return true;
    AbortRecord& a = *log_.abort;
    a.safe = g == GoAroundState::kSafe;
    a.safe_t = (k + 1) * s_.dt;
    a.failure = why;
    log_.outcome = a.safe ? RunOutcome::kAborted : RunOutcome::kMissed;
    log_.requirements = RequirementsResult();
    log_.requirements.failed = "aborted at t = " + std::to_string(a.t) + " s: " + a.reason;
    SimulationStep last = *st;
    last.t = (k + 1) * s_.dt;
    last.state = x_;
    last.status.reset();
    log_.steps.push_back(last);
    return false;
  }

  // The air over the step (steady wind and the step's gust), recorded with its air data.
  Wind AirOver(SimulationStep& st) const {
    st.gust_u = g_[0];
    st.gust_w = g_[1];
    const Wind air{st.true_wind.us, st.true_wind.ws, g_[0], g_[1]};
    const AirData<double> ad = ComputeAirData(x_, air);
    st.airspeed = ad.Va;
    st.alpha = ad.alpha;
    return air;
  }

  const Scenario& s_;
  const SimulationOptions& o_;
  NmpcTracker tracker_;
  DrydenGust gust_;
  AircraftParams plant_;
  Wind planned_;
  ControllerView view_;
  Actuators actuators_;
  InFlightReplanner replanner_;
  const Trajectory& reference_;  // the run's first plan (the shadow NMPC is built on it)
  State x_;
  Input command_;
  Eigen::Vector2d g_ = Eigen::Vector2d::Zero();
  double position_error_ = 0.0;
  double observe_seconds_ = 0.0;                      // the step's estimation
  std::chrono::steady_clock::time_point busy_since_;  // a threaded re-plan's start
  int busy_step_ = 0;
  bool last_replan_failed_ = false;
  bool aborting_ = false;
  bool late_decision_ = false;  // the decision moved to the late decision point
  // The decision taken at the decision point, at the late one.
  bool decided_ = false, late_decided_ = false;
  int abort_step_ = 0;
  FaultSchedule faults_;
  SimulationLog log_;
};

}  // namespace

const char* RunOutcomeName(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kLanded:
      return "landed";
    case RunOutcome::kAborted:
      return "aborted";
    case RunOutcome::kMissed:
      return "missed";
  }
  return "?";
}

bool AbortOptions::Validate(std::string* error) const {
  std::string go_around_error;
  const bool go_around_ok = go_around.Validate(&go_around_error);
  return internal::OptionChecks("AbortOptions")
      .That(std::isfinite(decision_before_tf) && decision_before_tf >= 0.0, "decision_before_tf",
            "must be finite and >= 0")
      .That(std::isfinite(late_decision_before_tf) && late_decision_before_tf >= 0.0,
            "late_decision_before_tf", "must be finite and >= 0")
      .That(std::isfinite(late_decision_margin) && late_decision_margin >= 0.0,
            "late_decision_margin", "must be finite and >= 0")
      .Above("position_error", position_error, 0.0)
      .Above("wind_error", wind_error, 0.0)
      .Above("model_error", model_error, 0.0)
      .That(std::isfinite(arrival_airspeed_margin) && arrival_airspeed_margin >= 0.0,
            "arrival_airspeed_margin", "must be finite and >= 0")
      .That(std::isfinite(mismatch_airspeed_margin) && mismatch_airspeed_margin >= 0.0,
            "mismatch_airspeed_margin", "must be finite and >= 0")
      .That(std::isfinite(arrival_height_margin) && arrival_height_margin >= 0.0,
            "arrival_height_margin", "must be finite and >= 0")
      .Nested(go_around_ok, "AbortOptions::go_around: " + go_around_error)
      .Done(error);
}

SimulationLog SimulateLanding(const AircraftParams& aircraft, const Scenario& s,
                              const Trajectory& reference, const SimulationOptions& o) {
  return ClosedLoop(aircraft, s, reference, o).Run();
}

namespace {

Statistic Stats(const std::vector<double>& v) {
  Statistic s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  if (v.size() > 1) {
    for (double x : v) s.stddev += (x - s.mean) * (x - s.mean);
    s.stddev = std::sqrt(s.stddev / (v.size() - 1));
  }
  return s;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const double f = pos - i;
  return i + 1 < v.size() ? (1 - f) * v[i] + f * v[i + 1] : v[i];
}

}  // namespace

RunRecord RecordOf(const SimulationLog& log) {
  RunRecord r;
  r.seed = log.seed;
  r.tracked = log.tracked;
  r.requirements = log.requirements;
  r.max_position_error = log.max_position_error;
  r.final_position_error = log.final_position_error;
  r.over_budget_steps = log.over_budget_steps;
  r.fallback_steps = log.fallback_steps;
  r.not_converged_steps = log.not_converged_steps;
  r.softened_steps = log.softened_steps;
  for (const SimulationStep& st : log.steps)
    if (st.status) r.solve_ms.push_back(1e3 * st.solve_seconds);
  r.rows = static_cast<int>(log.steps.size());
  r.outcome = log.outcome;
  r.max_wind_error = log.max_wind_error;
  r.final_wind_error = log.final_wind_error;
  for (const ReplanEvent& e : log.replans) {
    ++r.replans;
    r.replans_handed_over += e.handed_over;
    r.replans_late += e.late;
    r.replan_ms.push_back(1e3 * e.seconds);
  }
  r.replan_events = log.replans;
  if (log.abort) {
    r.abort_t = log.abort->t;
    r.abort_reason = log.abort->reason;
  }
  r.model_mismatch_t = log.model_mismatch_t;
  if (log.predicted_arrival) {
    r.predicted_arrival_t = log.predicted_arrival->t;
    r.predicted_arrival = log.predicted_arrival->requirements;
  }
  r.late_decision = log.late_decision;
  r.faults = log.faults;
  return r;
}

RunRange ShardRange(int runs, int index, int count) {
  CHECK(count >= 1 && index >= 0 && index < count) << "shard " << index << "/" << count;
  const auto at = [&](int i) {
    return static_cast<int>(static_cast<std::int64_t>(runs) * i / count);
  };
  return RunRange{at(index), at(index + 1)};
}

MonteCarloSummary SummarizeRuns(std::vector<RunRecord> records, int runs) {
  MonteCarloSummary sum;
  sum.runs = runs;
  sum.partial = static_cast<int>(records.size()) < runs;
  std::vector<double> xs, zs, vas, solve_ms, replan_ms;
  for (const RunRecord& l : records) {
    sum.tracked += l.tracked;
    sum.landed += l.outcome == RunOutcome::kLanded;
    sum.aborted += l.outcome == RunOutcome::kAborted;
    sum.missed += l.outcome == RunOutcome::kMissed;
    sum.replans += l.replans;
    sum.replans_handed_over += l.replans_handed_over;
    sum.replans_late += l.replans_late;
    sum.max_wind_error = std::max(sum.max_wind_error, l.max_wind_error);
    sum.model_mismatches += l.model_mismatch_t >= 0.0;
    replan_ms.insert(replan_ms.end(), l.replan_ms.begin(), l.replan_ms.end());
    sum.over_budget_steps += l.over_budget_steps;
    sum.fallback_steps += l.fallback_steps;
    sum.faults += l.faults;
    sum.not_converged_steps += l.not_converged_steps;
    sum.softened_steps += l.softened_steps;
    solve_ms.insert(solve_ms.end(), l.solve_ms.begin(), l.solve_ms.end());
    if (l.tracked && l.requirements.met) {
      ++sum.met_requirements;
      xs.push_back(l.requirements.x);
      zs.push_back(l.requirements.z);
      vas.push_back(l.requirements.airspeed);
    }
  }
  sum.x = Stats(xs);
  sum.z = Stats(zs);
  sum.airspeed = Stats(vas);
  sum.solve_ms_median = Quantile(solve_ms, 0.5);
  sum.solve_ms_p95 = Quantile(solve_ms, 0.95);
  sum.solve_ms_p99 = Quantile(solve_ms, 0.99);
  sum.solve_ms_p999 = Quantile(solve_ms, 0.999);
  sum.solve_ms_max = solve_ms.empty() ? 0.0 : *std::max_element(solve_ms.begin(), solve_ms.end());
  sum.steps = static_cast<int>(solve_ms.size());
  sum.replan_ms_median = Quantile(replan_ms, 0.5);
  sum.replan_ms_max =
      replan_ms.empty() ? 0.0 : *std::max_element(replan_ms.begin(), replan_ms.end());
  sum.records = std::move(records);
  return sum;
}

MonteCarloSummary RunMonteCarlo(const AircraftParams& aircraft, const Scenario& scenario,
                                const Trajectory& reference, const MonteCarloOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  std::string invalid;
  if (!o.Validate(&invalid)) throw std::invalid_argument(invalid);
  const RunRange range = ShardRange(o.runs, o.shard_index, o.shard_count);
  const int shard_runs = range.end - range.first;
  std::vector<SimulationLog> logs(o.runs);
  std::vector<std::optional<RunRecord>> records(o.runs);
  std::vector<int> todo;
  for (int i = range.first; i < range.end; ++i) {
    if (i < static_cast<int>(o.done.size()) && o.done[i]) {
      records[i] = o.done[i];
    } else {
      todo.push_back(i);
    }
  }
  std::atomic<int> done{shard_runs - static_cast<int>(todo.size())};
  std::mutex progress_mutex;
  internal::ParallelFor(
      static_cast<int>(todo.size()), o.threads,
      [&](int n) {
        const int i = todo[n];
        SimulationOptions so = o.simulation;
        so.seed = o.seed + static_cast<std::uint64_t>(i);
        if (o.ignore_time_budget) so.nmpc.time_budget = std::numeric_limits<double>::infinity();
        logs[i] = SimulateLanding(aircraft, scenario, reference, so);
        records[i] = RecordOf(logs[i]);
        const int d = ++done;
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (o.on_run) o.on_run(i, logs[i]);
        if (o.progress) o.progress(d, shard_runs);
      },
      o.stop);

  std::vector<RunRecord> finished;
  for (std::optional<RunRecord>& r : records)
    if (r) finished.push_back(std::move(*r));
  MonteCarloSummary sum = SummarizeRuns(std::move(finished), shard_runs);
  sum.shard_index = o.shard_index;
  sum.shard_count = o.shard_count;
  sum.first_run = range.first;
  sum.total_runs = o.runs;
  sum.nmpc = o.simulation.nmpc;
  sum.estimate_state = o.simulation.estimate_state;
  sum.estimator = o.simulation.estimator;
  if (o.ignore_time_budget) sum.nmpc.time_budget = std::numeric_limits<double>::infinity();
  if (o.keep_logs) {
    sum.logs.assign(std::make_move_iterator(logs.begin() + range.first),
                    std::make_move_iterator(logs.begin() + range.end));
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sum;
}

std::vector<MonteCarloSummary> RunMonteCarloCases(
    const AircraftParams& aircraft, const Trajectory& reference,
    const std::vector<MonteCarloCase>& cases, MonteCarloOptions options,
    const std::function<void(int, int)>& progress,
    const std::function<void(int, const Scenario&, MonteCarloOptions*)>& configure) {
  // A shard runs its block of each case's runs (RunMonteCarlo checks the shard fields).
  const bool shard_ok = options.shard_count >= 1 && options.shard_index >= 0 &&
                        options.shard_index < options.shard_count;
  const RunRange range = shard_ok
                             ? ShardRange(options.runs, options.shard_index, options.shard_count)
                             : RunRange{0, options.runs};
  const int per_case = range.end - range.first;
  const int total = per_case * static_cast<int>(cases.size());
  std::vector<MonteCarloSummary> summaries;
  for (size_t i = 0; i < cases.size(); ++i) {
    const int before = per_case * static_cast<int>(i);
    MonteCarloOptions o = options;
    o.simulation = cases[i].simulation;
    if (progress)
      o.progress = [&progress, before, total](int done, int) { progress(before + done, total); };
    if (configure) configure(static_cast<int>(i), cases[i].scenario, &o);
    if (options.stop && options.stop->load()) {
      summaries.push_back(SummarizeRuns({}, per_case));
      continue;
    }
    summaries.push_back(RunMonteCarlo(aircraft, cases[i].scenario, reference, o));
  }
  return summaries;
}

std::string MonteCarloSummary::BriefReport() const {
  std::ostringstream os;
  os << "Monte Carlo: " << runs << " runs, " << tracked << " tracked, " << met_requirements
     << " met the requirements";
  if (aborted > 0 || replans > 0) {
    os << " (landed " << landed << ", aborted " << aborted << ", missed " << missed << "; "
       << replans << " re-plans, " << replans_handed_over << " handed over, " << replans_late
       << " late, median " << replan_ms_median << " ms, max " << replan_ms_max << " ms)";
  }
  if (model_mismatches > 0) os << "; the model judged off in " << model_mismatches << " runs";
  os << "; at t_f x = " << x.mean << " +- " << x.stddev << " m, z = " << z.mean << " +- "
     << z.stddev << " m, Va = " << airspeed.mean << " +- " << airspeed.stddev
     << " m/s; NMPC step median " << solve_ms_median << " ms, p95 " << solve_ms_p95 << " ms, p99 "
     << solve_ms_p99 << " ms, max " << solve_ms_max << " ms; " << not_converged_steps << " of "
     << steps << " steps not converged; " << seconds << " s";
  return os.str();
}

}  // namespace perchland
