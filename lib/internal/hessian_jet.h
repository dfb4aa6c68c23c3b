// HessianJet<N, S>: a scalar carrying a value, its gradient and its (symmetric) Hessian with
// respect to N variables, i.e. second-order forward-mode automatic differentiation. One pass
// of a templated function over HessianJets gives the exact value, Jacobian and Hessian of
// every output; the interior point's exact-Hessian steps use it in place of differences of
// Jacobians (internal/second_order.h). It supports what the templated model and the
// functors use: + - * / with doubles and with each other, sin, cos, exp, sqrt, atan2 and
// comparisons (on the value).
//
// S is the number type of every entry: double, or Pack4 (internal/pack4.h) to differentiate
// four arcs in one pass, one per lane (no comparisons then). The Hessian is packed (the upper
// triangle): over Pack4 each entry is one vector operation, so the triangle costs 21 of the 36
// a full matrix would at N = 6.
#ifndef PERCHLAND_INTERNAL_HESSIAN_JET_H_
#define PERCHLAND_INTERNAL_HESSIAN_JET_H_

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>

// How these operators compile matters as much as their arithmetic: every loop over the
// entries is unrolled (each entry one vector operation at a fixed offset), and the products,
// quotients and chain rules stay out of line (GCC inlined them into the model's functions,
// whose frames then grew; the gain, with Pack4's uninitialised default (internal/pack4.h), is in
// docs/results.md, "Measurements behind code choices").
#if defined(__GNUC__)
#define PERCHLAND_HJ_OUT_OF_LINE __attribute__((noinline))
#else
#define PERCHLAND_HJ_OUT_OF_LINE
#endif

namespace perchland {
namespace internal {

template <int N, typename S = double>
struct HessianJet {
  static constexpr int kPacked = N * (N + 1) / 2;  // upper triangle, row by row

  S a;           // value
  S v[N];        // gradient
  S h[kPacked];  // Hessian, packed: (i, j), i <= j, at Index(i, j)

  HessianJet() : a(0.0) { Zero(); }
  explicit HessianJet(const S& value) : a(value) { Zero(); }
  // A constant from a double, the same in every lane (S = Pack4).
  template <typename D, typename = std::enable_if_t<std::is_arithmetic<D>::value &&
                                                    !std::is_same<S, double>::value>>
  explicit HessianJet(D value) : a(static_cast<double>(value)) {
    Zero();
  }
  // The variable number k (0 <= k < N) with this value.
  HessianJet(const S& value, int k) : a(value) {
    Zero();
    v[k] = S(1.0);
  }
  // The value only; the operators below fill v and h themselves (no zeroing first).
  struct Uninitialized {};
  HessianJet(const S& value, Uninitialized) : a(value) {}

  static constexpr int Index(int i, int j) { return i * N - i * (i - 1) / 2 + (j - i); }
  const S& Hessian(int i, int j) const { return i <= j ? h[Index(i, j)] : h[Index(j, i)]; }

  HessianJet& operator+=(const HessianJet& b) { return *this = *this + b; }
  HessianJet& operator-=(const HessianJet& b) { return *this = *this - b; }
  HessianJet& operator*=(const HessianJet& b) { return *this = *this * b; }
  HessianJet& operator/=(const HessianJet& b) { return *this = *this / b; }
  HessianJet& operator+=(double b) {
    a = a + b;
    return *this;
  }
  HessianJet& operator-=(double b) {
    a = a - b;
    return *this;
  }
  HessianJet& operator*=(double b) { return *this = *this * b; }
  HessianJet& operator/=(double b) { return *this = *this * (1.0 / b); }

