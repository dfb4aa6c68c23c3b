// Pack4: four doubles as one scalar of the templated model, so that one pass of Rk4Step
// integrates four arcs, one per lane (the line searches' trial points: every arc of the
// transcription at every trial). With AVX2 and glibc's vector math library (libmvec:
// PERCHLAND_HAVE_LIBMVEC) the lanes are one register and sin, cos, exp, atan2 are libmvec's;
// otherwise a loop over the lanes with the scalar functions.
//
// Each lane's arithmetic is its own (no operation mixes lanes), so the value of a lane
// depends only on that lane's inputs, not on what the other lanes hold. libmvec's functions
// may differ from the scalar libm's in the last bit (4 ulp at most, glibc's manual).
// Supports what the model uses: + - * / with doubles and with each other, sqrt, sin, cos, exp,
// atan2, and AddBelow and MinWithZero (functors.h) for the choices the functors make on a value.
// No comparisons: a lane-wise test has no single answer.
#ifndef PERCHLAND_INTERNAL_PACK4_H_
#define PERCHLAND_INTERNAL_PACK4_H_

#include <ceres/jet.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>

#if defined(__AVX2__) && defined(PERCHLAND_HAVE_LIBMVEC)
#include <immintrin.h>
#define PERCHLAND_PACK4_AVX2 1
extern "C" {
// libmvec's AVX2 variants (the x86_64 vector function ABI names).
__m256d _ZGVdN4v_sin(__m256d);
__m256d _ZGVdN4v_cos(__m256d);
__m256d _ZGVdN4v_exp(__m256d);
__m256d _ZGVdN4vv_atan2(__m256d, __m256d);
}
#endif

namespace perchland {
namespace internal {

#ifdef PERCHLAND_PACK4_AVX2

struct Pack4 {
  __m256d v;

  // Uninitialised, as a double is: the HessianJet operators fill every entry themselves,
  // and zeroing their ~28 entries first cost a store each.
  Pack4() = default;
  Pack4(double s) : v(_mm256_set1_pd(s)) {}  // NOLINT: every lane s, as a scalar converts
  explicit Pack4(__m256d x) : v(x) {}
  // Lane l holds l0 ... l3.
  Pack4(double l0, double l1, double l2, double l3) : v(_mm256_setr_pd(l0, l1, l2, l3)) {}
  void Store(double* lanes) const { _mm256_storeu_pd(lanes, v); }

