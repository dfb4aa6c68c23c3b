#include "perchland/generation/generation.h"

#include <glog/logging.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "perchland/internal/option_checks.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/ocp/internal/kkt_pieces.h"

namespace perchland {

bool GenerationOptions::Validate(std::string* error) const {
  std::string solver_error;
  const bool solver_ok = solver.Validate(&solver_error);  // before its message is read
  return internal::OptionChecks("GenerationOptions")
      .Nested(solver_ok, "GenerationOptions::solver: " + solver_error)
      .AtLeast("thrust_weight_homotopy", thrust_weight_homotopy, 1.0)
      .Above("homotopy_tolerance", homotopy_tolerance, 0.0)
      .AtLeast("threads", threads, 0)
      .Above("continuation_step", continuation_step, 0.0)
      .Above("min_continuation_step", min_continuation_step, 0.0)
      .That(min_continuation_step <= continuation_step, "min_continuation_step",
            "must not exceed continuation_step")
      .AtLeast("continuation_max_iterations", continuation_max_iterations, 1)
      .That(continuation_anchor_wind < 0 && std::isfinite(continuation_anchor_wind),
            "continuation_anchor_wind", "must be a (finite) headwind, below 0")
      .Above("wind_continuation_step", wind_continuation_step, 0.0)
      .Above("min_wind_continuation_step", min_wind_continuation_step, 0.0)
      .That(min_wind_continuation_step <= wind_continuation_step, "min_wind_continuation_step",
            "must not exceed wind_continuation_step")
      .Above("max_continuation_step", max_continuation_step, 0.0)
      .Above("feasibility_tolerance", feasibility_tolerance, 0.0)
      .Above("max_seconds", max_seconds, 0.0, /*allow_infinity=*/true)
      .Done(error);
}
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The one guess interpolation: the target's node at time t' takes the source at time
// t = t' * time_scale up to the target's t_f, one to one past it (the prediction part),
// clamped to the source's horizon. States are interpolated linearly, and before t_f the body
// velocities and pitch rate are multiplied by time_scale (the same path flown slower or
// faster); inputs are sampled (the arc that contains the source time).
Trajectory Regrid(const Trajectory& src, const ShootingTranscription& target, double time_scale) {
  CHECK_GT(src.NumArcs(), 0) << "guess without arcs";
  CHECK_GT(src.dt, 0.0) << "guess without a time step";
  Trajectory t = target.EmptyTrajectory();
  const double tf_dst = target.tf_index * target.dt;
  const double horizon_src = src.NumArcs() * src.dt;
  auto source_time = [&](double time) {
    const double s = time <= tf_dst ? time * time_scale : tf_dst * time_scale + (time - tf_dst);
    return std::min(s, horizon_src);
  };
  for (int k = 1; k <= target.num_arcs; ++k) {
    const double time = k * target.dt;
    const double s = source_time(time) / src.dt;
    const int i = std::min(static_cast<int>(std::floor(s)), src.NumArcs() - 1);
    const double f = s - i;
    t.states.row(k) = (1 - f) * src.states.row(i) + f * src.states.row(i + 1);
    if (time <= tf_dst) {
      t.states(k, kU) *= time_scale;
      t.states(k, kW) *= time_scale;
      t.states(k, kOmegaY) *= time_scale;
    }
  }
  for (int k = 1; k < target.num_arcs; ++k) {
    // The guard keeps a source time that is a whole number of arcs from rounding down.
    const double s = source_time(k * target.dt) / src.dt + 1e-9;
    const int i = std::min(static_cast<int>(std::floor(s)), src.NumArcs() - 1);
    t.inputs.row(k) = src.inputs.row(i);
  }
  return t;
}

// A guess on another grid of the same horizon, onto the transcription's grid.
Trajectory Resample(const ShootingTranscription& ocp, const Trajectory& in) {
  return Regrid(in, ocp, 1.0);
}

}  // namespace

