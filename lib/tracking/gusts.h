// Bounded Dryden gusts (docs/method.md, "Gusts"): two shaping filters driven by white noise, each
// discretised exactly (zero-order hold of the noise over the plant step), output clipped.
//   H_u(s) = sigma_u sqrt(2 V / (pi L_u)) / (s + V / L_u)
//   H_w(s) = sigma_w sqrt(3 V / (pi L_w)) / (s + V / L_w)^2
#ifndef PERCHLAND_GUSTS_H_
#define PERCHLAND_GUSTS_H_

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "perchland/problem/scenario.h"

namespace perchland {

class DrydenGust {
 public:
  // `dt`: the noise sample / plant step [s].
  DrydenGust(const GustSpec& spec, double dt, std::uint64_t seed);

  // Draws the next noise samples, advances both filters one step and returns the clipped
  // body-frame gust (ug, wg) to hold over the step.
  Eigen::Vector2d Next();
  // The same step without clipping (for statistics).
  Eigen::Vector2d NextUnclipped();

  // Stationary variances of the unclipped discrete outputs (discrete Lyapunov equations).
  double StationaryVarianceU() const;
  double StationaryVarianceW() const;

 private:
  GustSpec spec_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  // u: x <- au x + bu n;  w: [x1; x2] <- Aw [x1; x2] + Bw n, output x1.
  double au_, bu_, xu_ = 0.0;
  Eigen::Matrix2d aw_;
  Eigen::Vector2d bw_, xw_ = Eigen::Vector2d::Zero();
};

}  // namespace perchland

#endif  // PERCHLAND_GUSTS_H_
