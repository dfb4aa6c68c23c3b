#include "perchland/tracking/nmpc.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "perchland/internal/option_checks.h"
#include "perchland/model/dynamics.h"
#include "perchland/ocp/functors.h"
#include "perchland/ocp/internal/penalty.h"
#include "perchland/tracking/internal/tracking_functors.h"
#include "perchland/tracking/internal/tracking_sqp.h"

namespace perchland {

bool NmpcOptions::Validate(std::string* error) const {
  return internal::OptionChecks("NmpcOptions")
      .Above("time_budget", time_budget, 0.0, /*allow_infinity=*/true)
      .AtLeast("max_sqp_iterations", max_sqp_iterations, 1)
      .Above("kkt_tolerance", kkt_tolerance, 0.0)
      .Above("constraint_tolerance", constraint_tolerance, 0.0)
      .Above("soft_weight", soft_weight, 0.0)
      .AtLeast("max_outer_iterations", max_outer_iterations, 1)
      .AtLeast("max_inner_iterations", max_inner_iterations, 1)
      .Above("penalty", penalty, 0.0)
      .Above("violation_tolerance", violation_tolerance, 0.0)
      .Done(error);
}

namespace {

// The tracker's preconditions, as std::invalid_argument.
void CheckTrackerInputs(const Scenario& s, const Trajectory& ref, const NmpcOptions& o) {
  std::string error;
  if (!o.Validate(&error)) throw std::invalid_argument(error);
  if (s.nmpc.horizon < 1) throw std::invalid_argument("NmpcTracker: horizon below one arc");
  if (ref.NumArcs() < 1 || ref.states.rows() != ref.NumArcs() + 1)
    throw std::invalid_argument("NmpcTracker: the reference has no arcs, or not one node more");
  if (std::abs(ref.dt - s.dt) > 1e-9 * s.dt) {
    std::ostringstream os;
    os << "NmpcTracker: the reference's dt " << ref.dt << " s is not the scenario's " << s.dt
       << " s";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

struct NmpcTracker::Impl {
  using Clock = std::chrono::steady_clock;

  Impl(const AircraftParams& aircraft, const Scenario& s, const Trajectory& ref,
       const NmpcOptions& o)
      : scenario(s), reference(ref), options(o), n(s.nmpc.horizon) {
    const Wind wind = s.SteadyWind();
    defect = std::make_shared<ShootingDefect>(aircraft, wind, s.dt);
    StateConstraintSet set;
    set.alpha = s.nmpc.alpha;
    set.theta = s.nmpc.theta;
    set.omega_y = s.nmpc.omega_y;
    state_bounds = std::make_shared<StateConstraints>(BoundsOf(set), wind);
    corridor = std::make_shared<LineOfSightCorridor>(s.nmpc, wind);
    input_bounds = std::make_shared<InputConstraints>(InputBoundsOf(s.delta_e, s.delta_t));
    ns = state_bounds->Size();
    nc = corridor->Size();
    ni = input_bounds->Size();
    x = StateMatrix::Zero(n + 1, kStateSize);
    u = InputMatrix::Zero(n, kInputSize);
    xr = StateMatrix::Zero(n + 1, kStateSize);
    ur = InputMatrix::Zero(n, kInputSize);
    lambda = Eigen::VectorXd::Zero(kStateSize * n);
    mu_state = Eigen::VectorXd::Zero(ns * (n + 1));
    mu_corridor = Eigen::VectorXd::Zero(nc * (n + 1));
    mu_input = Eigen::VectorXd::Zero(ni * n);
    rho = o.penalty;
    internal::TrackingOcp tocp;
    tocp.horizon = n;
    tocp.defect = defect;
    tocp.state_bounds = state_bounds;
    tocp.corridor = corridor;
    tocp.input_bounds = input_bounds;
    for (int i = 0; i < kStateSize; ++i) {
      tocp.qx[i] = s.nmpc.Qx[i];
      tocp.qxf[i] = s.nmpc.terminal_factor * s.nmpc.Qx[i];
    }
    for (int i = 0; i < kInputSize; ++i) tocp.qu[i] = s.nmpc.Qu[i];
    sqp = std::make_unique<internal::TrackingSqp>(std::move(tocp));
    if (o.method == NmpcMethod::kPenaltyLevenbergMarquardt) Build();
  }

  double* X(int j) { return x.data() + kStateSize * j; }
  double* U(int j) { return u.data() + kInputSize * j; }

  void Build() {
    for (int j = 0; j <= n; ++j) problem.AddParameterBlock(X(j), kStateSize);
    for (int j = 0; j < n; ++j) problem.AddParameterBlock(U(j), kInputSize);
    problem.SetParameterBlockConstant(X(0));  // the measured state
    std::array<double, 6> qx, qxf;
    for (int i = 0; i < 6; ++i) {
      qx[i] = scenario.nmpc.Qx[i];
      qxf[i] = scenario.nmpc.terminal_factor * scenario.nmpc.Qx[i];
    }
    const std::array<double, 2> qu = {scenario.nmpc.Qu[0], scenario.nmpc.Qu[1]};
    for (int j = 0; j < n; ++j) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PenalizedDefect, kStateSize, kStateSize, kInputSize,
                                          kStateSize>(
              new PenalizedDefect(defect, lambda.data() + kStateSize * j, &rho)),
          nullptr, X(j), U(j), X(j + 1));
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<WeightedError<2>, 2, kInputSize>(
                                   new WeightedError<2>(qu, ur.data() + kInputSize * j)),
                               nullptr, U(j));
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PenalizedInequality<InputConstraints>, ceres::DYNAMIC,
                                          kInputSize>(
              new PenalizedInequality<InputConstraints>(input_bounds, mu_input.data() + ni * j,
                                                        &rho),
              ni),
          nullptr, U(j));
    }
    for (int j = 1; j <= n; ++j) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<WeightedError<6>, 6, kStateSize>(
              new WeightedError<6>(j == n ? qxf : qx, xr.data() + kStateSize * j)),
          nullptr, X(j));
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PenalizedInequality<StateConstraints>, ceres::DYNAMIC,
                                          kStateSize>(
              new PenalizedInequality<StateConstraints>(state_bounds, mu_state.data() + ns * j,
                                                        &rho),
              ns),
          nullptr, X(j));
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PenalizedInequality<LineOfSightCorridor>, ceres::DYNAMIC,
                                          kStateSize>(
              new PenalizedInequality<LineOfSightCorridor>(corridor, mu_corridor.data() + nc * j,
                                                           &rho),
              nc),
          nullptr, X(j));
    }
  }

  // Max |defect| and max positive inequality at the current arrays.
  void Violations(double* max_defect, double* max_violation, Eigen::VectorXd* c,
                  Eigen::VectorXd* gs, Eigen::VectorXd* gc, Eigen::VectorXd* gi) {
    c->resize(kStateSize * n);
    gs->setZero(ns * (n + 1));
    gc->setZero(nc * (n + 1));
    gi->resize(ni * n);
    for (int j = 0; j < n; ++j) {
      (*defect)(X(j), U(j), X(j + 1), c->data() + kStateSize * j);
      (*input_bounds)(U(j), gi->data() + ni * j);
    }
    for (int j = 1; j <= n; ++j) {
      (*state_bounds)(X(j), gs->data() + ns * j);
      (*corridor)(X(j), gc->data() + nc * j);
    }
    *max_defect = c->cwiseAbs().maxCoeff();
    *max_violation = std::max({0.0, gs->maxCoeff(), gc->maxCoeff(), gi->maxCoeff()});
  }

  // The reference window of step k (held at the reference's last node past its end).
  void SetWindow(int k) {
    const int last_node = static_cast<int>(reference.states.rows()) - 1;
    for (int j = 0; j <= n; ++j) xr.row(j) = reference.states.row(std::min(k + j, last_node));
    for (int j = 0; j < n; ++j) ur.row(j) = reference.inputs.row(std::min(k + j, last_node - 1));
  }

  // The previous plan's inputs one arc on, the last one from the reference window.
  void ShiftInputs() {
    for (int j = 0; j + 1 < n; ++j) u.row(j) = u.row(j + 1);
    u.row(n - 1) = ur.row(n - 1);
  }

  NmpcStepReport Step(int k, const State& measured) {
    return options.method == NmpcMethod::kSqp ? SqpStep(k, measured) : PenaltyStep(k, measured);
  }

  NmpcStepReport SqpStep(int k, const State& measured) {
    const auto start = Clock::now();
    NmpcStepReport rep;
    SetWindow(k);
    // Warm start: the previous plan's inputs shifted by one arc (the last one from the
    // reference) and its multipliers alike; states simulated from the measurement.
    if (warm) {
      ShiftInputs();
      sqp->ShiftMultipliers();
    } else {
      u = ur;
      sqp->ResetMultipliers();
    }
    x.row(0) = measured.transpose();
    for (int j = 0; j < n; ++j) x.row(j + 1) = defect->Propagate(X(j), U(j)).transpose();
    const InputMatrix u_start = u;
    internal::TrackingSqpOptions so;
    so.max_iterations = options.max_sqp_iterations;
    so.tolerance = options.kkt_tolerance;
    so.constraint_tolerance = options.constraint_tolerance;
    so.exact_hessian = options.exact_hessian;
    so.soft_weight = options.soft_weight;
    so.time_limit = options.time_budget;
    const internal::TrackingSqpSummary sum = sqp->Solve(xr, ur, so, &x, &u);
    rep.converged = sum.converged;
    rep.softened = sum.softened;
    rep.outer_iterations = sum.iterations;
    rep.inner_iterations = sum.qp_iterations;
    rep.objective = sum.objective;
    rep.stationarity = sum.stationarity;
    rep.max_defect = sum.max_defect;
    rep.max_violation = sum.max_violation;
    if (!x.allFinite() || !u.allFinite()) {
      u = u_start;
      rep.fallback = true;
      warm = false;
    } else {
      warm = true;
    }
    Finish(start, &rep);
    return rep;
  }

  // The tracking cost of the current plan (docs/method.md, "NMPC tracking", as the SQP's
  // objective).
  double PlanCost() const {
    double f = 0.0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < kInputSize; ++i)
        f += scenario.nmpc.Qu[i] * std::pow(u(j, i) - ur(j, i), 2);
    for (int j = 1; j <= n; ++j) {
      const double w = j == n ? scenario.nmpc.terminal_factor : 1.0;
      for (int i = 0; i < kStateSize; ++i)
        f += w * scenario.nmpc.Qx[i] * std::pow(x(j, i) - xr(j, i), 2);
    }
    return f;
  }

  // Clamps the input to U, stamps the time and the status.
  void Finish(Clock::time_point start, NmpcStepReport* rep) {
    rep->input = u.row(0).transpose();
    rep->input[kDeltaE] = std::clamp(rep->input[kDeltaE], scenario.delta_e.lo, scenario.delta_e.hi);
    rep->input[kDeltaT] = std::clamp(rep->input[kDeltaT], scenario.delta_t.lo, scenario.delta_t.hi);
    rep->solve_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (rep->solve_seconds > options.time_budget) rep->over_budget = true;
    rep->status = rep->fallback      ? NmpcStepStatus::kFallback
                  : rep->over_budget ? NmpcStepStatus::kOverBudget
                  : rep->converged   ? NmpcStepStatus::kConverged
                                     : NmpcStepStatus::kNotConverged;
  }

  NmpcStepReport PenaltyStep(int k, const State& measured) {
    const auto start = Clock::now();
    NmpcStepReport rep;
    SetWindow(k);
    // Warm start: the previous inputs shifted by one arc (the last one from the reference),
    // multipliers shifted alike; states re-simulated from the measurement so that the start
    // has no defects.
    if (warm) {
      ShiftInputs();
      for (int j = 0; j + 1 < n; ++j)
        lambda.segment<kStateSize>(kStateSize * j) =
            lambda.segment<kStateSize>(kStateSize * (j + 1));
      lambda.tail<kStateSize>().setZero();
      Shift(&mu_state, ns, n + 1);
      Shift(&mu_corridor, nc, n + 1);
      Shift(&mu_input, ni, n);
    } else {
      u = ur;
      lambda.setZero();
      mu_state.setZero();
      mu_corridor.setZero();
      mu_input.setZero();
    }
    x.row(0) = measured.transpose();
    for (int j = 0; j < n; ++j) x.row(j + 1) = defect->Propagate(X(j), U(j)).transpose();
    const InputMatrix u_start = u;

    ceres::Solver::Options so;
    so.linear_solver_type = options.linear_solver;
    so.max_num_iterations = options.max_inner_iterations;
    so.logging_type = ceres::SILENT;
    so.num_threads = 1;
    so.function_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-10;
    Eigen::VectorXd c, gs, gc, gi;
    bool failed = false;
    for (int outer = 0; outer < options.max_outer_iterations; ++outer) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (elapsed >= options.time_budget) {
        rep.over_budget = true;
        break;
      }
      so.max_solver_time_in_seconds = options.time_budget - elapsed;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      rep.outer_iterations = outer + 1;
      rep.inner_iterations += static_cast<int>(summary.iterations.size()) - 1;
      if (summary.termination_type == ceres::FAILURE || !x.allFinite() || !u.allFinite()) {
        failed = true;
        break;
      }
      Violations(&rep.max_defect, &rep.max_violation, &c, &gs, &gc, &gi);
      lambda += rho * c;
      mu_state = (mu_state + rho * gs).cwiseMax(0.0);
      mu_corridor = (mu_corridor + rho * gc).cwiseMax(0.0);
      mu_input = (mu_input + rho * gi).cwiseMax(0.0);
      if (std::max(rep.max_defect, rep.max_violation) <= options.violation_tolerance) {
        rep.converged = true;
        break;
      }
    }
    if (failed) {
      // The best input known to be sane: the shifted previous plan.
      u = u_start;
      rep.fallback = true;
      warm = false;
    } else {
      warm = true;
    }
    rep.objective = PlanCost();
    Finish(start, &rep);
    return rep;
  }

  static void Shift(Eigen::VectorXd* v, int block, int count) {
    for (int j = 0; j + 1 < count; ++j)
      v->segment(block * j, block) = v->segment(block * (j + 1), block);
    v->segment(block * (count - 1), block).setZero();
  }

  Scenario scenario;
  Trajectory reference;
  NmpcOptions options;
  int n;
  std::shared_ptr<ShootingDefect> defect;
  std::shared_ptr<StateConstraints> state_bounds;
  std::shared_ptr<LineOfSightCorridor> corridor;
  std::shared_ptr<InputConstraints> input_bounds;
  int ns = 0, nc = 0, ni = 0;
  StateMatrix x, xr;
  InputMatrix u, ur;
  Eigen::VectorXd lambda, mu_state, mu_corridor, mu_input;
  double rho = 1.0;
  bool warm = false;
  std::unique_ptr<internal::TrackingSqp> sqp;
  ceres::Problem problem;
};

const char* NmpcStepStatusName(NmpcStepStatus status) {
  switch (status) {
    case NmpcStepStatus::kConverged:
      return "converged";
    case NmpcStepStatus::kNotConverged:
      return "not_converged";
    case NmpcStepStatus::kOverBudget:
      return "over_budget";
    case NmpcStepStatus::kFallback:
      return "fallback";
  }
  return "?";
}

NmpcTracker::NmpcTracker(const AircraftParams& aircraft, const Scenario& scenario,
                         const Trajectory& reference, const NmpcOptions& options)
    : impl_((CheckTrackerInputs(scenario, reference, options),
             std::make_unique<Impl>(aircraft, scenario, reference, options))) {}
NmpcTracker::~NmpcTracker() = default;
NmpcStepReport NmpcTracker::Step(int k, const State& measured) { return impl_->Step(k, measured); }
void NmpcTracker::Reset() { impl_->warm = false; }
const StateMatrix& NmpcTracker::PredictedStates() const { return impl_->x; }
const InputMatrix& NmpcTracker::PredictedInputs() const { return impl_->u; }

}  // namespace perchland