Trajectory TimeStretchedGuess(const Trajectory& src, const ShootingTranscription& target) {
  const double tf_src = src.tf_index * src.dt, tf_dst = target.tf_index * target.dt;
  CHECK_GT(tf_src, 0.0) << "TimeStretchedGuess: the source has no t_f";
  return Regrid(src, target, tf_src / tf_dst);
}

const char* GenerationStageName(GenerationStage stage) {
  switch (stage) {
    case GenerationStage::kWarmStart:
      return "warm_start";
    case GenerationStage::kThrustHomotopy:
      return "thrust_homotopy";
    case GenerationStage::kHomotopyWarmStart:
      return "homotopy_warm_start";
    case GenerationStage::kColdStart:
      return "cold_start";
    case GenerationStage::kHorizonContinuation:
      return "horizon_continuation";
    case GenerationStage::kChainBack:
      return "chain_back";
  }
  return "?";
}

const char* GenerationStatusName(GenerationStatus s) {
  switch (s) {
    case GenerationStatus::kConverged:
      return "converged";
    case GenerationStatus::kFeasible:
      return "feasible";
    case GenerationStatus::kInfeasible:
      return "infeasible";
    case GenerationStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

ShootingTranscription BuildLandingTranscription(const AircraftParams& aircraft, const Scenario& s,
                                                const TrimResult& trim, int factor) {
  ShootingTranscription ocp;
  ocp.dt = s.dt * factor;
  // A coarse grid keeps t_f on a node; its horizon past t_f rounds up to whole coarse arcs.
  ocp.tf_index = s.ArcsToTf() / factor;
  ocp.num_arcs = ocp.tf_index + (s.TotalArcs() - s.ArcsToTf() + factor - 1) / factor;
  const Wind wind = s.SteadyWind();
  ocp.defect = std::make_shared<ShootingDefect>(aircraft, wind, ocp.dt);
  ocp.thrust_scale = std::sqrt(ocp.dt * s.generation.thrust_weight);
  // The rate cost penalises differences per fine step; on a grid `factor` times coarser the
  // same input history has `factor` times larger differences over `factor` times fewer arcs.
  ocp.rate_scale = std::sqrt(ocp.dt * s.generation.input_rate_weight) / factor;
  auto before = std::make_shared<StateConstraints>(BoundsOf(s.generation.before_tf), wind);
  auto at = std::make_shared<StateConstraints>(BoundsOf(s.generation.at_tf), wind);
  auto after = std::make_shared<StateConstraints>(BoundsOf(s.generation.after_tf), wind);
  ocp.node_constraints.assign(ocp.num_arcs + 1, nullptr);
  for (int k = 1; k <= ocp.num_arcs; ++k)
    ocp.node_constraints[k] = k < ocp.tf_index ? before : (k == ocp.tf_index ? at : after);
  ocp.input_constraints = std::make_shared<InputConstraints>(InputBoundsOf(s.delta_e, s.delta_t));
  ocp.x0 = trim.state;
  ocp.x0[kX] = s.x0;
  ocp.x0[kZ] = s.z0;
  ocp.u0 = trim.input;
  ocp.Finalize();
  return ocp;
}

Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& s,
                              const TrimResult& trim) {
  const Wind wind = s.SteadyWind();
  const GenerationSpec& g = s.generation;
  const double a[6] = {s.x0, s.z0, s.airspeed0, trim.alpha, trim.theta, 0.0};
  const double b[6] = {g.guess_x,     g.guess_z,     g.guess_airspeed,
                       g.guess_alpha, g.guess_theta, g.guess_omega_y};
  Trajectory t = ocp.EmptyTrajectory();
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    const double f = static_cast<double>(k) / ocp.num_arcs;
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = (1 - f) * a[i] + f * b[i];
    t.states.row(k) = StateFromAirData(v[0], v[1], v[2], v[3], v[4], v[5], wind).transpose();
  }
  return t;
}

