#include "perchland/ocp/interior_point.h"

#include <glog/logging.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "perchland/internal/option_checks.h"
#include "perchland/ocp/internal/kkt_pieces.h"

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
  double barrier;    // f - tau sum ln s
  double violation;  // |c|_1 + |g + s|_1
};

Merit EvaluateMerit(const ShootingTranscription& ocp, const Trajectory& t, const Eigen::VectorXd& s,
                    double tau) {
  Merit m;
  m.barrier = HalfObjective(ocp, t) - tau * s.array().log().sum();
  m.violation = ocp.Defects(t).lpNorm<1>() + (ocp.Inequalities(t) + s).lpNorm<1>();
  return m;
}

// State index of a quantity that is a state itself, -1 for air data.
int StateIndexOf(Quantity q) {
  switch (q) {
    case Quantity::kX:
      return kX;
    case Quantity::kZ:
      return kZ;
    case Quantity::kU:
      return kU;
    case Quantity::kW:
      return kW;
    case Quantity::kTheta:
      return kTheta;
    case Quantity::kOmegaY:
      return kOmegaY;
    default:
      return -1;
  }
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

Interval IntervalOf(const std::vector<Bound>& bounds, Quantity q) {
  Interval iv;
  for (const Bound& b : bounds) {
    if (b.quantity != q) continue;
    if (b.upper)
      iv.hi = std::min(iv.hi, b.value);
    else
      iv.lo = std::max(iv.lo, b.value);
  }
  return iv;
}

// Pushes every variable with a simple bound strictly inside it, as an interior point treats
// variable bounds; air-data bounds (alpha, Va) keep their slacks.
void PushIntoSimpleBounds(const ShootingTranscription& ocp, Trajectory* t) {
  const Quantity states[] = {Quantity::kX, Quantity::kZ,     Quantity::kU,
                             Quantity::kW, Quantity::kTheta, Quantity::kOmegaY};
  for (int k = 1; k <= ocp.num_arcs; ++k) {
    if (!ocp.node_constraints[k]) continue;
    for (Quantity q : states) {
      const Interval iv = IntervalOf(ocp.node_constraints[k]->bounds(), q);
      if (iv.IsBounded())
        t->states(k, StateIndexOf(q)) = PushInside(t->states(k, StateIndexOf(q)), iv);
    }
  }
  if (!ocp.input_constraints) return;
  const Interval de = IntervalOf(ocp.input_constraints->bounds(), Quantity::kDeltaE);
  const Interval dt = IntervalOf(ocp.input_constraints->bounds(), Quantity::kDeltaT);
  for (int k = 1; k < ocp.num_arcs; ++k) {
    t->inputs(k, kDeltaE) = PushInside(t->inputs(k, kDeltaE), de);
    t->inputs(k, kDeltaT) = PushInside(t->inputs(k, kDeltaT), dt);
  }
}

}  // namespace

std::string InteriorPointSummary::BriefReport() const {
  std::ostringstream os;
  os << "interior point: " << (converged ? "converged" : "not converged: " + message) << ", "
     << iterations << " iterations (" << inertia_corrections << " inertia corrections), tau " << tau
     << ", KKT error " << kkt_error << ", J = " << objective << ", max defect " << max_defect
     << ", max violation " << max_violation << ", " << seconds << " s (factorisation "
     << factorization_seconds << " s, evaluation " << evaluation_seconds << " s)";
  return os.str();
}

