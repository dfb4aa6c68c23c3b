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

// The interior point's iterate and its phases: start, residuals, Newton system (factorised
// once per iteration, solved for the predictor and the corrector), step. Sized once; Bind
// points it at one QP's data.
class DenseQpSolver::Iterate {
 public:
  Iterate(int n, int m) : n_(n), m_(m), soft_(m), llt_(n) {
    for (Eigen::VectorXd* v :
         {&s_, &z_, &t_, &y_, &rp_, &rw_, &rsz_, &rty_, &D_, &rhs_, &ds_, &dz_, &dt_, &dy_})
      v->setZero(m_);
    v_ = Eigen::VectorXd::Zero(n_);
    rd_.resize(n_);
    dv_.resize(n_);
    M_.resize(n_, n_);
    AtDinv_.resize(n_, m_);
  }

  void Bind(const Eigen::MatrixXd& H, const Eigen::VectorXd& h, const Eigen::MatrixXd& A,
            const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
    H_ = &H;
    h_ = &h;
    A_ = &A;
    b_ = &b;
    w_ = &w;
    for (int i = 0; i < m_; ++i) soft_[i] = std::isfinite(w[i]);
    pairs_ = m_ + static_cast<int>(soft_.count());
    v_.setZero();
  }

  // v = 0, unit slacks and multipliers (hard rows); on a soft row the elastic slack covers
  // any violation at v = 0 and y = w - z, so the dual box residual starts at zero.
  void Start() {
    const Eigen::VectorXd& b_ = *this->b_;
    const Eigen::VectorXd& w_ = *this->w_;
    t_.setZero();
    y_.setOnes();
    for (int i = 0; i < m_; ++i) {
      z_[i] = 1.0;
      if (soft_[i]) {
        z_[i] = std::min(1.0, 0.5 * w_[i]);
        y_[i] = w_[i] - z_[i];
        t_[i] = std::max(-b_[i], 0.0) + 1.0 / y_[i];
        s_[i] = std::max(b_[i] + t_[i], 1.0);
      } else {
        s_[i] = std::max(b_[i], 1.0);
      }
    }
  }

  // The residuals at the iterate; returns the duality measure mu.
  double Residuals() {
    const Eigen::VectorXd& w_ = *this->w_;
    // Term by term into the vectors (no temporaries), as Eigen evaluates the sums.
    rd_.noalias() = *H_ * v_;
    rd_ += *h_;
    rd_.noalias() += A_->transpose() * z_;
    rp_.noalias() = *A_ * v_;
    rp_ += s_;
    rp_ -= t_;
    rp_ -= *b_;
    for (int i = 0; i < m_; ++i) rw_[i] = soft_[i] ? w_[i] - z_[i] - y_[i] : 0.0;
    double sum = s_.dot(z_);
    for (int i = 0; i < m_; ++i)
      if (soft_[i]) sum += t_[i] * y_[i];
    return pairs_ ? sum / pairs_ : 0.0;
  }

  bool Converged(double mu, double tolerance) const {
    const double scale_d = 1.0 + h_->lpNorm<Eigen::Infinity>();
    const double scale_p = 1.0 + (m_ ? b_->lpNorm<Eigen::Infinity>() : 0.0);
    return rd_.lpNorm<Eigen::Infinity>() <= tolerance * scale_d &&
           (m_ == 0 || rp_.lpNorm<Eigen::Infinity>() <= tolerance * scale_p) && mu <= tolerance;
  }

  // H + A^T D^-1 A, D = s / z + t / y; false when even a regularised one is not SPD.
  bool Factorise() {
    for (int i = 0; i < m_; ++i) D_[i] = s_[i] / z_[i] + (soft_[i] ? t_[i] / y_[i] : 0.0);
    AtDinv_ = A_->transpose() * D_.cwiseInverse().asDiagonal();
    // (Coefficient-wise: at n = 10, m = 65 Eigen's blocked GEMM costs more.)
    M_ = *H_;
    M_.noalias() += AtDinv_.lazyProduct(*A_);
    llt_.compute(M_);
    if (llt_.info() == Eigen::Success) return true;
    M_.diagonal().array() += 1e-10 * (1.0 + M_.diagonal().cwiseAbs().maxCoeff());
    llt_.compute(M_);
    return llt_.info() == Eigen::Success;
  }