namespace {

// Solves `target` from `guess` (stretched onto its grid) with the direct solve only.
GenerationResult SolveFromGuess(const AircraftParams& aircraft, const Scenario& target,
                                const Trajectory& guess, const TrimResult& trim,
                                const GenerationOptions& inner) {
  const ShootingTranscription ocp = BuildLandingTranscription(aircraft, target, trim);
  GenerationOptions o = inner;
  o.initial_guess = TimeStretchedGuess(guess, ocp);
  return GenerateLanding(aircraft, target, o);
}

// The stage report of one interior-point solve.
StageReport StageOf(GenerationStage stage, const InteriorPointSummary& s) {
  StageReport r;
  r.stage = stage;
  r.iterations = s.iterations;
  r.exact_iterations = s.exact_iterations;
  r.inertia_corrections = s.inertia_corrections;
  r.seconds = s.seconds;
  r.objective = s.objective;
  r.max_defect = s.max_defect;
  r.max_violation = s.max_violation;
  r.converged = s.converged;
  r.message = s.message;
  return r;
}

// Whether the scenario is reached by a wind continuation from options.continuation_start:
// from a weaker headwind up to the anchor (the study's chain towards stronger winds), or from
// any stronger headwind (SPEC section 9's direction, the study's chain back).
bool ContinuesFromGivenLanding(const Scenario& scenario, const GenerationOptions& options) {
  if (!options.continuation_start || !(scenario.wind_us < 0.0)) return false;
  const double from = options.continuation_start->wind_us;
  return (from > scenario.wind_us && from <= options.continuation_anchor_wind + 1e-9) ||
         from < scenario.wind_us - 1e-9;
}

// SPEC section 9: headwind landings (t_f stretched by headwind_stretch * |u_s|) do not
// converge from the linear guess. Two continuations, each solve started from the previous
// landing stretched in time, a failed step retried with half the step:
//   over t_f at fixed wind, from the unstretched t_f (measured at u_s = -2: 24 -> 44 s in 16
//   solves, J = 3252), for winds down to continuation_anchor_wind; if that fails, from half
//   the wind (solved from the guess) over the wind;
//   over the wind with t_f stretched along, from the anchor's landing (or from
//   options.continuation_start: a weaker headwind going stronger, or any stronger one going
//   weaker), a failed step tried again as an L (wind at the old t_f, then over t_f).
void HorizonContinuation(const AircraftParams& aircraft, const Scenario& scenario,
                         const GenerationOptions& options, GenerationResult* res) {
  const double dt = scenario.dt, us = scenario.wind_us;
  const double tf_base = scenario.tf + scenario.headwind_stretch * std::min(0.0, us);
  if (!(us < 0.0) || !(tf_base < scenario.tf - 0.5 * dt) || tf_base < 2 * dt) return;
  const auto start = Clock::now();
  GenerationOptions inner = options;
  inner.horizon_continuation = false;
  inner.continuation_start.reset();
  inner.thrust_weight_homotopy = 1.0;  // the direct solve: each step is a small change
  inner.solver.max_iterations =
      std::max(inner.solver.max_iterations, options.continuation_max_iterations);
  inner.initial_guess.reset();
  inner.warm_start_multipliers.reset();
  auto with = [&](double wind, double tf) {
    Scenario s = scenario;
    s.wind_us = wind;
    s.tf = dt * std::round(tf / dt);
    return s;
  };
  int solves = 0;
  std::ostringstream path;
  GenerationResult r;
  Trajectory previous;
  // t_f from *tf to `target` at `wind`, from `previous`, in steps starting at `step` (halved
  // on failure down to min_continuation_step; when max_step > 0, doubled after a success up to
  // it). Leaves the last landing in r and previous, the t_f reached in *tf.
  auto continue_in_tf = [&](double wind, double* tf, double target, double step, double max_step) {
    while (std::abs(*tf - target) > 0.5 * dt) {
      if (Clock::now() >= options.solver.deadline) return false;
      const double next_tf =
          target > *tf ? std::min(target, *tf + step) : std::max(target, *tf - step);
      const Scenario next = with(wind, next_tf);
      r = SolveFromGuess(aircraft, next, previous, res->trim, inner);
      ++solves;
      if (options.log_progress)
        LOG(INFO) << "horizon continuation: u_s = " << wind << " m/s, t_f = " << next.tf
                  << " s: " << GenerationStatusName(r.status) << ", J = " << r.objective;
      if (!r.Feasible()) {
        step = 0.5 * std::min(step, std::abs(next.tf - *tf));  // a smaller step than the failed one
        if (step < options.min_continuation_step) return false;
        continue;
      }
      previous = r.trajectory;
      *tf = next.tf;
      if (max_step > 0) step = std::min(2 * step, max_step);
    }
    return true;
  };
  double wind = us;
  bool ok = false;
  bool from_half_wind = false;
  if (ContinuesFromGivenLanding(scenario, options)) {
    previous = options.continuation_start->trajectory;
    wind = options.continuation_start->wind_us;
    ok = true;
    path << "from the given landing at u_s = " << wind;
  } else if (us < options.continuation_anchor_wind) {
    // The anchor, solved (with its own t_f continuation) by a nested call.
    GenerationOptions anchor = options;
    anchor.continuation_start.reset();
    anchor.initial_guess.reset();
    anchor.warm_start_multipliers.reset();
    wind = options.continuation_anchor_wind;
    r = GenerateLanding(aircraft, with(wind, tf_base - scenario.headwind_stretch * wind), anchor);
    ++solves;
    ok = r.Feasible();
    previous = r.trajectory;
    path << "anchor u_s = " << wind << " " << (ok ? "solved" : "failed");
  } else {
    // Over t_f at the scenario's wind.
    r = GenerateLanding(aircraft, with(us, tf_base), inner);
    ++solves;
    previous = r.trajectory;  // a guess even when this first solve failed
    double tf = tf_base;
    if (previous.states.rows() > 0)
      // Measured at -2 m/s: a step grown back after a halving fails again (55 s each), so this
      // leg keeps the halved step.
      ok = continue_in_tf(us, &tf, scenario.tf, options.continuation_step, 0.0) && r.Feasible();
    path << "t_f from " << tf_base << " s to " << tf << " s";
    wind = us;
    if (!ok && options.half_wind_restart) {
      // Then from half the wind, solved from the linear guess (both paths, no continuation),
      // over the wind from there below.
      GenerationOptions half = options;
      half.horizon_continuation = false;
      half.continuation_start.reset();
      half.initial_guess.reset();
      half.warm_start_multipliers.reset();
      const double w = 0.5 * us;
      r = GenerateLanding(aircraft, with(w, tf_base - scenario.headwind_stretch * w), half);
      ++solves;
      ok = r.Feasible();
      path << "; u_s = " << w << " from the guess " << (ok ? "solved" : "failed");
      if (ok) {
        previous = r.trajectory;
        wind = w;
        from_half_wind = true;
      }
    }
  }
  // Over the wind, t_f stretched along. A failed step is tried again as an L: the new wind at
  // the old t_f, then t_f out to the stretched one; only then is the wind step halved.
  // From half the wind: in four steps (measured at -1 m/s: -0.5 -> -1 in 0.125 steps
  // converges; a 0.5 step, its L and then 0.25 steps do not).
  double step = from_half_wind ? 0.25 * std::abs(us - wind) : options.wind_continuation_step;
  while (ok && std::abs(wind - us) > 1e-9) {
    if (Clock::now() >= options.solver.deadline) {
      ok = false;
      break;
    }
    const double w = wind > us ? std::max(us, wind - step) : std::min(us, wind + step);
    const double tf_w = dt * std::round((tf_base - scenario.headwind_stretch * w) / dt);
    r = SolveFromGuess(aircraft, with(w, tf_w), previous, res->trim, inner);
    ++solves;
    if (options.log_progress)
      LOG(INFO) << "wind continuation: u_s = " << w << " m/s: " << GenerationStatusName(r.status)
                << ", J = " << r.objective;
    if (!r.Feasible() && options.l_shaped_wind_steps) {
      double tf = dt * std::round((tf_base - scenario.headwind_stretch * wind) / dt);
      r = SolveFromGuess(aircraft, with(w, tf), previous, res->trim, inner);
      ++solves;
      if (options.log_progress)
        LOG(INFO) << "wind continuation: u_s = " << w << " m/s at t_f = " << tf
                  << " s: " << GenerationStatusName(r.status) << ", J = " << r.objective;
      if (r.Feasible()) {
        const Trajectory before = previous;
        previous = r.trajectory;
        if (continue_in_tf(w, &tf, tf_w, 0.5 * options.continuation_step,
                           options.max_continuation_step)) {
          path << ", L at " << w << " m/s";
        } else {
          previous = before;
          r.status = GenerationStatus::kInfeasible;
        }
      }
    }
    if (!r.Feasible()) {
      step = 0.5 * std::min(step, std::abs(w - wind));  // a smaller step than the failed one
      if (step < options.min_wind_continuation_step) {
        ok = false;
        break;
      }
      continue;
    }
    previous = r.trajectory;
    wind = w;
  }
  if (us < options.continuation_anchor_wind || options.continuation_start || from_half_wind)
    path << ", wind to " << wind << " m/s";
  StageReport stage;
  stage.stage = GenerationStage::kHorizonContinuation;
  stage.seconds = Seconds(start);
  stage.objective = r.objective;
  stage.max_defect = r.verification.max_defect;
  stage.max_violation = r.verification.max_violation;
  stage.converged = ok && r.Feasible() &&
                    std::abs(r.trajectory.tf_index * dt - scenario.tf) < 0.5 * dt &&
                    std::abs(wind - us) < 1e-9;
  std::ostringstream msg;
  msg << solves << " solves: " << path.str();
  stage.message = msg.str();
  for (const StageReport& st : r.stages) stage.iterations += st.iterations;
  std::vector<StageReport> stages = res->stages;
  stages.push_back(stage);
  if (stage.converged) {
    *res = r;
    res->found_by = stage.stage;
  } else {
    res->reason += "; continuation: " + stage.message;
  }
  res->stages = stages;
}

}  // namespace

