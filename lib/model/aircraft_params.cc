#include "perchland/model/aircraft_params.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace perchland {

std::vector<std::string> ValidateAircraft(const AircraftParams& a) {
  std::vector<std::string> problems;
  auto positive = [&](const char* key, double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << key << ": " << what << " must be positive (got " << v << ")";
      problems.push_back(os.str());
    }
  };
  positive("mass", a.mass, "mass");
  positive("Jy", a.Jy, "pitch inertia");
  positive("S", a.S, "wing area");
  positive("b", a.b, "span");
  positive("c", a.c, "chord");
  positive("rho", a.rho, "air density");
  positive("g", a.g, "gravity");
  positive("e", a.e, "Oswald efficiency");
  positive("S_prop", a.S_prop, "propeller area");
  positive("k_motor", a.k_motor, "motor constant");
  positive("M_blend", a.M_blend, "blend rate");
  positive("lift_scale", a.lift_scale, "lift scale factor");
  positive("drag_scale", a.drag_scale, "drag scale factor");
  positive("moment_scale", a.moment_scale, "moment scale factor");
  return problems;
}

double ScaleChange(const AircraftParams& a, const AircraftParams& b) {
  return std::max({std::abs(a.lift_scale - b.lift_scale), std::abs(a.drag_scale - b.drag_scale),
                   std::abs(a.moment_scale - b.moment_scale)});
}

}  // namespace perchland
