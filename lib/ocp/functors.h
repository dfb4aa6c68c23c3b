// Autodiff functors of the multiple-shooting transcription (docs/method.md): the dynamics
// (ShootingDefect) and the constraints of a node (StateConstraints, with the line-of-sight
// corridors of X_MPC) and of an arc's input (InputConstraints). Each one is a templated function
// of its parameter blocks, usable as a Ceres AutoDiffCostFunction, by the feasibility
// restoration's penalty residuals, by the interior point's first- and second-order evaluations
// and by the NMPC's SQP.
#ifndef PERCHLAND_OCP_FUNCTORS_H_
#define PERCHLAND_OCP_FUNCTORS_H_

#include <cmath>
#include <string>
#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/dynamics.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// Shooting defect of one arc: c = x_{k+1} - F(x_k, u_k), F one RK4 step of length dt in a
// known steady wind. 6 residuals; blocks x_k (6), u_k (2), x_{k+1} (6).
class ShootingDefect {
 public:
  ShootingDefect(const AircraftParams& aircraft, const Wind& wind, double dt)
      : aircraft_(aircraft), wind_(wind), dt_(dt) {}

  // F(x_k, u_k): the state the arc reaches.
  template <typename T>
  StateT<T> Propagate(const T* xk, const T* uk) const {
    const Eigen::Map<const StateT<T>> x(xk);
    const Eigen::Map<const InputT<T>> u(uk);
    return Rk4Step<T>(aircraft_, x, u, wind_, dt_);
  }

  template <typename T>
  bool operator()(const T* xk, const T* uk, const T* xk1, T* c) const {
    const StateT<T> next = Propagate(xk, uk);
    for (int i = 0; i < kStateSize; ++i) c[i] = xk1[i] - next[i];
    return true;
  }

  double dt() const { return dt_; }
  const Wind& wind() const { return wind_; }
  // The NMPC predicts with the estimated steady wind and model (TrackingOcp::SetSteadyWind,
  // SetAircraft).
  void set_wind(const Wind& wind) { wind_ = wind; }
  const AircraftParams& aircraft() const { return aircraft_; }
  void set_aircraft(const AircraftParams& aircraft) { aircraft_ = aircraft; }

 private:
  AircraftParams aircraft_;
  Wind wind_;
  double dt_;
};

// Thrust cost sqrt(dt w) delta_t (1 residual; block u_k).
struct ThrustCost {
  explicit ThrustCost(double scale) : scale(scale) {}
  template <typename T>
  bool operator()(const T* u, T* r) const {
    r[0] = scale * u[kDeltaT];
    return true;
  }
  double scale;  // sqrt(dt * thrust_weight)
};

// Input-rate cost sqrt(dt w) (u_k - u_{k-1}) (2 residuals; blocks u_{k-1}, u_k).
struct InputRateCost {
  explicit InputRateCost(double scale) : scale(scale) {}
  template <typename T>
  bool operator()(const T* u_prev, const T* u, T* r) const {
    r[0] = scale * (u[0] - u_prev[0]);
    r[1] = scale * (u[1] - u_prev[1]);
    return true;
  }
  double scale;  // sqrt(dt * input_rate_weight)
};

// A quantity of a node state that a bound can act on.
enum class Quantity { kX, kZ, kU, kW, kAirspeed, kAlpha, kTheta, kOmegaY, kDeltaE, kDeltaT };
const char* QuantityName(Quantity q);

// One side of one interval: g = value - bound <= 0 (upper) or bound - value <= 0 (lower).
struct Bound {
  Quantity quantity;
  bool upper;
  double value;
  std::string Describe() const;  // e.g. "alpha >= 1.5708"
};

// The finite sides of a constraint set, in a fixed order.
std::vector<Bound> BoundsOf(const StateConstraintSet& set);
std::vector<Bound> InputBoundsOf(const Interval& delta_e, const Interval& delta_t);

// g = v - bound (upper) or bound - v (lower): <= 0 when v satisfies the bound.
template <typename T>
T BoundResidual(const Bound& b, const T& v) {
  return b.upper ? v - b.value : T(b.value) - v;
}

