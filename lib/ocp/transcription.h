// Direct multiple shooting of an OCP on a uniform grid: the one problem description that the
// interior point (interior_point.h) and the NMPC's SQP solve, and that ocp_factory.h builds for
// the landing, the re-plan and the NMPC from a scenario (docs/method.md, "Generation OCP",
// "NMPC tracking"):
//   min  J(x_0..x_N, u_0..u_{N-1})               (the cost slot: costs.h)
//   s.t. x_{k+1} - F(x_k, u_k) = 0            k = 0..N-1  (ShootingDefect)
//        g_node,k(x_k) <= 0                    k = 1..N    (StateConstraints, per node)
//        g_input(u_k) <= 0                     the free inputs (InputConstraints)
//        x_0 fixed; u_0 fixed (fixed_initial_input, the landing) or free (the NMPC).
// It knows nothing about landings: the factory fills it, the solvers read it.
#ifndef PERCHLAND_OCP_TRANSCRIPTION_H_
#define PERCHLAND_OCP_TRANSCRIPTION_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "perchland/ocp/costs.h"
#include "perchland/ocp/functors.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// Plain problem data: fill the fields, then call Finalize() once before use. The const
// methods below only read, so a finalized transcription may be shared between threads (the
// two solve paths of GenerateLanding do).
struct ShootingTranscription {
  int num_arcs = 0;
  double dt = 0.1;
  int tf_index = 0;  // node reported as t_f
  std::shared_ptr<const ShootingDefect> defect;
  std::shared_ptr<const ShootingCost> cost;
  // node_constraints[k] for k = 1..N (entry 0 unused: x_0 is fixed); null: none at node k.
  std::vector<std::shared_ptr<const StateConstraints>> node_constraints;
  // The rows of every free input: arcs FirstFreeInput()..N-1.
  std::shared_ptr<const InputConstraints> input_constraints;
  State x0 = State::Zero();
  Input u0 = Input::Zero();
  // u_0 = u0 is fixed (the landing and the re-plan start from a flown input); false: u_0 is a
  // decision (the NMPC decides the input it applies now).
  bool fixed_initial_input = true;
  int FirstFreeInput() const { return fixed_initial_input ? 1 : 0; }

  // Checks the fields against each other (sizes, shared pieces present, at most kMaxNodeRows
  // rows a node) and computes the row offsets of g; throws std::invalid_argument naming the
  // field otherwise. Must be called again after a field changes; the methods throw
  // std::logic_error when it was not called for the current num_arcs.
  void Finalize();

  // Rows of the stacked inequality vector g: node constraints of nodes 1..N in order,
  // then input constraints of arcs FirstFreeInput()..N-1.
  int NumInequalities() const;
  int NodeRowOffset(int k) const {  // first row of node k
    CheckFinalized();
    return node_offsets_[k];
  }
  int InputRowOffset(int k) const {  // first row of arc k
    CheckFinalized();
    const int per_arc = input_constraints ? input_constraints->Size() : 0;
    return node_offsets_[num_arcs + 1] + (k - FirstFreeInput()) * per_arc;
  }
  std::string DescribeInequality(int row) const;  // "node 240 (t = 24 s): alpha >= 1.5708"

  // J of the header comment (the cost slot's value).
  double Objective(const Trajectory& t) const { return cost->Value(t.states, t.inputs); }
  // Stacked defects, 6 N (arc-major). The second form writes into *c, reusing its storage
  // (the solvers' line searches call it at every trial point).
  Eigen::VectorXd Defects(const Trajectory& t) const;
  void Defects(const Trajectory& t, Eigen::VectorXd* c) const;
  // Stacked inequalities g (<= 0 is feasible); the second form as above.
  // (The node rows in lanes: a node with corridor rows is not supported here.)
  Eigen::VectorXd Inequalities(const Trajectory& t) const;
  void Inequalities(const Trajectory& t, Eigen::VectorXd* g) const;
  // The residuals of the arcs k in [begin, end) into c (sized 6 N), and the inequalities of
  // the nodes k + 1 and input rows of the arcs k + 1 for k in [begin, end) into g (sized
  // NumInequalities()): disjoint chunks of [0, N) fill the vectors independently (the solvers
  // split them over threads).
  void DefectsOfArcs(const Trajectory& t, int begin, int end, double* c) const;
  void InequalitiesOfStages(const Trajectory& t, int begin, int end, double* g) const;

  // The most rows one node's constraints may have: the lane evaluations hold a node's rows in
  // fixed-size arrays (InequalitiesOfStages here, the interior point's Jacobians).
  static constexpr int kMaxNodeRows = 32;

  // The number of nodes k, k + 1, ... (at most max_run, none past last) whose constraints are
  // node k's (the same StateConstraints): the solvers evaluate such a run in one pass, one
  // node per lane.
  int NodeRun(int k, int last, int max_run) const {
    int run = 1;
    while (run < max_run && k + run <= last && node_constraints[k + run] == node_constraints[k])
      ++run;
    return run;
  }

  // Builds the piecewise-constant-input trajectory of `inputs` by integrating from x0
  // (single shooting), keeping u_0 = u0 when it is fixed.
  Trajectory Simulate(const InputMatrix& inputs) const;

  // A trajectory of the right shape (states/inputs zero except x_0, u_0).
  Trajectory EmptyTrajectory() const;

 private:
  std::vector<int> node_offsets_;  // first row of node k; [N + 1]: first input row
  // Inline: the solvers ask for row offsets in their inner loops.
  void CheckFinalized() const {
    if (static_cast<int>(node_offsets_.size()) != num_arcs + 2) NotFinalized();
  }
  [[noreturn]] void NotFinalized() const;
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_TRANSCRIPTION_H_
