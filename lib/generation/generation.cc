#include "perchland/generation/generation.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "perchland/generation/internal/multiplier_map.h"
#include "perchland/internal/option_checks.h"
#include "perchland/internal/parallel_for.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/model/dynamics.h"
#include "perchland/ocp/optimality.h"

namespace perchland {

std::vector<ColdStartPath> DefaultColdStartPaths() {
  // The direct solve with the solver's settings; x3 and x5.5 homotopies, each solve capped
  // at 250 iterations (docs/method.md, "Cold start"); the x5.5 one switching to the exact
  // Hessian early (1e-1), which is how it reaches the nominal's lowest known optimum
  // (908.61).
  return {ColdStartPath{1.0, std::nullopt, 0, std::nullopt},
          ColdStartPath{3.0, std::nullopt, 250, std::nullopt},
          ColdStartPath{5.5, 1e-1, 250, std::nullopt}};
}

bool GenerationOptions::Validate(std::string* error) const {
  std::string solver_error, plan_error;
  const bool solver_ok = solver.Validate(&solver_error);  // before its message is read
  const bool plan_ok = !continuation_plan || continuation_plan->Validate(&plan_error);
  std::string arrival_error;
  const bool arrival_ok = arrival_time.Validate(&arrival_error);
  return internal::OptionChecks("GenerationOptions")
      .Nested(solver_ok, "GenerationOptions::solver: " + solver_error)
      .Nested(plan_ok, "GenerationOptions::continuation_plan: " + plan_error)
      .Nested(arrival_ok, "GenerationOptions::arrival_time: " + arrival_error)
      .That(!cold_start_paths.empty(), "cold_start_paths", "must name at least one path")
      .That(std::all_of(cold_start_paths.begin(), cold_start_paths.end(),
                        [](const ColdStartPath& p) {
                          return p.thrust_weight_factor >= 1.0 &&
                                 p.restoration_after.value_or(0) >= 0 &&
                                 std::isfinite(p.thrust_weight_factor) &&
                                 std::isfinite(p.exact_hessian_after_error.value_or(0.0)) &&
                                 p.max_iterations >= 0;
                        }),
            "cold_start_paths",
            "each needs a finite thrust_weight_factor >= 1, a finite "
            "exact_hessian_after_error when set and max_iterations >= 0")
      .Above("homotopy_tolerance", homotopy_tolerance, 0.0)
      .That(std::isfinite(warm_start_exact_hessian_after_error),
            "warm_start_exact_hessian_after_error", "must be finite")
      .AtLeast("warm_start_max_iterations", warm_start_max_iterations, 0)
      .That(solve_from_guess_above_warm_cost >= 0.0, "solve_from_guess_above_warm_cost",
            "must be >= 0 (infinity: never)")
      .AtLeast("threads", threads, 0)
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
  if (!(src.NumArcs() > 0) || !(src.dt > 0.0))
    throw std::invalid_argument("a guess needs at least one arc and a positive time step");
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
  if (!(tf_src > 0.0) || !(tf_dst > 0.0))
    throw std::invalid_argument("TimeStretchedGuess: the source and the target need a t_f");
  return Regrid(src, target, tf_src / tf_dst);
}

StageReport GenerationResult::Totals() const {
  StageReport t;
  for (const StageReport& st : stages) {
    t.iterations += st.iterations;
    t.exact_iterations += st.exact_iterations;
    t.inertia_corrections += st.inertia_corrections;
  }
  return t;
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
    case GenerationStage::kFeasibilityRestoration:
      return "feasibility_restoration";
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

namespace {

// The linear guess from a = (x, z, Va, alpha, theta, q) at t = 0 to the scenario's terminal
// point.
Trajectory LinearGuessFrom(const ShootingTranscription& ocp, const Scenario& s,
                           const double (&a)[6]) {
  const Wind wind = s.SteadyWind();
  const GenerationSpec& g = s.generation;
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

}  // namespace

Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& s,
                              const TrimResult& trim) {
  const double a[6] = {s.x0, s.z0, s.airspeed0, trim.alpha, trim.theta, 0.0};
  return LinearGuessFrom(ocp, s, a);
}

Trajectory LinearInitialGuess(const ShootingTranscription& ocp, const Scenario& s,
                              const LandingStart& start) {
  const State& x = start.state;
  const AirData<double> air = ComputeAirData<double>(x, s.SteadyWind());
  const double a[6] = {x[kX], x[kZ], air.Va, air.alpha, x[kTheta], x[kOmegaY]};
  return LinearGuessFrom(ocp, s, a);
}

namespace {

GenerationResult GenerateNested(const AircraftParams& aircraft, const Scenario& scenario,
                                const GenerationOptions& given);

// The landing's start: the given one, or the scenario's trimmed level flight.
LandingStart StartOf(const Scenario& s, const GenerationOptions& o, const TrimResult& trim) {
  return o.start ? *o.start : TrimmedStart(s, trim);
}

// The linear guess from the landing's start.
Trajectory StartGuess(const ShootingTranscription& ocp, const Scenario& s,
                      const GenerationOptions& o, const TrimResult& trim) {
  return o.start ? LinearInitialGuess(ocp, s, *o.start) : LinearInitialGuess(ocp, s, trim);
}

// GenerateLanding's pipeline with the deadline already in options.solver.deadline; without the
// final feasibility restoration when restore_feasibility is false.
// `solver` runs every solve of this thread (the continuation's steps included), so that its
// workspace is allocated once.
GenerationResult GenerateLandingWithin(const AircraftParams& aircraft, const Scenario& scenario,
                                       const GenerationOptions& options, Clock::time_point start,
                                       InteriorPoint* solver, bool restore_feasibility = true);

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

// The options of a nested cold start (a continuation's path start, a free t_f's probe):
// no plans of its own, no guess or multipliers of the caller's.
GenerationOptions NestedColdOptions(const GenerationOptions& options) {
  GenerationOptions cold = options;
  cold.horizon_continuation = false;  // one level: the plan's solves run no plans
  cold.continuation_plan.reset();
  cold.initial_guess.reset();
  cold.warm_start_multipliers.reset();
  return cold;
}

// The direct solve alone with the plan's iteration budget.
GenerationOptions DirectSolveOptions(const GenerationOptions& options,
                                     const ContinuationPlan& plan) {
  GenerationOptions direct = NestedColdOptions(options);
  direct.cold_start_paths = {ColdStartPath()};
  direct.solver.max_iterations =
      std::max(direct.solver.max_iterations, plan.max_iterations_per_solve);
  return direct;
}

// A step from a neighbouring landing (a continuation's, a free t_f's pattern search): the
// direct solve with the plan's per-step settings.
GenerationOptions StepOptions(const GenerationOptions& options, const ContinuationPlan& plan) {
  GenerationOptions step = DirectSolveOptions(options, plan);
  step.solver.stall_iterations = plan.stall_iterations_per_step;
  step.solver.max_iterations_to_exact = plan.max_iterations_to_exact_per_step;
  step.solver.exact_hessian_after_error = plan.exact_hessian_after_error_per_step;
  step.solver.second_order_correction_infeasibility =
      plan.second_order_correction_infeasibility_per_step;
  // Interpolated backtracking: a step's solve spends most of its time in line-search trial
  // points; interpolation halves them (docs/method.md, "Continuation").
  step.solver.backtracking = InteriorPointOptions::Backtracking::kInterpolation;
  return step;
}

// Runs `plan` with this pipeline's solves (continuation.h): a step from the previous landing
// is the direct solve from it stretched onto the step's grid (each step is a small change),
// with the plan's iteration budget; a path's start is the cold start from the linear guess,
// or (kDirectSolve) the direct solve from it with that budget. Appends the stage to res->stages; a
// landing at the scenario's wind and t_f replaces *res, else the reason is extended.
void RunPlan(const AircraftParams& aircraft, const Scenario& scenario,
             const GenerationOptions& options, const ContinuationPlan& plan, InteriorPoint* solver,
             GenerationResult* res) {
  const ContinuationPoint end = plan.paths.empty() ? ContinuationPoint() : plan.paths[0].End();
  if (plan.paths.empty() || std::abs(end.wind_us - scenario.wind_us) > 1e-9 ||
      std::abs(end.tf - scenario.tf) > 0.5 * scenario.dt) {
    std::ostringstream os;
    os << "; continuation plan not run: it ends at u_s = " << end.wind_us << ", t_f = " << end.tf
       << ", not at the scenario's u_s = " << scenario.wind_us << ", t_f = " << scenario.tf;
    res->reason += os.str();
    return;
  }
  const GenerationOptions cold = NestedColdOptions(options);
  const GenerationOptions direct = DirectSolveOptions(options, plan);
  const GenerationOptions step = StepOptions(options, plan);
  auto solve = [&](const ContinuationPoint& p, const Trajectory* guess,
                   ContinuationStartKind start) {
    Scenario s = scenario;
    s.wind_us = p.wind_us;
    s.tf = s.dt * std::round(p.tf / s.dt);
    // A point the scenario cannot hold (t_f under a step) fails its step, before any grid.
    if (const std::vector<std::string> problems = ValidateScenario(s); !problems.empty()) {
      GenerationResult bad;
      bad.status = GenerationStatus::kInvalidInput;
      bad.reason = problems.front();
      return bad;
    }
    if (start == ContinuationStartKind::kColdStart) return GenerateNested(aircraft, s, cold);
    // A step (from the previous landing stretched onto its grid) or the direct start: one
    // direct solve and no feasibility restoration, whose certificate a failed step does not
    // need (it is retried shorter; the pipeline certifies the scenario once, at its end).
    GenerationOptions o = guess ? step : direct;
    if (guess) {
      o.initial_guess =
          TimeStretchedGuess(*guess, BuildLandingOcp(aircraft, s, StartOf(s, options, res->trim)));
    }
    return GenerateLandingWithin(aircraft, s, o, Clock::now(), solver, false);
  };
  const ContinuationOutcome out =
      RunContinuationPlan(plan, solve, options.solver.deadline, options.log_progress);
  StageReport stage = out.totals;
  stage.objective = out.last.objective;
  stage.max_defect = out.last.verification.max_defect;
  stage.max_violation = out.last.verification.max_violation;
  stage.converged =
      out.reached && out.last.Feasible() &&
      std::abs(out.last.trajectory.tf_index * scenario.dt - scenario.tf) < 0.5 * scenario.dt;
  std::ostringstream msg;
  msg << out.solves << " solves: " << out.path;
  stage.message = msg.str();
  std::vector<StageReport> stages = res->stages;
  stages.push_back(stage);
  if (stage.converged) {
    *res = out.last;
    res->found_by = GenerationStage::kHorizonContinuation;
  } else {
    res->reason += "; continuation: " + stage.message;
  }
  res->stages = stages;
}

}  // namespace

namespace {

// What makes a scenario unsolvable before any iteration: an invalid aircraft or scenario or
// no trim at the start (kInvalidInput), or a net out of reach in the time allowed
// (kInfeasible). Fills res->trim; true when res holds such a verdict.
bool RejectBeforeSolving(const AircraftParams& aircraft, const Scenario& scenario,
                         const std::optional<LandingStart>& start, GenerationResult* res) {
  std::vector<std::string> problems = ValidateAircraft(aircraft);
  for (const std::string& p : ValidateScenario(scenario)) problems.push_back(p);
  if (start) {
    if (!start->state.allFinite() || !start->input.allFinite()) {
      problems.push_back("GenerationOptions::start: the state and input must be finite");
    } else if (!(start->state[kX] < scenario.net_x)) {
      std::ostringstream os;
      os << "GenerationOptions::start: x = " << start->state[kX]
         << " m is not before the net (x = " << scenario.net_x << " m)";
      problems.push_back(os.str());
    }
  }
  if (!problems.empty()) {
    res->status = GenerationStatus::kInvalidInput;
    res->reason = problems.front();
    for (size_t i = 1; i < problems.size(); ++i) res->reason += "; " + problems[i];
    return true;
  }
  res->trim = ComputeTrim(aircraft, scenario.airspeed0, scenario.SteadyWind());
  if (!start && !res->trim.success) {  // a given start needs no trim
    res->status = GenerationStatus::kInvalidInput;
    res->reason = "start: " + res->trim.message;
    return true;
  }
  // A net too far for the time allowed fails the ground-speed bounds whatever the inputs.
  const Interval& u = scenario.generation.before_tf.u;
  const Interval& w = scenario.generation.before_tf.w;
  const double umax = std::max(std::abs(u.lo), std::abs(u.hi));
  const double wmax = std::max(std::abs(w.lo), std::abs(w.hi));
  const double vmax = std::sqrt(umax * umax + wmax * wmax);
  const double x0 = start ? start->state[kX] : scenario.x0;
  const double z0 = start ? start->state[kZ] : scenario.z0;
  const double distance =
      std::hypot(scenario.net_x - x0, 0.5 * (scenario.net_z.lo + scenario.net_z.hi) - z0);
  if (std::isfinite(vmax) && distance > vmax * scenario.tf) {
    res->status = GenerationStatus::kInfeasible;
    std::ostringstream os;
    os << "net unreachable: " << distance << " m to the net in t_f = " << scenario.tf << " s needs "
       << distance / scenario.tf << " m/s, above the ground-speed bound " << vmax
       << " m/s of |u|, |w| <= " << umax << ", " << wmax;
    res->reason = os.str();
    return true;
  }
  return false;
}

int ResolvedThreads(int threads) {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Below this many arcs a solve's loops stay on one thread: the hand-over per loop costs more
// than half the loop (BM_IterationCost; docs/results.md, "Measurements behind code choices").
constexpr int kMinArcsForThreads = 400;

// A solve's options: its loops over the stages split over GenerationOptions::threads (a cold
// start running paths side by side has already divided them among its paths).
InteriorPointOptions StageSolverOptions(const GenerationOptions& options,
                                        const ShootingTranscription& ocp) {
  InteriorPointOptions so = options.solver;
  so.log_progress = options.log_progress && so.log_progress;
  so.threads = ocp.num_arcs >= kMinArcsForThreads ? ResolvedThreads(options.threads) : 1;
  return so;
}

// One interior-point solve of `ocp` from (t, m) into *res: its trajectory, the independent
// check, the status read off that check, and the stage appended. Touches nothing else, so
// two may run at once on separate results.
void SolveStage(const AircraftParams& aircraft, const Scenario& scenario,
                const GenerationOptions& options, const ShootingTranscription& ocp,
                GenerationStage stage, Trajectory t, Multipliers m, MultiplierStart start,
                InteriorPoint* solver, GenerationResult* res) {
  const InteriorPointSummary s =
      solver->Solve(ocp, StageSolverOptions(options, ocp), &t, &m, start);
  if (options.log_progress) LOG(INFO) << GenerationStageName(stage) << ": " << s.BriefReport();
  res->stages.push_back(StageOf(stage, s));
  res->found_by = stage;
  res->trajectory = std::move(t);
  res->multipliers = std::move(m);
  res->kkt_error = s.kkt_error;
  res->objective = ocp.Objective(res->trajectory);
  res->stationarity = LagrangianGradientNorm(ocp, res->trajectory, res->multipliers);
  res->verification = VerifyLanding(aircraft, scenario, ocp.x0, res->trajectory,
                                    options.start ? options.start->held : std::vector<State>());
  res->phases = SegmentPhases(aircraft, res->trajectory, scenario.SteadyWind());
  const bool feasible = res->verification.Passed(options.feasibility_tolerance);
  if (feasible && s.converged) {
    res->status = GenerationStatus::kConverged;
    res->reason.clear();
  } else if (feasible) {
    res->status = GenerationStatus::kFeasible;
    res->reason = "feasible, but not optimal to tolerance: " + s.message;
  } else {
    res->status = GenerationStatus::kInfeasible;
    std::ostringstream os;
    os << "no feasible landing found (" << (s.converged ? "solver converged" : s.message)
       << "): max defect " << res->verification.max_defect << ", max violation "
       << res->verification.max_violation;
    if (!res->verification.worst_constraint.empty())
      os << " (" << res->verification.worst_constraint << ")";
    res->reason = os.str();
  }
}

// A user guess on the transcription's grid, with its fixed start.
Trajectory PrepareGuess(const ShootingTranscription& ocp, const Trajectory& guess) {
  Trajectory t = guess.NumArcs() == ocp.num_arcs && std::abs(guess.dt - ocp.dt) < 1e-12
                     ? guess
                     : Resample(ocp, guess);
  t.dt = ocp.dt;
  t.tf_index = ocp.tf_index;
  t.states.row(0) = ocp.x0.transpose();
  t.inputs.row(0) = ocp.u0.transpose();
  return t;
}

// The thrust-weight homotopy into *res: the heavier problem to homotopy_tolerance from
// `guess`, then the true problem warm-started from it (the stage kHomotopyWarmStart).
void SolveThrustHomotopy(const AircraftParams& aircraft, const Scenario& scenario,
                         const GenerationOptions& options, double factor,
                         const ShootingTranscription& ocp, const Trajectory& guess,
                         InteriorPoint* solver, GenerationResult* res) {
  Scenario heavy = scenario;
  heavy.generation.thrust_weight *= factor;
  const ShootingTranscription hocp =
      BuildLandingOcp(aircraft, heavy, LandingStart{ocp.x0, ocp.u0, {}});
  InteriorPointOptions so = StageSolverOptions(options, hocp);
  // Only the basin matters here: the warm start does the accuracy.
  so.tolerance = std::max(so.tolerance, options.homotopy_tolerance);
  so.constraint_tolerance = std::max(so.constraint_tolerance, options.homotopy_tolerance);
  Trajectory t = guess;
  Multipliers m;
  const InteriorPointSummary hs = solver->Solve(hocp, so, &t, &m);
  if (options.log_progress) LOG(INFO) << "thrust_homotopy x" << factor << ": " << hs.BriefReport();
  StageReport r = StageOf(GenerationStage::kThrustHomotopy, hs);
  r.objective = ocp.Objective(t);  // the true J, not the heavier one solved
  res->stages.push_back(r);
  if (hs.converged)
    SolveStage(aircraft, scenario, options, ocp, GenerationStage::kHomotopyWarmStart, std::move(t),
               std::move(m), MultiplierStart::kWarmStart, solver, res);
}

// The warm start from a primal-dual point (`guess`, `m`: a neighbouring problem's landing) into
// *res, with the warm start's Hessian (GenerationOptions::warm_start_exact_hessian_after_error).
void SolveWarmStart(const AircraftParams& aircraft, const Scenario& scenario,
                    const GenerationOptions& options, const ShootingTranscription& ocp,
                    const Trajectory& guess, Multipliers m, InteriorPoint* solver,
                    GenerationResult* res) {
  GenerationOptions warm = options;
  warm.solver.exact_hessian_after_error = options.warm_start_exact_hessian_after_error;
  if (options.warm_start_max_iterations > 0)
    warm.solver.max_iterations =
        std::min(warm.solver.max_iterations, options.warm_start_max_iterations);
  SolveStage(aircraft, scenario, warm, ocp, GenerationStage::kWarmStart, PrepareGuess(ocp, guess),
             std::move(m), MultiplierStart::kWarmStart, solver, res);
}

// The cold start from `guess`: every path of options.cold_start_paths on its own result
// (independent: on up to options.threads threads, each on its own copy of the
// transcription), merged in path order so that the outcome does not depend on the threads:
// the lowest converged landing, else the lowest feasible one, else the nearest to feasible.
// With options.cold_start_until_landed the paths run one after another, up to the first that
// lands, and the merge is over those run.
void SolveCold(const AircraftParams& aircraft, const Scenario& scenario,
               const GenerationOptions& options, const ShootingTranscription& ocp,
               const Trajectory& guess, InteriorPoint* solver, GenerationResult* res) {
  const std::vector<ColdStartPath>& paths = options.cold_start_paths;
  const int n = static_cast<int>(paths.size());
  std::vector<GenerationResult> out(n, *res);
  std::vector<char> solved(n, 0);  // the path got to a solve of the true problem
  // The threads go to the paths first; what is left over splits each path's solves.
  const int threads = ResolvedThreads(options.threads);
  const int per_path = std::max(1, threads / std::min(n, threads));
  // Paths side by side solve with solvers of their own; one after the other, with this thread's.
  const bool side_by_side = std::min(n, threads) > 1;
  auto run = [&](int i, int path_threads, InteriorPoint* path_solver) {
    const ColdStartPath& path = paths[i];
    GenerationOptions po = options;
    po.threads = path_threads;
    if (path.exact_hessian_after_error)
      po.solver.exact_hessian_after_error = *path.exact_hessian_after_error;
    if (path.max_iterations > 0) po.solver.max_iterations = path.max_iterations;
    if (path.restoration_after) po.solver.restoration_after = *path.restoration_after;
    const ShootingTranscription path_ocp = ocp;
    out[i].stages.clear();
    if (path.thrust_weight_factor > 1.0) {
      SolveThrustHomotopy(aircraft, scenario, po, path.thrust_weight_factor, path_ocp, guess,
                          path_solver, &out[i]);
    } else {
      SolveStage(aircraft, scenario, po, path_ocp, GenerationStage::kColdStart, guess,
                 Multipliers(), MultiplierStart::kInitialize, path_solver, &out[i]);
    }
    for (StageReport& st : out[i].stages) st.thrust_weight_factor = path.thrust_weight_factor;
    const GenerationStage last =
        out[i].stages.empty() ? GenerationStage::kThrustHomotopy : out[i].stages.back().stage;
    solved[i] = last != GenerationStage::kThrustHomotopy;
  };
  if (options.cold_start_until_landed) {
    // In list order on every thread, up to the first path that lands; the others not run.
    for (GenerationResult& r : out) r.stages.clear();
    for (int i = 0; i < n; ++i) {
      run(i, threads, solver);
      if (out[i].Feasible()) break;
    }
  } else {
    // Started last path first: the homotopies (listed after the direct solve) take longer.
    internal::ParallelFor(n, threads, [&](int started) {
      InteriorPoint own;
      run(n - 1 - started, per_path, side_by_side ? &own : solver);
    });
  }
  int best = 0;
  auto rank_of = [&](int i) {
    const GenerationResult& r = out[i];
    if (!solved[i]) return 3;
    return r.status == GenerationStatus::kConverged ? 0 : r.Feasible() ? 1 : 2;
  };
  // Nothing feasible: the last iterate nearest to feasibility (the feasibility restoration
  // starts from it).
  auto infeasibility = [](const GenerationResult& r) {
    return std::max(r.verification.max_defect, r.verification.max_violation);
  };
  for (int i = 1; i < n; ++i) {
    const int ri = rank_of(i), rb = rank_of(best);
    if (ri < rb || (ri == rb && ri < 2 && out[i].objective < out[best].objective) ||
        (ri == rb && ri == 2 && infeasibility(out[i]) < infeasibility(out[best])))
      best = i;
  }
  std::vector<StageReport> stages = res->stages;
  for (const GenerationResult& r : out)
    stages.insert(stages.end(), r.stages.begin(), r.stages.end());
  *res = std::move(out[best]);
  res->stages = std::move(stages);
  if (options.log_progress && n > 1)
    LOG(INFO) << "cold start: path " << best + 1 << " of " << n << " kept (thrust weight x"
              << paths[best].thrust_weight_factor << ", J = " << res->objective << ")";
}

// GenerationOptions::solve_from_guess_above_warm_cost: beside the warm start's landing in *res, the
// first cold-start path from the start's linear guess; the lower landing is kept, both stages
// listed.
void SolveFromGuessToo(const AircraftParams& aircraft, const Scenario& scenario,
                       const GenerationOptions& options, const ShootingTranscription& ocp,
                       InteriorPoint* solver, GenerationResult* res) {
  GenerationOptions direct = options;
  direct.cold_start_paths = {options.cold_start_paths.front()};
  GenerationResult rival = *res;
  SolveCold(aircraft, scenario, direct, ocp, StartGuess(ocp, scenario, options, res->trim), solver,
            &rival);
  const bool lower =
      rival.Feasible() && rival.objective < res->objective - 1e-9 * std::abs(res->objective);
  if (lower) {
    *res = std::move(rival);
  } else {
    res->stages = std::move(rival.stages);
  }
}

// Nothing feasible so far: minimise the infeasibility from the last iterate of this
// scenario's grid (ocp/feasibility.h). A feasible point found there is solved again from it;
// a local minimiser of the infeasibility is the reason of the kInfeasible status.
void RestoreFeasibility(const AircraftParams& aircraft, const Scenario& scenario,
                        const GenerationOptions& options, const ShootingTranscription& ocp,
                        InteriorPoint* solver, GenerationResult* res) {
  const auto start = Clock::now();
  Trajectory t = res->trajectory.NumArcs() == ocp.num_arcs
                     ? PrepareGuess(ocp, res->trajectory)
                     : StartGuess(ocp, scenario, options, res->trim);
  InfeasibilityOptions io;
  io.feasible_violation = 0.1 * options.feasibility_tolerance;
  io.max_seconds =
      std::max(0.0, std::chrono::duration<double>(options.solver.deadline - start).count());
  const InfeasibilityReport rep = MinimizeInfeasibility(ocp, &t, io);
  if (options.log_progress) LOG(INFO) << "feasibility_restoration: " << rep.BriefReport();
  StageReport stage;
  stage.stage = GenerationStage::kFeasibilityRestoration;
  stage.iterations = rep.iterations;
  stage.seconds = Seconds(start);
  stage.objective = ocp.Objective(t);
  stage.max_violation = rep.violation;
  stage.converged = rep.feasible;
  stage.message = rep.BriefReport();
  std::vector<StageReport> stages = res->stages;
  stages.push_back(stage);
  if (rep.feasible) {
    GenerationResult again = *res;
    SolveStage(aircraft, scenario, options, ocp, GenerationStage::kFeasibilityRestoration,
               std::move(t), Multipliers(), MultiplierStart::kInitialize, solver, &again);
    stages.push_back(again.stages.back());
    if (again.Feasible()) {
      again.stages = stages;
      *res = std::move(again);
      return;
    }
  }
  res->infeasibility = rep;
  res->stages = stages;
  res->reason =
      (rep.local_minimiser ? "locally infeasible: " : "") + rep.BriefReport() + "; " + res->reason;
}

// The stages of the header's pipeline, each returning as soon as it has a feasible landing.
GenerationResult GenerateLandingWithin(const AircraftParams& aircraft, const Scenario& scenario,
                                       const GenerationOptions& options, Clock::time_point start,
                                       InteriorPoint* solver, bool restore_feasibility) {
  GenerationResult res;
  auto done = [&]() {
    res.solve_seconds = Seconds(start);
    return res;
  };
  if (RejectBeforeSolving(aircraft, scenario, options.start, &res)) return done();
  // A guess on another horizon would be resampled node by node onto this one, its t_f elsewhere.
  if (options.initial_guess) {
    const Trajectory& g = *options.initial_guess;
    const double horizon = scenario.tf + scenario.Tp;
    if (!g.SpansHorizon(horizon)) {
      std::ostringstream os;
      os << "GenerationOptions::initial_guess spans " << g.NumArcs() * g.dt
         << " s; this scenario's t_f + T_p is " << horizon << " s";
      res.status = GenerationStatus::kInvalidInput;
      res.reason = os.str();
      return done();
    }
  }
  const ShootingTranscription ocp =
      BuildLandingOcp(aircraft, scenario, StartOf(scenario, options, res.trim));

  // A given plan (e.g. a study's next headwind from the previous landing) runs first.
  std::string continuation_reason;  // why that failed, kept for the final reason
  if (options.continuation_plan) {
    RunPlan(aircraft, scenario, options, *options.continuation_plan, solver, &res);
    if (res.Feasible()) return done();
    if (!options.cold_start_after_continuation) {
      res.status = GenerationStatus::kInfeasible;
      res.reason = "no feasible landing found" + res.reason;  // "; continuation: ..."
      return done();
    }
    continuation_reason = res.reason;
  }

  if (options.initial_guess && options.warm_start_multipliers) {
    SolveWarmStart(aircraft, scenario, options, ocp, *options.initial_guess,
                   *options.warm_start_multipliers, solver, &res);
    if (res.Feasible()) {
      if (std::isfinite(options.solve_from_guess_above_warm_cost) &&
          res.objective > (1.0 + options.solve_from_guess_above_warm_cost) *
                              ocp.Objective(PrepareGuess(ocp, *options.initial_guess)))
        SolveFromGuessToo(aircraft, scenario, options, ocp, solver, &res);
      return done();
    }
    if (options.log_progress) LOG(INFO) << "warm start failed (" << res.reason << "); cold start";
  }
  const Trajectory guess = options.initial_guess && !options.warm_start_multipliers
                               ? PrepareGuess(ocp, *options.initial_guess)
                               : StartGuess(ocp, scenario, options, res.trim);
  SolveCold(aircraft, scenario, options, ocp, guess, solver, &res);
  if (res.Feasible()) return done();
  if (options.horizon_continuation) {
    const ContinuationPlan plan = DefaultHeadwindPlan(scenario);
    if (!plan.paths.empty()) RunPlan(aircraft, scenario, options, plan, solver, &res);
  }
  if (!res.Feasible() && !continuation_reason.empty())
    res.reason += continuation_reason;  // "; continuation: ... from the given landing ..."
  if (restore_feasibility && options.restore_feasibility && !res.Feasible() &&
      Clock::now() < options.solver.deadline)
    RestoreFeasibility(aircraft, scenario, options, ocp, solver, &res);
  return done();
}

// A free t_f (arrival_time.h): the search over fixed-t_f landings of this pipeline, those
// from the guess with all of it (the first with the caller's guess, if any), the pattern
// search's steps as a continuation's steps from the best landing.
GenerationResult GenerateWithFreeArrivalTime(const AircraftParams& aircraft,
                                             const Scenario& scenario,
                                             const GenerationOptions& options,
                                             InteriorPoint* solver) {
  GenerationResult res;
  if (RejectBeforeSolving(aircraft, scenario, options.start, &res) &&
      res.status == GenerationStatus::kInvalidInput)
    return res;
  // No headwind plan: its stretched t_f is what a free t_f replaces.
  GenerationOptions given = options;
  given.horizon_continuation = false;
  given.continuation_plan.reset();
  const GenerationOptions cold = NestedColdOptions(given);
  GenerationOptions step = StepOptions(given, ContinuationPlan());
  step.solver.max_iterations = options.arrival_time.max_step_iterations;
  bool first = true;
  auto solve = [&](double tf, FixedArrivalStart how, const GenerationResult* warm) {
    const Scenario s = scenario.WithArrivalTime(tf);
    GenerationOptions o = first ? given : cold;
    first = false;
    if (how == FixedArrivalStart::kGuess || how == FixedArrivalStart::kCertify) {
      return GenerateLandingWithin(aircraft, s, o, Clock::now(), solver,
                                   how == FixedArrivalStart::kCertify);
    }
    o = step;
    // A polish runs as long as a warm start may.
    if (how == FixedArrivalStart::kPolish)
      o.solver.max_iterations = options.warm_start_max_iterations > 0
                                    ? options.warm_start_max_iterations
                                    : options.solver.max_iterations;
    const ShootingTranscription to = BuildLandingOcp(aircraft, s, StartOf(s, options, warm->trim));
    o.initial_guess = TimeStretchedGuess(warm->trajectory, to);
    // With primal_dual_steps first from the primal-dual point: the landing's multipliers too,
    // node for node at the stretched times, when the two problems' rows match (a re-plan's
    // steps of one arc took twice its warm solve from the guess alone); then, when that has
    // not landed, from the stretched guess alone (the cold-start paths from it).
    const Trajectory& w = warm->trajectory;
    if (options.arrival_time.primal_dual_steps) {
      // The landing's own problem: this one when the t_f is the same (a polish).
      std::optional<ShootingTranscription> other;
      if (w.tf_index != to.tf_index) {
        const Scenario ws = scenario.WithArrivalTime(w.tf_index * w.dt);
        other = BuildLandingOcp(aircraft, ws, StartOf(ws, options, warm->trim));
      }
      const ShootingTranscription& from = other ? *other : to;
      Multipliers m;
      if (from.num_arcs == w.NumArcs() &&
          internal::MapMultipliers(
              from, to, warm->multipliers,
              [&](int j) { return internal::StretchedNode(j, to.tf_index, w.tf_index); }, &m)) {
        const auto t0 = Clock::now();
        GenerationResult r;
        if (!RejectBeforeSolving(aircraft, s, o.start, &r))
          SolveWarmStart(aircraft, s, o, to, *o.initial_guess, std::move(m), solver, &r);
        r.solve_seconds = Seconds(t0);
        if (r.Feasible() || r.status == GenerationStatus::kInvalidInput) return r;
      }
    }
    return GenerateLandingWithin(aircraft, s, o, Clock::now(), solver, false);
  };
  GenerationResult best =
      SearchArrivalTime(*scenario.tf_range, scenario.dt, scenario.tf, scenario.wind_us < 0.0, solve,
                        options.arrival_time, options.solver.deadline);
  if (options.log_progress) LOG(INFO) << "free arrival time: " << best.arrival_time->Describe();
  return best;
}

}  // namespace

namespace {

// GenerateLanding without its check of the solver's two derived fields: the nested calls (a
// continuation's cold start) pass the deadline on in options.solver.deadline.
GenerationResult GenerateNested(const AircraftParams& aircraft, const Scenario& scenario,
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
  InteriorPoint own;  // this call's solves on this thread, unless the caller keeps one
  InteriorPoint* solver = options.workspace ? options.workspace : &own;
  GenerationResult res = scenario.tf_range
                             ? GenerateWithFreeArrivalTime(aircraft, scenario, options, solver)
                             : GenerateLandingWithin(aircraft, scenario, options, start, solver);
  res.solve_seconds = Seconds(start);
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

}  // namespace

GenerationResult GenerateLanding(const AircraftParams& aircraft, const Scenario& scenario,
                                 const GenerationOptions& options) {
  // One knob a setting: the solver's threads and deadline are GenerateLanding's to set.
  const char* shadowed =
      options.solver.threads != InteriorPointOptions().threads
          ? "GenerationOptions::solver.threads: set from GenerationOptions::threads; set that"
      : options.solver.deadline != InteriorPointOptions().deadline
          ? "GenerationOptions::solver.deadline: set from GenerationOptions::max_seconds; set "
            "that"
          : nullptr;
  if (shadowed) {
    GenerationResult bad;
    bad.status = GenerationStatus::kInvalidInput;
    bad.reason = shadowed;
    return bad;
  }
  return GenerateNested(aircraft, scenario, options);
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
    os << "  stage " << GenerationStageName(s.stage);
    if (s.thrust_weight_factor != 1.0) os << " (thrust weight x" << s.thrust_weight_factor << ")";
    os << ": " << (s.converged ? "converged" : "not converged")
       << (s.message.empty() ? "" : " (" + s.message + ")") << ", " << s.iterations
       << " interior-point iterations (" << s.exact_iterations << " exact Hessian, "
       << s.inertia_corrections << " inertia corrections)";
    os << ", " << s.seconds << " s, J = " << s.objective << ", max defect " << s.max_defect
       << ", max violation " << s.max_violation << "\n";
  }
  os << "  verification (re-integrated inputs): max defect " << verification.max_defect
     << ", re-integration error " << verification.max_window_reintegration_error << " ("
     << kVerificationWindow << " s windows; " << verification.max_reintegration_error
     << " over the whole horizon), max violation " << verification.max_violation;
  if (!verification.worst_constraint.empty()) os << " (" << verification.worst_constraint << ")";
  os << ", RK4 vs 10 substeps " << verification.fine_integration_gap << "\n";
  os << "  first-order optimality: ||grad L||_inf = " << stationarity << ", KKT error " << kkt_error
     << "\n";
  os << "  phases: " << phases.Describe() << "\n";
  return os.str();
}

}  // namespace perchland