namespace {

// GenerateLanding with the deadline already in options.solver.deadline.
GenerationResult GenerateLandingWithin(const AircraftParams& aircraft, const Scenario& scenario,
                                       const GenerationOptions& options, Clock::time_point start) {
  GenerationResult res;
  {
    std::vector<std::string> problems = ValidateAircraft(aircraft);
    for (const std::string& p : ValidateScenario(scenario)) problems.push_back(p);
    if (!problems.empty()) {
      res.status = GenerationStatus::kInvalidInput;
      res.reason = problems.front();
      for (size_t i = 1; i < problems.size(); ++i) res.reason += "; " + problems[i];
      return res;
    }
  }
  const Wind wind = scenario.SteadyWind();
  res.trim = ComputeTrim(aircraft, scenario.airspeed0, wind);
  if (!res.trim.success) {
    res.status = GenerationStatus::kInvalidInput;
    res.reason = "start: " + res.trim.message;
    return res;
  }
  const ShootingTranscription ocp = BuildLandingTranscription(aircraft, scenario, res.trim);
  {
    // A net too far for the time allowed fails the ground-speed bounds whatever the inputs:
    // say so at once instead of iterating.
    const Interval& u = scenario.generation.before_tf.u;
    const Interval& w = scenario.generation.before_tf.w;
    const double umax = std::max(std::abs(u.lo), std::abs(u.hi));
    const double wmax = std::max(std::abs(w.lo), std::abs(w.hi));
    const double vmax = std::sqrt(umax * umax + wmax * wmax);
    const double distance = std::hypot(scenario.net_x - scenario.x0,
                                       0.5 * (scenario.net_z.lo + scenario.net_z.hi) - scenario.z0);
    if (std::isfinite(vmax) && distance > vmax * scenario.tf) {
      res.status = GenerationStatus::kInfeasible;
      std::ostringstream os;
      os << "net unreachable: " << distance << " m to the net in t_f = " << scenario.tf
         << " s needs " << distance / scenario.tf << " m/s, above the ground-speed bound " << vmax
         << " m/s of |u|, |w| <= " << umax << ", " << wmax;
      res.reason = os.str();
      res.solve_seconds = Seconds(start);
      return res;
    }
  }

  // A study's next-stronger headwind: straight to the wind continuation from the given
  // landing (the direct solves are measured to fail there).
  bool continued = false;
  std::string continuation_reason;  // why that failed, kept for the final reason
  if (options.horizon_continuation && ContinuesFromGivenLanding(scenario, options)) {
    HorizonContinuation(aircraft, scenario, options, &res);
    continued = true;
    if (res.Feasible()) {
      res.solve_seconds = Seconds(start);
      return res;
    }
    if (!options.cold_start_after_continuation) {
      res.status = GenerationStatus::kInfeasible;
      res.reason = "no feasible landing found" + res.reason;  // "; continuation: ..."
      res.solve_seconds = Seconds(start);
      return res;
    }
    continuation_reason = res.reason;
  }

  // One interior-point solve of `ocp` from (t, m) into `res` (its trajectory, status and
  // checks; the stage appended): the parameters, which hide the function's own `res` and
  // `ocp`. Touches nothing else, so two may run at once.
  auto solve_into = [&](GenerationResult& res, const ShootingTranscription& ocp,
                        GenerationStage stage, Trajectory t, Multipliers m, bool warm) {
    InteriorPointOptions so = options.solver;
    so.log_progress = options.log_progress && so.log_progress;
    const InteriorPointSummary s = SolveInteriorPoint(ocp, so, &t, &m, warm);
    if (options.log_progress) LOG(INFO) << GenerationStageName(stage) << ": " << s.BriefReport();
    res.stages.push_back(StageOf(stage, s));
    res.found_by = stage;
    res.trajectory = std::move(t);
    res.multipliers = std::move(m);
    res.kkt_error = s.kkt_error;
    res.objective = ocp.Objective(res.trajectory);
    res.stationarity = internal::LagrangianGradientNorm(ocp, res.trajectory, res.multipliers);
    res.verification = VerifyLanding(aircraft, scenario, ocp.x0, res.trajectory);
    res.phases = SegmentPhases(aircraft, res.trajectory, wind);
    const bool feasible = res.verification.Passed(options.feasibility_tolerance);
    if (feasible && s.converged) {
      res.status = GenerationStatus::kConverged;
      res.reason.clear();
    } else if (feasible) {
      res.status = GenerationStatus::kFeasible;
      res.reason = "feasible, but not optimal to tolerance: " + s.message;
    } else {
      res.status = GenerationStatus::kInfeasible;
      std::ostringstream os;
      os << "no feasible landing found (" << (s.converged ? "solver converged" : s.message)
         << "): max defect " << res.verification.max_defect << ", max violation "
         << res.verification.max_violation;
      if (!res.verification.worst_constraint.empty())
        os << " (" << res.verification.worst_constraint << ")";
      res.reason = os.str();
    }
  };
  auto solve = [&](GenerationStage stage, Trajectory t, Multipliers m, bool warm) {
    solve_into(res, ocp, stage, std::move(t), std::move(m), warm);
  };

  auto prepare = [&](const Trajectory& guess) {
    Trajectory t = guess.NumArcs() == ocp.num_arcs && std::abs(guess.dt - ocp.dt) < 1e-12
                       ? guess
                       : Resample(ocp, guess);
    t.dt = ocp.dt;
    t.tf_index = ocp.tf_index;
    t.states.row(0) = ocp.x0.transpose();
    t.inputs.row(0) = ocp.u0.transpose();
    return t;
  };

  if (options.initial_guess && options.warm_start_multipliers) {
    solve(GenerationStage::kWarmStart, prepare(*options.initial_guess),
          *options.warm_start_multipliers, true);
    if (res.Feasible()) {
      res.solve_seconds = Seconds(start);
      return res;
    }
    if (options.log_progress) LOG(INFO) << "warm start failed (" << res.reason << "); cold start";
  }
  const Trajectory guess = options.initial_guess && !options.warm_start_multipliers
                               ? prepare(*options.initial_guess)
                               : LinearInitialGuess(ocp, scenario, res.trim);
  // The direct solve does not depend on the homotopy: with two cores it runs beside it, on
  // its own copy of the transcription, into its own result (merged below in a fixed order,
  // so the outcome does not depend on the threads).
  const bool homotopy_on = options.thrust_weight_homotopy > 1.0;
  const bool parallel =
      homotopy_on && options.also_solve_directly &&
      (options.threads >= 2 || (options.threads == 0 && std::thread::hardware_concurrency() >= 2));
  GenerationResult direct = res;
  direct.stages.clear();
  bool direct_done = false;
  std::thread direct_thread;
  if (parallel) {
    direct_thread = std::thread([&, direct_ocp = ocp, direct_guess = guess]() {
      solve_into(direct, direct_ocp, GenerationStage::kColdStart, direct_guess, Multipliers(),
                 false);
    });
    direct_done = true;
  }
  if (homotopy_on) {
    // Solve with a heavier thrust weight first, then the true problem from there: measured on
    // the nominal landing this reaches J = 936.63 (heavier factors reach 908.61, unreliably)
    // where the direct solve stops at 1018.57.
    Scenario heavy = scenario;
    heavy.generation.thrust_weight *= options.thrust_weight_homotopy;
    const ShootingTranscription hocp = BuildLandingTranscription(aircraft, heavy, res.trim);
    InteriorPointOptions so = options.solver;
    so.log_progress = options.log_progress && so.log_progress;
    // Only the basin matters here: the warm start below does the accuracy.
    so.tolerance = std::max(so.tolerance, options.homotopy_tolerance);
    so.constraint_tolerance = std::max(so.constraint_tolerance, options.homotopy_tolerance);
    Trajectory t = guess;
    Multipliers m;
    const InteriorPointSummary hs = SolveInteriorPoint(hocp, so, &t, &m, false);
    if (options.log_progress) LOG(INFO) << "thrust_homotopy: " << hs.BriefReport();
    StageReport r = StageOf(GenerationStage::kThrustHomotopy, hs);
    r.objective = ocp.Objective(t);  // the true J, not the heavier one solved
    res.stages.push_back(r);
    if (hs.converged) {
      solve(GenerationStage::kHomotopyWarmStart, std::move(t), std::move(m), true);
      if (res.status == GenerationStatus::kConverged && !options.also_solve_directly) {
        res.solve_seconds = Seconds(start);
        return res;
      }
    }
    if (res.status != GenerationStatus::kConverged && options.log_progress)
      LOG(INFO) << "thrust homotopy failed (" << res.reason << "); direct";
  }
  // The homotopy's landing (if it converged), kept if the direct solve does no better: over
  // the 121-start grid each path finds the lower optimum about as often as the other.
  if (direct_thread.joinable()) direct_thread.join();
  if (!direct_done)
    solve_into(direct, ocp, GenerationStage::kColdStart, guess, Multipliers(), false);
  std::vector<StageReport> stages = res.stages;
  stages.insert(stages.end(), direct.stages.begin(), direct.stages.end());
  const bool homotopy_converged = res.status == GenerationStatus::kConverged;
  if (!homotopy_converged ||
      (direct.status == GenerationStatus::kConverged && direct.objective < res.objective))
    res = std::move(direct);
  res.stages = std::move(stages);
  if (!res.Feasible() && options.horizon_continuation && !continued)
    HorizonContinuation(aircraft, scenario, options, &res);
  if (!res.Feasible() && !continuation_reason.empty())
    res.reason += continuation_reason;  // "; continuation: ... from the given landing ..."
  res.solve_seconds = Seconds(start);
  return res;
}

}  // namespace

