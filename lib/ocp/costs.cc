#include "perchland/ocp/costs.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace perchland {

double InputEffortCost::Value(const StateMatrix&, const InputMatrix& u) const {
  double j = 0.0;
  for (int k = 1; k < u.rows(); ++k) {
    const double th = thrust_scale_ * u(k, kDeltaT);
    const double de = rate_scale_ * (u(k, 0) - u(k - 1, 0));
    const double dd = rate_scale_ * (u(k, 1) - u(k - 1, 1));
    j += th * th + de * de + dd * dd;
  }
  return j;
}

void InputEffortCost::NodeGradient(const StateMatrix&, const InputMatrix& u, int k, double* gx,
                                   double* gu) const {
  if (gx) std::fill(gx, gx + kStateSize, 0.0);
  const int n = static_cast<int>(u.rows());
  if (!gu || k >= n) return;
  const double st = thrust_scale_ * thrust_scale_;
  const double sr = rate_scale_ * rate_scale_;
  // u_k: its thrust cost, then the rate costs of arcs k (u_k - u_{k-1}) and k + 1.
  std::fill(gu, gu + kInputSize, 0.0);
  if (k >= 1) {
    gu[kDeltaT] += st * u(k, kDeltaT);
    for (int j = 0; j < kInputSize; ++j) gu[j] += sr * (u(k, j) - u(k - 1, j));
  }
  if (k + 1 < n) {
    for (int j = 0; j < kInputSize; ++j) gu[j] -= sr * (u(k + 1, j) - u(k, j));
  }
}

std::vector<CostHessianEntry> InputEffortCost::HessianEntries(int num_arcs) const {
  const double st = thrust_scale_ * thrust_scale_;
  const double sr = rate_scale_ * rate_scale_;
  auto input = [](int k, int j) { return CostVariable{k, true, j}; };
  std::vector<CostHessianEntry> h;
  for (int k = 1; k < num_arcs; ++k) {
    h.push_back({input(k, kDeltaT), input(k, kDeltaT), st});
    for (int j = 0; j < kInputSize; ++j) {
      h.push_back({input(k, j), input(k, j), sr});
      h.push_back({input(k - 1, j), input(k - 1, j), sr});
      h.push_back({input(k, j), input(k - 1, j), -sr});
      h.push_back({input(k - 1, j), input(k, j), -sr});
    }
  }
  return h;
}

TrackingErrorCost::TrackingErrorCost(int num_arcs, const std::array<double, kStateSize>& qx,
                                     const std::array<double, kStateSize>& qxf,
                                     const std::array<double, kInputSize>& qu)
    : n_(num_arcs),
      qx_(qx),
      qxf_(qxf),
      qu_(qu),
      xr_(StateMatrix::Zero(num_arcs + 1, kStateSize)),
      ur_(InputMatrix::Zero(num_arcs, kInputSize)) {
  if (num_arcs < 1) throw std::invalid_argument("TrackingErrorCost: a horizon below one arc");
}

void TrackingErrorCost::SetReference(const StateMatrix& xr, const InputMatrix& ur) {
  if (xr.rows() != n_ + 1 || ur.rows() != n_) {
    std::ostringstream os;
    os << "TrackingErrorCost::SetReference: " << xr.rows() << " states and " << ur.rows()
       << " inputs for a horizon of " << n_ << " arcs (needs " << n_ + 1 << " and " << n_ << ")";
    throw std::invalid_argument(os.str());
  }
  xr_ = xr;  // same sizes: no allocation
  ur_ = ur;
}

double TrackingErrorCost::Value(const StateMatrix& x, const InputMatrix& u) const {
  double f = 0.0;
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < kInputSize; ++i) f += qu_[i] * std::pow(u(j, i) - ur_(j, i), 2);
  for (int j = 1; j <= n_; ++j) {
    const auto& q = j == n_ ? qxf_ : qx_;
    for (int i = 0; i < kStateSize; ++i) f += q[i] * std::pow(x(j, i) - xr_(j, i), 2);
  }
  return f;
}

void TrackingErrorCost::NodeGradient(const StateMatrix& x, const InputMatrix& u, int k, double* gx,
                                     double* gu) const {
  if (gx) {
    const auto& q = k == n_ ? qxf_ : qx_;
    for (int i = 0; i < kStateSize; ++i) gx[i] = k == 0 ? 0.0 : q[i] * (x(k, i) - xr_(k, i));
  }
  if (gu && k < n_)
    for (int i = 0; i < kInputSize; ++i) gu[i] = qu_[i] * (u(k, i) - ur_(k, i));
}

std::vector<CostHessianEntry> TrackingErrorCost::HessianEntries(int num_arcs) const {
  std::vector<CostHessianEntry> h;
  for (int j = 0; j < num_arcs; ++j)
    for (int i = 0; i < kInputSize; ++i)
      h.push_back({CostVariable{j, true, i}, CostVariable{j, true, i}, qu_[i]});
  for (int j = 1; j <= num_arcs; ++j) {
    const auto& q = j == num_arcs ? qxf_ : qx_;
    for (int i = 0; i < kStateSize; ++i)
      h.push_back({CostVariable{j, false, i}, CostVariable{j, false, i}, q[i]});
  }
  return h;
}

}  // namespace perchland
