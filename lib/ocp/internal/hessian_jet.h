// HessianJet<N>: a scalar carrying a value, its gradient and its (symmetric) Hessian with
// respect to N variables, i.e. second-order forward-mode automatic differentiation. One pass
// of a templated function over HessianJets gives the exact value, Jacobian and Hessian of
// every output; the interior point's exact-Hessian steps use it in place of differences of
// Jacobians (ocp/internal/second_order.h). It supports what the templated model and the
// functors use: + - * / with doubles and with each other, sin, cos, exp, sqrt, atan2 and
// comparisons (on the value).
#ifndef PERCHLAND_OCP_INTERNAL_HESSIAN_JET_H_
#define PERCHLAND_OCP_INTERNAL_HESSIAN_JET_H_

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace perchland {
namespace internal {

template <int N>
struct HessianJet {
  double a;         // value
  double v[N];      // gradient
  double h[N * N];  // Hessian, row by row; read through Hessian(i, j)

  HessianJet() : a(0.0), v{}, h{} {}
  explicit HessianJet(double value) : a(value), v{}, h{} {}
  // The variable number k (0 <= k < N) with this value.
  HessianJet(double value, int k) : a(value), v{}, h{} { v[k] = 1.0; }
  // The value only; the operators below fill v and h themselves (no zeroing first).
  struct Uninitialized {};
  HessianJet(double value, Uninitialized) : a(value) {}

  // Every operator fills all N^2 entries, each row a contiguous loop the compiler
  // vectorises (a packed triangle does not), but an entry (i, j), i <= j, reads only entries
  // (i, j) of its operands: the upper triangle is the packed triangle's arithmetic, bit for
  // bit, and it is what Hessian() returns. The lower one can differ from it in the last bit
  // (the outer-product terms are summed in the other order).
  static constexpr int Index(int i, int j) { return i * N + j; }
  double Hessian(int i, int j) const { return i <= j ? h[Index(i, j)] : h[Index(j, i)]; }

  HessianJet& operator+=(const HessianJet& b) { return *this = *this + b; }
  HessianJet& operator-=(const HessianJet& b) { return *this = *this - b; }
  HessianJet& operator*=(const HessianJet& b) { return *this = *this * b; }
  HessianJet& operator/=(const HessianJet& b) { return *this = *this / b; }
  HessianJet& operator+=(double b) {
    a += b;
    return *this;
  }
  HessianJet& operator-=(double b) {
    a -= b;
    return *this;
  }
  HessianJet& operator*=(double b) { return *this = *this * b; }
  HessianJet& operator/=(double b) { return *this = *this * (1.0 / b); }
};

// f(a) with f' = d1 and f'' = d2 at a.value: gradient d1 a', Hessian d1 a'' + d2 a' a'^T.
template <int N>
HessianJet<N> Chain(const HessianJet<N>& x, double f, double d1, double d2) {
  HessianJet<N> r(f, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = d1 * x.v[i];
  for (int i = 0; i < N; ++i) {
    const double di = d2 * x.v[i];
    for (int j = 0; j < N; ++j) r.h[i * N + j] = d1 * x.h[i * N + j] + di * x.v[j];
  }
  return r;
}

template <int N>
HessianJet<N> operator+(const HessianJet<N>& x, const HessianJet<N>& y) {
  HessianJet<N> r(x.a + y.a, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + y.v[i];
  for (int k = 0; k < N * N; ++k) r.h[k] = x.h[k] + y.h[k];
  return r;
}

template <int N>
HessianJet<N> operator-(const HessianJet<N>& x, const HessianJet<N>& y) {
  HessianJet<N> r(x.a - y.a, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] - y.v[i];
  for (int k = 0; k < N * N; ++k) r.h[k] = x.h[k] - y.h[k];
  return r;
}

template <int N>
HessianJet<N> operator-(const HessianJet<N>& x) {
  HessianJet<N> r(-x.a, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = -x.v[i];
  for (int k = 0; k < N * N; ++k) r.h[k] = -x.h[k];
  return r;
}

template <int N>
HessianJet<N> operator+(const HessianJet<N>& x) {
  return x;
}

template <int N>
HessianJet<N> operator*(const HessianJet<N>& x, double s) {
  HessianJet<N> r(x.a * s, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * s;
  for (int k = 0; k < N * N; ++k) r.h[k] = x.h[k] * s;
  return r;
}

template <int N>
HessianJet<N> operator*(double s, const HessianJet<N>& x) {
  return x * s;
}

// (x y)'' = x y'' + y x'' + x' y'^T + y' x'^T.
template <int N>
HessianJet<N> operator*(const HessianJet<N>& x, const HessianJet<N>& y) {
  HessianJet<N> r(x.a * y.a, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = x.a * y.v[i] + y.a * x.v[i];
  for (int i = 0; i < N; ++i) {
    const double xi = x.v[i], yi = y.v[i];
    for (int j = 0; j < N; ++j) {
      const int k = i * N + j;
      r.h[k] = x.a * y.h[k] + y.a * x.h[k] + xi * y.v[j] + yi * x.v[j];
    }
  }
  return r;
}

// q = x / y from x = q y: q' = (x' - q y') / y, q'' = (x'' - q y'' - q' y'^T - y' q'^T) / y.
template <int N>
HessianJet<N> operator/(const HessianJet<N>& x, const HessianJet<N>& y) {
  const double inv = 1.0 / y.a;
  HessianJet<N> r(x.a * inv, typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = (x.v[i] - r.a * y.v[i]) * inv;
  for (int i = 0; i < N; ++i) {
    const double ri = r.v[i], yi = y.v[i];
    for (int j = 0; j < N; ++j) {
      const int k = i * N + j;
      r.h[k] = (x.h[k] - r.a * y.h[k] - ri * y.v[j] - yi * r.v[j]) * inv;
    }
  }
  return r;
}

template <int N>
HessianJet<N> operator/(const HessianJet<N>& x, double s) {
  return x * (1.0 / s);
}

template <int N>
HessianJet<N> operator/(double s, const HessianJet<N>& y) {
  const double inv = 1.0 / y.a;
  return Chain(y, s * inv, -s * inv * inv, 2.0 * s * inv * inv * inv);
}

template <int N>
HessianJet<N> operator+(const HessianJet<N>& x, double s) {
  HessianJet<N> r = x;
  r.a += s;
  return r;
}

template <int N>
HessianJet<N> operator+(double s, const HessianJet<N>& x) {
  return x + s;
}

template <int N>
HessianJet<N> operator-(const HessianJet<N>& x, double s) {
  return x + (-s);
}

template <int N>
HessianJet<N> operator-(double s, const HessianJet<N>& x) {
  return -x + s;
}

template <int N>
HessianJet<N> sin(const HessianJet<N>& x) {
  const double s = std::sin(x.a), c = std::cos(x.a);
  return Chain(x, s, c, -s);
}

template <int N>
HessianJet<N> cos(const HessianJet<N>& x) {
  const double s = std::sin(x.a), c = std::cos(x.a);
  return Chain(x, c, -s, -c);
}

template <int N>
HessianJet<N> exp(const HessianJet<N>& x) {
  const double e = std::exp(x.a);
  return Chain(x, e, e, e);
}

// Precondition: x.a > 0 (the derivatives are infinite at 0).
template <int N>
HessianJet<N> sqrt(const HessianJet<N>& x) {
  const double s = std::sqrt(x.a);
  return Chain(x, s, 0.5 / s, -0.25 / (s * x.a));
}

// atan2(y, x): d/dy = x / r2, d/dx = -y / r2, d2/dy2 = -2xy / r2^2 = -d2/dx2,
// d2/dxdy = (y^2 - x^2) / r2^2, r2 = x^2 + y^2 > 0.
template <int N>
HessianJet<N> atan2(const HessianJet<N>& y, const HessianJet<N>& x) {
  const double r2 = x.a * x.a + y.a * y.a;
  const double dy = x.a / r2, dx = -y.a / r2;
  const double dyy = -2.0 * x.a * y.a / (r2 * r2), dxy = (y.a * y.a - x.a * x.a) / (r2 * r2);
  HessianJet<N> r(std::atan2(y.a, x.a), typename HessianJet<N>::Uninitialized());
  for (int i = 0; i < N; ++i) r.v[i] = dy * y.v[i] + dx * x.v[i];
  for (int i = 0; i < N; ++i) {
    const double xi = x.v[i], yi = y.v[i];
    for (int j = 0; j < N; ++j) {
      const int k = i * N + j;
      r.h[k] = dy * y.h[k] + dx * x.h[k] + dyy * (yi * y.v[j] - xi * x.v[j]) +
               dxy * (xi * y.v[j] + yi * x.v[j]);
    }
  }
  return r;
}

#define PERCHLAND_HESSIAN_JET_COMPARISON(op)                         \
  template <int N>                                                   \
  bool operator op(const HessianJet<N>& x, const HessianJet<N>& y) { \
    return x.a op y.a;                                               \
  }                                                                  \
  template <int N>                                                   \
  bool operator op(const HessianJet<N>& x, double y) {               \
    return x.a op y;                                                 \
  }                                                                  \
  template <int N>                                                   \
  bool operator op(double x, const HessianJet<N>& y) {               \
    return x op y.a;                                                 \
  }
PERCHLAND_HESSIAN_JET_COMPARISON(<)
PERCHLAND_HESSIAN_JET_COMPARISON(>)
PERCHLAND_HESSIAN_JET_COMPARISON(<=)
PERCHLAND_HESSIAN_JET_COMPARISON(>=)
#undef PERCHLAND_HESSIAN_JET_COMPARISON

}  // namespace internal
}  // namespace perchland

// So that Eigen matrices of HessianJets (the model's StateT<T>) work.
namespace Eigen {
template <int N>
struct NumTraits<perchland::internal::HessianJet<N>> {
  using Real = perchland::internal::HessianJet<N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  static Real dummy_precision() { return Real(1e-12); }
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(-std::numeric_limits<double>::max()); }
  static int digits10() { return NumTraits<double>::digits10(); }
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 3,
    HasFloatingPoint = 1,
    RequireInitialization = 1
  };
};
}  // namespace Eigen

#endif  // PERCHLAND_OCP_INTERNAL_HESSIAN_JET_H_
