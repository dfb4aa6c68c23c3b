#include "perchland/generation/continuation.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace perchland {

const char* ContinuationQuantityName(ContinuationQuantity q) {
  switch (q) {
    case ContinuationQuantity::kFinalTime:
      return "t_f";
    case ContinuationQuantity::kWind:
      return "u_s";
  }
  return "?";
}

namespace {

// The point a leg reaches from `at` (its start) when its quantity is `value`.
ContinuationPoint Along(const ContinuationLeg& leg, const ContinuationPoint& at, double value) {
  ContinuationPoint p = at;
  if (leg.quantity == ContinuationQuantity::kFinalTime) {
    p.tf = value;
  } else {
    p.wind_us = value;
    p.tf = at.tf + leg.tf_per_wind * (value - at.wind_us);
  }
  return p;
}

double ValueOf(ContinuationQuantity q, const ContinuationPoint& p) {
  return q == ContinuationQuantity::kFinalTime ? p.tf : p.wind_us;
}

std::string RuleText(const ContinuationStepRule& r) {
  std::ostringstream os;
  os << "step " << r.step;
  if (r.max_step > r.step) os << " up to " << r.max_step;
  if (r.max_step == r.step) os << ", regrowing";
  return os.str();
}

bool RuleValid(const ContinuationStepRule& r) {
  return std::isfinite(r.step) && r.min_step > 0.0 && r.min_step <= r.step &&
         std::isfinite(r.max_step);
}

}  // namespace

ContinuationPoint ContinuationPath::End() const {
  ContinuationPoint p = start;
  for (const ContinuationLeg& leg : legs) p = Along(leg, p, leg.to);
  return p;
}

namespace {

// "; u_s to -3 (step 0.5, t_f -10 s per m/s, L retries)" for each leg.
std::string LegsText(const std::vector<ContinuationLeg>& legs) {
  std::ostringstream os;
  for (const ContinuationLeg& leg : legs) {
    os << "; " << ContinuationQuantityName(leg.quantity) << " to " << leg.to << " ("
       << RuleText(leg.rule);
    if (leg.quantity == ContinuationQuantity::kWind && leg.tf_per_wind != 0.0)
      os << ", t_f " << leg.tf_per_wind << " s per m/s";
    if (leg.l_retry) os << ", L retries";
    os << ")";
  }
  return os.str();
}

// Checks that `legs` chain from `at` (each starts where the previous one ends) and that every
// step rule can move; moves `at` to where they end. Appends the first problem to *os, its
// place named by `where` ("path 1" ...).
bool LegsChain(const std::vector<ContinuationLeg>& legs, const std::string& where,
               ContinuationPoint* at, std::ostringstream* os) {
  for (size_t j = 0; j < legs.size(); ++j) {
    const ContinuationLeg& leg = legs[j];
    const double from = ValueOf(leg.quantity, *at);
    if (std::abs(leg.from - from) > 1e-9) {
      *os << where << ", leg " << j << ": starts at " << ContinuationQuantityName(leg.quantity)
          << " = " << leg.from << " but the path is at " << from;
      return false;
    }
    if (!std::isfinite(leg.to) || !RuleValid(leg.rule) ||
        (leg.l_retry && !RuleValid(*leg.l_retry))) {
      *os << where << ", leg " << j << ": a step rule needs 0 < min_step <= step";
      return false;
    }
    *at = Along(leg, *at, leg.to);
    // Legs are linear in their quantity, so a positive t_f at both ends stays positive.
    if (!(at->tf > 0.0) || !std::isfinite(at->tf)) {
      *os << where << ", leg " << j << ": ends at t_f = " << at->tf << " s (must be positive)";
      return false;
    }
  }
  return true;
}

bool SamePoint(const ContinuationPoint& a, const ContinuationPoint& b) {
  return std::abs(a.wind_us - b.wind_us) <= 1e-9 && std::abs(a.tf - b.tf) <= 1e-9;
}

}  // namespace

std::string ContinuationPath::Describe() const {
  std::ostringstream os;
  os << (start_kind == ContinuationStartKind::kGivenLanding
             ? "from the given landing"
             : (start_kind == ContinuationStartKind::kDirectSolve ? "from the direct solve"
                                                                  : "from the guess"))
     << " at u_s = " << start.wind_us << ", t_f = " << start.tf << LegsText(legs);
  return os.str();
}

