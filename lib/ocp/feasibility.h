// The infeasibility of a ShootingTranscription and its minimisation, to tell "no solution
// found" from "no solution near here": theta(p) = 1/2 |c(p)|^2 + 1/2 |max(0, g(p))|^2 over the
// free states and inputs, minimised by Ceres (Levenberg-Marquardt, sparse normal Cholesky) on
// the transcription's own autodiff functors (ShootingDefect, StateConstraints,
// InputConstraints). A minimiser with theta > 0 is a point of local infeasibility, the
// certificate IPOPT's restoration phase gives: no feasible point is reachable from it by
// descent on the violation, so the solver that stopped there did not merely run out of steps.
#ifndef PERCHLAND_OCP_FEASIBILITY_H_
#define PERCHLAND_OCP_FEASIBILITY_H_

#include <string>

#include "perchland/ocp/transcription.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct InfeasibilityOptions {
  int max_iterations = 5000;         // Levenberg-Marquardt iterations
  double stationarity = 1e-4;        // a minimiser: |grad theta|_inf <= this * |r|_2
  double feasible_violation = 1e-6;  // max |c|, max g below this: feasible, not a certificate
  double max_seconds = 30.0;
};

struct InfeasibilityReport {
  double initial_violation = 0.0;  // max(|c|_inf, max g) at the start
  double violation = 0.0;          // the same at the end
  double theta = 0.0;              // 1/2 |c|^2 + 1/2 |max(0, g)|^2 at the end
  double gradient = 0.0;           // |grad theta|_inf = |J^T r|_inf at the end
  int iterations = 0;
  bool feasible = false;         // violation <= feasible_violation: a feasible point exists
  bool local_minimiser = false;  // not feasible, and stationary: locally infeasible
  std::string worst;             // the worst row at the end, e.g. "node 240 (t = 24 s): ..."
  std::string termination;       // Ceres' message
  std::string BriefReport() const;
};

// Minimises theta from *t (x_0, u_0 kept) and leaves the minimiser in *t.
// Precondition: ocp finalized, t on its grid.
InfeasibilityReport MinimizeInfeasibility(
    const ShootingTranscription& ocp, Trajectory* t,
    const InfeasibilityOptions& options = InfeasibilityOptions());

}  // namespace perchland

#endif  // PERCHLAND_OCP_FEASIBILITY_H_
