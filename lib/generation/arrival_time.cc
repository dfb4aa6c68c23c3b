#include "perchland/generation/arrival_time.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace perchland {

bool ArrivalTimeOptions::Validate(std::string* error) const {
  std::string e;
  if (!(std::isfinite(first_step) && first_step > 0))
    e = "ArrivalTimeOptions::first_step must be positive and finite";
  else if (!(std::isfinite(probe_step) && probe_step > 0))
    e = "ArrivalTimeOptions::probe_step must be positive and finite";
  else if (!(std::isfinite(grow) && grow >= 1.0))
    e = "ArrivalTimeOptions::grow must be finite and >= 1";
  else if (max_step_iterations < 1)
    e = "ArrivalTimeOptions::max_step_iterations must be at least 1";
  if (error) *error = e;
  return e.empty();
}

ArrivalTimeOptions ArrivalTimeOptions::ForReplan() {
  ArrivalTimeOptions o;
  o.first_step = 0.1;
  o.grow = 1.0;
  o.resolve_landed = false;
  o.primal_dual_steps = true;
  o.max_step_iterations = 40;
  o.assume_unimodal = true;
  o.polish = true;
  return o;
}

std::string ArrivalTimeReport::Describe() const {
  std::ostringstream os;
  if (tf > 0)
    os << "t_f = " << tf << " s of [" << range.lo << ", " << range.hi << "]";
  else
    os << "no landing at any t_f tried in [" << range.lo << ", " << range.hi << "]";
  int landed = 0, guess = 0;
  for (const ArrivalTimeSample& s : samples) {
    landed += s.status == GenerationStatus::kConverged || s.status == GenerationStatus::kFeasible;
    guess += s.from_guess;
  }
  os << " (" << samples.size() << " fixed-t_f solves, " << guess << " from the guess, " << landed
     << " landed; started at " << tf_start << " s)";
  if (infeasible_over_range) {
    os << "; infeasible at every probe:";
    for (const ArrivalTimeSample& s : samples)
      if (s.certified) os << " " << s.tf << " s: " << s.infeasibility << ";";
  }
  if (time_limit_reached) os << "; time limit reached";
  return os.str();
}

namespace {

using Clock = std::chrono::steady_clock;

// max(defect, violation) of the result's landing by re-integration, or the infeasibility
// minimised when that ran (nothing landed).
double InfeasibilityOf(const GenerationResult& r) {
  if (r.infeasibility) return r.infeasibility->violation;
  return std::max(r.verification.max_defect, r.verification.max_violation);
}

// The search's state: the grid, the samples, the best landing.
class Search {
 public:
  Search(const Interval& range, double dt, double probe_step, const FixedArrivalSolve& solve,
         Clock::time_point end)
      : dt_(dt),
        probe_step_(probe_step),
        k_lo_(static_cast<int>(std::ceil(range.lo / dt - 1e-9))),
        k_hi_(static_cast<int>(std::floor(range.hi / dt + 1e-9))),
        solve_(solve),
        deadline_(end) {
    report_.range = range;
  }

  // The time of node k [s], rounded to 1e-9 s (k dt alone prints 24.200000000000003).
  double Time(int k) const { return std::round(k * dt_ * 1e9) / 1e9; }
  int Clamp(double t) const {
    return std::clamp(static_cast<int>(std::lround(t / dt_)), k_lo_, k_hi_);
  }
  int Arcs(double seconds) const {
    return std::max(1, static_cast<int>(std::lround(seconds / dt_)));
  }
  bool InRange(int k) const { return k >= k_lo_ && k <= k_hi_; }
  bool Expired() {
    if (Clock::now() < deadline_) return false;
    report_.time_limit_reached = true;
    return true;
  }

  // Solves at node k; keeps the result when it is the lowest landing (or, with no landing
  // yet, the nearest to one). True when it is a new best landing.
  bool Sample(int k, FixedArrivalStart how) {
    const auto start = Clock::now();
    GenerationResult r = solve_(Time(k), how, how == FixedArrivalStart::kWarm ? &best_ : nullptr);
    Record(k, how, r, start);
    if (r.Feasible()) landed_.insert(k);
    if (r.status == GenerationStatus::kInvalidInput) invalid_ = true;
    const bool better =
        r.Feasible() &&
        (!has_landing_ || r.objective < best_.objective - 1e-9 * std::abs(best_.objective));
    if (better || !has_any_ ||
        (!has_landing_ && !r.Feasible() && InfeasibilityOf(r) < InfeasibilityOf(best_))) {
      best_ = std::move(r);
      best_k_ = k;
      has_any_ = true;
      if (better) {
        has_landing_ = true;
        ++version_;
      }
    }
    return better;
  }

  // The best landing, when it is not a KKT point (a step that stopped at its iteration cap),
  // solved on from its own primal-dual point at its t_f; the converged landing replaces it
  // when it is not higher (to 1e-6).
  void Polish() {
    if (!has_landing_ || best_.status == GenerationStatus::kConverged || Expired()) return;
    const auto start = Clock::now();
    GenerationResult r = solve_(Time(best_k_), FixedArrivalStart::kPolish, &best_);
    Record(best_k_, FixedArrivalStart::kPolish, r, start);
    if (r.status == GenerationStatus::kConverged &&
        r.objective <= best_.objective + 1e-6 * std::abs(best_.objective))
      best_ = std::move(r);
  }