  Pack4& operator+=(const Pack4& b) { return *this = Pack4(_mm256_add_pd(v, b.v)); }
  Pack4& operator-=(const Pack4& b) { return *this = Pack4(_mm256_sub_pd(v, b.v)); }
  Pack4& operator*=(const Pack4& b) { return *this = Pack4(_mm256_mul_pd(v, b.v)); }
  Pack4& operator/=(const Pack4& b) { return *this = Pack4(_mm256_div_pd(v, b.v)); }
};

inline __m256d Broadcast(double s) { return _mm256_set1_pd(s); }
inline Pack4 operator+(const Pack4& a, const Pack4& b) { return Pack4(_mm256_add_pd(a.v, b.v)); }
inline Pack4 operator-(const Pack4& a, const Pack4& b) { return Pack4(_mm256_sub_pd(a.v, b.v)); }
inline Pack4 operator*(const Pack4& a, const Pack4& b) { return Pack4(_mm256_mul_pd(a.v, b.v)); }
inline Pack4 operator/(const Pack4& a, const Pack4& b) { return Pack4(_mm256_div_pd(a.v, b.v)); }
inline Pack4 operator+(const Pack4& a, double s) { return Pack4(_mm256_add_pd(a.v, Broadcast(s))); }
inline Pack4 operator+(double s, const Pack4& a) { return Pack4(_mm256_add_pd(Broadcast(s), a.v)); }
inline Pack4 operator-(const Pack4& a, double s) { return Pack4(_mm256_sub_pd(a.v, Broadcast(s))); }
inline Pack4 operator-(double s, const Pack4& a) { return Pack4(_mm256_sub_pd(Broadcast(s), a.v)); }
inline Pack4 operator*(const Pack4& a, double s) { return Pack4(_mm256_mul_pd(a.v, Broadcast(s))); }
inline Pack4 operator*(double s, const Pack4& a) { return Pack4(_mm256_mul_pd(Broadcast(s), a.v)); }
inline Pack4 operator/(const Pack4& a, double s) { return Pack4(_mm256_div_pd(a.v, Broadcast(s))); }
inline Pack4 operator/(double s, const Pack4& a) { return Pack4(_mm256_div_pd(Broadcast(s), a.v)); }
// -a flips each lane's sign bit, as the scalar negation does.
inline Pack4 operator-(const Pack4& a) { return Pack4(_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))); }
inline Pack4 sqrt(const Pack4& a) { return Pack4(_mm256_sqrt_pd(a.v)); }
inline Pack4 sin(const Pack4& a) { return Pack4(_ZGVdN4v_sin(a.v)); }
inline Pack4 cos(const Pack4& a) { return Pack4(_ZGVdN4v_cos(a.v)); }
inline Pack4 exp(const Pack4& a) { return Pack4(_ZGVdN4v_exp(a.v)); }
inline Pack4 atan2(const Pack4& y, const Pack4& x) { return Pack4(_ZGVdN4vv_atan2(y.v, x.v)); }
// a b + c and c - a b, fused (one rounding) where the CPU has FMA: HessianJet's products and
// quotients are made of these (internal/hessian_jet.h).
inline Pack4 MulAdd(const Pack4& a, const Pack4& b, const Pack4& c) {
#ifdef __FMA__
  return Pack4(_mm256_fmadd_pd(a.v, b.v, c.v));
#else
  return Pack4(_mm256_add_pd(_mm256_mul_pd(a.v, b.v), c.v));
#endif
}
inline Pack4 NegMulAdd(const Pack4& a, const Pack4& b, const Pack4& c) {
#ifdef __FMA__
  return Pack4(_mm256_fnmadd_pd(a.v, b.v, c.v));
#else
  return Pack4(_mm256_sub_pd(c.v, _mm256_mul_pd(a.v, b.v)));
#endif
}
// a + shift in the lanes where a < threshold (functors.h's AddBelow).
inline Pack4 AddBelow(const Pack4& a, double threshold, double shift) {
  const __m256d below = _mm256_cmp_pd(a.v, _mm256_set1_pd(threshold), _CMP_LT_OQ);
  return Pack4(_mm256_blendv_pd(a.v, _mm256_add_pd(a.v, _mm256_set1_pd(shift)), below));
}
// v in the lanes where test < 0, +0 elsewhere (functors.h's MinWithZero).
inline Pack4 WhereNegative(const Pack4& test, const Pack4& v) {
  const __m256d negative = _mm256_cmp_pd(test.v, _mm256_setzero_pd(), _CMP_LT_OQ);
  return Pack4(_mm256_and_pd(v.v, negative));
}

#else  // a loop over the lanes

struct Pack4 {
  double v[4];

  Pack4() = default;                  // uninitialised, as a double is (see above)
  Pack4(double s) : v{s, s, s, s} {}  // NOLINT: every lane s, as a scalar converts
  Pack4(double l0, double l1, double l2, double l3) : v{l0, l1, l2, l3} {}
  void Store(double* lanes) const {
    for (int l = 0; l < 4; ++l) lanes[l] = v[l];
  }

  template <typename Op>
  static Pack4 Map(const Pack4& a, const Pack4& b, Op op) {
    Pack4 r;
    for (int l = 0; l < 4; ++l) r.v[l] = op(a.v[l], b.v[l]);
    return r;
  }
  template <typename Op>
  static Pack4 Map(const Pack4& a, Op op) {
    Pack4 r;
    for (int l = 0; l < 4; ++l) r.v[l] = op(a.v[l]);
    return r;
  }

  Pack4& operator+=(const Pack4& b) { return *this = Map(*this, b, std::plus<double>()); }
  Pack4& operator-=(const Pack4& b) { return *this = Map(*this, b, std::minus<double>()); }
  Pack4& operator*=(const Pack4& b) { return *this = Map(*this, b, std::multiplies<double>()); }
  Pack4& operator/=(const Pack4& b) { return *this = Map(*this, b, std::divides<double>()); }
};

