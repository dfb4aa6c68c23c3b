#include "perchland/ocp/interior_point.h"

#include <glog/logging.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "perchland/internal/option_checks.h"
#include "perchland/ocp/feasibility.h"
#include "perchland/ocp/internal/kkt_pieces.h"
#include "perchland/ocp/internal/riccati.h"

namespace perchland {

bool InteriorPointOptions::Validate(std::string* error) const {
  return internal::OptionChecks("InteriorPointOptions")
      .AtLeast("max_iterations", max_iterations, 0)
      .Above("tolerance", tolerance, 0.0)
      .Above("constraint_tolerance", constraint_tolerance, 0.0)
      .Above("initial_tau", initial_tau, 0.0)
      .Above("warm_start_tau", warm_start_tau, 0.0)
      .Above("kappa_eps", kappa_eps, 0.0)
      .Between("kappa_tau", kappa_tau, 0.0, 1.0)
      .Between("theta_tau", theta_tau, 1.0, 2.0)
      .Between("min_fraction_to_boundary", min_fraction_to_boundary, 0.0, 1.0)
      .Above("slack_push", slack_push, 0.0)
      .Above("initial_bound_multiplier", initial_bound_multiplier, 0.0)
      .AtLeast("constraint_regularization", constraint_regularization, 0.0)
      .Between("armijo", armijo, 0.0, 1.0)
      .AtLeast("max_backtracks", max_backtracks, 1)
      .AtLeast("threads", threads, 1)
      .Above("acceptable_tolerance", acceptable_tolerance, 0.0)
      .AtLeast("acceptable_iterations", acceptable_iterations, 0)
      .AtLeast("stall_iterations", stall_iterations, 0)
      .AtLeast("max_iterations_to_exact", max_iterations_to_exact, 0)
      .AtLeast("restoration_after", restoration_after, 0)
      .Above("restoration_step", restoration_step, 0.0)
      .AtLeast("max_restorations", max_restorations, 0)
      .AtLeast("restoration_max_iterations", restoration_max_iterations, 1)
      .That(second_order_correction_infeasibility >= 0.0, "second_order_correction_infeasibility",
            "must be >= 0 (infinity: always)")
      .That(std::isfinite(exact_hessian_after_error), "exact_hessian_after_error", "must be finite")
      .Done(error);
}
namespace {

using namespace internal;  // NOLINT: the shared solver pieces

// The objective f = J / 2 at a trajectory.
double HalfObjective(const ShootingTranscription& ocp, const Trajectory& t) {
  return 0.5 * ocp.Objective(t);
}

struct Merit {
  double barrier = 0.0;    // f - tau sum ln s
  double violation = 0.0;  // |c|_1 + |g + s|_1
  Eigen::VectorXd c;       // the defects and g at the point (a second-order correction's
  Eigen::VectorXd g;       // residuals)
};

// The merit's two terms at trajectory t with defects c, inequalities g and slacks s.
void FinishMerit(const ShootingTranscription& ocp, const Trajectory& t, const Eigen::VectorXd& c,
                 const Eigen::VectorXd& g, const Eigen::VectorXd& s, double tau, Merit* m) {
  m->barrier = HalfObjective(ocp, t) - tau * s.array().log().sum();
  m->violation = c.lpNorm<1>() + (g + s).lpNorm<1>();
}

// Moves a value strictly inside [lo, hi] (IPOPT's bound push: kappa1 = kappa2 = 1e-2).
double PushInside(double v, const Interval& iv) {
  const double width = iv.hi - iv.lo;
  if (iv.lo > -kInf) {
    const double p = std::min(1e-2 * std::max(1.0, std::abs(iv.lo)), 1e-2 * width);
    v = std::max(v, iv.lo + p);
  }
  if (iv.hi < kInf) {
    const double p = std::min(1e-2 * std::max(1.0, std::abs(iv.hi)), 1e-2 * width);
    v = std::min(v, iv.hi - p);
  }
  return v;
}

int VariableOf(const StateConstraints::RowGradient& r) { return r.state; }
int VariableOf(const InputConstraints::RowGradient& r) { return r.input; }

// The interval of variable `index` that the one-variable rows (gradient sign e_index) of a
// constraint set give: rows(i) = {variable, sign}, value(i) the bound of row i.
template <typename Rows, typename Value>
Interval IntervalOfVariable(const Rows& rows, const Value& value, int index) {
  Interval iv;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].sign == 0.0 || VariableOf(rows[i]) != index) continue;
    if (rows[i].sign > 0)
      iv.hi = std::min(iv.hi, value(i));
    else
      iv.lo = std::max(iv.lo, value(i));
  }
  return iv;
}

// Pushes every variable with a simple bound strictly inside it, as an interior point treats
// variable bounds; curved rows (alpha, Va, corridors) keep their slacks.
void PushIntoSimpleBounds(const ShootingTranscription& ocp, Trajectory* t) {
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    const auto& fn = ocp.node_constraints[k];
    if (!fn) continue;
    auto value = [&fn](size_t i) { return fn->bounds()[i].value; };
    for (int j = 0; j < kStateSize; ++j) {
      const Interval iv = IntervalOfVariable(fn->row_gradients(), value, j);
      if (iv.IsBounded()) t->states(k, j) = PushInside(t->states(k, j), iv);
    }
  }
  if (!ocp.input_constraints) return;
  const InputConstraints& in = *ocp.input_constraints;
  auto value = [&in](size_t i) { return in.bounds()[i].value; };
  const Interval iv[kInputSize] = {IntervalOfVariable(in.row_gradients(), value, 0),
                                   IntervalOfVariable(in.row_gradients(), value, 1)};
  for (int k = 1; k < ocp.num_arcs; ++k) {
    t->inputs(k, kDeltaE) = PushInside(t->inputs(k, kDeltaE), iv[kDeltaE]);
    t->inputs(k, kDeltaT) = PushInside(t->inputs(k, kDeltaT), iv[kDeltaT]);
  }
}

}  // namespace

