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

#include "perchland/internal/option_checks.h"
#include "perchland/internal/parallel_for.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/gusts.h"
#include "perchland/tracking/sensors.h"

namespace perchland {

bool SimulationOptions::Validate(std::string* error) const {
  std::string nmpc_error;
  const bool nmpc_ok = nmpc.Validate(&nmpc_error);  // before its message is read
  std::string estimator_error;
  const bool estimator_ok = estimator.Validate(&estimator_error);
  return internal::OptionChecks("SimulationOptions")
      .AtLeast("substeps", substeps, 1)
      .Nested(estimator_ok, "SimulationOptions::estimator: " + estimator_error)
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

// What the controller knows at each step: the state and steady wind it hands the NMPC, from
// the plant's state (the paper's loop) or from the sensors through the estimator.
class ControllerView {
 public:
  ControllerView(const AircraftParams& model, const Scenario& s, const SimulationOptions& o)
      : model_(model),
        dt_(s.dt),
        options_(o),
        planned_(s.SteadyWind()),
        delay_(s.plant.sensors.delay_steps),
        exact_(!o.estimate_state && s.plant.sensors.noise.position == 0.0 &&
               s.plant.sensors.noise.velocity == 0.0 && s.plant.sensors.noise.theta == 0.0 &&
               s.plant.sensors.noise.omega_y == 0.0),
        sensors_(s.plant.sensors.noise, o.seed) {}

  // Step k: the plant at `x` in the air `air` (held over the last step); `last_command`
  // the command sent over the last step (ignored at k = 0).
  void Observe(int k, const State& x, const Wind& air, const Input& last_command) {
    const Measurement y = exact_ ? Measurement::Zero().eval() : sensors_.Sample(x, air);
    const State x_seen = exact_ ? x : StateFromMeasurement(y);
    const State delayed_x = (delay_ > 0 && k > 0) ? previous_x_ : x_seen;
    const Measurement delayed_y = (delay_ > 0 && k > 0) ? previous_y_ : y;
    previous_x_ = x_seen;
    previous_y_ = y;
    if (!options_.estimate_state) {
      state_ = delayed_x;
      wind_ = planned_;
      return;
    }
    // With a delay the filter stands at the measurement's time, one step back, and the
    // state handed on is its prediction through the last command.
    if (!estimator_) {
      estimator_.emplace(model_, dt_, options_.estimator, delayed_y, planned_);
    } else if (delay_ == 0) {
      estimator_->Predict(last_command);
      estimator_->Update(y);
    } else if (k >= 2) {  // at k = 1 the measurement received is the first one, used already
      estimator_->Predict(command_before_last_);
      estimator_->Update(delayed_y);
    }
    state_ = estimator_->state();
    wind_ = estimator_->wind();
    if (delay_ > 0 && k > 0) state_ = Rk4Step<double>(model_, state_, last_command, wind_, dt_);
    command_before_last_ = last_command;
  }
  const State& state() const { return state_; }
  const Wind& wind() const { return wind_; }

 private:
  AircraftParams model_;
  double dt_;
  SimulationOptions options_;
  Wind planned_;
  int delay_;
  bool exact_;  // the plant's state as it is (no noise, no estimator)
  Sensors sensors_;
  std::optional<StateWindEstimator> estimator_;
  State state_ = State::Zero(), previous_x_ = State::Zero();
  Measurement previous_y_ = Measurement::Zero();
  Wind wind_;
  Input command_before_last_ = Input::Zero();
};

}  // namespace

SimulationLog SimulateLanding(const AircraftParams& aircraft, const Scenario& s,
                              const Trajectory& reference, const SimulationOptions& o) {
  SimulationLog log;
  log.seed = o.seed;
  NmpcTracker tracker(aircraft, s, reference, o.nmpc);
  DrydenGust gust(s.gusts, s.dt, o.seed);
  const AircraftParams plant = PlantAircraft(aircraft, s.plant.mismatch);
  const Wind planned = s.SteadyWind();
  ControllerView view(aircraft, s, o);
  Actuators actuators(s.plant.actuator, s.dt, reference.InputAt(0));
  const int steps = s.ArcsToTf();
  State x = reference.StateAt(0);
  log.tracked = true;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  Input command = reference.InputAt(0);
  for (int k = 0; k <= steps; ++k) {
    SimulationStep st;
    st.t = k * s.dt;
    st.state = x;
    st.true_wind = s.plant.SteadyWindAt(planned, st.t);
    st.reference_state = reference.StateAt(std::min(k, reference.NumArcs()));
    st.reference_input = reference.InputAt(std::min(k, reference.NumArcs() - 1));
    const double err = std::hypot(x[kX] - st.reference_state[kX], x[kZ] - st.reference_state[kZ]);
    log.max_position_error = std::max(log.max_position_error, err);
    if (!x.allFinite() || err > o.envelope_position_error) {
      log.tracked = false;
      std::ostringstream os;
      os << (x.allFinite() ? "left the envelope" : "diverged") << " at t = " << st.t
         << " s (position error " << err << " m)";
      log.reason = os.str();
      log.steps.push_back(st);
      break;
    }
    // The air over the last step (its gust), which the air data saw.
    const Wind last_air{st.true_wind.us, st.true_wind.ws, g[0], g[1]};
    view.Observe(k, x, last_air, command);
    st.estimate = view.state();
    st.wind_estimate = view.wind();
    const double wind_err =
        std::hypot(st.wind_estimate.us - st.true_wind.us, st.wind_estimate.ws - st.true_wind.ws);
    log.max_wind_error = std::max(log.max_wind_error, wind_err);
    log.final_wind_error = wind_err;
    if (k < steps) {
      if (o.estimate_state) tracker.SetSteadyWind(view.wind());
      const NmpcStepReport rep = tracker.Step(k, view.state());
      command = rep.input;
      st.input = rep.input;
      st.solve_seconds = rep.solve_seconds;
      st.status = rep.status;
      log.over_budget_steps += rep.over_budget;
      log.fallback_steps += rep.fallback;
      log.not_converged_steps += !rep.converged;
      log.softened_steps += rep.softened;
      if (o.gusts) g = gust.Next();
      st.applied_input = actuators.Apply(command);
    } else {
      st.input = log.steps.back().input;
      st.applied_input = log.steps.back().applied_input;
    }
    st.gust_u = g[0];
    st.gust_w = g[1];
    const Wind air{st.true_wind.us, st.true_wind.ws, g[0], g[1]};
    const AirData<double> ad = ComputeAirData(x, air);
    st.airspeed = ad.Va;
    st.alpha = ad.alpha;
    log.steps.push_back(st);
    if (k == steps) {
      log.final_position_error = err;
      log.requirements = CheckRequirements(s, x, air);
      break;
    }
    x = PlantStep(plant, x, st.applied_input, air, s.dt, o.substeps);
  }
  if (!log.tracked) {
    log.requirements = RequirementsResult();
    log.requirements.failed = "not tracked: " + log.reason;
  }
  return log;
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
  std::vector<double> xs, zs, vas, solve_ms;
  for (const RunRecord& l : records) {
    sum.tracked += l.tracked;
    sum.over_budget_steps += l.over_budget_steps;
    sum.fallback_steps += l.fallback_steps;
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

std::string MonteCarloSummary::BriefReport() const {
  std::ostringstream os;
  os << "Monte Carlo: " << runs << " runs, " << tracked << " tracked, " << met_requirements
     << " met the requirements; at t_f x = " << x.mean << " +- " << x.stddev << " m, z = " << z.mean
     << " +- " << z.stddev << " m, Va = " << airspeed.mean << " +- " << airspeed.stddev
     << " m/s; NMPC step median " << solve_ms_median << " ms, p95 " << solve_ms_p95 << " ms, p99 "
     << solve_ms_p99 << " ms, max " << solve_ms_max << " ms; " << not_converged_steps << " of "
     << steps << " steps not converged; " << seconds << " s";
  return os.str();
}

}  // namespace perchland