inline Pack4 operator+(const Pack4& a, const Pack4& b) {
  return Pack4::Map(a, b, std::plus<double>());
}
inline Pack4 operator-(const Pack4& a, const Pack4& b) {
  return Pack4::Map(a, b, std::minus<double>());
}
inline Pack4 operator*(const Pack4& a, const Pack4& b) {
  return Pack4::Map(a, b, std::multiplies<double>());
}
inline Pack4 operator/(const Pack4& a, const Pack4& b) {
  return Pack4::Map(a, b, std::divides<double>());
}
inline Pack4 operator+(const Pack4& a, double s) { return a + Pack4(s); }
inline Pack4 operator+(double s, const Pack4& a) { return Pack4(s) + a; }
inline Pack4 operator-(const Pack4& a, double s) { return a - Pack4(s); }
inline Pack4 operator-(double s, const Pack4& a) { return Pack4(s) - a; }
inline Pack4 operator*(const Pack4& a, double s) { return a * Pack4(s); }
inline Pack4 operator*(double s, const Pack4& a) { return Pack4(s) * a; }
inline Pack4 operator/(const Pack4& a, double s) { return a / Pack4(s); }
inline Pack4 operator/(double s, const Pack4& a) { return Pack4(s) / a; }
inline Pack4 operator-(const Pack4& a) {
  return Pack4::Map(a, [](double x) { return -x; });
}
inline Pack4 sqrt(const Pack4& a) {
  return Pack4::Map(a, [](double x) { return std::sqrt(x); });
}
inline Pack4 sin(const Pack4& a) {
  return Pack4::Map(a, [](double x) { return std::sin(x); });
}
inline Pack4 cos(const Pack4& a) {
  return Pack4::Map(a, [](double x) { return std::cos(x); });
}
inline Pack4 exp(const Pack4& a) {
  return Pack4::Map(a, [](double x) { return std::exp(x); });
}
inline Pack4 atan2(const Pack4& y, const Pack4& x) {
  return Pack4::Map(y, x, [](double a, double b) { return std::atan2(a, b); });
}
inline Pack4 AddBelow(const Pack4& a, double threshold, double shift) {
  return Pack4::Map(a, [=](double x) { return x < threshold ? x + shift : x; });
}
inline Pack4 WhereNegative(const Pack4& test, const Pack4& v) {
  return Pack4::Map(test, v, [](double t, double x) { return t < 0.0 ? x : 0.0; });
}
inline Pack4 MulAdd(const Pack4& a, const Pack4& b, const Pack4& c) { return a * b + c; }
inline Pack4 NegMulAdd(const Pack4& a, const Pack4& b, const Pack4& c) { return c - a * b; }

#endif

inline Pack4 operator+(const Pack4& a) { return a; }

// First-order Jets of Pack4 (the arcs' Jacobians, four at a time): Ceres defines the Jet
// operators with a scalar of the Jet's own type only; the model also multiplies, divides,
// adds and subtracts plain doubles.
template <int N>
ceres::Jet<Pack4, N> AddBelow(const ceres::Jet<Pack4, N>& a, double threshold, double shift) {
  ceres::Jet<Pack4, N> r = a;
  r.a = AddBelow(a.a, threshold, shift);
  return r;
}
inline Pack4 MinWithZero(const Pack4& a) { return WhereNegative(a, a); }
template <int N>
ceres::Jet<Pack4, N> MinWithZero(const ceres::Jet<Pack4, N>& a) {
  ceres::Jet<Pack4, N> r;
  r.a = WhereNegative(a.a, a.a);
  for (int j = 0; j < N; ++j) r.v[j] = WhereNegative(a.a, a.v[j]);
  return r;
}
template <int N>
ceres::Jet<Pack4, N> operator*(double s, const ceres::Jet<Pack4, N>& f) {
  return Pack4(s) * f;
}
template <int N>
ceres::Jet<Pack4, N> operator*(const ceres::Jet<Pack4, N>& f, double s) {
  return f * Pack4(s);
}
template <int N>
ceres::Jet<Pack4, N> operator/(const ceres::Jet<Pack4, N>& f, double s) {
  return f / Pack4(s);
}
template <int N>
ceres::Jet<Pack4, N> operator/(double s, const ceres::Jet<Pack4, N>& f) {
  return Pack4(s) / f;
}
template <int N>
ceres::Jet<Pack4, N> operator+(double s, const ceres::Jet<Pack4, N>& f) {
  return Pack4(s) + f;
}
template <int N>
ceres::Jet<Pack4, N> operator+(const ceres::Jet<Pack4, N>& f, double s) {
  return f + Pack4(s);
}
template <int N>
ceres::Jet<Pack4, N> operator-(double s, const ceres::Jet<Pack4, N>& f) {
  return Pack4(s) - f;
}
template <int N>
ceres::Jet<Pack4, N> operator-(const ceres::Jet<Pack4, N>& f, double s) {
  return f - Pack4(s);
}

}  // namespace internal
}  // namespace perchland

// So that Eigen matrices of Pack4 (the model's StateT<T>) work.
namespace Eigen {
template <>
struct NumTraits<perchland::internal::Pack4> : NumTraits<double> {
  using Real = perchland::internal::Pack4;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1,
    RequireInitialization = 1
  };
};
}  // namespace Eigen

#endif  // PERCHLAND_INTERNAL_PACK4_H_