std::string InteriorPointSummary::BriefReport() const {
  std::ostringstream os;
  os << "interior point: " << (converged ? "converged" : "not converged: " + message) << ", "
     << iterations << " iterations (" << inertia_corrections << " inertia corrections), tau " << tau
     << ", KKT error " << kkt_error << ", J = " << objective << ", max defect " << max_defect
     << ", max violation " << max_violation << ", " << seconds << " s (factorisation "
     << factorization_seconds << " s, evaluation " << evaluation_seconds << " s, line search "
     << line_search_seconds << " s over " << trial_points << " trial points)";
  if (restorations > 0)
    os << ", " << restorations << " restoration phases (" << restoration_seconds << " s)";
  return os.str();
}

namespace internal {

// The solver's fixed numbers, IPOPT's defaults where it has them (Waechter & Biegler 2006).
constexpr double kTauMinFactor = 10.0;         // tau stops at tolerance / this
constexpr double kScalingThreshold = 100.0;    // s_max of the scaled KKT error (eq. 5)
constexpr double kMultiplierSafeguard = 1e10;  // kappa_Sigma: mu within [1/k, k] * tau / s
// Inertia correction (section 3.1): the first dw, its decrease from the last successful
// value, its growth without and with a previous value, its limit, and the attempts.
constexpr double kFirstRegularization = 1e-4;
constexpr double kMinRegularization = 1e-20;
constexpr double kRegularizationDecrease = 3.0;  // dw <- dw_last / this
constexpr double kFirstRegularizationGrowth = 100.0;
constexpr double kRegularizationGrowth = 8.0;
constexpr double kMaxRegularization = 1e40;
constexpr int kMaxInertiaAttempts = 60;
// l1 merit penalty nu: raised to the value that makes the step a descent direction with this
// margin (nu >= (dphi + margin) / (share * theta)), and by at least this factor.
constexpr double kPenaltyMargin = 1e-4;
constexpr double kPenaltyShare = 0.9;
constexpr double kPenaltyGrowth = 1.5;
constexpr double kBacktrackFactor = 0.5;     // the longest backtrack: half the step
constexpr double kMinBacktrackFactor = 0.1;  // the shortest: a tenth
constexpr int kForcedStepHalvings = 10;      // a rejected line search still moves alpha_p / 2^10
// Second-order corrections per rejected full step, continued while each one reduces the
// violation by this factor (IPOPT's max_soc and kappa_soc).
constexpr int kMaxSecondOrderCorrections = 4;
constexpr double kSecondOrderCorrectionContraction = 0.99;

// FractionToBoundary's limits of one chunk of rows.
struct StepLimit {
  double alpha_p = 1.0, alpha_d = 1.0;
  int blocking = -1;
};

// The interior point's iteration, its phases in the order Solve() runs them, and every vector
// and stage block it uses: kept from one solve to the next (InteriorPoint owns one), so that a
// solve of a size solved before allocates nothing and touches no fresh memory (the first
// touch of fresh memory costs a page fault per 4 KB; a continuation runs hundreds of solves
// of one size). Every entry is written before it is read in each solve.
class InteriorPointSolver {
 public:
  // One solve of `ocp` from (*t, *m); the pointers are held for its length only.
  InteriorPointSummary Solve(const ShootingTranscription& ocp, const InteriorPointOptions& o,
                             Trajectory* t, Multipliers* m, MultiplierStart start);

 private:
  // Points the solver at one problem and resets the iteration's scalars.
  void Bind(const ShootingTranscription& ocp, const InteriorPointOptions& o, Trajectory* t,
            Multipliers* m);
  InteriorPointSummary Iterate(bool use_multipliers);
  void Initialize(bool use_multipliers);
  void Restore();
  // Evaluates the pieces at the iterate; false when the KKT error is not finite.
  bool Evaluate();
  double KktError(double mu_target) const;
  void UpdateBarrier();
  void AssembleKkt();
  void StageBlocksOfNode(int k);  // the Riccati solver's blocks of node k
  NodeHessian NodeBlock(int k) const;
  template <typename Body>
  void ForEachInputBarrier(const Body& body) const;
  // body(row) for the rows of g whose G^T entries land in x_k and u_k: node k's, then (k < N)
  // the input rows of u_k, in stacked order.
  template <typename Body>
  void ForRowsOfNode(int k, const Body& body) const;
  void RightHandSideOfNode(int k, const Eigen::VectorXd& c, const Eigen::VectorXd& rg,
                           Eigen::VectorXd* rhs);
  bool FactorizeWithInertiaCorrection();
  bool FactorizeSparse(double dw, const Eigen::VectorXd& base_diagonal);
  void BuildRightHandSide(const Eigen::VectorXd& c, const Eigen::VectorXd& rg,
                          Eigen::VectorXd* rhs);  // every node's RightHandSideOfNode
  void ComputeDirection();
  void SolveDirection(const Eigen::VectorXd& rhs, const Eigen::VectorXd& rg);
  void FractionToBoundary(double ftb);
  bool TrySecondOrderCorrections(double ftb, double phi0, double decrease);
  // The objective's gradient and the merit at the iterate (grad_f_, merit_) for the line search.
  void MeritAtIterate();
  void LineSearchAndStep();
  void LogIteration() const;
  // The step of length a along (dp, ds) into trial_, s_trial_ and the merit there into
  // trial_merit_ (counted and timed in the summary); false when the merit is not finite.
  bool EvaluateTrial(double a);

  // a() and b() at once on two of the team's threads, or one after the other on this one.
  template <typename A, typename B>
  void RunSideBySide(const A& a, const B& b) {
    if (team_) {
      team_->RunTasks(2, [&](int task) { task == 0 ? a() : b(); });
    } else {
      a();
      b();
    }
  }
  // body(chunk, begin, end) over [0, n) on the team's threads, or on this one.
  template <typename Body>
  void ForStages(int n, const Body& body) {
    if (team_) {
      team_->Run(n, body);
    } else {
      body(0, 0, n);
    }
  }
  double GRow(int i, const Eigen::VectorXd& dp) const;  // row i of G dp

  // The solve's problem, options and in/out arguments (Bind).
  const ShootingTranscription* ocp_ = nullptr;
  const InteriorPointOptions* o_ = nullptr;
  Trajectory* t_ = nullptr;
  Multipliers* m_ = nullptr;
  Layout lay_;
  int np_ = 0, nl_ = 0, nm_ = 0;
  std::vector<InequalityRow> rows_;  // where each row of g lives in p
  InteriorPointSummary sum_;