 private:
  void Zero() {
    for (S& e : v) e = S(0.0);
    for (S& e : h) e = S(0.0);
  }
};

// a b + c and c - a b: unfused for double (the source's arithmetic, bit for bit), fused for
// Pack4 where the CPU has FMA (internal/pack4.h): half the operations of the products below.
inline double MulAdd(double a, double b, double c) { return a * b + c; }
inline double NegMulAdd(double a, double b, double c) { return c - a * b; }

// f(a) with f' = d1 and f'' = d2 at a.value: gradient d1 a', Hessian d1 a'' + d2 a' a'^T.
template <int N, typename S>
PERCHLAND_HJ_OUT_OF_LINE HessianJet<N, S> Chain(const HessianJet<N, S>& x, const S& f, const S& d1,
                                                const S& d2) {
  HessianJet<N, S> r(f, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = d1 * x.v[i];
  int k = 0;
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) {
    const S di = d2 * x.v[i];
#pragma GCC unroll 32
    for (int j = i; j < N; ++j, ++k) r.h[k] = MulAdd(di, x.v[j], d1 * x.h[k]);
  }
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator+(const HessianJet<N, S>& x, const HessianJet<N, S>& y) {
  HessianJet<N, S> r(x.a + y.a, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + y.v[i];
#pragma GCC unroll 32
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = x.h[k] + y.h[k];
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator-(const HessianJet<N, S>& x, const HessianJet<N, S>& y) {
  HessianJet<N, S> r(x.a - y.a, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] - y.v[i];
#pragma GCC unroll 32
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = x.h[k] - y.h[k];
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator-(const HessianJet<N, S>& x) {
  HessianJet<N, S> r(-x.a, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = -x.v[i];
#pragma GCC unroll 32
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = -x.h[k];
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator+(const HessianJet<N, S>& x) {
  return x;
}

template <int N, typename S>
HessianJet<N, S> operator*(const HessianJet<N, S>& x, double s) {
  HessianJet<N, S> r(x.a * s, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * s;
#pragma GCC unroll 32
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = x.h[k] * s;
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator*(double s, const HessianJet<N, S>& x) {
  return x * s;
}

// (x y)'' = x y'' + y x'' + x' y'^T + y' x'^T.
template <int N, typename S>
PERCHLAND_HJ_OUT_OF_LINE HessianJet<N, S> operator*(const HessianJet<N, S>& x,
                                                    const HessianJet<N, S>& y) {
  HessianJet<N, S> r(x.a * y.a, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = MulAdd(y.a, x.v[i], x.a * y.v[i]);
  int k = 0;
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i)
#pragma GCC unroll 32
    for (int j = i; j < N; ++j, ++k)
      r.h[k] = MulAdd(y.v[i], x.v[j], MulAdd(x.v[i], y.v[j], MulAdd(y.a, x.h[k], x.a * y.h[k])));
  return r;
}

// q = x / y from x = q y: q' = (x' - q y') / y, q'' = (x'' - q y'' - q' y'^T - y' q'^T) / y.
template <int N, typename S>
PERCHLAND_HJ_OUT_OF_LINE HessianJet<N, S> operator/(const HessianJet<N, S>& x,
                                                    const HessianJet<N, S>& y) {
  const S inv = 1.0 / y.a;
  HessianJet<N, S> r(x.a * inv, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = NegMulAdd(r.a, y.v[i], x.v[i]) * inv;
  int k = 0;
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i)
#pragma GCC unroll 32
    for (int j = i; j < N; ++j, ++k)
      r.h[k] =
          NegMulAdd(y.v[i], r.v[j], NegMulAdd(r.v[i], y.v[j], NegMulAdd(r.a, y.h[k], x.h[k]))) *
          inv;
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator/(const HessianJet<N, S>& x, double s) {
  return x * (1.0 / s);
}

template <int N, typename S>
HessianJet<N, S> operator/(double s, const HessianJet<N, S>& y) {
  const S inv = 1.0 / y.a;
  return Chain(y, s * inv, -s * inv * inv, 2.0 * s * inv * inv * inv);
}

template <int N, typename S>
HessianJet<N, S> operator+(const HessianJet<N, S>& x, double s) {
  HessianJet<N, S> r = x;
  r.a = r.a + s;
  return r;
}

template <int N, typename S>
HessianJet<N, S> operator+(double s, const HessianJet<N, S>& x) {
  return x + s;
}

template <int N, typename S>
HessianJet<N, S> operator-(const HessianJet<N, S>& x, double s) {
  return x + (-s);
}

template <int N, typename S>
HessianJet<N, S> operator-(double s, const HessianJet<N, S>& x) {
  return -x + s;
}

template <int N, typename S>
HessianJet<N, S> sin(const HessianJet<N, S>& x) {
  using std::cos;
  using std::sin;
  const S s = sin(x.a), c = cos(x.a);
  return Chain(x, s, c, -s);
}

template <int N, typename S>
HessianJet<N, S> cos(const HessianJet<N, S>& x) {
  using std::cos;
  using std::sin;
  const S s = sin(x.a), c = cos(x.a);
  return Chain(x, c, -s, -c);
}

template <int N, typename S>
HessianJet<N, S> exp(const HessianJet<N, S>& x) {
  using std::exp;
  const S e = exp(x.a);
  return Chain(x, e, e, e);
}

// Precondition: x.a > 0 (the derivatives are infinite at 0).
template <int N, typename S>
HessianJet<N, S> sqrt(const HessianJet<N, S>& x) {
  using std::sqrt;
  const S s = sqrt(x.a);
  return Chain(x, s, 0.5 / s, -0.25 / (s * x.a));
}

// atan2(y, x): d/dy = x / r2, d/dx = -y / r2, d2/dy2 = -2xy / r2^2 = -d2/dx2,
// d2/dxdy = (y^2 - x^2) / r2^2, r2 = x^2 + y^2 > 0.
template <int N, typename S>
PERCHLAND_HJ_OUT_OF_LINE HessianJet<N, S> atan2(const HessianJet<N, S>& y,
                                                const HessianJet<N, S>& x) {
  using std::atan2;
  const S r2 = x.a * x.a + y.a * y.a;
  const S dy = x.a / r2, dx = -y.a / r2;
  const S dyy = -2.0 * x.a * y.a / (r2 * r2), dxy = (y.a * y.a - x.a * x.a) / (r2 * r2);
  HessianJet<N, S> r(atan2(y.a, x.a), typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = dy * y.v[i] + dx * x.v[i];
  int k = 0;
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i)
#pragma GCC unroll 32
    for (int j = i; j < N; ++j, ++k)
      r.h[k] = dy * y.h[k] + dx * x.h[k] + dyy * (y.v[i] * y.v[j] - x.v[i] * x.v[j]) +
               dxy * (x.v[i] * y.v[j] + y.v[i] * x.v[j]);
  return r;
}

// x + s y in one pass (model/dynamics.h's AddScaled): the entries of s y rounded, then added,
// as the two operators would.
template <int N, typename S>
HessianJet<N, S> AddScaled(const HessianJet<N, S>& x, double s, const HessianJet<N, S>& y) {
  HessianJet<N, S> r(x.a + s * y.a, typename HessianJet<N, S>::Uninitialized());
#pragma GCC unroll 32
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + s * y.v[i];
#pragma GCC unroll 32
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = x.h[k] + s * y.h[k];
  return r;
}

// a + shift where the value of a is below threshold (functors.h's AddBelow); lane by lane
// for S = Pack4. The derivatives are those of a.
inline double AddBelow(double a, double threshold, double shift) {
  return a < threshold ? a + shift : a;
}
template <int N, typename S>
HessianJet<N, S> AddBelow(const HessianJet<N, S>& a, double threshold, double shift) {
  HessianJet<N, S> r = a;
  r.a = AddBelow(a.a, threshold, shift);
  return r;
}

// min(a, 0) (functors.h's MinWithZero): a with its derivatives where its value is negative,
// zero elsewhere; lane by lane for S = Pack4.
inline double WhereNegative(double test, double v) { return test < 0.0 ? v : 0.0; }
template <int N, typename S>
HessianJet<N, S> MinWithZero(const HessianJet<N, S>& a) {
  HessianJet<N, S> r = a;
  r.a = WhereNegative(a.a, a.a);
  for (int j = 0; j < N; ++j) r.v[j] = WhereNegative(a.a, a.v[j]);
  for (int k = 0; k < HessianJet<N, S>::kPacked; ++k) r.h[k] = WhereNegative(a.a, a.h[k]);
  return r;
}

#define PERCHLAND_HESSIAN_JET_COMPARISON(op)                               \
  template <int N, typename S>                                             \
  bool operator op(const HessianJet<N, S>& x, const HessianJet<N, S>& y) { \
    return x.a op y.a;                                                     \
  }                                                                        \
  template <int N, typename S>                                             \
  bool operator op(const HessianJet<N, S>& x, double y) {                  \
    return x.a op y;                                                       \
  }                                                                        \
  template <int N, typename S>                                             \
  bool operator op(double x, const HessianJet<N, S>& y) {                  \
    return x op y.a;                                                       \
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
template <int N, typename S>
struct NumTraits<perchland::internal::HessianJet<N, S>> {
  using Real = perchland::internal::HessianJet<N, S>;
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

#undef PERCHLAND_HJ_OUT_OF_LINE

#endif  // PERCHLAND_INTERNAL_HESSIAN_JET_H_
