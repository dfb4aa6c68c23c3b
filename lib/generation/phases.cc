#include "perchland/generation/phases.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "perchland/model/dynamics.h"

namespace perchland {

LandingPhases SegmentPhases(const AircraftParams& p, const Trajectory& traj, const Wind& wind,
                            const PhaseOptions& o) {
  LandingPhases ph;
  ph.critical_alpha = CriticalAngleOfAttack(p);
  const int n = traj.tf_index > 0 ? traj.tf_index : traj.NumArcs();
  std::vector<double> alpha(n + 1), va(n + 1);
  for (int k = 0; k <= n; ++k) {
    const AirData<double> a = ComputeAirData<double>(traj.StateAt(k), wind);
    alpha[k] = a.alpha;
    va[k] = a.Va;
  }
  int entry = -1;
  for (int k = 1; k <= n && entry < 0; ++k)
    if (alpha[k] > ph.critical_alpha && alpha[k - 1] <= ph.critical_alpha) entry = k;
  if (entry < 0) return ph;
  // Linear interpolation of the crossing time.
  auto crossing = [&](int k) {
    const double a0 = alpha[k - 1], a1 = alpha[k];
    const double f = (ph.critical_alpha - a0) / (a1 - a0);
    return traj.Time(k - 1) + f * traj.dt;
  };
  ph.stall_entry_time = crossing(entry);
  // Longest run of steady AoA above critical (central-difference rate).
  int best_start = -1, best_len = 0, run_start = -1;
  for (int k = entry; k < n; ++k) {
    const double rate = (alpha[k + 1] - alpha[k - 1]) / (2 * traj.dt);
    const bool steady = alpha[k] > ph.critical_alpha && std::abs(rate) < o.steady_alpha_rate;
    if (steady && run_start < 0) run_start = k;
    if ((!steady || k == n - 1) && run_start >= 0) {
      const int end = steady ? k : k - 1;
      if (end - run_start + 1 > best_len) {
        best_len = end - run_start + 1;
        best_start = run_start;
      }
      run_start = -1;
    }
  }
  int search_from = entry;
  if (best_start >= 0 && (best_len - 1) * traj.dt >= o.min_steady_duration) {
    ph.deep_stall_start = traj.Time(best_start);
    ph.deep_stall_end = traj.Time(best_start + best_len - 1);
    double sa = 0, sv = 0;
    for (int k = best_start; k < best_start + best_len; ++k) {
      sa += alpha[k];
      sv += va[k];
    }
    ph.deep_stall_alpha = sa / best_len;
    ph.deep_stall_airspeed = sv / best_len;
    search_from = best_start + best_len;
  }
  for (int k = search_from; k <= n; ++k) {
    if (alpha[k] <= ph.critical_alpha && alpha[k - 1] > ph.critical_alpha) {
      ph.stall_exit_time = crossing(k);
      break;
    }
  }
  return ph;
}

std::string LandingPhases::Describe() const {
  std::ostringstream os;
  const double d = 180.0 / M_PI;
  os << "stall entry " << stall_entry_time << " s (alpha_c = " << critical_alpha * d
     << " deg), stable deep stall " << deep_stall_start << "-" << deep_stall_end
     << " s at alpha = " << deep_stall_alpha * d << " deg, Va = " << deep_stall_airspeed
     << " m/s, stall exit " << stall_exit_time << " s";
  return os.str();
}

LandingExtent MeasureExtent(const Trajectory& t) {
  LandingExtent e;
  const int last = std::min(t.tf_index, static_cast<int>(t.states.rows()) - 1);
  if (last < 0) return e;
  double forward = t.states(0, kX);
  e.max_pitch = t.states(0, kTheta);
  for (int k = 0; k <= last; ++k) {
    forward = std::max(forward, t.states(k, kX));
    e.max_flown_away = std::max(e.max_flown_away, forward - t.states(k, kX));
    e.max_pitch = std::max(e.max_pitch, t.states(k, kTheta));
  }
  return e;
}

}  // namespace perchland