  Pieces pc_;
  Eigen::VectorXd s_;         // slacks of g + s = 0
  double tau_ = 0.0;          // barrier parameter
  double nu_ = 1.0;           // l1 penalty of the merit
  double prev_error_ = kInf;  // primal infeasibility at the last iterate
  double dw_ = 0.0;           // this iteration's regularisation
  double dw_last_ = 0.0;      // last successful regularisation
  bool exact_ = false;        // this iteration uses the exact Hessian
  Eigen::VectorXd rd_, rg_, rhs_, sigma_, dp_, dl_, ds_, dmu_;
  double primal_ = 0.0, sd_ = 1.0, sc_ = 1.0;  // infeasibility and the error's scalings
  // Step of the line search: the accepted length, the boundary limits and the blocking row.
  double alpha_ = 0.0, alpha_p_ = 1.0, alpha_d_ = 1.0;
  int blocking_ = -1;
  bool accepted_ = false;

  // The line search's trial point and the merit there; the iterate's merit; scratch of the
  // right-hand side and the solution (no allocation per iteration).
  Trajectory trial_;
  Eigen::VectorXd s_trial_;
  Merit trial_merit_, merit_;
  Eigen::VectorXd grad_f_, solution_, c_soc_, rg_soc_, rhs_soc_;
  Eigen::VectorXd dp0_, dl0_, ds0_, dmu0_;

