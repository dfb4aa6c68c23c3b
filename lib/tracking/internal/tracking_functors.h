// Functors the NMPC tracker adds to those of the generation OCP (ocp/functors.h): the
// error-state cost of docs/method.md, "NMPC tracking" and the line-of-sight corridors of X_MPC.
#ifndef PERCHLAND_OCP_TRACKING_FUNCTORS_H_
#define PERCHLAND_OCP_TRACKING_FUNCTORS_H_

#include <array>
#include <cmath>

#include "perchland/model/dynamics.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// sqrt(w_i) (p_i - ref_i) for a block of size N; the reference is read through a pointer
// so that the tracker moves its window without rebuilding the problem.
template <int N>
class WeightedError {
 public:
  WeightedError(const std::array<double, N>& weights, const double* reference)
      : reference_(reference) {
    for (int i = 0; i < N; ++i) sqrt_w_[i] = std::sqrt(weights[i]);
  }
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = sqrt_w_[i] * (p[i] - reference_[i]);
    return true;
  }

 private:
  std::array<double, N> sqrt_w_;
  const double* reference_;
};

// The two line-of-sight corridors of X_MPC (docs/method.md, "NMPC tracking"), three rows g <= 0:
//   z_floor + z_slope x - z   (x < 0; z_floor - z once x >= 0)
//   z - z_ceiling
//   Va - (va_max + va_slope x) (x < 0; Va - va_max once x >= 0)
// Each is piecewise in x; the branch is the one of the current x (docs/method.md, "Choices where
// the paper is silent").
class LineOfSightCorridor {
 public:
  LineOfSightCorridor(const NmpcSpec& spec, const Wind& wind) : s_(spec), wind_(wind) {}

  template <typename T>
  bool operator()(const T* x, T* g) const {
    const Eigen::Map<const StateT<T>> state(x);
    const AirData<T> air = ComputeAirData<T>(state, wind_);
    const bool before_net = x[kX] < T(0.0);
    const T floor =
        before_net ? T(s_.corridor_z_floor) + s_.corridor_z_slope * x[kX] : T(s_.corridor_z_floor);
    const T va_max =
        before_net ? T(s_.corridor_va_max) + s_.corridor_va_slope * x[kX] : T(s_.corridor_va_max);
    g[0] = floor - x[kZ];
    g[1] = x[kZ] - s_.corridor_z_ceiling;
    g[2] = air.Va - va_max;
    return true;
  }
  int Size() const { return 3; }

 private:
  NmpcSpec s_;
  Wind wind_;
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_TRACKING_FUNCTORS_H_
