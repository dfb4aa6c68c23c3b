// Penalty residual wrappers around the constraint functors (ocp/functors.h), for Ceres.
// They hold the multipliers and the penalty by pointer, so that an outer loop (the NMPC
// step by step) changes them in place; with zero multipliers and rho = 1 they are the
// plain residuals c and max(0, g) (the infeasibility of ocp/feasibility.h).
#ifndef PERCHLAND_OCP_PENALTY_H_
#define PERCHLAND_OCP_PENALTY_H_

#include <cmath>
#include <memory>

#include "perchland/ocp/functors.h"

namespace perchland {

// sqrt(rho) (c + lambda / rho) for the 6 defect rows of one arc.
class PenalizedDefect {
 public:
  PenalizedDefect(std::shared_ptr<const ShootingDefect> defect, const double* lambda,
                  const double* rho)
      : defect_(std::move(defect)), lambda_(lambda), rho_(rho) {}

  template <typename T>
  bool operator()(const T* xk, const T* uk, const T* xk1, T* r) const {
    T c[kStateSize];
    (*defect_)(xk, uk, xk1, c);
    const double s = std::sqrt(*rho_);
    for (int i = 0; i < kStateSize; ++i) r[i] = s * (c[i] + lambda_[i] / *rho_);
    return true;
  }

 private:
  std::shared_ptr<const ShootingDefect> defect_;
  const double* lambda_;
  const double* rho_;
};

// sqrt(rho) max(0, g + mu / rho) for the rows of a one-block inequality functor F
// (StateConstraints, InputConstraints, the NMPC corridors).
template <class F>
class PenalizedInequality {
 public:
  PenalizedInequality(std::shared_ptr<const F> f, const double* mu, const double* rho)
      : f_(std::move(f)), mu_(mu), rho_(rho), g_size_(f_->Size()) {}

  template <typename T>
  bool operator()(const T* p, T* r) const {
    T g[kMaxRows];
    (*f_)(p, g);
    const double s = std::sqrt(*rho_);
    for (int i = 0; i < g_size_; ++i) {
      const T v = g[i] + mu_[i] / *rho_;
      r[i] = v > T(0.0) ? T(s) * v : T(0.0);
    }
    return true;
  }

  static constexpr int kMaxRows = 32;

 private:
  std::shared_ptr<const F> f_;
  const double* mu_;
  const double* rho_;
  int g_size_;
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_PENALTY_H_
