#include "perchland/tracking/internal/dense_qp.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace perchland {
namespace internal {
namespace {

// Largest a in (0, 1] with x + a dx >= (1 - fraction) x, elementwise (x > 0).
double StepToBoundary(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double fraction,
                      const Eigen::Array<bool, Eigen::Dynamic, 1>* mask = nullptr) {
  double a = 1.0;
  for (int i = 0; i < x.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    if (dx[i] < 0) a = std::min(a, -fraction * x[i] / dx[i]);
  }
  return a;
}

}  // namespace

DenseQpResult SolveDenseQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                           const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           const Eigen::VectorXd& soft_weight, const DenseQpOptions& options) {
  const int n = static_cast<int>(h.size());
  const int m = static_cast<int>(b.size());
  CHECK_EQ(H.rows(), n);
  CHECK_EQ(H.cols(), n);
  CHECK_EQ(A.rows(), m);
  CHECK_EQ(A.cols(), n);
  CHECK_EQ(soft_weight.size(), m);
  Eigen::Array<bool, Eigen::Dynamic, 1> soft(m);
  for (int i = 0; i < m; ++i) soft[i] = std::isfinite(soft_weight[i]);
  const int complementarity_pairs = m + static_cast<int>(soft.count());

  DenseQpResult r;
  r.v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd s(m), z(m), t = Eigen::VectorXd::Zero(m), y = Eigen::VectorXd::Ones(m);
  // Start: v = 0, unit slacks and multipliers (hard rows); on a soft row the elastic slack
  // covers any violation at v = 0 and y = w - z, so the dual box residual starts at zero.
  const Eigen::VectorXd gap = b;
  for (int i = 0; i < m; ++i) {
    z[i] = 1.0;
    if (soft[i]) {
      z[i] = std::min(1.0, 0.5 * soft_weight[i]);
      y[i] = soft_weight[i] - z[i];
      t[i] = std::max(-gap[i], 0.0) + 1.0 / y[i];
      s[i] = std::max(gap[i] + t[i], 1.0);
    } else {
      s[i] = std::max(gap[i], 1.0);
    }
  }
  const double scale_d = 1.0 + h.lpNorm<Eigen::Infinity>();
  const double scale_p = 1.0 + (m ? b.lpNorm<Eigen::Infinity>() : 0.0);

  Eigen::VectorXd rd(n), rp(m), rw(m), rsz(m), rty(m), D(m), rhs(m);
  Eigen::VectorXd dv(n), ds(m), dz(m), dt(m), dy(m);
  Eigen::VectorXd ds_aff(m), dz_aff(m), dt_aff(m), dy_aff(m);
  Eigen::MatrixXd M(n, n), AtDinv(n, m);
  Eigen::LLT<Eigen::MatrixXd> llt(n);

  auto duality = [&]() {
    double sum = s.dot(z);
    for (int i = 0; i < m; ++i)
      if (soft[i]) sum += t[i] * y[i];
    return complementarity_pairs ? sum / complementarity_pairs : 0.0;
  };
  // Solves the Newton system for the current rsz, rty (factorisation reused).
  auto solve_direction = [&]() {
    for (int i = 0; i < m; ++i) {
      rhs[i] = -rp[i] + rsz[i] / z[i];
      if (soft[i]) rhs[i] -= (rty[i] + t[i] * rw[i]) / y[i];
    }
    dv = llt.solve(-rd + AtDinv * rhs);
    dz = (A * dv - rhs).cwiseQuotient(D);
    ds = (-rsz - s.cwiseProduct(dz)).cwiseQuotient(z);
    for (int i = 0; i < m; ++i) {
      if (soft[i]) {
        dy[i] = rw[i] - dz[i];
        dt[i] = (-rty[i] - t[i] * dy[i]) / y[i];
      } else {
        dy[i] = 0.0;
        dt[i] = 0.0;
      }
    }
  };
  auto step_length = [&](double fraction) {
    double a = StepToBoundary(s, ds, fraction);
    a = std::min(a, StepToBoundary(z, dz, fraction));
    a = std::min(a, StepToBoundary(t, dt, fraction, &soft));
    return std::min(a, StepToBoundary(y, dy, fraction, &soft));
  };

  bool mehrotra = true;
  double mu_history[2] = {0.0, 0.0};
  for (int it = 0; it < options.max_iterations; ++it) {
    rd = H * r.v + h + A.transpose() * z;
    rp = A * r.v + s - t - b;
    for (int i = 0; i < m; ++i) rw[i] = soft[i] ? soft_weight[i] - z[i] - y[i] : 0.0;
    const double mu = duality();
    r.iterations = it;
    if (rd.lpNorm<Eigen::Infinity>() <= options.tolerance * scale_d &&
        (m == 0 || rp.lpNorm<Eigen::Infinity>() <= options.tolerance * scale_p) &&
        mu <= options.tolerance) {
      r.converged = true;
      break;
    }
    for (int i = 0; i < m; ++i) D[i] = s[i] / z[i] + (soft[i] ? t[i] / y[i] : 0.0);
    AtDinv = A.transpose() * D.cwiseInverse().asDiagonal();
    // (Coefficient-wise: at n = 10, m = 65 Eigen's blocked GEMM costs more.)
    M = H;
    M.noalias() += AtDinv.lazyProduct(A);
    llt.compute(M);
    if (llt.info() != Eigen::Success) {
      M.diagonal().array() += 1e-10 * (1.0 + M.diagonal().cwiseAbs().maxCoeff());
      llt.compute(M);
      if (llt.info() != Eigen::Success) break;
    }
    // Predictor (affine scaling).
    rsz = s.cwiseProduct(z);
    for (int i = 0; i < m; ++i) rty[i] = soft[i] ? t[i] * y[i] : 0.0;
    solve_direction();
    const double a_aff = step_length(1.0);
    double mu_aff = 0.0;
    for (int i = 0; i < m; ++i) {
      mu_aff += (s[i] + a_aff * ds[i]) * (z[i] + a_aff * dz[i]);
      if (soft[i]) mu_aff += (t[i] + a_aff * dt[i]) * (y[i] + a_aff * dy[i]);
    }
    mu_aff /= complementarity_pairs;
    // Mehrotra's corrector (centring plus the predictor's second-order term) until the
    // duality measure stalls: on degenerate QPs (several input bounds active at once) it can
    // cycle (measured: a 4-iteration cycle at mu ~ 1e-4), so from then on plain centring
    // with a fixed sigma, which is the convergent path-following method.
    if (it >= 15 && mu > 0.9 * mu_history[it % 2]) mehrotra = false;
    mu_history[it % 2] = mu;
    const double sigma = mehrotra ? std::pow(mu_aff / mu, 3) : 0.2;
    const double second_order = mehrotra ? 1.0 : 0.0;
    ds_aff = ds;
    dz_aff = dz;
    dt_aff = dt;
    dy_aff = dy;
    rsz = s.cwiseProduct(z) + second_order * ds_aff.cwiseProduct(dz_aff) -
          Eigen::VectorXd::Constant(m, sigma * mu);
    for (int i = 0; i < m; ++i)
      rty[i] = soft[i] ? t[i] * y[i] + second_order * dt_aff[i] * dy_aff[i] - sigma * mu : 0.0;
    solve_direction();
    const double a = step_length(0.995);
    r.v += a * dv;
    s += a * ds;
    z += a * dz;
    for (int i = 0; i < m; ++i) {
      if (!soft[i]) continue;
      t[i] += a * dt[i];
      y[i] += a * dy[i];
    }
    r.iterations = it + 1;
  }
  r.z = z;
  r.t = t;
  for (int i = 0; i < m; ++i)
    if (!soft[i]) r.t[i] = 0.0;
  return r;
}

}  // namespace internal
}  // namespace perchland
