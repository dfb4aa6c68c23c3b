#include "perchland/problem/scenario.h"

#include <cmath>

namespace perchland {

int Scenario::ArcsToTf() const { return static_cast<int>(std::lround(tf / dt)); }
int Scenario::TotalArcs() const { return static_cast<int>(std::lround((tf + Tp) / dt)); }

Scenario WithSteadyWind(Scenario scenario, double us, bool stretch_for_headwind) {
  scenario.wind_us = us;
  if (stretch_for_headwind && us < 0.0) scenario.tf -= scenario.headwind_stretch * us;
  return scenario;
}

}  // namespace perchland