  // The Newton direction towards s z = t y = sigma_mu; second_order = 1 subtracts the
  // products of the previous (predictor) direction as well (Mehrotra's corrector).
  void Direction(double sigma_mu, double second_order) {
    if (second_order == 0.0 && sigma_mu == 0.0) {  // the predictor
      rsz_ = s_.cwiseProduct(z_);
      for (int i = 0; i < m_; ++i) rty_[i] = soft_[i] ? t_[i] * y_[i] : 0.0;
    } else {
      rsz_ = s_.cwiseProduct(z_) + second_order * ds_.cwiseProduct(dz_) -
             Eigen::VectorXd::Constant(m_, sigma_mu);
      for (int i = 0; i < m_; ++i)
        rty_[i] = soft_[i] ? t_[i] * y_[i] + second_order * dt_[i] * dy_[i] - sigma_mu : 0.0;
    }
    for (int i = 0; i < m_; ++i) {
      rhs_[i] = -rp_[i] + rsz_[i] / z_[i];
      if (soft_[i]) rhs_[i] -= (rty_[i] + t_[i] * rw_[i]) / y_[i];
    }
    dv_ = -rd_;
    dv_.noalias() += AtDinv_ * rhs_;
    llt_.solveInPlace(dv_);
    dz_.noalias() = *A_ * dv_;
    dz_ -= rhs_;
    dz_.array() /= D_.array();
    ds_ = (-rsz_ - s_.cwiseProduct(dz_)).cwiseQuotient(z_);
    for (int i = 0; i < m_; ++i) {
      dy_[i] = soft_[i] ? rw_[i] - dz_[i] : 0.0;
      dt_[i] = soft_[i] ? (-rty_[i] - t_[i] * dy_[i]) / y_[i] : 0.0;
    }
  }

  // The largest step keeping every slack and multiplier above (1 - fraction) of itself.
  double StepLength(double fraction) const {
    double a = StepToBoundary(s_, ds_, fraction);
    a = std::min(a, StepToBoundary(z_, dz_, fraction));
    a = std::min(a, StepToBoundary(t_, dt_, fraction, &soft_));
    return std::min(a, StepToBoundary(y_, dy_, fraction, &soft_));
  }

  // The duality measure after a step of length a.
  double DualityAfter(double a) const {
    double sum = 0.0;
    for (int i = 0; i < m_; ++i) {
      sum += (s_[i] + a * ds_[i]) * (z_[i] + a * dz_[i]);
      if (soft_[i]) sum += (t_[i] + a * dt_[i]) * (y_[i] + a * dy_[i]);
    }
    return sum / pairs_;
  }

  void Step(double a) {
    v_ += a * dv_;
    s_ += a * ds_;
    z_ += a * dz_;
    for (int i = 0; i < m_; ++i) {
      if (!soft_[i]) continue;
      t_[i] += a * dt_[i];
      y_[i] += a * dy_[i];
    }
  }

  void Result(DenseQpResult* r) const {
    r->v = v_;
    r->z = z_;
    r->t = t_;
    for (int i = 0; i < m_; ++i)
      if (!soft_[i]) r->t[i] = 0.0;
  }