  bool riccati_ = true;
  std::optional<RiccatiKktSolver> stages_;
  std::vector<StepLimit> limits_;                             // FractionToBoundary's, per chunk
  std::optional<RiccatiKktSolver::Blocks> objective_blocks_;  // the objective's part of W
  bool objective_built_ = false;            // objective_blocks_ hold this solve's objective
  std::vector<Triplet> objective_hessian_;  // constant: the costs are quadratic in the inputs
  std::optional<WorkerTeam> team_;          // options.threads > 1, kept while the count is
  std::vector<Triplet> trip_;
  Eigen::SparseMatrix<double> k_;
  std::vector<int> diagonal_;  // position in k_'s values of (i, i), i < np
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt_;
  bool analyzed_ = false;
  bool in_use_ = false;  // a solve is running (InteriorPoint is not reentrant)
};

void InteriorPointSolver::Bind(const ShootingTranscription& ocp, const InteriorPointOptions& o,
                               Trajectory* t, Multipliers* m) {
  ocp_ = &ocp;
  o_ = &o;
  t_ = t;
  m_ = m;
  lay_ = Layout(ocp);
  np_ = lay_.np;
  nl_ = lay_.nl;
  nm_ = lay_.nm;
  sum_ = InteriorPointSummary();
  tau_ = 0.0;
  nu_ = 1.0;
  prev_error_ = kInf;
  dw_ = dw_last_ = 0.0;
  exact_ = false;
  primal_ = 0.0;
  sd_ = sc_ = 1.0;
  alpha_ = 0.0;
  alpha_p_ = alpha_d_ = 1.0;
  blocking_ = -1;
  accepted_ = false;
  riccati_ = o.linear_solver == InteriorPointOptions::LinearSolver::kRiccati;
  objective_built_ = false;
  InequalityRows(ocp, lay_, &rows_);
  rd_.resize(np_);
  if (riccati_ && (!stages_ || stages_->num_stages() != lay_.n)) stages_.emplace(lay_);
  if (o.threads <= 1) {
    team_.reset();
  } else if (!team_ || team_->size() != o.threads) {
    team_.reset();
    team_.emplace(o.threads);
  }
  objective_hessian_.clear();
  ObjectiveHessian(ocp, lay_, &objective_hessian_);
  if (!riccati_) {
    k_.resize(np_ + nl_, np_ + nl_);
    diagonal_.clear();
    analyzed_ = false;
  }
}

double InteriorPointSolver::GRow(int i, const Eigen::VectorXd& dp) const {
  const InequalityRow& r = rows_[i];
  if (r.local < 0) return r.sign * dp[r.p_index];
  double v = 0.0;
  for (int j = 0; j < kStateSize; ++j) v += pc_.G[r.node](r.local, j) * dp[r.p_index + j];
  return v;
}

template <typename Body>
void InteriorPointSolver::ForRowsOfNode(int k, const Body& body) const {
  for (int i = ocp_->NodeRowOffset(k); i < ocp_->NodeRowOffset(k + 1); ++i) body(i);
  if (k == lay_.n || !ocp_->input_constraints) return;
  const int begin = ocp_->InputRowOffset(k);
  for (int i = begin; i < begin + ocp_->input_constraints->Size(); ++i) body(i);
}

// Start: the bound push, slacks off zero, and the multipliers (given or initial).
void InteriorPointSolver::Initialize(bool use_multipliers) {
  const bool warm = use_multipliers && m_->lambda.size() == nl_ && m_->mu.size() == nm_;
  if (!warm) PushIntoSimpleBounds(*ocp_, t_);
  EvaluatePieces(*ocp_, lay_, *t_,
                 Multipliers{Eigen::VectorXd::Zero(nl_), Eigen::VectorXd::Zero(nm_)}, false, &pc_);
  s_ = (-pc_.g).cwiseMax(o_->slack_push);
  trial_ = *t_;  // the shape; EvaluateTrial writes every entry
  s_trial_.resize(nm_);
  tau_ = o_->initial_tau;
  if (warm) {
    // A neighbouring solution: restart the barrier at warm_start_tau with the slacks and
    // multipliers pushed off zero so that complementarity s mu is about tau (a too small
    // tau pins the iterates to the old active set and the steps to the boundary).
    tau_ = o_->warm_start_tau;
    s_ = (-pc_.g).cwiseMax(std::sqrt(tau_) * 1e-2);
    for (int i = 0; i < nm_; ++i) m_->mu[i] = std::max(m_->mu[i], tau_ / s_[i]);
  } else {
    m_->lambda = Eigen::VectorXd::Zero(nl_);
    m_->mu = Eigen::VectorXd::Constant(nm_, o_->initial_bound_multiplier);
  }
}

bool InteriorPointSolver::Evaluate() {
  const auto t_eval = Clock::now();
  exact_ = o_->exact_hessian_after_error > 0 ? prev_error_ <= o_->exact_hessian_after_error
                                             : o_->exact_hessian_after_error == 0;
  EvaluatePieces(*ocp_, lay_, *t_, *m_, exact_, &pc_, team_ ? &*team_ : nullptr);
  // Gauss-Newton (!exact_): the constraint curvature pc_.HA, pc_.HG is dropped (not
  // evaluated, and the assembly leaves it out); the reduced Hessian is then the (convex) cost
  // Hessian plus barrier terms.
  if (exact_) ++sum_.exact_iterations;
  ForStages(lay_.n, [this](int, int begin, int end) {
    StationarityOfNodes(*ocp_, lay_, *t_, *m_, pc_, begin, end, rd_.data());
  });
  sum_.evaluation_seconds += Seconds(t_eval);
  rg_ = pc_.g + s_;
  const double mu_norm = m_->mu.lpNorm<1>();
  const double mult_norm = (m_->lambda.lpNorm<1>() + mu_norm) / std::max(1, nl_ + nm_);
  sd_ = std::max(kScalingThreshold, mult_norm) / kScalingThreshold;
  sc_ = std::max(kScalingThreshold, mu_norm / std::max(1, nm_)) / kScalingThreshold;
  primal_ = std::max(pc_.c.cwiseAbs().maxCoeff(), rg_.cwiseAbs().maxCoeff());
  sum_.kkt_error = KktError(0.0);
  prev_error_ = primal_;
  return std::isfinite(sum_.kkt_error);
}

// Scaled KKT error of the barrier problem at mu_target (IPOPT eq. 5).
double InteriorPointSolver::KktError(double mu_target) const {
  const double comp = (s_.cwiseProduct(m_->mu).array() - mu_target).abs().maxCoeff();
  return std::max({rd_.cwiseAbs().maxCoeff() / sd_, primal_, comp / sc_});
}

// Fiacco-McCormick: tau decreases, possibly several times at one point, once the barrier
// problem is solved to kappa_eps * tau.
void InteriorPointSolver::UpdateBarrier() {
  const double tau_min = o_->tolerance / kTauMinFactor;
  while (tau_ > tau_min && KktError(tau_) <= o_->kappa_eps * tau_) {
    tau_ = std::max(tau_min, std::min(o_->kappa_tau * tau_, std::pow(tau_, o_->theta_tau)));
  }
}

// The reduced KKT matrix (lower triangle) without the regularisation, and its right-hand side.
void InteriorPointSolver::AssembleKkt() {
  sigma_.resize(nm_);
  rhs_.resize(np_ + nl_);
  if (riccati_ && !objective_built_) {
    // The objective's blocks are constant: built once, copied per stage each iteration.
    RiccatiKktSolver& st = *stages_;
    st.ClearHessian();
    for (const Triplet& e : objective_hessian_) st.AddHessianEntry(e.row(), e.col(), e.value());
    objective_blocks_ = st.blocks();
    objective_built_ = true;
  }
  ForStages(lay_.n, [&](int, int begin, int end) {
    for (int k = begin + 1; k <= end; ++k) {
      ForRowsOfNode(k, [this](int i) { sigma_[i] = m_->mu[i] / s_[i]; });
      RightHandSideOfNode(k, pc_.c, rg_, &rhs_);
      if (riccati_) StageBlocksOfNode(k);
    }
  });
  if (riccati_) return;
  trip_ = objective_hessian_;
  for (int k = 0; k < lay_.n; ++k) {
    for (int a = 0; a < kArc; ++a) {
      const int ia = lay_.Arc(k, a);
      if (ia < 0) continue;
      for (int b = 0; b < kArc; ++b) {
        const int ib = lay_.Arc(k, b);
        // Gauss-Newton keeps the entry (zero): the pattern stays the analysed one.
        if (ib >= 0 && ib <= ia) trip_.emplace_back(ia, ib, exact_ ? pc_.HA[k](a, b) : 0.0);
      }
    }
    for (int i = 0; i < kStateSize; ++i) {
      const int row = lay_.L(k) + i;
      trip_.emplace_back(row, lay_.X(k + 1) + i, 1.0);
      for (int j = 0; j < kArc; ++j) {
        const int col = lay_.Arc(k, j);
        if (col >= 0) trip_.emplace_back(row, col, -pc_.A[k](i, j));
      }
      trip_.emplace_back(row, row, -o_->constraint_regularization);
    }
  }
  for (int k = 1; k <= lay_.n; ++k) {
    const NodeHessian h = NodeBlock(k);
    for (int a = 0; a < kStateSize; ++a)
      for (int b = 0; b <= a; ++b) trip_.emplace_back(lay_.X(k) + a, lay_.X(k) + b, h(a, b));
  }
  ForEachInputBarrier([this](int idx, double v) { trip_.emplace_back(idx, idx, v); });
}

// Node k's block of W: the constraint curvature plus the barrier term G' Sigma G.
NodeHessian InteriorPointSolver::NodeBlock(int k) const {
  NodeHessian h = exact_ ? pc_.HG[k] : NodeHessian::Zero();
  const auto& fn = ocp_->node_constraints[k];
  if (!fn) return h;
  const int off = ocp_->NodeRowOffset(k);
  // Row by row in fixed size (a dynamic-size product would go through Eigen's GEMM kernels,
  // which cost more than the arithmetic for these few rows).
  for (int i = 0; i < fn->Size(); ++i) {
    const StateConstraints::RowGradient& r = fn->row_gradients()[i];
    if (r.state >= 0) {
      h(r.state, r.state) += (sigma_[off + i] * r.sign) * r.sign;
      continue;
    }
    const Eigen::Matrix<double, kStateSize, 1> g = pc_.G[k].row(r.curved_index).transpose();
    h.noalias() += (sigma_[off + i] * g) * g.transpose();
  }
  return h;
}

// The input bounds' barrier terms: body(index in p, sigma) for each input bound row.
template <typename Body>
void InteriorPointSolver::ForEachInputBarrier(const Body& body) const {
  for (int i = 0; i < nm_; ++i) {
    if (rows_[i].node == 0) body(rows_[i].p_index, sigma_[i]);
  }
}

// Node k's part of the same matrix as stage blocks: the objective's blocks, the curvature and
// dynamics of arc k (arc 0 starts at the fixed (x_0, u_0): no free column), the node block and
// the input rows' barrier terms.
void InteriorPointSolver::StageBlocksOfNode(int k) {
  RiccatiKktSolver::Blocks& b = stages_->blocks();
  const bool arc = k < lay_.n;
  b.Hxx[k] = objective_blocks_->Hxx[k];
  if (arc) {
    b.Hux[k] = objective_blocks_->Hux[k];
    b.Huu[k] = objective_blocks_->Huu[k];
    b.Hup[k] = objective_blocks_->Hup[k];
  }
  if (arc && exact_) {
    b.Hxx[k] += pc_.HA[k].topLeftCorner<kStateSize, kStateSize>();
    b.Hux[k] += pc_.HA[k].bottomLeftCorner<kInputSize, kStateSize>();
    b.Huu[k] += pc_.HA[k].bottomRightCorner<kInputSize, kInputSize>();
  }
  if (arc) {
    b.A[k] = pc_.A[k].leftCols<kStateSize>();
    b.B[k] = pc_.A[k].rightCols<kInputSize>();
  }
  b.Hxx[k] += NodeBlock(k);
  if (!arc) return;
  for (int i = ocp_->InputRowOffset(k); i < ocp_->InputRowOffset(k + 1); ++i) {
    const int j = rows_[i].p_index - lay_.U(k);
    b.Huu[k](j, j) += sigma_[i];
  }
}

// Node k's entries of the right-hand side of the reduced KKT system for constraint residuals c
// (defects) and rg (g + s), the Newton step's (pc_.c, rg_) or a second-order correction's:
// x_k's and u_k's rows, then the defect rows of arc k - 1.
void InteriorPointSolver::RightHandSideOfNode(int k, const Eigen::VectorXd& c,
                                              const Eigen::VectorXd& rg, Eigen::VectorXd* rhs) {
  double* out = rhs->data();
  for (int j = 0; j < kStateSize; ++j) out[lay_.X(k) + j] = -rd_[lay_.X(k) + j];
  if (k < lay_.n)
    for (int j = 0; j < kInputSize; ++j) out[lay_.U(k) + j] = -rd_[lay_.U(k) + j];
  ForRowsOfNode(k, [&](int i) {
    // G^T (mu - tau / s - Sigma (g + s)) row by row.
    const double v = m_->mu[i] - tau_ * (1.0 / s_[i]) - sigma_[i] * rg[i];
    const InequalityRow& r = rows_[i];
    if (r.local >= 0) {
      for (int j = 0; j < kStateSize; ++j) out[r.p_index + j] += pc_.G[r.node](r.local, j) * v;
    } else {
      out[r.p_index] += r.sign * v;
    }
  });
  for (int i = 0; i < kStateSize; ++i) out[lay_.L(k - 1) + i] = -c[kStateSize * (k - 1) + i];
}

void InteriorPointSolver::BuildRightHandSide(const Eigen::VectorXd& c, const Eigen::VectorXd& rg,
                                             Eigen::VectorXd* rhs) {
  rhs->resize(np_ + nl_);
  ForStages(lay_.n, [&](int, int begin, int end) {
    for (int k = begin + 1; k <= end; ++k) RightHandSideOfNode(k, c, rg, rhs);
  });
}

// LDL^T of the KKT matrix with dw raised until it has exactly np positive pivots (IPOPT's
// inertia correction); false when no dw up to kMaxRegularization gives that inertia.
bool InteriorPointSolver::FactorizeWithInertiaCorrection() {
  dw_ = 0.0;
  Eigen::VectorXd base_diagonal;
  if (!riccati_) {
    // The matrix once; each attempt only sets dw on the diagonal of p (every p index has a
    // diagonal entry: the node and input-cost blocks), the pattern staying the same.
    k_.setFromTriplets(trip_.begin(), trip_.end());
    if (diagonal_.empty()) {
      diagonal_.resize(np_);
      for (int i = 0; i < np_; ++i) {
        const int* rows = k_.innerIndexPtr();
        const int begin = k_.outerIndexPtr()[i], end = k_.outerIndexPtr()[i + 1];
        const int* at = std::lower_bound(rows + begin, rows + end, i);
        CHECK(at != rows + end && *at == i) << "KKT matrix without a diagonal entry at " << i;
        diagonal_[i] = static_cast<int>(at - rows);
      }
    }
    base_diagonal.resize(np_);
    for (int i = 0; i < np_; ++i) base_diagonal[i] = k_.valuePtr()[diagonal_[i]];
  }
  for (int attempt = 0; attempt < kMaxInertiaAttempts; ++attempt) {
    const auto t_fact = Clock::now();
    const bool ok = riccati_ ? stages_->Factorize(dw_) : FactorizeSparse(dw_, base_diagonal);
    sum_.factorization_seconds += Seconds(t_fact);
    if (ok) {
      if (dw_ > 0) dw_last_ = dw_;
      return true;
    }
    ++sum_.inertia_corrections;
    if (dw_ == 0.0) {
      dw_ = dw_last_ == 0.0 ? kFirstRegularization
                            : std::max(kMinRegularization, dw_last_ / kRegularizationDecrease);
    } else {
      dw_ *= dw_last_ == 0.0 ? kFirstRegularizationGrowth : kRegularizationGrowth;
    }
    if (dw_ > kMaxRegularization) break;
  }
  return false;
}

// LDL^T of the KKT matrix with dw on the diagonal of p; true when it has exactly np positive
// pivots.
bool InteriorPointSolver::FactorizeSparse(double dw, const Eigen::VectorXd& base_diagonal) {
  for (int i = 0; i < np_; ++i) k_.valuePtr()[diagonal_[i]] = base_diagonal[i] + dw;
  if (!analyzed_) {
    ldlt_.analyzePattern(k_);
    analyzed_ = true;
  }
  ldlt_.factorize(k_);
  if (ldlt_.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = ldlt_.vectorD();
  int positive = 0;
  for (int i = 0; i < np_ + nl_; ++i) positive += d[i] > 0;
  return positive == np_;
}

// The primal-dual direction from the factorised system: dp, dl, then ds and dmu.
void InteriorPointSolver::ComputeDirection() { SolveDirection(rhs_, rg_); }

void InteriorPointSolver::SolveDirection(const Eigen::VectorXd& rhs, const Eigen::VectorXd& rg) {
  Eigen::VectorXd& sol = solution_;
  if (riccati_) {
    stages_->Solve(rhs, &sol);
  } else {
    sol = ldlt_.solve(rhs);
  }
  dp_ = sol.head(np_);
  dl_ = sol.tail(nl_);
  ds_.resize(nm_);
  dmu_.resize(nm_);
  ForStages(nm_, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      ds_[i] = -rg[i] - GRow(i, dp_);
      dmu_[i] = (tau_ * (1.0 / s_[i]) - m_->mu[i]) - sigma_[i] * ds_[i];
    }
  });
}