// The state index of a quantity that is a state component (kX ... kOmegaY), -1 for the air
// data (airspeed, AoA) and the inputs.
int StateIndexOf(Quantity q);

// True for the quantities that need the air data of the state (airspeed and AoA).
inline bool NeedsAirData(Quantity q) { return q == Quantity::kAirspeed || q == Quantity::kAlpha; }

// a + shift where the value of a is below threshold, else a. The lane types of the solvers
// (internal/pack4.h: four values in one) overload it with a lane-by-lane choice.
template <typename T>
T AddBelow(const T& a, double threshold, double shift) {
  return a < threshold ? a + shift : a;
}

// min(a, 0): a where its value is negative (with its derivatives), zero elsewhere. The lane
// types overload it lane by lane, as AddBelow.
template <typename T>
T MinWithZero(const T& a) {
  return a < 0.0 ? a : T(0.0);
}

// AoA with the branch cut moved: atan2 jumps at +-180 deg; a trajectory pushed past the perch
// band (alpha > 180 deg) must see a large positive AoA, not a large negative one, or the
// bound pulls it the wrong way. Moving the cut to -90 deg keeps alpha continuous over every
// AoA a landing can reach (the bounds span [-10, 110] deg).
template <typename T>
T ContinuousAlpha(const AirData<T>& air) {
  return AddBelow(air.alpha, -M_PI / 2, 2 * M_PI);
}

// A quantity of a state, `air` being its air data (read for airspeed and AoA only).
template <typename T>
T QuantityOf(Quantity q, const T* x, const AirData<T>& air) {
  switch (q) {
    case Quantity::kX:
      return x[kX];
    case Quantity::kZ:
      return x[kZ];
    case Quantity::kU:
      return x[kU];
    case Quantity::kW:
      return x[kW];
    case Quantity::kTheta:
      return x[kTheta];
    case Quantity::kOmegaY:
      return x[kOmegaY];
    case Quantity::kAirspeed:
      return air.Va;
    default:
      return ContinuousAlpha(air);
  }
}

// The two line-of-sight corridors of X_MPC (docs/method.md, "NMPC tracking"), three rows g <= 0:
//   z_floor + z_slope x - z   (x < 0; z_floor - z once x >= 0)
//   z - z_ceiling
//   Va - (va_max + va_slope x) (x < 0; Va - va_max once x >= 0)
// Each is piecewise in x; the branch is the one of the current x (docs/method.md, "Choices where
// the paper is silent"), written as min(x, 0) so that the lane types evaluate it too.
class LineOfSightCorridor {
 public:
  static constexpr int kRows = 3;
  LineOfSightCorridor(const NmpcSpec& spec, const Wind& wind) : s_(spec), wind_(wind) {}

  template <typename T>
  bool operator()(const T* x, T* g) const {
    const Eigen::Map<const StateT<T>> state(x);
    const AirData<T> air = ComputeAirData<T>(state, wind_);
    const T before_net = MinWithZero(x[kX]);  // x before the net, 0 past it
    const T floor = T(s_.corridor_z_floor) + s_.corridor_z_slope * before_net;
    const T va_max = T(s_.corridor_va_max) + s_.corridor_va_slope * before_net;
    g[0] = floor - x[kZ];
    g[1] = x[kZ] - s_.corridor_z_ceiling;
    g[2] = air.Va - va_max;
    return true;
  }
  int Size() const { return kRows; }
  static const char* RowName(int row);  // "z >= corridor floor", ...
  void set_wind(const Wind& wind) { wind_ = wind; }

 private:
  NmpcSpec s_;
  Wind wind_;
};

// The inequalities g(x_k) <= 0 of one node: bounds on state quantities (one phase column of
// docs/method.md, "Generation OCP", or the AoA/pitch limits of X_MPC), then, optionally, the
// line-of-sight corridor rows of X_MPC. Block x_k (6); Size() outputs.
class StateConstraints {
 public:
  // How row i depends on the state: a bound on one state component is linear, its gradient
  // sign e_state (sign +1 upper, -1 lower); an airspeed, AoA or corridor row (state = -1) is
  // curved: row curved_index of EvaluateCurvedRows.
  struct RowGradient {
    int state;
    double sign;
    int curved_index;
  };

