// First-order optimality of a multiple-shooting problem at a point, as the solvers measure it.
#ifndef PERCHLAND_OCP_OPTIMALITY_H_
#define PERCHLAND_OCP_OPTIMALITY_H_

#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// ||grad_p L||_inf at (t, m) over the free variables p = (x_1..x_N, u_1..u_{N-1}) of a
// problem with a fixed u_0, L = J / 2 + lambda^T c + mu^T g (multipliers.h's convention).
// Preconditions: a finalized problem with fixed_initial_input, t on its grid, m of its sizes.
double LagrangianGradientNorm(const ShootingTranscription& ocp, const Trajectory& t,
                              const Multipliers& m);

}  // namespace perchland

#endif  // PERCHLAND_OCP_OPTIMALITY_H_
