#include "perchland/tracking/nmpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "perchland/internal/option_checks.h"
#include "perchland/ocp/ocp_factory.h"
#include "perchland/tracking/internal/tracking_sqp.h"

namespace perchland {

bool NmpcOptions::Validate(std::string* error) const {
  return internal::OptionChecks("NmpcOptions")
      .Above("time_budget", time_budget, 0.0, /*allow_infinity=*/true)
      .AtLeast("max_sqp_iterations", max_sqp_iterations, 1)
      .Above("kkt_tolerance", kkt_tolerance, 0.0)
      .Above("constraint_tolerance", constraint_tolerance, 0.0)
      .Above("soft_weight", soft_weight, 0.0)
      .Done(error);
}

namespace {

// A reference's preconditions, as std::invalid_argument.
void CheckReference(const Scenario& s, const Trajectory& ref) {
  if (ref.NumArcs() < 1 || ref.states.rows() != ref.NumArcs() + 1)
    throw std::invalid_argument("NmpcTracker: the reference has no arcs, or not one node more");
  if (std::abs(ref.dt - s.dt) > 1e-9 * s.dt) {
    std::ostringstream os;
    os << "NmpcTracker: the reference's dt " << ref.dt << " s is not the scenario's " << s.dt
       << " s";
    throw std::invalid_argument(os.str());
  }
}

// The tracker's preconditions, as std::invalid_argument.
void CheckTrackerInputs(const Scenario& s, const Trajectory& ref, const NmpcOptions& o) {
  std::string error;
  if (!o.Validate(&error)) throw std::invalid_argument(error);
  if (s.nmpc.horizon < 1) throw std::invalid_argument("NmpcTracker: horizon below one arc");
  CheckReference(s, ref);
}

}  // namespace

struct NmpcTracker::Impl {
  using Clock = std::chrono::steady_clock;

  Impl(const AircraftParams& aircraft, const Scenario& s, const Trajectory& ref,
       const NmpcOptions& o)
      : scenario(s), reference(ref), options(o), n(s.nmpc.horizon) {
    TrackingOcp tocp = BuildTrackingOcp(aircraft, s);
    defect = tocp.defect;
    cost = tocp.cost;
    wind_handles.defect = tocp.defect;
    wind_handles.node_constraints = tocp.node_constraints;
    sqp = std::make_unique<internal::TrackingSqp>(std::move(tocp.ocp));
    x = StateMatrix::Zero(n + 1, kStateSize);
    u = InputMatrix::Zero(n, kInputSize);
    xr = StateMatrix::Zero(n + 1, kStateSize);
    ur = InputMatrix::Zero(n, kInputSize);
    u_start = InputMatrix::Zero(n, kInputSize);
    sqp_options.max_iterations = o.max_sqp_iterations;
    sqp_options.tolerance = o.kkt_tolerance;
    sqp_options.constraint_tolerance = o.constraint_tolerance;
    sqp_options.exact_hessian = o.exact_hessian;
    sqp_options.soft_weight = o.soft_weight;
    sqp_options.time_limit = o.time_budget;
  }

  double* X(int j) { return x.data() + kStateSize * j; }
  double* U(int j) { return u.data() + kInputSize * j; }

  // The reference window of step k (held at the reference's first node before its start and
  // its last node past its end).
  void SetWindow(int k) {
    const int last_node = static_cast<int>(reference.states.rows()) - 1;
    auto node = [&](int j, int last) { return std::clamp(k - first_step + j, 0, last); };
    for (int j = 0; j <= n; ++j) xr.row(j) = reference.states.row(node(j, last_node));
    for (int j = 0; j < n; ++j) ur.row(j) = reference.inputs.row(node(j, last_node - 1));
    cost->SetReference(xr, ur);
  }

  // The previous plan's inputs one arc on, the last one from the reference window.
  void ShiftInputs() {
    for (int j = 0; j + 1 < n; ++j) u.row(j) = u.row(j + 1);
    u.row(n - 1) = ur.row(n - 1);
  }

  NmpcStepReport Step(int k, const State& measured) {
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
    u_start = u;
    const internal::TrackingSqpSummary sum = sqp->Solve(sqp_options, &x, &u);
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

  // Clamps the input to U, stamps the time (and the budget flag).
  void Finish(Clock::time_point start, NmpcStepReport* rep) {
    rep->input = u.row(0).transpose();
    rep->input[kDeltaE] = std::clamp(rep->input[kDeltaE], scenario.delta_e.lo, scenario.delta_e.hi);
    rep->input[kDeltaT] = std::clamp(rep->input[kDeltaT], scenario.delta_t.lo, scenario.delta_t.hi);
    rep->solve_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (rep->solve_seconds > options.time_budget) rep->over_budget = true;
  }

  Scenario scenario;
  Trajectory reference;
  int first_step = 0;  // the step of the reference's node 0
  NmpcOptions options;
  int n;
  std::shared_ptr<const ShootingDefect> defect;
  std::shared_ptr<TrackingErrorCost> cost;  // the problem's, its window moved each step
  TrackingOcp wind_handles;  // the defect and constraints only, for SetSteadyWind, SetModel
  StateMatrix x, xr;
  InputMatrix u, ur, u_start;
  internal::TrackingSqpOptions sqp_options;
  bool warm = false;
  std::unique_ptr<internal::TrackingSqp> sqp;
};

NmpcStepStatus NmpcStepReport::status() const {
  return fallback      ? NmpcStepStatus::kFallback
         : over_budget ? NmpcStepStatus::kOverBudget
         : converged   ? NmpcStepStatus::kConverged
                       : NmpcStepStatus::kNotConverged;
}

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
void NmpcTracker::SetReference(const Trajectory& reference, int first_step) {
  CheckReference(impl_->scenario, reference);
  if (first_step < 0) throw std::invalid_argument("NmpcTracker::SetReference: first_step < 0");
  impl_->reference = reference;
  impl_->first_step = first_step;
}
void NmpcTracker::SetSteadyWind(const Wind& wind) {
  if (!std::isfinite(wind.us) || !std::isfinite(wind.ws))
    throw std::invalid_argument("NmpcTracker::SetSteadyWind: the wind is not finite");
  impl_->wind_handles.SetSteadyWind(wind);
}
Wind NmpcTracker::SteadyWind() const { return impl_->defect->wind(); }

void NmpcTracker::SetModel(const AircraftParams& aircraft) {
  const std::vector<std::string> problems = ValidateAircraft(aircraft);
  if (!problems.empty()) throw std::invalid_argument("NmpcTracker::SetModel: " + problems.front());
  impl_->wind_handles.SetAircraft(aircraft);
}

const AircraftParams& NmpcTracker::Model() const { return impl_->defect->aircraft(); }
void NmpcTracker::Reset() { impl_->warm = false; }
const StateMatrix& NmpcTracker::PredictedStates() const { return impl_->x; }
const InputMatrix& NmpcTracker::PredictedInputs() const { return impl_->u; }

}  // namespace perchland