  StateConstraints(std::vector<Bound> bounds, const Wind& wind);
  StateConstraints(std::vector<Bound> bounds, const Wind& wind,
                   const LineOfSightCorridor& corridor);

  template <typename T>
  bool operator()(const T* x, T* g) const {
    // The air data once per node, not once per airspeed or AoA row.
    AirData<T> air{T(0.0), T(0.0), T(0.0), T(0.0)};
    if (needs_air_data_) air = ComputeAirData<T>(Eigen::Map<const StateT<T>>(x), wind_);
    for (size_t i = 0; i < bounds_.size(); ++i) {
      const Bound& b = bounds_[i];
      g[i] = BoundResidual(b, QuantityOf(b.quantity, x, air));
    }
    if (has_corridor_) corridor_(x, g + bounds_.size());
    return true;
  }

  // The rows by their curvature: the solvers differentiate only the curved rows (the air-data
  // rows, 2 of the 12 rows of a landing's node, and the corridor's) and use the state rows'
  // constant gradients.
  const std::vector<RowGradient>& row_gradients() const { return row_gradients_; }
  const std::vector<int>& curved_rows() const { return curved_rows_; }  // curved_index -> row
  // g of the curved rows only, g[i] for row curved_rows()[i]; the same numbers as operator()'s
  // rows.
  template <typename T>
  void EvaluateCurvedRows(const T* x, T* g) const {
    const AirData<T> air = ComputeAirData<T>(Eigen::Map<const StateT<T>>(x), wind_);
    for (size_t i = 0; i < num_air_data_rows_; ++i) {
      const Bound& b = bounds_[curved_rows_[i]];
      g[i] = BoundResidual(b, QuantityOf(b.quantity, x, air));
    }
    if (has_corridor_) corridor_(x, g + num_air_data_rows_);
  }

  int Size() const { return static_cast<int>(bounds_.size()) + (has_corridor_ ? 3 : 0); }
  // The bound rows (rows 0 .. bounds().size() - 1); the corridor rows follow them.
  const std::vector<Bound>& bounds() const { return bounds_; }
  bool has_corridor() const { return has_corridor_; }
  std::string DescribeRow(int row) const;  // "alpha >= 1.5708", "corridor: z <= ceiling"
  const Wind& wind() const { return wind_; }
  void set_wind(const Wind& wind) {
    wind_ = wind;
    corridor_.set_wind(wind);
  }

 private:
  std::vector<Bound> bounds_;
  Wind wind_;
  bool needs_air_data_ = false;
  bool has_corridor_ = false;
  LineOfSightCorridor corridor_{NmpcSpec(), Wind()};
  std::vector<RowGradient> row_gradients_;
  std::vector<int> curved_rows_;
  size_t num_air_data_rows_ = 0;
};

// Input inequalities g(u_k) <= 0 (the box U). Block u_k (2). Every row is linear in one
// input: its gradient is sign e_input.
class InputConstraints {
 public:
  struct RowGradient {
    int input;
    double sign;
  };

  explicit InputConstraints(std::vector<Bound> bounds);

  template <typename T>
  bool operator()(const T* u, T* g) const {
    for (size_t i = 0; i < bounds_.size(); ++i) {
      const Bound& b = bounds_[i];
      g[i] = BoundResidual(b, b.quantity == Quantity::kDeltaE ? u[kDeltaE] : u[kDeltaT]);
    }
    return true;
  }

  int Size() const { return static_cast<int>(bounds_.size()); }
  const std::vector<Bound>& bounds() const { return bounds_; }
  const std::vector<RowGradient>& row_gradients() const { return row_gradients_; }

 private:
  std::vector<Bound> bounds_;
  std::vector<RowGradient> row_gradients_;
};

}  // namespace perchland

#endif  // PERCHLAND_OCP_FUNCTORS_H_
