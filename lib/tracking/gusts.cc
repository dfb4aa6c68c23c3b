#include "perchland/tracking/gusts.h"

#include <algorithm>
#include <cmath>

namespace perchland {

DrydenGust::DrydenGust(const GustSpec& s, double dt, std::uint64_t seed)
    : spec_(s), rng_(seed), noise_(0.0, s.noise_std) {
  // First order: x' = -a x + k n, a = V / L_u, k = sigma_u sqrt(2 V / (pi L_u)); exact ZOH.
  const double a = s.airspeed / s.L_u;
  const double k = s.sigma_u * std::sqrt(2.0 * s.airspeed / (M_PI * s.L_u));
  au_ = std::exp(-a * dt);
  bu_ = k * (1.0 - au_) / a;
  // Second order, double pole at -c: x1' = -c x1 + x2, x2' = -c x2 + k n, y = x1, so that
  // y / n = k / (s + c)^2. e^{A dt} = e^{-c dt} [[1, dt], [0, 1]];
  // int_0^dt e^{A t} dt B = k [(1 - e^{-c dt}(1 + c dt)) / c^2, (1 - e^{-c dt}) / c].
  const double c = s.airspeed / s.L_w;
  const double kw = s.sigma_w * std::sqrt(3.0 * s.airspeed / (M_PI * s.L_w));
  const double e = std::exp(-c * dt);
  aw_ << e, e * dt, 0.0, e;
  bw_ << kw * (1.0 - e * (1.0 + c * dt)) / (c * c), kw * (1.0 - e) / c;
}

Eigen::Vector2d DrydenGust::NextUnclipped() {
  const double nu = noise_(rng_), nw = noise_(rng_);
  xu_ = au_ * xu_ + bu_ * nu;
  xw_ = aw_ * xw_ + bw_ * nw;
  return Eigen::Vector2d(xu_, xw_[0]);
}

Eigen::Vector2d DrydenGust::Next() {
  const Eigen::Vector2d g = NextUnclipped();
  return g.cwiseMax(-spec_.clip).cwiseMin(spec_.clip);
}

double DrydenGust::StationaryVarianceU() const {
  const double q = spec_.noise_std * spec_.noise_std;
  return bu_ * bu_ * q / (1.0 - au_ * au_);
}

double DrydenGust::StationaryVarianceW() const {
  // P = A P A^T + B B^T q, solved by iteration (A is stable with spectral radius e^{-c dt}).
  const double q = spec_.noise_std * spec_.noise_std;
  Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Matrix2d next = aw_ * p * aw_.transpose() + bw_ * bw_.transpose() * q;
    if ((next - p).cwiseAbs().maxCoeff() < 1e-16) {
      p = next;
      break;
    }
    p = next;
  }
  return p(0, 0);
}

}  // namespace perchland