GenerationResult GenerateLanding(const AircraftParams& aircraft, const Scenario& scenario,
                                 const GenerationOptions& given) {
  const auto start = Clock::now();
  std::string invalid;
  if (!given.Validate(&invalid)) {
    GenerationResult bad;
    bad.status = GenerationStatus::kInvalidInput;
    bad.reason = invalid;
    return bad;
  }
  // The wall-clock limit becomes the solvers' deadline; nested calls (the continuations)
  // inherit it and keep the earliest.
  GenerationOptions options = given;
  if (std::isfinite(options.max_seconds)) {
    const auto limit = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.max_seconds));
    options.solver.deadline = std::min(options.solver.deadline, start + limit);
  }
  GenerationResult res = GenerateLandingWithin(aircraft, scenario, options, start);
  if (res.status != GenerationStatus::kConverged && res.status != GenerationStatus::kInvalidInput &&
      Clock::now() >= options.solver.deadline) {
    res.time_limit_reached = true;
    std::ostringstream os;
    os << "time limit reached";
    if (std::isfinite(given.max_seconds)) os << " (" << given.max_seconds << " s)";
    os << (res.Feasible() ? ": the best feasible landing found so far"
                          : ": no feasible landing found before it");
    res.reason = os.str() + (res.reason.empty() ? "" : "; " + res.reason);
  }
  return res;
}