  void Record(int k, FixedArrivalStart how, const GenerationResult& r, Clock::time_point start) {
    ArrivalTimeSample s;
    s.tf = Time(k);
    s.from_guess = how != FixedArrivalStart::kWarm && how != FixedArrivalStart::kPolish;
    s.certified = how == FixedArrivalStart::kCertify;
    s.status = r.status;
    s.found_by = r.found_by;
    s.objective = r.objective;
    s.infeasibility = InfeasibilityOf(r);
    s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report_.samples.push_back(s);
  }
  bool Done() { return has_landing_ || invalid_ || Expired(); }

  // Step 2: the probes. Each side outward from k0 while the infeasibility falls (the
  // preferred side first), then halving around the least infeasible, then the rest of the
  // probe grid.
  void Probe(int k0, bool prefer_later) {
    const int p = Arcs(probe_step_);
    std::set<int> tried = {k0};
    auto probe = [&](int k) {
      if (!InRange(k) || tried.count(k) || Done()) return false;
      tried.insert(k);
      Sample(k, FixedArrivalStart::kGuess);
      if ((k - k0) % p == 0) probes_.push_back(k);
      return true;
    };
    for (int side : {prefer_later ? 1 : -1, prefer_later ? -1 : 1}) {
      double last = report_.samples.front().infeasibility;
      for (int k = k0 + side * p; probe(k); k += side * p) {
        const double now = report_.samples.back().infeasibility;
        if (!(now < last)) break;
        last = now;
      }
    }
    for (int step = p / 2; step >= 1 && !Done(); step /= 2) {
      const int centre = best_k_;  // the least infeasible so far
      probe(centre - step);
      probe(centre + step);
    }
    for (int j = 1; !Done() && (InRange(k0 + j * p) || InRange(k0 - j * p)); ++j) {
      probe(k0 + (prefer_later ? j : -j) * p);
      probe(k0 - (prefer_later ? j : -j) * p);
    }
  }

  // Nothing landed: each probe again with the infeasibility minimised; a landing found there
  // ends the verdict (the pattern search goes on from it).
  void Certify(int k0) {
    std::vector<int> grid = {k0};
    grid.insert(grid.end(), probes_.begin(), probes_.end());
    for (int k : grid) {
      if (Done()) return;
      Sample(k, FixedArrivalStart::kCertify);
      if (!has_landing_ && report_.samples.back().infeasibility <= 0.0) positive_ = false;
    }
    report_.infeasible_over_range =
        !has_landing_ && !invalid_ && positive_ && !report_.time_limit_reached;
  }

  // Step 3: the pattern search around the best landing.
  // A landing strictly between the best and node k (J* rises there: none is below the best).
  bool RiseBefore(int k) const {
    const int lo = std::min(k, best_k_), hi = std::max(k, best_k_);
    auto it = landed_.upper_bound(lo);
    return it != landed_.end() && *it < hi;
  }

  void Descend(int first_step, double grow, bool resolve_landed, bool unimodal) {
    int step = first_step, dir = 1;
    std::map<int, int> tried;  // node -> version_ of the best it was tried from
    while (step >= 1 && !Expired()) {
      bool moved = false;
      for (int d : {dir, -dir}) {
        const int k = best_k_ + d * step;
        if (!InRange(k) || (!resolve_landed && landed_.count(k)) || (unimodal && RiseBefore(k)))
          continue;
        auto it = tried.find(k);
        if (it != tried.end() && it->second == version_) continue;
        tried[k] = version_;
        if (Sample(k, FixedArrivalStart::kWarm)) {
          dir = d;
          moved = true;
          step = std::max(step, static_cast<int>(std::lround(step * grow)));
          break;
        }
        if (Expired()) break;
      }
      if (!moved) step /= 2;
    }
  }

  GenerationResult Finish(double tf_start) {
    report_.tf_start = tf_start;
    report_.tf = has_landing_ ? Time(best_k_) : 0.0;
    GenerationResult r = std::move(best_);
    if (!has_landing_ && r.status != GenerationStatus::kInvalidInput) {
      r.status = GenerationStatus::kInfeasible;
      std::ostringstream os;
      os << report_.Describe();
      if (!r.reason.empty())
        os << "; the least infeasible, at " << Time(best_k_) << " s: " << r.reason;
      r.reason = os.str();
    }
    r.arrival_time = report_;
    return r;
  }

  bool has_landing() const { return has_landing_; }
  bool invalid() const { return invalid_; }

 private:
  double dt_, probe_step_;
  int k_lo_, k_hi_;
  const FixedArrivalSolve& solve_;
  Clock::time_point deadline_;
  ArrivalTimeReport report_;
  GenerationResult best_;
  int best_k_ = 0;
  bool has_landing_ = false, has_any_ = false, invalid_ = false;
  bool positive_ = true;     // every certified probe's infeasibility > 0
  std::vector<int> probes_;  // step 2's grid
  std::set<int> landed_;     // the nodes a solve has landed at
  int version_ = 0;          // bumped with every new best landing
};

}  // namespace

GenerationResult SearchArrivalTime(const Interval& range, double dt, double tf_start,
                                   bool prefer_later, const FixedArrivalSolve& solve,
                                   const ArrivalTimeOptions& options, Clock::time_point deadline) {
  Search search(range, dt, options.probe_step, solve, deadline);
  const int k0 = search.Clamp(tf_start);
  search.Sample(k0, FixedArrivalStart::kGuess);
  if (!search.Done()) search.Probe(k0, prefer_later);
  if (!search.Done()) search.Certify(k0);
  if (search.has_landing())
    search.Descend(search.Arcs(options.first_step), options.grow, options.resolve_landed,
                   options.assume_unimodal);
  if (options.polish) search.Polish();
  return search.Finish(search.Time(k0));
}

}  // namespace perchland