InteriorPointSummary SolveInteriorPoint(const ShootingTranscription& ocp,
                                        const InteriorPointOptions& o, Trajectory* t,
                                        Multipliers* m, bool use_multipliers) {
  const auto start = Clock::now();
  const Layout lay(ocp);
  const int np = lay.np, nl = lay.nl, nm = lay.nm, nk = np + nl;
  const std::vector<int> owner = InequalityOwners(ocp, lay);
  InteriorPointSummary sum;

  const bool warm = use_multipliers && m->lambda.size() == nl && m->mu.size() == nm;
  if (!warm) PushIntoSimpleBounds(ocp, t);
  Pieces pc;
  EvaluatePieces(ocp, lay, *t, Multipliers{Eigen::VectorXd::Zero(nl), Eigen::VectorXd::Zero(nm)},
                 false, &pc);
  Eigen::VectorXd s = (-pc.g).cwiseMax(o.slack_push);
  double tau = o.initial_tau;
  if (warm) {
    // A neighbouring solution: restart the barrier at warm_start_tau with the slacks and
    // multipliers pushed off zero so that complementarity s mu is about tau (a too small
    // tau pins the iterates to the old active set and the steps to the boundary).
    tau = o.warm_start_tau;
    s = (-pc.g).cwiseMax(std::sqrt(tau) * 1e-2);
    for (int i = 0; i < nm; ++i) m->mu[i] = std::max(m->mu[i], tau / s[i]);
  } else {
    m->lambda = Eigen::VectorXd::Zero(nl);
    m->mu = Eigen::VectorXd::Constant(nm, o.initial_bound_multiplier);
  }
  double nu = 1.0;           // l1 penalty of the merit
  double prev_error = kInf;  // primal infeasibility at the last iterate
  double dw_last = 0.0;      // last successful regularisation

  Eigen::VectorXd rd(np), rhs(nk), sol(nk), ds(nm), dmu(nm), Gdp(nm);
  std::vector<Triplet> trip;
  Eigen::SparseMatrix<double> K(nk, nk);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  bool analyzed = false;
  const double tau_min = o.tolerance / 10.0;

  // G dp for the stacked inequalities.
  auto apply_g = [&](const Eigen::VectorXd& dp, Eigen::VectorXd* out) {
    for (int i = 0; i < nm; ++i) {
      const int k = owner[i];
      if (k > 0) {
        const int local = i - ocp.NodeRowOffset(k);
        double v = 0.0;
        for (int j = 0; j < kStateSize; ++j) v += pc.G[k](local, j) * dp[lay.X(k) + j];
        (*out)[i] = v;
      } else {
        int idx;
        double sg;
        InputRowGradient(ocp, lay, i, &idx, &sg);
        (*out)[i] = sg * dp[idx];
      }
    }
  };
  // out += G^T v.
  auto apply_gt = [&](const Eigen::VectorXd& v, double* out) {
    for (int i = 0; i < nm; ++i) {
      const int k = owner[i];
      if (k > 0) {
        const int local = i - ocp.NodeRowOffset(k);
        for (int j = 0; j < kStateSize; ++j) out[lay.X(k) + j] += pc.G[k](local, j) * v[i];
      } else {
        int idx;
        double sg;
        InputRowGradient(ocp, lay, i, &idx, &sg);
        out[idx] += sg * v[i];
      }
    }
  };

  for (sum.iterations = 0; sum.iterations < o.max_iterations; ++sum.iterations) {
    auto t_eval = Clock::now();
    if (t_eval >= o.deadline) {
      sum.message = "time limit";
      break;
    }
    const bool exact = o.exact_hessian_after_error > 0 ? prev_error <= o.exact_hessian_after_error
                                                       : o.exact_hessian_after_error == 0;
    EvaluatePieces(ocp, lay, *t, *m, exact, &pc);
    if (exact) {
      ++sum.exact_iterations;
    } else {
      // Gauss-Newton: the constraint curvature is dropped; the reduced Hessian is then the
      // (convex) cost Hessian plus barrier terms.
      pc.HA.assign(lay.n, ArcHessian::Zero());
      pc.HG.assign(lay.n + 1, NodeHessian::Zero());
    }
    Stationarity(ocp, lay, *t, *m, pc, rd.data());
    sum.evaluation_seconds += Seconds(t_eval);
    const Eigen::VectorXd rg = pc.g + s;
    // Scaled KKT error (IPOPT eq. 5, s_max = 100).
    const double mult_norm = (m->lambda.lpNorm<1>() + m->mu.lpNorm<1>()) / std::max(1, nl + nm);
    const double sd = std::max(100.0, mult_norm) / 100.0;
    const double sc = std::max(100.0, m->mu.lpNorm<1>() / std::max(1, nm)) / 100.0;
    const double primal = std::max(pc.c.cwiseAbs().maxCoeff(), rg.cwiseAbs().maxCoeff());
    auto error = [&](double mu_target) {
      const double comp = (s.cwiseProduct(m->mu).array() - mu_target).abs().maxCoeff();
      return std::max({rd.cwiseAbs().maxCoeff() / sd, primal, comp / sc});
    };
    sum.kkt_error = error(0.0);
    prev_error = std::max(pc.c.cwiseAbs().maxCoeff(), rg.cwiseAbs().maxCoeff());
    if (!std::isfinite(sum.kkt_error)) {
      sum.message = "non-finite KKT error";
      break;
    }
    if (sum.kkt_error <= o.tolerance && primal <= o.constraint_tolerance) {
      sum.converged = true;
      break;
    }
    // Barrier update, possibly several times at one point.
    while (tau > tau_min && error(tau) <= o.kappa_eps * tau) {
      tau = std::max(tau_min, std::min(o.kappa_tau * tau, std::pow(tau, o.theta_tau)));
    }
    const Eigen::VectorXd sigma = m->mu.cwiseQuotient(s);

    // Reduced KKT matrix (lower triangle is read).
    trip.clear();
    ObjectiveHessian(ocp, lay, &trip);
    for (int k = 0; k < lay.n; ++k) {
      for (int a = 0; a < kArc; ++a) {
        const int ia = lay.Arc(k, a);
        if (ia < 0) continue;
        for (int b = 0; b < kArc; ++b) {
          const int ib = lay.Arc(k, b);
          if (ib >= 0 && ib <= ia) trip.emplace_back(ia, ib, pc.HA[k](a, b));
        }
      }
      for (int i = 0; i < kStateSize; ++i) {
        const int row = lay.L(k) + i;
        trip.emplace_back(row, lay.X(k + 1) + i, 1.0);
        for (int j = 0; j < kArc; ++j) {
          const int col = lay.Arc(k, j);
          if (col >= 0) trip.emplace_back(row, col, -pc.A[k](i, j));
        }
        trip.emplace_back(row, row, -o.constraint_regularization);
      }
    }
    for (int k = 1; k <= lay.n; ++k) {
      const auto& fn = ocp.node_constraints[k];
      NodeHessian h = NodeHessian::Zero();
      if (fn) {
        const int off = ocp.NodeRowOffset(k);
        const int rows = fn->Size();
        const auto Gk = pc.G[k].topRows(rows);
        h = pc.HG[k] + Gk.transpose() * sigma.segment(off, rows).asDiagonal() * Gk;
      }
      for (int a = 0; a < kStateSize; ++a)
        for (int b = 0; b <= a; ++b) trip.emplace_back(lay.X(k) + a, lay.X(k) + b, h(a, b));
    }
    for (int i = 0; i < nm; ++i) {
      if (owner[i] > 0) continue;
      int idx;
      double sg;
      InputRowGradient(ocp, lay, i, &idx, &sg);
      trip.emplace_back(idx, idx, sigma[i]);
    }
    const size_t base_size = trip.size();

    // Right-hand side.
    rhs.setZero();
    rhs.head(np) = -rd;
    const Eigen::VectorXd v = m->mu - tau * s.cwiseInverse() - sigma.cwiseProduct(rg);
    apply_gt(v, rhs.data());
    rhs.tail(nl) = -pc.c;

    // Factorise with inertia correction.
    double dw = 0.0;
    bool ok = false;
    for (int attempt = 0; attempt < 60; ++attempt) {
      trip.resize(base_size);
      if (dw > 0)
        for (int i = 0; i < np; ++i) trip.emplace_back(i, i, dw);
      K.setFromTriplets(trip.begin(), trip.end());
      const auto t_fact = Clock::now();
      if (!analyzed) {
        ldlt.analyzePattern(K);
        analyzed = true;
      }
      ldlt.factorize(K);
      sum.factorization_seconds += Seconds(t_fact);
      int positive = 0;
      if (ldlt.info() == Eigen::Success) {
        const Eigen::VectorXd d = ldlt.vectorD();
        for (int i = 0; i < nk; ++i) positive += d[i] > 0;
      }
      if (ldlt.info() == Eigen::Success && positive == np) {
        ok = true;
        break;
      }
      ++sum.inertia_corrections;
      dw = dw == 0.0 ? (dw_last == 0.0 ? 1e-4 : std::max(1e-20, dw_last / 3.0))
                     : dw * (dw_last == 0.0 ? 100.0 : 8.0);
      if (dw > 1e40) break;
    }
    if (!ok) {
      sum.message = "inertia correction failed";
      break;
    }
    if (dw > 0) dw_last = dw;
    sol = ldlt.solve(rhs);
    const Eigen::VectorXd dp = sol.head(np), dl = sol.tail(nl);
    apply_g(dp, &Gdp);
    ds = -rg - Gdp;
    dmu = (tau * s.cwiseInverse() - m->mu) - sigma.cwiseProduct(ds);

    // Fraction to the boundary.
    const double ftb = std::max(o.min_fraction_to_boundary, 1.0 - tau);
    double alpha_p = 1.0, alpha_d = 1.0;
    int blocking = -1;
    for (int i = 0; i < nm; ++i) {
      if (ds[i] < 0 && -ftb * s[i] / ds[i] < alpha_p) {
        alpha_p = -ftb * s[i] / ds[i];
        blocking = i;
      }
      if (dmu[i] < 0) alpha_d = std::min(alpha_d, -ftb * m->mu[i] / dmu[i]);
    }

    Eigen::VectorXd grad_f(np);
    ObjectiveGradient(ocp, lay, *t, grad_f.data());
    const Merit m0 = EvaluateMerit(ocp, *t, s, tau);
    const double dbarrier = grad_f.dot(dp) - tau * ds.cwiseQuotient(s).sum();
    double alpha = alpha_p;
    bool accepted = false;
    Trajectory trial;
    Eigen::VectorXd s_trial;
    auto try_step = [&](double a, Merit* mt) {
      trial = *t;
      AddStep(lay, dp, a, &trial);
      s_trial = s + a * ds;
      *mt = EvaluateMerit(ocp, trial, s_trial, tau);
      return std::isfinite(mt->barrier) && std::isfinite(mt->violation);
    };
    // l1 merit phi + nu theta with nu large enough for a descent direction.
    const double nu_needed = m0.violation > 1e-14 ? (dbarrier + 1e-4) / (0.9 * m0.violation) : 0.0;
    if (nu < nu_needed) nu = std::max(nu_needed, 1.5 * nu);
    const double slope = dbarrier - nu * m0.violation;
    const double phi0 = m0.barrier + nu * m0.violation;
    for (int b = 0; b < o.max_backtracks; ++b, alpha *= 0.5) {
      Merit mt;
      if (!try_step(alpha, &mt)) continue;
      if (mt.barrier + nu * mt.violation <= phi0 + o.armijo * alpha * std::min(slope, 0.0)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // No acceptable point along the step: take a short one anyway (a restoration phase
      // would go here); the next barrier level or regularisation may recover.
      alpha = alpha_p * std::pow(0.5, 10);
      Merit mt;
      try_step(alpha, &mt);
      ++sum.rejected_steps;
    }
    *t = trial;
    s = s_trial;
    if (o.slack_reset) {
      // A constraint satisfied with more margin than its slack claims gets that margin as
      // slack: keeps slacks (and so the barrier's view of the boundary) from collapsing.
      const Eigen::VectorXd g_new = ocp.Inequalities(*t);
      for (int i = 0; i < nm; ++i) s[i] = std::max(s[i], -g_new[i]);
    }
    m->lambda += alpha * dl;
    m->mu += alpha_d * dmu;
    // Keep mu within a factor of the barrier's complementarity (IPOPT eq. 16).
    for (int i = 0; i < nm; ++i) {
      m->mu[i] = std::max(std::min(m->mu[i], 1e10 * tau / s[i]), tau / (1e10 * s[i]));
    }
    if (o.log_progress && VLOG_IS_ON(1)) {
      // Every iteration with --v=1; the default output is one line per stage (generation.cc).
      std::ostringstream line;
      line << "  IP " << sum.iterations + 1 << ": J = " << ocp.Objective(*t) << ", tau " << tau
           << ", KKT error " << sum.kkt_error << ", infeasibility " << primal << ", dw " << dw
           << ", step " << alpha << " (max " << alpha_p << ", dual " << alpha_d << ")"
           << (blocking >= 0 ? ", boundary: " + ocp.DescribeInequality(blocking) : std::string())
           << (accepted ? "" : " (forced)") << (exact ? "" : ", Gauss-Newton");
      VLOG(1) << line.str();
    }
  }
  if (!sum.converged && sum.message.empty()) sum.message = "iteration limit";
  sum.tau = tau;
  const Eigen::VectorXd c = ocp.Defects(*t), g = ocp.Inequalities(*t);
  sum.max_defect = c.cwiseAbs().maxCoeff();
  sum.max_violation = std::max(0.0, g.maxCoeff());
  sum.objective = ocp.Objective(*t);
  sum.seconds = Seconds(start);
  return sum;
}

}  // namespace perchland
