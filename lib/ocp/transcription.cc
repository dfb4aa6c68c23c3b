#include "perchland/ocp/transcription.h"

#include <glog/logging.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "perchland/internal/pack4.h"

namespace perchland {

namespace {

// The error style of docs/architecture.md: a precondition broken by the caller's data.
void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void ShootingTranscription::Finalize() {
  Require(num_arcs > 0,
          "ShootingTranscription::num_arcs: must be positive, got " + std::to_string(num_arcs));
  Require(dt > 0.0, "ShootingTranscription::dt: must be positive");
  Require(
      tf_index >= 1 && tf_index <= num_arcs,
      "ShootingTranscription::tf_index: must be in 1..num_arcs, got " + std::to_string(tf_index));
  Require(defect != nullptr, "ShootingTranscription::defect: not set");
  Require(cost != nullptr, "ShootingTranscription::cost: not set");
  Require(static_cast<int>(node_constraints.size()) == num_arcs + 1,
          "ShootingTranscription::node_constraints: one entry per node 0..N needed, got " +
              std::to_string(node_constraints.size()) + " for N = " + std::to_string(num_arcs));
  Require(input_constraints || num_arcs == FirstFreeInput(),
          "ShootingTranscription::input_constraints: not set");
  for (int k = 1; k <= num_arcs; ++k)
    Require(!node_constraints[k] || node_constraints[k]->Size() <= kMaxNodeRows,
            "ShootingTranscription::node_constraints: node " + std::to_string(k) + " has " +
                std::to_string(node_constraints[k] ? node_constraints[k]->Size() : 0) +
                " rows, more than kMaxNodeRows");
  node_offsets_.assign(num_arcs + 2, 0);
  int row = 0;
  for (int k = 1; k <= num_arcs; ++k) {
    node_offsets_[k] = row;
    row += node_constraints[k] ? node_constraints[k]->Size() : 0;
  }
  node_offsets_[num_arcs + 1] = row;  // first input row
}

void ShootingTranscription::NotFinalized() const {
  std::ostringstream os;
  os << "ShootingTranscription::Finalize() not called after the last change ("
     << node_offsets_.size() << " node offsets for " << num_arcs << " arcs)";
  throw std::logic_error(os.str());
}

int ShootingTranscription::NumInequalities() const { return InputRowOffset(num_arcs); }

std::string ShootingTranscription::DescribeInequality(int row) const {
  CheckFinalized();
  std::ostringstream os;
  if (row < node_offsets_[num_arcs + 1]) {
    int k = 1;
    while (k < num_arcs && node_offsets_[k + 1] <= row) ++k;
    os << "node " << k << " (t = " << k * dt
       << " s): " << node_constraints[k]->DescribeRow(row - node_offsets_[k]);
  } else {
    const int per_arc = input_constraints->Size();
    const int local = row - node_offsets_[num_arcs + 1];
    const int k = FirstFreeInput() + local / per_arc;
    os << "arc " << k << " (t = " << k * dt
       << " s): " << input_constraints->bounds()[local % per_arc].Describe();
  }
  return os.str();
}

Eigen::VectorXd ShootingTranscription::Defects(const Trajectory& t) const {
  Eigen::VectorXd c;
  Defects(t, &c);
  return c;
}

void ShootingTranscription::Defects(const Trajectory& t, Eigen::VectorXd* c) const {
  c->resize(kStateSize * num_arcs);
  DefectsOfArcs(t, 0, num_arcs, c->data());
}

namespace {

// Entry j of rows rows[0..4) of m as the four lanes of a Pack4.
template <typename Matrix>
internal::Pack4 ColumnLanes(const Matrix& m, const int (&rows)[4], int j) {
  return internal::Pack4(m(rows[0], j), m(rows[1], j), m(rows[2], j), m(rows[3], j));
}

}  // namespace

void ShootingTranscription::DefectsOfArcs(const Trajectory& t, int begin, int end,
                                          double* c) const {
  // Four arcs per pass of the model, one per lane of a Pack4 (a last, partial group repeats
  // its last arc). A lane's value depends only on its own arc, so the defects are the same
  // however [0, N) is split into calls.
  using internal::Pack4;
  for (int g = begin; g < end; g += 4) {
    int arc[4];
    for (int l = 0; l < 4; ++l) arc[l] = std::min(g + l, end - 1);
    Pack4 x[kStateSize], u[kInputSize];
    for (int j = 0; j < kStateSize; ++j) x[j] = ColumnLanes(t.states, arc, j);
    for (int j = 0; j < kInputSize; ++j) u[j] = ColumnLanes(t.inputs, arc, j);
    const StateT<Pack4> next = defect->Propagate(x, u);
    double lanes[kStateSize][4];
    for (int i = 0; i < kStateSize; ++i) next[i].Store(lanes[i]);
    for (int l = 0; l < 4; ++l) {
      const int k = g + l;
      if (k >= end) break;
      // c = x_{k+1} - F(x_k, u_k), as ShootingDefect::operator().
      for (int i = 0; i < kStateSize; ++i) c[kStateSize * k + i] = t.states(k + 1, i) - lanes[i][l];
    }
  }
}

Eigen::VectorXd ShootingTranscription::Inequalities(const Trajectory& t) const {
  Eigen::VectorXd g;
  Inequalities(t, &g);
  return g;
}

void ShootingTranscription::Inequalities(const Trajectory& t, Eigen::VectorXd* g) const {
  g->resize(NumInequalities());
  InequalitiesOfStages(t, 0, num_arcs, g->data());
}

void ShootingTranscription::InequalitiesOfStages(const Trajectory& t, int begin, int end,
                                                 double* g) const {
  // Four nodes per pass where consecutive nodes share their constraints, one per lane (a
  // shorter run repeats its last node); each node's values are its own lane's.
  using internal::Pack4;
  for (int k = begin + 1; k <= end;) {
    const auto& fn = node_constraints[k];
    const int run = NodeRun(k, end, 4);
    if (!fn || fn->Size() == 0) {
      k += run;
      continue;
    }
    DCHECK_LE(fn->Size(), kMaxNodeRows);  // Finalize checked it
    int node[4];
    for (int l = 0; l < 4; ++l) node[l] = k + std::min(l, run - 1);
    Pack4 x[kStateSize], out[kMaxNodeRows];
    for (int j = 0; j < kStateSize; ++j) x[j] = ColumnLanes(t.states, node, j);
    (*fn)(x, out);
    double lanes[4];
    for (int i = 0; i < fn->Size(); ++i) {
      out[i].Store(lanes);
      for (int l = 0; l < run; ++l) g[NodeRowOffset(node[l]) + i] = lanes[l];
    }
    k += run;
  }
  // Stage k's input rows are arc k + 1's; a free u_0's rows go with the first stage.
  const int first = begin == 0 ? FirstFreeInput() : begin + 1;
  for (int k = first; k <= std::min(end, num_arcs - 1); ++k) {
    (*input_constraints)(t.inputs.row(k).data(), g + InputRowOffset(k));
  }
}

Trajectory ShootingTranscription::EmptyTrajectory() const {
  Trajectory t;
  t.dt = dt;
  t.tf_index = tf_index;
  t.states = StateMatrix::Zero(num_arcs + 1, kStateSize);
  t.inputs = InputMatrix::Zero(num_arcs, kInputSize);
  t.states.row(0) = x0.transpose();
  t.inputs.row(0) = u0.transpose();
  return t;
}

Trajectory ShootingTranscription::Simulate(const InputMatrix& inputs) const {
  Trajectory t = EmptyTrajectory();
  t.inputs = inputs;
  if (fixed_initial_input) t.inputs.row(0) = u0.transpose();
  for (int k = 0; k < num_arcs; ++k) {
    t.states.row(k + 1) =
        defect->Propagate(t.states.row(k).data(), t.inputs.row(k).data()).transpose();
  }
  return t;
}

const char* QuantityName(Quantity q) {
  switch (q) {
    case Quantity::kX:
      return "x";
    case Quantity::kZ:
      return "z";
    case Quantity::kU:
      return "u";
    case Quantity::kW:
      return "w";
    case Quantity::kAirspeed:
      return "Va";
    case Quantity::kAlpha:
      return "alpha";
    case Quantity::kTheta:
      return "theta";
    case Quantity::kOmegaY:
      return "omega_y";
    case Quantity::kDeltaE:
      return "delta_e";
    case Quantity::kDeltaT:
      return "delta_t";
  }
  return "?";
}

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

StateConstraints::StateConstraints(std::vector<Bound> bounds, const Wind& wind)
    : bounds_(std::move(bounds)), wind_(wind) {
  for (size_t i = 0; i < bounds_.size(); ++i) {
    const Bound& b = bounds_[i];
    Require(NeedsAirData(b.quantity) || StateIndexOf(b.quantity) >= 0,
            "StateConstraints: a state constraint on an input: " + b.Describe());
    needs_air_data_ = needs_air_data_ || NeedsAirData(b.quantity);
    const bool air = NeedsAirData(b.quantity);
    row_gradients_.push_back({StateIndexOf(b.quantity), b.upper ? 1.0 : -1.0,
                              air ? static_cast<int>(curved_rows_.size()) : -1});
    if (air) curved_rows_.push_back(static_cast<int>(i));
  }
  num_air_data_rows_ = curved_rows_.size();
}

StateConstraints::StateConstraints(std::vector<Bound> bounds, const Wind& wind,
                                   const LineOfSightCorridor& corridor)
    : StateConstraints(std::move(bounds), wind) {
  has_corridor_ = true;
  corridor_ = corridor;
  for (int r = 0; r < corridor.Size(); ++r) {
    row_gradients_.push_back({-1, 0.0, static_cast<int>(curved_rows_.size())});
    curved_rows_.push_back(static_cast<int>(bounds_.size()) + r);
  }
}

std::string StateConstraints::DescribeRow(int row) const {
  const int nb = static_cast<int>(bounds_.size());
  if (row < nb) return bounds_[row].Describe();
  return std::string("corridor: ") + LineOfSightCorridor::RowName(row - nb);
}

const char* LineOfSightCorridor::RowName(int row) {
  switch (row) {
    case 0:
      return "z >= floor";
    case 1:
      return "z <= ceiling";
    default:
      return "Va <= va_max";
  }
}

InputConstraints::InputConstraints(std::vector<Bound> bounds) : bounds_(std::move(bounds)) {
  for (const Bound& b : bounds_) {
    Require(b.quantity == Quantity::kDeltaE || b.quantity == Quantity::kDeltaT,
            "InputConstraints: an input constraint on a state: " + b.Describe());
    row_gradients_.push_back(
        {b.quantity == Quantity::kDeltaE ? kDeltaE : kDeltaT, b.upper ? 1.0 : -1.0});
  }
}

std::string Bound::Describe() const {
  std::ostringstream os;
  os << QuantityName(quantity) << (upper ? " <= " : " >= ") << value;
  return os.str();
}

namespace {
void AddSides(Quantity q, const Interval& iv, std::vector<Bound>* out) {
  if (iv.lo > -kInf) out->push_back({q, false, iv.lo});
  if (iv.hi < kInf) out->push_back({q, true, iv.hi});
}
}  // namespace

std::vector<Bound> BoundsOf(const StateConstraintSet& s) {
  std::vector<Bound> b;
  AddSides(Quantity::kX, s.x, &b);
  AddSides(Quantity::kZ, s.z, &b);
  AddSides(Quantity::kU, s.u, &b);
  AddSides(Quantity::kW, s.w, &b);
  AddSides(Quantity::kAirspeed, s.airspeed, &b);
  AddSides(Quantity::kAlpha, s.alpha, &b);
  AddSides(Quantity::kTheta, s.theta, &b);
  AddSides(Quantity::kOmegaY, s.omega_y, &b);
  return b;
}

std::vector<Bound> InputBoundsOf(const Interval& delta_e, const Interval& delta_t) {
  std::vector<Bound> b;
  AddSides(Quantity::kDeltaE, delta_e, &b);
  AddSides(Quantity::kDeltaT, delta_t, &b);
  return b;
}

}  // namespace perchland