std::string ContinuationPlan::Describe() const {
  std::ostringstream os;
  for (size_t i = 0; i < paths.size(); ++i) os << (i ? " | else " : "") << paths[i].Describe();
  if (end_excursion_wind > 0.0)
    os << " | at the end, " << end_excursion_wind << " m/s stronger and back";
  if (!end_round_trip.empty()) os << " | then out and back" << LegsText(end_round_trip);
  return os.str();
}

bool ContinuationPlan::Validate(std::string* error) const {
  std::ostringstream os;
  if (max_iterations_per_solve < 1) os << "max_iterations_per_solve must be >= 1";
  if (stall_iterations_per_step < 0) os << "stall_iterations_per_step must be >= 0";
  if (max_iterations_to_exact_per_step < 0) os << "max_iterations_to_exact_per_step must be >= 0";
  if (!std::isfinite(exact_hessian_after_error_per_step))
    os << "exact_hessian_after_error_per_step must be finite";
  if (!(second_order_correction_infeasibility_per_step >= 0.0))
    os << "second_order_correction_infeasibility_per_step must be >= 0";
  if (!(end_excursion_wind >= 0.0) || !std::isfinite(end_excursion_wind))
    os << "end_excursion_wind must be finite and >= 0";
  for (size_t i = 0; i < paths.size() && os.tellp() == 0; ++i) {
    ContinuationPoint at = paths[i].start;
    if (!(at.tf > 0.0) || !std::isfinite(at.tf) || !std::isfinite(at.wind_us)) {
      os << "path " << i << ": starts at (u_s = " << at.wind_us << ", t_f = " << at.tf
         << "), needs a finite wind and a positive t_f";
      break;
    }
    if ((paths[i].start_kind == ContinuationStartKind::kGivenLanding) !=
        paths[i].start_landing.has_value()) {
      os << "path " << i << ": a start_landing goes with (and only with) kGivenLanding";
      break;
    }
    if (const Trajectory* l = paths[i].start_landing ? &*paths[i].start_landing : nullptr;
        l && !(l->dt > 0.0 && l->NumArcs() >= 1 && l->states.rows() == l->NumArcs() + 1 &&
               l->tf_index >= 1 && l->tf_index <= l->NumArcs() &&
               std::abs(l->tf_index * l->dt - at.tf) <= 0.5 * l->dt)) {
      os << "path " << i << ": the start_landing needs a grid (dt > 0, N >= 1 arcs, N + 1 "
         << "states) with its t_f node at the start's t_f = " << at.tf << " s";
      break;
    }
    if (!LegsChain(paths[i].legs, "path " + std::to_string(i), &at, &os)) break;
    if (i > 0) {
      const ContinuationPoint a = paths[0].End(), b = paths[i].End();
      if (!SamePoint(a, b))
        os << "path " << i << " ends at (u_s = " << b.wind_us << ", t_f = " << b.tf
           << "), elsewhere than path 0 (u_s = " << a.wind_us << ", t_f = " << a.tf << ")";
    }
  }
  if (os.tellp() == 0 && !end_round_trip.empty()) {
    const ContinuationPoint end = paths.empty() ? ContinuationPoint() : paths[0].End();
    ContinuationPoint at = end;
    if (LegsChain(end_round_trip, "end_round_trip", &at, &os) && !SamePoint(at, end))
      os << "end_round_trip ends at (u_s = " << at.wind_us << ", t_f = " << at.tf
         << "), not at the end (u_s = " << end.wind_us << ", t_f = " << end.tf << ")";
  }
  if (error) *error = "ContinuationPlan: " + os.str();
  return os.tellp() == 0;
}

namespace {

// The state of one RunContinuationPlan.
class PlanRunner {
 public:
  PlanRunner(const ContinuationPlan& plan, const ContinuationSolve& solve,
             std::chrono::steady_clock::time_point deadline, bool log)
      : plan_(plan), solve_(solve), deadline_(deadline), log_(log) {}

  ContinuationOutcome Run() {
    for (size_t i = 0; i < plan_.paths.size() && !out_.reached; ++i) {
      if (i > 0) path_ << "; else ";
      out_.reached = RunPath(plan_.paths[i]);
    }
    if (out_.reached && plan_.end_excursion_wind > 0.0) EndExcursion();
    if (out_.reached && !plan_.end_round_trip.empty()) EndRoundTrip();
    out_.path = path_.str();
    return std::move(out_);
  }

