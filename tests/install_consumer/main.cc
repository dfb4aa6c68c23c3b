// A planner outside the project: loads the installed data files, trims the aircraft and plans
// the nominal landing through the installed headers and library.
#include <cmath>
#include <cstdio>
#include <string>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/trim.h"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const std::string data = argv[1];
  const perchland::AircraftParams a = perchland::LoadAircraft(data + "/aircraft/aerosonde.yaml");
  const perchland::Scenario s = perchland::LoadScenario(data + "/scenarios/nominal.yaml");
  const perchland::TrimResult t = perchland::ComputeTrim(a, s.airspeed0, perchland::Wind());
  std::printf("trim alpha = %.4f deg, delta_t = %.4f\n", t.alpha * 180 / M_PI, t.delta_t);
  if (!t.success || std::abs(t.delta_t - 0.3335) > 1e-3) return 1;
  perchland::GenerationOptions o;
  o.log_progress = false;
  const perchland::GenerationResult r = perchland::GenerateLanding(a, s, o);
  std::printf("%s\n", r.BriefReport().c_str());
  // The paper's nominal landing as docs/results.md reports it (J = 908.61).
  return r.status == perchland::GenerationStatus::kConverged &&
                 std::abs(r.objective - 908.61) < 0.01
             ? 0
             : 1;
}
