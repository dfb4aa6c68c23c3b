// Value, Jacobian and the weighted Hessian sum_i w_i d2f_i/dz2 of a templated function
// f: R^N -> R^M. EvaluateFirstOrder: the Jacobian by ceres::Jet forward mode.
// EvaluateSecondOrder: the Hessian as differences of exact Jacobians (central, or forward for
// the NMPC's SQP, which needs the curvature only roughly and the time more). The Lanes
// variants evaluate four points in one pass (Pack4): EvaluateSecondOrderExactLanes gives all
// three exactly by one HessianJet pass (the interior point's exact-Hessian steps). The interior
// point needs the constraint curvature that Gauss-Newton drops; these get it from the same
// templated functors Ceres differentiates.
#ifndef PERCHLAND_INTERNAL_SECOND_ORDER_H_
#define PERCHLAND_INTERNAL_SECOND_ORDER_H_

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <new>
#include <type_traits>

#include "perchland/internal/hessian_jet.h"
#include "perchland/internal/pack4.h"

namespace perchland {

// Value and Jacobian only (first-order Jets).
template <int N, int MaxM, typename F>
void EvaluateFirstOrder(const F& f, const double* z, int m, double* value,
                        Eigen::Matrix<double, MaxM, N>* jacobian) {
  using J = ceres::Jet<double, N>;
  J zj[N];
  for (int j = 0; j < N; ++j) zj[j] = J(z[j], j);
  J out[MaxM];
  f(zj, out);
  for (int i = 0; i < m; ++i) {
    value[i] = out[i].a;
    for (int j = 0; j < N; ++j) (*jacobian)(i, j) = out[i].v[j];
  }
}

// f(const T* z, T* out) evaluates the function's m <= MaxM outputs for T = ceres::Jet.
// Fills value[0..m), the first m rows of `jacobian` and `hessian` = sum_i w_i d2f_i/dz2.
// Central differences (2N Jacobians, error O(h^2)) by default; forward differences from the
// Jacobian at z (N Jacobians, error O(h)) when `forward` is set, for a Newton method that
// needs the curvature only roughly and the time more (the NMPC's SQP).
template <int N, int MaxM, typename F>
void EvaluateSecondOrder(const F& f, const double* z, int m, const double* weights, double* value,
                         Eigen::Matrix<double, MaxM, N>* jacobian,
                         Eigen::Matrix<double, N, N>* hessian, bool forward = false) {
  EvaluateFirstOrder<N, MaxM>(f, z, m, value, jacobian);
  bool any = false;
  for (int i = 0; i < m; ++i) any = any || weights[i] != 0.0;
  hessian->setZero();
  if (!any) return;
  double zp[N];
  double vp[MaxM];
  Eigen::Matrix<double, MaxM, N> jp, jm;
  for (int j = 0; j < N; ++j) zp[j] = z[j];
  for (int j = 0; j < N; ++j) {
    // h ~ cbrt(machine epsilon) * scale (central) or sqrt(machine epsilon) * scale
    // (forward): balances truncation and round-off.
    const double h = (forward ? 1.5e-8 : 6e-6) * std::max(1.0, std::abs(z[j]));
    zp[j] = z[j] + h;
    EvaluateFirstOrder<N, MaxM>(f, zp, m, vp, &jp);
    if (forward) {
      jm = *jacobian;
    } else {
      zp[j] = z[j] - h;
      EvaluateFirstOrder<N, MaxM>(f, zp, m, vp, &jm);
    }
    const double span = forward ? h : 2.0 * h;
    zp[j] = z[j];
    for (int i = 0; i < m; ++i) {
      if (weights[i] == 0.0) continue;
      for (int r = 0; r < N; ++r) (*hessian)(r, j) += weights[i] * (jp(i, r) - jm(i, r)) / span;
    }
  }
  *hessian = 0.5 * (*hessian + hessian->transpose()).eval();
}

namespace internal {

// Lane l of each Pack4 entry of four points: z[0..4)[j].
inline Pack4 LanesOf(const double* const (&z)[4], int j) {
  return Pack4(z[0][j], z[1][j], z[2][j], z[3][j]);
}

// The values and Jacobians of the first `lanes` lanes of m outputs (Jets or HessianJets of
// Pack4: .a and .v[j]) into value[l][i] and row i of *jacobian[l].
template <int N, int MaxM, typename T, int Options>
void StoreValuesAndJacobians(const T* out, int m, int lanes, double* const (&value)[4],
                             Eigen::Matrix<double, MaxM, N, Options>* const (&jacobian)[4]) {
  double lane[4];
  for (int i = 0; i < m; ++i) {
    out[i].a.Store(lane);
    for (int l = 0; l < lanes; ++l) value[l][i] = lane[l];
    for (int j = 0; j < N; ++j) {
      out[i].v[j].Store(lane);
      for (int l = 0; l < lanes; ++l) (*jacobian[l])(i, j) = lane[l];
    }
  }
}

}  // namespace internal

// EvaluateFirstOrder, and the exact value, Jacobian and weighted Hessian, at four points at
// once, one per lane of the Pack4 arithmetic (internal/pack4.h): z[l] points at lane l's N entries,
// f runs once over Jets (HessianJets) of Pack4. f may make no choice on a value but through
// AddBelow. The first `lanes` (1..4) lanes are written: value[l][0..m), the first m rows of
// *jacobian[l] and *hessian[l] = sum_i weights[l][i] d2f_i/dz2; the others are evaluated and
// dropped (the caller repeats a point there). Each lane's numbers depend only on its own point.
template <int N, int MaxM, typename F, int Options>
void EvaluateFirstOrderLanes(const F& f, const double* const (&z)[4], int lanes, int m,
                             double* const (&value)[4],
                             Eigen::Matrix<double, MaxM, N, Options>* const (&jacobian)[4]) {
  using internal::Pack4;
  using J = ceres::Jet<Pack4, N>;
  J zj[N];
  for (int j = 0; j < N; ++j) zj[j] = J(internal::LanesOf(z, j), j);
  J out[MaxM];
  f(zj, out);
  internal::StoreValuesAndJacobians<N, MaxM>(out, m, lanes, value, jacobian);
}

template <int N, int MaxM, typename F, int Options>
void EvaluateSecondOrderExactLanes(const F& f, const double* const (&z)[4], int lanes, int m,
                                   const double* const (&weights)[4], double* const (&value)[4],
                                   Eigen::Matrix<double, MaxM, N, Options>* const (&jacobian)[4],
                                   Eigen::Matrix<double, N, N>* const (&hessian)[4]) {
  using internal::Pack4;
  using H = internal::HessianJet<N, Pack4>;
  H zh[N];
  for (int j = 0; j < N; ++j) zh[j] = H(internal::LanesOf(z, j), j);
  // Only the m rows f writes are constructed, and without zeroing: a node's MaxM = 32
  // HessianJets of Pack4 would be 28 KB to clear for its ~10 rows.
  alignas(H) unsigned char storage[sizeof(H) * MaxM];
  static_assert(std::is_trivially_destructible<H>::value, "rows are never destroyed");
  H* out = reinterpret_cast<H*>(storage);
  for (int i = 0; i < m; ++i) new (out + i) H(Pack4(0.0), typename H::Uninitialized());
  f(zh, out);
  // sum_i w_i H_i lane by lane, in the order of i (a zero weight adds a zero).
  Pack4 sum[H::kPacked];
  for (Pack4& e : sum) e = Pack4(0.0);
  for (int i = 0; i < m; ++i) {
    const Pack4 w(weights[0][i], weights[1][i], weights[2][i], weights[3][i]);
    for (int k = 0; k < H::kPacked; ++k) sum[k] += w * out[i].h[k];
  }
  internal::StoreValuesAndJacobians<N, MaxM>(out, m, lanes, value, jacobian);
  double lane[4];
  for (int r = 0; r < N; ++r)
    for (int c = r; c < N; ++c) {
      sum[H::Index(r, c)].Store(lane);
      for (int l = 0; l < lanes; ++l) (*hessian[l])(r, c) = (*hessian[l])(c, r) = lane[l];
    }
}

}  // namespace perchland

#endif  // PERCHLAND_INTERNAL_SECOND_ORDER_H_