 private:
  bool TimeLeft() const { return std::chrono::steady_clock::now() < deadline_; }

  // One step at `p` from landing_ (or a start from the guess); true when feasible, landing_
  // then updated.
  bool Solve(const ContinuationPoint& p, const ContinuationStartKind* start, const char* what) {
    out_.last = start ? solve_(p, nullptr, *start)
                      : solve_(p, &landing_, ContinuationStartKind::kGivenLanding);
    ++out_.solves;
    const StageReport t = out_.last.Totals();
    out_.totals.iterations += t.iterations;
    out_.totals.exact_iterations += t.exact_iterations;
    out_.totals.inertia_corrections += t.inertia_corrections;
    const bool ok = out_.last.Feasible();
    if (log_)
      LOG(INFO) << what << " continuation: u_s = " << p.wind_us << " m/s, t_f = " << p.tf
                << " s: " << GenerationStatusName(out_.last.status)
                << ", J = " << out_.last.objective << ", " << t.iterations << " iterations, "
                << out_.last.solve_seconds << " s";
    if (ok) landing_ = out_.last.trajectory;
    return ok;
  }

  bool RunPath(const ContinuationPath& path) {
    at_ = path.start;
    if (path.start_kind == ContinuationStartKind::kGivenLanding) {
      landing_ = *path.start_landing;
      path_ << "from the given landing at u_s = " << at_.wind_us;
    } else {
      if (!TimeLeft()) return false;
      const bool ok = Solve(at_, &path.start_kind, "start");
      path_ << "u_s = " << at_.wind_us << ", t_f = " << at_.tf << " from the guess "
            << (ok ? "solved" : "failed");
      if (path.start_kind == ContinuationStartKind::kDirectSolve) {
        if (out_.last.trajectory.states.rows() == 0) return false;
        landing_ = out_.last.trajectory;  // the guess of the first step, even unconverged
      } else if (!ok) {
        return false;
      }
    }
    for (const ContinuationLeg& leg : path.legs) {
      const bool ok = RunLeg(leg, leg.rule, Along(leg, at_, leg.to));
      path_ << ", " << ContinuationQuantityName(leg.quantity) << " to "
            << ValueOf(leg.quantity, at_);
      if (!ok) {
        path_ << " (stopped)";
        return false;
      }
    }
    return true;
  }

  // Moves at_ to `target` along the leg's quantity by `rule`; when the leg has an l_retry rule
  // a failed wind step is tried again as an L (its t_f part by that rule) before it is halved.
  bool RunLeg(const ContinuationLeg& leg, const ContinuationStepRule& rule,
              const ContinuationPoint& target) {
    const ContinuationQuantity q = leg.quantity;
    const double goal = ValueOf(q, target);
    double step = rule.step;
    bool after_failure = false;  // the last solve of the leg failed
    while (std::abs(ValueOf(q, at_) - goal) > 1e-9) {
      if (!TimeLeft()) return false;
      const double now = ValueOf(q, at_);
      const double value = goal > now ? std::min(goal, now + step) : std::max(goal, now - step);
      const ContinuationPoint next = q == ContinuationQuantity::kWind
                                         ? Along(leg, at_, value)
                                         : ContinuationPoint{at_.wind_us, value};
      bool reached = Solve(next, nullptr, ContinuationQuantityName(q));
      if (!reached && leg.l_retry) reached = TryLShapedStep(leg, next);
      if (!reached) {
        step = 0.5 * std::min(step, std::abs(value - now));  // shorter than the failed step
        if (step < rule.min_step) return false;
        after_failure = true;
        continue;
      }
      at_ = next;
      // No growth on the success right after a failure (as step-size control of ODE solvers
      // after a rejected step): the step that just failed would be tried again at once.
      if (rule.max_step >= rule.step && !after_failure) step = std::min(2 * step, rule.max_step);
      after_failure = false;
    }
    return true;
  }