// The largest steps in (0, 1] that keep s and mu a fraction ftb off zero, and the slack row
// that blocks the primal one.
void InteriorPointSolver::FractionToBoundary(double ftb) {
  // Per chunk of rows, then combined in row order: the first row reaching the smallest
  // step blocks, as in one pass.
  limits_.assign(team_ ? team_->num_chunks() : 1, StepLimit());
  ForStages(nm_, [&](int chunk, int begin, int end) {
    // A local copy, stored once: the chunks' entries share cache lines, and a store per row
    // bounced them between the cores (perf: most of this loop's time was that store).
    StepLimit l;
    for (int i = begin; i < end; ++i) {
      if (ds_[i] < 0 && -ftb * s_[i] / ds_[i] < l.alpha_p) {
        l.alpha_p = -ftb * s_[i] / ds_[i];
        l.blocking = i;
      }
      if (dmu_[i] < 0) l.alpha_d = std::min(l.alpha_d, -ftb * m_->mu[i] / dmu_[i]);
    }
    limits_[chunk] = l;
  });
  alpha_p_ = 1.0;
  alpha_d_ = 1.0;
  blocking_ = -1;
  for (const StepLimit& l : limits_) {
    if (l.alpha_p < alpha_p_) {
      alpha_p_ = l.alpha_p;
      blocking_ = l.blocking;
    }
    alpha_d_ = std::min(alpha_d_, l.alpha_d);
  }
}

