// Lagrange multipliers of a ShootingTranscription: lambda for the defects (6 per arc),
// mu >= 0 for the stacked inequalities. Both refer to the objective J / 2, the Ceres cost
// 1/2 sum r^2 of the cost residuals.
#ifndef PERCHLAND_OCP_MULTIPLIERS_H_
#define PERCHLAND_OCP_MULTIPLIERS_H_

#include <Eigen/Core>

namespace perchland {

struct Multipliers {
  Eigen::VectorXd lambda;  // 6 N
  Eigen::VectorXd mu;      // NumInequalities()
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_MULTIPLIERS_H_