  // From the end (at_, landing_, out_.last): the stronger headwind at the same t_f, then back;
  // keeps whichever landing at the end is lower.
  void EndExcursion() {
    const ContinuationPoint end = at_;
    GenerationResult reached = out_.last;
    const ContinuationPoint out{end.wind_us - plan_.end_excursion_wind, end.tf};
    const bool lower = TimeLeft() && Solve(out, nullptr, "excursion") && TimeLeft() &&
                       Solve(end, nullptr, "excursion back") &&
                       out_.last.objective < reached.objective;
    path_ << ", excursion to " << out.wind_us << (lower ? " kept" : " not kept");
    if (!lower) {
      out_.last = std::move(reached);
      landing_ = out_.last.trajectory;
    }
    at_ = end;
  }

  // From the end: the round trip's legs out and back; keeps whichever landing at the end is
  // lower (the one before when a leg fails).
  void EndRoundTrip() {
    const ContinuationPoint end = at_;
    GenerationResult reached = out_.last;
    const Trajectory landing = landing_;
    bool back = true;
    for (const ContinuationLeg& leg : plan_.end_round_trip) {
      back = RunLeg(leg, leg.rule, Along(leg, at_, leg.to));
      if (!back) break;
    }
    const bool lower = back && out_.last.objective < reached.objective;
    path_ << ", round trip " << (back ? (lower ? "kept" : "not kept") : "failed");
    if (!lower) {
      out_.last = std::move(reached);
      landing_ = landing;
    }
    at_ = end;
  }

  // The wind of `next` at the current t_f, then t_f over to next.tf. On failure at_ and
  // landing_ are as before.
  bool TryLShapedStep(const ContinuationLeg& leg, const ContinuationPoint& next) {
    const ContinuationPoint corner{next.wind_us, at_.tf};
    const ContinuationPoint before = at_;
    const Trajectory landing_before = landing_;
    if (!Solve(corner, nullptr, "wind (L)")) return false;
    at_ = corner;
    ContinuationLeg tf_leg;  // no l_retry of its own: no L inside an L
    tf_leg.quantity = ContinuationQuantity::kFinalTime;
    if (RunLeg(tf_leg, *leg.l_retry, next)) {
      path_ << ", L at " << next.wind_us << " m/s";
      return true;
    }
    at_ = before;
    landing_ = landing_before;
    return false;
  }

  const ContinuationPlan& plan_;
  const ContinuationSolve& solve_;
  const std::chrono::steady_clock::time_point deadline_;
  const bool log_;
  ContinuationOutcome out_;
  ContinuationPoint at_;
  Trajectory landing_;  // the last feasible landing, the next solve's guess
  std::ostringstream path_;
};

}  // namespace