// Second-order corrections (Waechter & Biegler 2006, section 2.4): when the full step is
// rejected, re-solve with the constraint residuals accumulated at the trial points, which
// bends the step back onto the curved constraints (the Maratos effect: near a solution a
// full Newton step raises the l1 violation by its second-order term, and the merit rejects
// it however good it is). Takes the first corrected step the merit accepts (Armijo against
// the original step's model); false when none is.
bool InteriorPointSolver::TrySecondOrderCorrections(double ftb, double phi0, double decrease) {
  // trial_merit_ holds the residuals at the rejected full step.
  c_soc_ = alpha_p_ * pc_.c + trial_merit_.c;
  rg_soc_ = alpha_p_ * rg_ + trial_merit_.g + s_trial_;
  double violation = trial_merit_.violation;
  const double alpha_first = alpha_p_;
  // The Newton step aside (swapped: SolveDirection rewrites every entry of the four).
  dp0_.swap(dp_);
  dl0_.swap(dl_);
  ds0_.swap(ds_);
  dmu0_.swap(dmu_);
  for (int p = 0; p < kMaxSecondOrderCorrections; ++p) {
    BuildRightHandSide(c_soc_, rg_soc_, &rhs_soc_);
    SolveDirection(rhs_soc_, rg_soc_);
    FractionToBoundary(ftb);
    if (!EvaluateTrial(alpha_p_)) break;
    const Merit& mt = trial_merit_;
    if (mt.barrier + nu_ * mt.violation <= phi0 + o_->armijo * alpha_first * decrease) {
      alpha_ = alpha_p_;
      ++sum_.second_order_corrections;
      return true;
    }
    if (mt.violation > kSecondOrderCorrectionContraction * violation) break;
    violation = mt.violation;
    c_soc_ = alpha_p_ * c_soc_ + mt.c;
    rg_soc_ = alpha_p_ * rg_soc_ + mt.g + s_trial_;
  }
  // Back to the Newton step for the backtracking.
  dp_.swap(dp0_);
  dl_.swap(dl0_);
  ds_.swap(ds0_);
  dmu_.swap(dmu0_);
  FractionToBoundary(ftb);
  return false;
}

// The next step length after alpha was rejected: the minimiser of the quadratic through
// phi(0) = phi0, phi'(0) = slope and phi(alpha), kept within [0.1, 0.5] alpha (Nocedal and
// Wright, section 3.5); halving when the model has no minimum there.
double NextBacktrack(double alpha, double phi0, double slope, double phi) {
  const double curvature = phi - phi0 - slope * alpha;
  if (!(slope < 0.0) || !(curvature > 0.0) || !std::isfinite(phi)) return kBacktrackFactor * alpha;
  const double minimiser = -slope * alpha * alpha / (2.0 * curvature);
  return std::min(kBacktrackFactor * alpha, std::max(kMinBacktrackFactor * alpha, minimiser));
}

void InteriorPointSolver::MeritAtIterate() {
  grad_f_.resize(np_);
  ObjectiveGradientOfNodes(*ocp_, lay_, *t_, 0, lay_.n, grad_f_.data());
  // The iterate's own defects and inequalities are the ones Evaluate() computed.
  FinishMerit(*ocp_, *t_, pc_.c, pc_.g, s_, tau_, &merit_);
}

