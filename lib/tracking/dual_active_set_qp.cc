#include "perchland/tracking/internal/dual_active_set_qp.h"

#include <glog/logging.h>

#include <cmath>
#include <limits>

namespace perchland {
namespace internal {

const char* DualActiveSetStatusName(DualActiveSetStatus status) {
  switch (status) {
    case DualActiveSetStatus::kSolved:
      return "solved";
    case DualActiveSetStatus::kInfeasible:
      return "infeasible";
    case DualActiveSetStatus::kNotConvex:
      return "not_convex";
    case DualActiveSetStatus::kIterationLimit:
      return "iteration_limit";
  }
  return "?";
}

DualActiveSetQp::DualActiveSetQp(int num_variables, int num_rows)
    : n_(num_variables),
      m_(num_rows),
      llt_(num_variables),
      J_(num_variables, num_variables),
      R_(num_variables, num_variables),
      d_(num_variables),
      step_(num_variables),
      dual_step_(num_variables),
      slack_(num_rows),
      row_norm_(num_rows),
      u_(num_variables),
      normal_(num_variables),
      active_(num_variables, -1),
      is_active_(num_rows, 0) {}

void DualActiveSetQp::AddRow(int p) {
  // d = J^T n_p is current (Solve computed it with this J). Rotations of columns (j-1, j) of
  // J, bottom up, move d's tail into entry q.
  for (int j = n_ - 1; j > q_; --j) {
    const double a = d_[j - 1], b = d_[j];
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
    d_[j - 1] = h;
    d_[j] = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double x = J_(i, j - 1), y = J_(i, j);
      J_(i, j - 1) = c * x + s * y;
      J_(i, j) = -s * x + c * y;
    }
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_[q_] = p;
  is_active_[p] = 1;
  ++q_;
}

void DualActiveSetQp::DropRow(int l) {
  is_active_[active_[l]] = 0;
  for (int c = l; c + 1 < q_; ++c) {
    R_.col(c).head(q_) = R_.col(c + 1).head(q_);
    active_[c] = active_[c + 1];
    u_[c] = u_[c + 1];
  }
  // R's first q rows over q - 1 columns are upper Hessenberg from column l: rotations of rows
  // (j, j + 1), and of J's columns alike, take the subdiagonal out.
  for (int j = l; j + 1 < q_; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
    for (int k = j; k + 1 < q_; ++k) {
      const double x = R_(j, k), y = R_(j + 1, k);
      R_(j, k) = c * x + s * y;
      R_(j + 1, k) = -s * x + c * y;
    }
    R_(j + 1, j) = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double x = J_(i, j), y = J_(i, j + 1);
      J_(i, j) = c * x + s * y;
      J_(i, j + 1) = -s * x + c * y;
    }
  }
  --q_;
  active_[q_] = -1;
}

bool DualActiveSetQp::Factorise(const Eigen::MatrixXd& H) {
  llt_.compute(H);
  if (llt_.info() != Eigen::Success) return false;
  // J = L^-T (upper triangular: U J = I with U = L^T), column by column.
  const auto U = llt_.matrixU();
  J_.setZero();
  for (int c = 0; c < n_; ++c) {
    J_(c, c) = 1.0 / U(c, c);
    for (int r = c - 1; r >= 0; --r) {
      double sum = 0.0;
      for (int k = r + 1; k <= c; ++k) sum += U(r, k) * J_(k, c);
      J_(r, c) = -sum / U(r, r);
    }
  }
  return true;
}

int DualActiveSetQp::MostViolatedRow(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                     const Eigen::VectorXd& v, const std::vector<char>* ignore) {
  // Violations within round-off of the row's terms do not count.
  slack_ = b;
  slack_.noalias() -= A * v;
  const double v_max = v.lpNorm<Eigen::Infinity>();
  int p = -1;
  double worst = 0.0;
  for (int i = 0; i < m_; ++i) {
    if (is_active_[i] || (ignore && (*ignore)[i])) continue;
    const double s = slack_[i];
    if (s < worst && s < -1e-12 * (1.0 + std::abs(b[i]) + row_norm_[i] * v_max)) {
      worst = s;
      p = i;
    }
  }
  return p;
}

void DualActiveSetQp::Directions(const Eigen::MatrixXd& A, int p) {
  for (int k = 0; k < n_; ++k) normal_[k] = -A(p, k);
  d_.noalias() = J_.transpose() * normal_;
  // Primal direction J2 d2 (the columns of J past the active set), dual R^-1 d1.
  const int free = n_ - q_;
  step_.noalias() = J_.rightCols(free) * d_.tail(free);
  for (int j = q_ - 1; j >= 0; --j) {
    double sum = d_[j];
    for (int k = j + 1; k < q_; ++k) sum -= R_(j, k) * dual_step_[k];
    dual_step_[j] = sum / R_(j, j);
  }
}

DualActiveSetStatus DualActiveSetQp::Solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                                           const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                           int max_iterations, Eigen::VectorXd* v,
                                           Eigen::VectorXd* z, int* iterations,
                                           const std::vector<char>* ignore) {
  CHECK_EQ(H.rows(), n_);
  CHECK_EQ(H.cols(), n_);
  CHECK_EQ(h.size(), n_);
  CHECK_EQ(A.rows(), m_);
  CHECK_EQ(A.cols(), n_);
  CHECK_EQ(b.size(), m_);
  CHECK_EQ(v->size(), n_);
  CHECK_EQ(z->size(), m_);
  CHECK(ignore == nullptr || static_cast<int>(ignore->size()) == m_);
  *iterations = 0;
  q_ = 0;
  infeasible_row_ = -1;
  std::fill(is_active_.begin(), is_active_.end(), 0);
  std::fill(active_.begin(), active_.end(), -1);
  z->setZero();
  row_norm_.noalias() = A.cwiseAbs().rowwise().sum();
  if (!Factorise(H)) return DualActiveSetStatus::kNotConvex;
  // The unconstrained minimum v = -H^-1 h = -J J^T h.
  d_.noalias() = J_.transpose() * h;
  v->noalias() = -J_ * d_;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (;;) {
    const int p = MostViolatedRow(A, b, *v, ignore);
    if (p < 0) break;
    double u_p = 0.0;  // the entering row's multiplier
    for (;;) {
      if (*iterations >= max_iterations) return DualActiveSetStatus::kIterationLimit;
      Directions(A, p);
      const int free = n_ - q_;
      // Partial step: the first active multiplier to reach zero; full step: the row met.
      double t1 = kInf;
      int l = -1;
      for (int j = 0; j < q_; ++j) {
        if (dual_step_[j] > 0.0 && u_[j] / dual_step_[j] < t1) {
          t1 = u_[j] / dual_step_[j];
          l = j;
        }
      }
      const double d2 = d_.tail(free).squaredNorm();
      double t2 = kInf;
      if (d2 > 1e-24 * std::max(1.0, d_.squaredNorm())) {
        const double s = b[p] - A.row(p).dot(*v);
        t2 = std::max(0.0, -s / step_.dot(normal_));
      }
      if (t1 == kInf && t2 == kInf) {
        infeasible_row_ = p;
        return DualActiveSetStatus::kInfeasible;
      }
      ++*iterations;
      const double t = std::min(t1, t2);
      if (t2 < kInf) v->noalias() += t * step_;
      u_.head(q_) -= t * dual_step_.head(q_);
      u_p += t;
      if (t2 <= t1) {
        AddRow(p);
        u_[q_ - 1] = u_p;
        break;
      }
      DropRow(l);
    }
  }
  for (int j = 0; j < q_; ++j) (*z)[active_[j]] = u_[j];
  return DualActiveSetStatus::kSolved;
}

}  // namespace internal
}  // namespace perchland