std::string GenerationResult::BriefReport() const {
  std::ostringstream os;
  os << "perchland generation: " << GenerationStatusName(status) << ", J = " << objective
     << ", max defect " << verification.max_defect << ", max violation "
     << verification.max_violation << ", " << solve_seconds << " s";
  if (!reason.empty()) os << " (" << reason << ")";
  return os.str();
}

std::string GenerationResult::FullReport() const {
  std::ostringstream os;
  os << BriefReport() << "\n";
  os << "  trim: alpha " << trim.alpha * 180 / M_PI << " deg, delta_e " << trim.delta_e * 180 / M_PI
     << " deg, delta_t " << trim.delta_t << "\n";
  for (const StageReport& s : stages) {
    os << "  stage " << GenerationStageName(s.stage) << ": "
       << (s.converged ? "converged" : "not converged")
       << (s.message.empty() ? "" : " (" + s.message + ")") << ", " << s.iterations
       << " interior-point iterations (" << s.exact_iterations << " exact Hessian, "
       << s.inertia_corrections << " inertia corrections)";
    os << ", " << s.seconds << " s, J = " << s.objective << ", max defect " << s.max_defect
       << ", max violation " << s.max_violation << "\n";
  }
  os << "  verification (re-integrated inputs): max defect " << verification.max_defect
     << ", re-integration error " << verification.max_reintegration_error << ", max violation "
     << verification.max_violation;
  if (!verification.worst_constraint.empty()) os << " (" << verification.worst_constraint << ")";
  os << ", RK4 vs 10 substeps " << verification.fine_integration_gap << "\n";
  os << "  first-order optimality: ||grad L||_inf = " << stationarity << ", KKT error " << kkt_error
     << "\n";
  os << "  phases: " << phases.Describe() << "\n";
  return os.str();
}

}  // namespace perchland