// Fraction to the boundary, backtracking on the l1 merit, and the step of (p, s, lambda, mu).
void InteriorPointSolver::LineSearchAndStep() {
  const double ftb = std::max(o_->min_fraction_to_boundary, 1.0 - tau_);
  FractionToBoundary(ftb);
  const Merit& m0 = merit_;  // MeritAtIterate's
  const double dbarrier = grad_f_.dot(dp_) - tau_ * ds_.cwiseQuotient(s_).sum();
  const double nu_needed =
      m0.violation > 1e-14 ? (dbarrier + kPenaltyMargin) / (kPenaltyShare * m0.violation) : 0.0;
  if (nu_ < nu_needed) nu_ = std::max(nu_needed, kPenaltyGrowth * nu_);
  const double slope = dbarrier - nu_ * m0.violation;
  const double phi0 = m0.barrier + nu_ * m0.violation;
  alpha_ = alpha_p_;
  accepted_ = false;
  const double decrease = std::min(slope, 0.0);
  for (int b = 0; b < o_->max_backtracks; ++b) {
    if (!EvaluateTrial(alpha_)) {
      alpha_ *= kBacktrackFactor;
      continue;
    }
    const double phi = trial_merit_.barrier + nu_ * trial_merit_.violation;
    if (phi <= phi0 + o_->armijo * alpha_ * decrease) {
      accepted_ = true;
      break;
    }
    if (b == 0 && o_->second_order_corrections &&
        (exact_ || primal_ <= o_->second_order_correction_infeasibility) &&
        TrySecondOrderCorrections(ftb, phi0, decrease)) {
      accepted_ = true;
      break;
    }
    alpha_ = o_->backtracking == InteriorPointOptions::Backtracking::kInterpolation
                 ? NextBacktrack(alpha_, phi0, decrease, phi)
                 : kBacktrackFactor * alpha_;
  }
  if (!accepted_) {
    // No acceptable point along the step: take a short one anyway; the next barrier level or
    // regularisation may recover.
    alpha_ = alpha_p_ * std::pow(kBacktrackFactor, kForcedStepHalvings);
    EvaluateTrial(alpha_);
    ++sum_.rejected_steps;
  }
  // The trial point becomes the iterate (swapped: trial_ is rewritten by the next trial).
  t_->states.swap(trial_.states);
  t_->inputs.swap(trial_.inputs);
  s_.swap(s_trial_);
  m_->lambda += alpha_ * dl_;
  ForStages(nm_, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      // A constraint satisfied with more margin than its slack claims gets that margin as
      // slack: keeps slacks (and so the barrier's view of the boundary) from collapsing.
      if (o_->slack_reset) s_[i] = std::max(s_[i], -trial_merit_.g[i]);
      // Keep mu within a factor of the barrier's complementarity (IPOPT eq. 16).
      const double mu = m_->mu[i] + alpha_d_ * dmu_[i];
      m_->mu[i] = std::max(std::min(mu, kMultiplierSafeguard * tau_ / s_[i]),
                           tau_ / (kMultiplierSafeguard * s_[i]));
    }
  });
}

// The restoration phase (InteriorPointOptions::restoration_after): the infeasibility minimised
// from the iterate, then fresh slacks and multipliers there at the same barrier parameter.
void InteriorPointSolver::Restore() {
  const auto t0 = Clock::now();
  InfeasibilityOptions fo;
  fo.max_iterations = o_->restoration_max_iterations;
  if (o_->deadline != Clock::time_point::max())
    fo.max_seconds = std::max(0.0, std::chrono::duration<double>(o_->deadline - t0).count());
  const InfeasibilityReport r = MinimizeInfeasibility(*ocp_, t_, fo);
  const double tau = tau_;
  Initialize(false);
  tau_ = tau;
  ++sum_.restorations;
  sum_.restoration_seconds += Seconds(t0);
  if (o_->log_progress && VLOG_IS_ON(1)) VLOG(1) << "  IP restoration: " << r.BriefReport();
}

bool InteriorPointSolver::EvaluateTrial(double a) {
  const auto t_eval = Clock::now();
  // (p, s) + a (dp, ds), node by node (x_0 and u_0 fixed), then the defects and inequalities
  // there (arc k reads node k + 1, which another chunk may write: a second loop).
  trial_.states.row(0) = t_->states.row(0);
  trial_.inputs.row(0) = t_->inputs.row(0);
  ForStages(lay_.n, [this, a](int, int begin, int end) {
    for (int k = begin + 1; k <= end; ++k) {
      for (int j = 0; j < kStateSize; ++j)
        trial_.states(k, j) = t_->states(k, j) + a * dp_[lay_.X(k) + j];
      if (k < lay_.n)
        for (int j = 0; j < kInputSize; ++j)
          trial_.inputs(k, j) = t_->inputs(k, j) + a * dp_[lay_.U(k) + j];
      ForRowsOfNode(k, [&](int i) { s_trial_[i] = s_[i] + a * ds_[i]; });
    }
  });
  trial_merit_.c.resize(nl_);
  trial_merit_.g.resize(nm_);
  ForStages(lay_.n, [this](int, int begin, int end) {
    ocp_->DefectsOfArcs(trial_, begin, end, trial_merit_.c.data());
    ocp_->InequalitiesOfStages(trial_, begin, end, trial_merit_.g.data());
  });
  FinishMerit(*ocp_, trial_, trial_merit_.c, trial_merit_.g, s_trial_, tau_, &trial_merit_);
  ++sum_.trial_points;
  sum_.line_search_seconds += Seconds(t_eval);
  return std::isfinite(trial_merit_.barrier) && std::isfinite(trial_merit_.violation);
}

void InteriorPointSolver::LogIteration() const {
  if (!o_->log_progress || !VLOG_IS_ON(1)) return;
  // Every iteration with --v=1; the default output is one line per stage (generation.cc).
  std::ostringstream line;
  line << "  IP " << sum_.iterations + 1 << ": J = " << ocp_->Objective(*t_) << ", tau " << tau_
       << ", KKT error " << sum_.kkt_error << ", infeasibility " << primal_ << ", dw " << dw_
       << ", step " << alpha_ << " (max " << alpha_p_ << ", dual " << alpha_d_ << ")"
       << (blocking_ >= 0 ? ", boundary: " + ocp_->DescribeInequality(blocking_) : std::string())
       << (accepted_ ? "" : " (forced)") << (exact_ ? "" : ", Gauss-Newton");
  VLOG(1) << line.str();
}

