// A planner outside the project: loads the installed data files and trims the aircraft.
#include <cmath>
#include <cstdio>
#include <string>

#include "perchland/io/yaml_loader.h"
#include "perchland/model/trim.h"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string data = argv[1];
  const perchland::AircraftParams a = perchland::LoadAircraft(data + "/aircraft/aerosonde.yaml");
  const perchland::Scenario s = perchland::LoadScenario(data + "/scenarios/nominal.yaml");
  const perchland::TrimResult t = perchland::ComputeTrim(a, s.airspeed0, perchland::Wind());
  std::printf("trim alpha = %.4f deg, delta_t = %.4f\n", t.alpha * 180 / M_PI, t.delta_t);
  return t.success && std::abs(t.delta_t - 0.3335) < 1e-3 ? 0 : 1;
}