ContinuationOutcome RunContinuationPlan(const ContinuationPlan& plan,
                                        const ContinuationSolve& solve,
                                        std::chrono::steady_clock::time_point deadline,
                                        bool log_progress) {
  std::string error;
  if (!plan.Validate(&error)) throw std::invalid_argument("RunContinuationPlan: " + error);
  const auto start = std::chrono::steady_clock::now();
  ContinuationOutcome out = PlanRunner(plan, solve, deadline, log_progress).Run();
  out.totals.stage = GenerationStage::kHorizonContinuation;
  out.totals.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// The default plan's numbers (docs/method.md, "Continuation").
namespace {
constexpr double kTfStep = 2.0;     // [s] t_f leg at the wind
constexpr double kMinTfStep = 0.2;  // [s]
constexpr double kWindStep = 0.5;   // [m/s] wind leg past the anchor
constexpr double kMinWindStep = 0.125;
constexpr double kMaxLTfStep = 8.0;       // [s] the t_f part of an L starts at kTfStep / 2
constexpr double kMinLWindStep = 0.0625;  // [m/s] the wind part of an L step
constexpr double kRoundTripWind = 1.0;    // [m/s] how much stronger the round trip goes

// t_f stretched from the unstretched tf_calm to another wind. Not rounded to the grid: each
// solve rounds its point's t_f (a rounded start plus a wind leg's exact stretch would end a
// path off the others' end, and which way a tie rounds is up to the last bit).
double TfAt(const Scenario& s, double tf_calm, double wind) {
  return tf_calm - s.headwind_stretch * std::min(0.0, wind);
}

ContinuationLeg WindLeg(const Scenario& s, double from, double to, double step) {
  ContinuationLeg leg;
  leg.quantity = ContinuationQuantity::kWind;
  leg.from = from;
  leg.to = to;
  leg.rule = {step, std::min(step, kMinWindStep), 0.0};
  leg.tf_per_wind = -s.headwind_stretch;
  leg.l_retry = ContinuationStepRule{0.5 * kTfStep, kMinTfStep, kMaxLTfStep};
  return leg;
}

// Legs from `from` to the stronger headwind `to` as L steps: each wind step (wind_step
// m/s) at a fixed t_f, then t_f over to the new wind's stretched value. A stronger headwind at
// the same t_f lowers J, a longer t_f raises it; moving one at a time keeps the path in the
// lower basins that the diagonal step (both at once) leaves (docs/results.md, "Known limits").
void AppendLSteps(const Scenario& s, double tf_calm, double from, double to, double wind_step,
                  ContinuationPath* path) {
  for (double w = from; w > to + 1e-9;) {
    const double next = std::max(to, w - wind_step);
    ContinuationLeg wind;
    wind.quantity = ContinuationQuantity::kWind;
    wind.from = w;
    wind.to = next;
    wind.rule = {w - next, kMinLWindStep, 0.0};
    path->legs.push_back(wind);
    ContinuationLeg tf;
    tf.quantity = ContinuationQuantity::kFinalTime;
    tf.from = TfAt(s, tf_calm, w);
    tf.to = TfAt(s, tf_calm, next);
    tf.rule = {0.5 * kTfStep, kMinTfStep, kMaxLTfStep};
    path->legs.push_back(tf);
    w = next;
  }
}

// The paths that reach `wind` (down to the anchor) with its stretched t_f: over t_f at the
// wind from the unstretched t_f; else half the wind from the guess, then over the wind in
// four steps; else the calm landing over the wind in four steps.
std::vector<ContinuationPath> PathsTo(const Scenario& s, double tf_calm, double wind) {
  ContinuationPath over_tf;
  over_tf.start = {wind, TfAt(s, tf_calm, 0.0)};
  over_tf.start_kind = ContinuationStartKind::kDirectSolve;
  ContinuationLeg tf_leg;
  tf_leg.quantity = ContinuationQuantity::kFinalTime;
  tf_leg.from = over_tf.start.tf;
  tf_leg.to = TfAt(s, tf_calm, wind);
  // Regrowing: where the landing changes basin a step may fail and the next ones be halved,
  // but further on the 2 s steps land again (a step that stays short costs tens of solves).
  tf_leg.rule = {kTfStep, kMinTfStep, kTfStep};
  over_tf.legs.push_back(tf_leg);
  ContinuationPath from_half;
  from_half.start = {0.5 * wind, TfAt(s, tf_calm, 0.5 * wind)};
  from_half.legs.push_back(WindLeg(s, 0.5 * wind, wind, 0.25 * std::abs(0.5 * wind)));
  // The calm landing (the cold start's most reliable case) over the whole wind.
  ContinuationPath from_calm;
  from_calm.start = {0.0, TfAt(s, tf_calm, 0.0)};
  from_calm.legs.push_back(WindLeg(s, 0.0, wind, 0.25 * std::abs(wind)));
  if (wind <= kContinuationAnchorWind) return {over_tf, from_half, from_calm};
  // Weaker than the anchor: the anchor's own landing (its t_f leg, then 0.5 m/s stronger at
  // that t_f and back), then over the wind to this one with t_f following: from the stronger
  // side, as the wind study's chain back (at -1 m/s the t_f leg at the wind stops near 31 s,
  // and the paths from half the wind and from the calm landing fail too). First from half the
  // anchor's wind on: there the t_f leg at the wind failed after 40-47 s (-1, -1.5 m/s), while
  // at -0.5 m/s it lands in 2 s.
  ContinuationPath from_anchor;
  from_anchor.start = {kContinuationAnchorWind, TfAt(s, tf_calm, 0.0)};
  from_anchor.start_kind = ContinuationStartKind::kDirectSolve;
  ContinuationLeg anchor_tf = tf_leg;
  anchor_tf.to = TfAt(s, tf_calm, kContinuationAnchorWind);
  from_anchor.legs.push_back(anchor_tf);
  ContinuationLeg out;
  out.quantity = ContinuationQuantity::kWind;
  out.from = kContinuationAnchorWind;
  out.to = kContinuationAnchorWind - kWindStep;
  out.rule = {kWindStep, kMinLWindStep, 0.0};
  ContinuationLeg back = out;
  std::swap(back.from, back.to);
  from_anchor.legs.push_back(out);
  from_anchor.legs.push_back(back);
  from_anchor.legs.push_back(WindLeg(s, kContinuationAnchorWind, wind, kWindStep));
  if (wind <= 0.5 * kContinuationAnchorWind) return {from_anchor, over_tf, from_half, from_calm};
  return {over_tf, from_anchor, from_half, from_calm};
}
}  // namespace

ContinuationPlan DefaultHeadwindPlan(const Scenario& scenario) {
  ContinuationPlan plan;
  const double us = scenario.wind_us;
  const double tf_calm = scenario.tf + scenario.headwind_stretch * std::min(0.0, us);
  const bool stretched =
      us < 0.0 && tf_calm < scenario.tf - 0.5 * scenario.dt && tf_calm >= 2 * scenario.dt;
  if (!stretched) return plan;
  plan.end_excursion_wind = kWindStep;
  if (us >= kContinuationAnchorWind) {
    plan.paths = PathsTo(scenario, tf_calm, us);
    return plan;
  }
  ContinuationPath round_trip;  // its legs
  AppendLSteps(scenario, tf_calm, us, us - kRoundTripWind, kWindStep, &round_trip);
  round_trip.legs.push_back(WindLeg(scenario, us - kRoundTripWind, us, kWindStep));
  plan.end_round_trip = std::move(round_trip.legs);
  for (ContinuationPath p : PathsTo(scenario, tf_calm, kContinuationAnchorWind)) {
    AppendLSteps(scenario, tf_calm, kContinuationAnchorWind, us, kWindStep, &p);
    plan.paths.push_back(std::move(p));
  }
  return plan;
}

namespace {

// The scenario's t_f without its headwind stretch.
double CalmTf(const Scenario& scenario) {
  return scenario.tf + scenario.headwind_stretch * std::min(0.0, scenario.wind_us);
}

}  // namespace

bool FitLandingToWind(const Scenario& scenario, double from_wind_us, Trajectory* landing,
                      std::string* error) {
  std::ostringstream os;
  const double tf = TfAt(scenario, CalmTf(scenario), from_wind_us);
  const double span = landing->NumArcs() * landing->dt;
  if (!std::isfinite(from_wind_us) || from_wind_us > 0.0 || scenario.wind_us > 0.0) {
    os << "the landing's wind (" << from_wind_us << " m/s) and the scenario's (" << scenario.wind_us
       << " m/s) must be headwinds or calm (t_f stretches for headwinds)";
  } else if (from_wind_us == scenario.wind_us) {
    os << "the landing is at the scenario's own wind (" << from_wind_us
       << " m/s): a warm start (GenerationOptions::initial_guess), not a continuation";
  } else if (!(tf >= landing->dt)) {
    os << "at " << from_wind_us << " m/s t_f would be " << tf << " s, under a step";
  } else if (!landing->SpansHorizon(tf + scenario.Tp)) {
    os << "the landing spans " << span << " s; at " << from_wind_us
       << " m/s it should span t_f + T_p = " << tf + scenario.Tp << " s";
  }
  if (os.tellp() != 0) {
    if (error) *error = os.str();
    return false;
  }
  landing->tf_index = static_cast<int>(std::lround(tf / landing->dt));
  return true;
}

ContinuationPlan PlanFromLanding(const Scenario& scenario, const Trajectory& landing,
                                 double from_wind_us) {
  const double tf_calm = CalmTf(scenario);
  ContinuationPath p;
  p.start = {from_wind_us, TfAt(scenario, tf_calm, from_wind_us)};
  p.start_kind = ContinuationStartKind::kGivenLanding;
  p.start_landing = landing;
  ContinuationPlan plan;
  if (scenario.wind_us < from_wind_us) {
    // Into a stronger headwind: as the default plan past its anchor.
    AppendLSteps(scenario, tf_calm, from_wind_us, scenario.wind_us, kWindStep, &p);
    plan.end_excursion_wind = kWindStep;
  } else {
    p.legs.push_back(WindLeg(scenario, from_wind_us, scenario.wind_us, kWindStep));
  }
  plan.paths.push_back(std::move(p));
  return plan;
}

}  // namespace perchland
