// A trajectory on a uniform shooting grid: node states x_0..x_N and arc inputs u_0..u_{N-1}.
#ifndef PERCHLAND_TRAJECTORY_H_
#define PERCHLAND_TRAJECTORY_H_

#include <Eigen/Core>

#include "perchland/model/state.h"

namespace perchland {

// Row-major so that each node state and each arc input is one contiguous parameter block.
using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, kStateSize, Eigen::RowMajor>;
using InputMatrix = Eigen::Matrix<double, Eigen::Dynamic, kInputSize, Eigen::RowMajor>;

struct Trajectory {
  double dt = 0.1;     // arc length [s]
  int tf_index = 0;    // node at t_f
  StateMatrix states;  // N + 1 rows
  InputMatrix inputs;  // N rows; input k is held on [t_k, t_{k+1})

  int NumArcs() const { return static_cast<int>(inputs.rows()); }
  double Time(int k) const { return k * dt; }
  State StateAt(int k) const { return states.row(k).transpose(); }
  Input InputAt(int k) const { return inputs.row(k).transpose(); }

  // True when the grid spans `horizon` [s] as a landing's grid of this step does: to within
  // half a step below, and less than a step above (the part past t_f rounds up to whole arcs).
  bool SpansHorizon(double horizon) const {
    const double span = NumArcs() * dt;
    return dt > 0.0 && span >= horizon - 0.5 * dt - 1e-9 && span < horizon + dt - 1e-9;
  }
};

}  // namespace perchland

#endif  // PERCHLAND_TRAJECTORY_H_