 private:
  const Eigen::MatrixXd* H_ = nullptr;
  const Eigen::VectorXd* h_ = nullptr;
  const Eigen::MatrixXd* A_ = nullptr;
  const Eigen::VectorXd* b_ = nullptr;
  const Eigen::VectorXd* w_ = nullptr;
  const int n_, m_;
  Eigen::Array<bool, Eigen::Dynamic, 1> soft_;
  int pairs_ = 0;  // complementarity pairs: s z on every row, t y on the soft ones
  Eigen::VectorXd v_, s_, z_, t_, y_;
  Eigen::VectorXd rd_, rp_, rw_, rsz_, rty_, D_, rhs_;
  Eigen::VectorXd dv_, ds_, dz_, dt_, dy_;
  Eigen::MatrixXd M_, AtDinv_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

DenseQpSolver::DenseQpSolver(int num_variables, int num_rows)
    : n_(num_variables),
      m_(num_rows),
      ip_(std::make_unique<Iterate>(num_variables, num_rows)),
      active_set_(num_variables, num_rows),
      elastic_(num_rows, 0),
      h_elastic_(num_variables) {}
DenseQpSolver::~DenseQpSolver() = default;

DenseQpResult DenseQpSolver::MakeResult() const {
  DenseQpResult r;
  r.v = Eigen::VectorXd::Zero(n_);
  r.z = Eigen::VectorXd::Zero(m_);
  r.t = Eigen::VectorXd::Zero(m_);
  return r;
}

void DenseQpSolver::Solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                          const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                          const Eigen::VectorXd& soft_weight, const DenseQpOptions& options,
                          DenseQpResult* r) {
  CHECK_EQ(h.size(), n_);
  CHECK_EQ(b.size(), m_);
  CHECK_EQ(H.rows(), n_);
  CHECK_EQ(H.cols(), n_);
  CHECK_EQ(A.rows(), m_);
  CHECK_EQ(A.cols(), n_);
  CHECK_EQ(soft_weight.size(), m_);
  r->by_active_set = false;
  if (options.active_set_first) {
    int guesses = 0;
    for (;;) {
      int correction = -1;
      if (SolveByActiveSet(H, h, A, b, soft_weight, options, r, &correction)) return;
      if (correction < 0 || ++guesses > options.max_elastic_guesses) break;
      elastic_[correction] = !elastic_[correction];
    }
  }
  Iterate& ip = *ip_;
  ip.Bind(H, h, A, b, soft_weight);
  ip.Start();
  r->converged = false;
  r->iterations = 0;
  bool mehrotra = true;
  double mu_history[2] = {0.0, 0.0};
  for (int it = 0; it < options.max_iterations; ++it) {
    const double mu = ip.Residuals();
    r->iterations = it;
    if (ip.Converged(mu, options.tolerance)) {
      r->converged = true;
      break;
    }
    if (!ip.Factorise()) break;
    // Predictor (affine scaling), then the corrector from its step.
    ip.Direction(0.0, 0.0);
    const double mu_aff = ip.DualityAfter(ip.StepLength(1.0));
    // Mehrotra's corrector (centring plus the predictor's second-order term) until the
    // duality measure stalls: on degenerate QPs (several input bounds active at once) it can
    // cycle (a 4-iteration cycle at mu ~ 1e-4), so from then on plain centring with a fixed
    // sigma, which is the convergent path-following method.
    if (it >= 15 && mu > 0.9 * mu_history[it % 2]) mehrotra = false;
    mu_history[it % 2] = mu;
    const double sigma = mehrotra ? std::pow(mu_aff / mu, 3) : 0.2;
    ip.Direction(sigma * mu, mehrotra ? 1.0 : 0.0);
    ip.Step(ip.StepLength(0.995));
    r->iterations = it + 1;
  }
  ip.Result(r);
  // The soft rows this solution violates: the next solve's first guess (the NMPC's next QP,
  // its second-order correction or its next iteration, usually violates the same).
  for (int i = 0; i < m_; ++i)
    elastic_[i] = std::isfinite(soft_weight[i]) && r->t[i] > 1e-9 * (1.0 + std::abs(b[i]));
}

bool DenseQpSolver::SolveByActiveSet(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                                     const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                     const Eigen::VectorXd& soft_weight,
                                     const DenseQpOptions& options, DenseQpResult* r,
                                     int* correction) {
  *correction = -1;
  h_elastic_ = h;
  for (int i = 0; i < m_; ++i) {
    if (elastic_[i] && !std::isfinite(soft_weight[i])) elastic_[i] = 0;  // a hard row now
    if (elastic_[i]) h_elastic_.noalias() += soft_weight[i] * A.row(i).transpose();
  }
  int changes = 0;
  const DualActiveSetStatus status = active_set_.Solve(
      H, h_elastic_, A, b, options.max_active_set_iterations, &r->v, &r->z, &changes, &elastic_);
  if (status == DualActiveSetStatus::kInfeasible) {
    // The entering row if it is soft; else (a hard row the active soft rows keep out of
    // reach) the active soft row with the largest multiplier.
    const int p = active_set_.InfeasibleRow();
    if (p >= 0 && std::isfinite(soft_weight[p])) {
      *correction = p;
    } else {
      double largest = -1.0;
      for (int j = 0; j < active_set_.ActiveRows(); ++j) {
        const int row = active_set_.ActiveRow(j);
        if (std::isfinite(soft_weight[row]) && active_set_.ActiveMultiplier(j) > largest) {
          largest = active_set_.ActiveMultiplier(j);
          *correction = row;
        }
      }
    }
    return false;
  }
  if (status != DualActiveSetStatus::kSolved) return false;
  // The l1 QP's conditions: an elastic row violated (slack t = A_i v - b_i >= 0, multiplier
  // w_i), every other soft row's multiplier within its weight (slack 0).
  for (int i = 0; i < m_; ++i) {
    if (elastic_[i]) {
      const double violation = A.row(i).dot(r->v) - b[i];
      if (violation < 0.0) {
        *correction = i;
        return false;
      }
      r->z[i] = soft_weight[i];
      r->t[i] = violation;
    } else {
      if (r->z[i] > soft_weight[i]) {
        *correction = i;
        return false;
      }
      r->t[i] = 0.0;
    }
  }
  r->converged = true;
  r->by_active_set = true;
  r->iterations = changes;
  return true;
}

DenseQpResult SolveDenseQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& h,
                           const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           const Eigen::VectorXd& soft_weight, const DenseQpOptions& options) {
  DenseQpSolver solver(static_cast<int>(h.size()), static_cast<int>(b.size()));
  DenseQpResult r = solver.MakeResult();
  solver.Solve(H, h, A, b, soft_weight, options, &r);
  return r;
}

}  // namespace internal
}  // namespace perchland
