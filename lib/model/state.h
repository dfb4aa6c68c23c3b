// State and input layout (docs/method.md, "Model") and the wind seen by the aircraft.
#ifndef PERCHLAND_MODEL_STATE_H_
#define PERCHLAND_MODEL_STATE_H_

#include <Eigen/Core>

namespace perchland {

// x = [x, z, u, w, theta, omega_y]: inertial position (z down), body-frame ground
// velocity, pitch, pitch rate.
enum StateIndex { kX = 0, kZ = 1, kU = 2, kW = 3, kTheta = 4, kOmegaY = 5 };
// u = [delta_e, delta_t]: elevator [rad], throttle [0, 1].
enum InputIndex { kDeltaE = 0, kDeltaT = 1 };

constexpr int kStateSize = 6;
constexpr int kInputSize = 2;

template <typename T>
using StateT = Eigen::Matrix<T, kStateSize, 1>;
template <typename T>
using InputT = Eigen::Matrix<T, kInputSize, 1>;
using State = StateT<double>;
using Input = InputT<double>;

// Steady wind (us, ws) in the inertial frame (us > 0: tailwind, blowing towards the net)
// plus gusts (ug, wg) in the body frame (docs/method.md, "Model").
struct Wind {
  double us = 0.0;
  double ws = 0.0;
  double ug = 0.0;
  double wg = 0.0;
};

}  // namespace perchland

#endif  // PERCHLAND_MODEL_STATE_H_
