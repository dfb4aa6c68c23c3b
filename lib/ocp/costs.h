// The cost slot of a ShootingTranscription (transcription.h): the objective J of a
// multiple-shooting OCP as a sum of stage terms quadratic in the node states x_0..x_N and the
// arc inputs u_0..u_{N-1}, so that its Hessian is constant. The interior point minimises J / 2,
// the NMPC's SQP J; gradients and Hessian entries here are those of J / 2 (the SQP doubles
// them, which is exact).
//
// Two costs are provided: InputEffortCost (the landing, docs/method.md "Generation OCP") and
// TrackingErrorCost (the NMPC, docs/method.md "NMPC tracking"). A new OCP with another cost
// derives from ShootingCost; the solvers need nothing else of it.
#ifndef PERCHLAND_OCP_COSTS_H_
#define PERCHLAND_OCP_COSTS_H_

#include <array>
#include <vector>

#include "perchland/model/state.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// A variable of the stage terms: node k's state entry `index` (input = false) or arc k's
// input entry `index` (input = true).
struct CostVariable {
  int node = 0;
  bool input = false;
  int index = 0;
};

// One entry of the constant Hessian of J / 2 (both triangles are listed; duplicates add).
struct CostHessianEntry {
  CostVariable row, col;
  double value = 0.0;
};

class ShootingCost {
 public:
  virtual ~ShootingCost() = default;
  // J at (states, inputs): N + 1 node states, N arc inputs (one trajectory's matrices).
  virtual double Value(const StateMatrix& states, const InputMatrix& inputs) const = 0;
  // d(J/2)/dx_k into gx[0..6) and d(J/2)/du_k into gu[0..2) (k < N), each written whole (not
  // accumulated); a null pointer skips that part. 0 <= k <= N.
  virtual void NodeGradient(const StateMatrix& states, const InputMatrix& inputs, int k, double* gx,
                            double* gu) const = 0;
  // Every entry of the constant Hessian of J / 2 over a horizon of `num_arcs` arcs, fixed
  // variables included (a solver drops those it does not have), in a fixed order.
  virtual std::vector<CostHessianEntry> HessianEntries(int num_arcs) const = 0;
};

// The landing's input cost (docs/method.md, "Generation OCP"):
//   J = sum_{k=1..N-1} [ (thrust_scale delta_t,k)^2 + |rate_scale (u_k - u_{k-1})|^2 ]
// thrust_scale = sqrt(dt w_t), rate_scale = sqrt(dt w_r) (divided by the grid factor on a
// coarse grid).
class InputEffortCost : public ShootingCost {
 public:
  InputEffortCost(double thrust_scale, double rate_scale)
      : thrust_scale_(thrust_scale), rate_scale_(rate_scale) {}
  double Value(const StateMatrix& states, const InputMatrix& inputs) const override;
  void NodeGradient(const StateMatrix& states, const InputMatrix& inputs, int k, double* gx,
                    double* gu) const override;
  std::vector<CostHessianEntry> HessianEntries(int num_arcs) const override;

  double thrust_scale() const { return thrust_scale_; }
  double rate_scale() const { return rate_scale_; }

 private:
  double thrust_scale_, rate_scale_;
};

// The NMPC's error-state cost (docs/method.md, "NMPC tracking"):
//   J = sum_{j=0..N-1} |u_j - ur_j|^2_{Qu} + sum_{j=1..N} |x_j - xr_j|^2_{Q_j}
// with Q_j = Qx for j < N and Q_N = Qxf, over a reference window (xr, ur) that the tracker
// moves every step (SetReference: no allocation once sized).
class TrackingErrorCost : public ShootingCost {
 public:
  TrackingErrorCost(int num_arcs, const std::array<double, kStateSize>& qx,
                    const std::array<double, kStateSize>& qxf,
                    const std::array<double, kInputSize>& qu);
  double Value(const StateMatrix& states, const InputMatrix& inputs) const override;
  void NodeGradient(const StateMatrix& states, const InputMatrix& inputs, int k, double* gx,
                    double* gu) const override;
  std::vector<CostHessianEntry> HessianEntries(int num_arcs) const override;

  // The window: N + 1 reference states and N reference inputs (the sizes of construction).
  void SetReference(const StateMatrix& xr, const InputMatrix& ur);
  const StateMatrix& reference_states() const { return xr_; }
  const InputMatrix& reference_inputs() const { return ur_; }

 private:
  int n_;
  std::array<double, kStateSize> qx_, qxf_;
  std::array<double, kInputSize> qu_;
  StateMatrix xr_;
  InputMatrix ur_;
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_COSTS_H_
