// The success test of a landing at t_f (docs/method.md, "Success at t_f"):
//   Va(t_f) <= c1 Va_r,   z(t_f) in the net opening,   |x(t_f)| <= xdot(t_f) dt.
#ifndef PERCHLAND_REQUIREMENTS_H_
#define PERCHLAND_REQUIREMENTS_H_

#include <string>

#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"

namespace perchland {

struct RequirementsResult {
  bool met = false;
  bool airspeed_ok = false, height_ok = false, position_ok = false;
  double x = 0.0, z = 0.0, airspeed = 0.0, xdot = 0.0;
  std::string failed;  // which requirement(s) failed, empty when met
};

// `wind` is the air the aircraft flies in at t_f (steady wind plus the gust then).
RequirementsResult CheckRequirements(const Scenario& scenario, const State& at_tf,
                                     const Wind& wind);

}  // namespace perchland

#endif  // PERCHLAND_REQUIREMENTS_H_