InteriorPointSummary InteriorPointSolver::Iterate(bool use_multipliers) {
  const auto start = Clock::now();
  Initialize(use_multipliers);
  int acceptable_run = 0;      // iterations in a row at the acceptable level
  int last_tau_decrease = 0;   // iteration of the last barrier decrease (stall_iterations)
  bool reached_exact = false;  // an exact-Hessian iteration so far (max_iterations_to_exact)
  int short_steps = 0;         // iterations in a row with a step below restoration_step
  for (sum_.iterations = 0; sum_.iterations < o_->max_iterations; ++sum_.iterations) {
    if (Clock::now() >= o_->deadline) {
      sum_.message = "time limit";
      break;
    }
    if (!Evaluate()) {
      sum_.message = "non-finite KKT error";
      break;
    }
    if (sum_.kkt_error <= o_->tolerance && primal_ <= o_->constraint_tolerance) {
      sum_.converged = true;
      break;
    }
    acceptable_run =
        sum_.kkt_error <= o_->acceptable_tolerance && primal_ <= o_->constraint_tolerance
            ? acceptable_run + 1
            : 0;
    if (o_->acceptable_iterations > 0 && acceptable_run >= o_->acceptable_iterations) {
      sum_.acceptable = true;
      std::ostringstream os;
      os << "acceptable level: KKT error <= " << o_->acceptable_tolerance << " for "
         << acceptable_run << " iterations";
      sum_.message = os.str();
      break;
    }
    reached_exact = reached_exact || exact_;
    if (o_->max_iterations_to_exact > 0 && o_->exact_hessian_after_error > 0 && !reached_exact &&
        sum_.iterations >= o_->max_iterations_to_exact) {
      sum_.stalled = true;
      std::ostringstream os;
      os << "stalled: infeasibility " << primal_ << " not below " << o_->exact_hessian_after_error
         << " in " << sum_.iterations << " iterations";
      sum_.message = os.str();
      break;
    }
    const double tau_before = tau_;
    UpdateBarrier();
    if (tau_ != tau_before) last_tau_decrease = sum_.iterations;
    if (o_->stall_iterations > 0 && sum_.iterations - last_tau_decrease >= o_->stall_iterations) {
      sum_.stalled = true;
      std::ostringstream os;
      os << "stalled: tau " << tau_ << " for " << sum_.iterations - last_tau_decrease
         << " iterations, infeasibility " << primal_;
      sum_.message = os.str();
      break;
    }
    AssembleKkt();
    // The factorisation runs stage after stage on one thread; the merit at the iterate, which
    // the line search needs and the step does not change, beside it.
    bool factorized = false;
    RunSideBySide([&] { factorized = FactorizeWithInertiaCorrection(); },
                  [&] { MeritAtIterate(); });
    if (!factorized) {
      sum_.message = "inertia correction failed";
      break;
    }
    ComputeDirection();
    LineSearchAndStep();
    LogIteration();
    short_steps =
        alpha_ < o_->restoration_step && primal_ > o_->constraint_tolerance ? short_steps + 1 : 0;
    if (o_->restoration_after > 0 && short_steps >= o_->restoration_after &&
        sum_.restorations < o_->max_restorations) {
      Restore();
      short_steps = 0;
    }
  }
  if (!sum_.converged && sum_.message.empty()) sum_.message = "iteration limit";
  sum_.tau = tau_;
  const Eigen::VectorXd c = ocp_->Defects(*t_), g = ocp_->Inequalities(*t_);
  sum_.max_defect = c.cwiseAbs().maxCoeff();
  sum_.max_violation = std::max(0.0, g.maxCoeff());
  sum_.objective = ocp_->Objective(*t_);
  sum_.seconds = Seconds(start);
  return sum_;
}

// Why a problem or a call cannot be solved, or empty.
std::string Unsolvable(const ShootingTranscription& ocp, const Trajectory* t,
                       const Multipliers* m) {
  std::ostringstream os;
  if (t == nullptr || m == nullptr) {
    os << "null trajectory or multipliers";
  } else if (!ocp.fixed_initial_input) {
    os << "the problem's u_0 is free; the interior point solves problems with a fixed u_0";
  } else if (t->NumArcs() != ocp.num_arcs || t->states.rows() != ocp.num_arcs + 1) {
    os << "the trajectory has " << t->NumArcs() << " arcs, the problem " << ocp.num_arcs;
  } else {
    for (int k = 1; k <= ocp.num_arcs; ++k) {
      if (ocp.node_constraints[k] && ocp.node_constraints[k]->Size() > kMaxNodeRows) {
        os << "node " << k << " has " << ocp.node_constraints[k]->Size()
           << " constraint rows, more than " << kMaxNodeRows;
        break;
      }
    }
  }
  return os.str();
}

InteriorPointSummary InteriorPointSolver::Solve(const ShootingTranscription& ocp,
                                                const InteriorPointOptions& o, Trajectory* t,
                                                Multipliers* m, MultiplierStart start) {
  InteriorPointSummary refused;
  refused.message = Unsolvable(ocp, t, m);
  if (refused.message.empty() && in_use_)
    refused.message = "InteriorPoint::Solve called during a solve of the same solver";
  if (!refused.message.empty()) {
    refused.message = "InteriorPoint: " + refused.message;
    return refused;
  }
  in_use_ = true;
  Bind(ocp, o, t, m);
  InteriorPointSummary sum = Iterate(start == MultiplierStart::kWarmStart);
  ocp_ = nullptr;
  o_ = nullptr;
  t_ = nullptr;
  m_ = nullptr;
  in_use_ = false;
  return sum;
}

}  // namespace internal

InteriorPoint::InteriorPoint() : solver_(std::make_unique<internal::InteriorPointSolver>()) {}
InteriorPoint::~InteriorPoint() = default;
InteriorPoint::InteriorPoint(InteriorPoint&&) noexcept = default;
InteriorPoint& InteriorPoint::operator=(InteriorPoint&&) noexcept = default;

InteriorPointSummary InteriorPoint::Solve(const ShootingTranscription& ocp,
                                          const InteriorPointOptions& options,
                                          Trajectory* trajectory, Multipliers* multipliers,
                                          MultiplierStart start) {
  return solver_->Solve(ocp, options, trajectory, multipliers, start);
}

InteriorPointSummary SolveInteriorPoint(const ShootingTranscription& ocp,
                                        const InteriorPointOptions& options, Trajectory* t,
                                        Multipliers* m, MultiplierStart start) {
  return InteriorPoint().Solve(ocp, options, t, m, start);
}

}  // namespace perchland
