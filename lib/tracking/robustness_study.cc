#include "perchland/tracking/robustness_study.h"

#include <sstream>

#include "perchland/tracking/turbulence_study.h"

namespace perchland {

std::string RobustnessPoint::Label() const {
  std::ostringstream os;
  os << factor << "=" << value << " replan=" << (replanning ? "on" : "off");
  return os.str();
}

std::vector<RobustnessPoint> DefaultRobustnessPoints() {
  std::vector<RobustnessPoint> points;
  auto add = [&](const std::string& factor, double value) {
    for (bool replanning : {false, true}) points.push_back({factor, value, replanning});
  };
  for (int i = -4; i <= 4; ++i) add("wind_error", 0.25 * i);
  for (const char* at : {"wind_change_at_5", "wind_change_at_10", "wind_change_at_15"})
    for (double du : {-1.0, -0.5, 0.5}) add(at, du);
  for (const char* c : {"lift", "drag", "moment", "mass", "inertia", "propeller"})
    for (double f : {0.8, 0.9, 1.1, 1.2}) add(c, f);
  for (double f : {0.0, 1.0, 2.0}) add("sensor_noise", f);
  for (double std : {0.25, 0.5, 0.75, 1.0}) add("turbulence", std);
  return points;
}

MonteCarloCase RobustnessCase(const Scenario& scenario, const SimulationOptions& simulation,
                              const RobustnessPoint& p, const Interval& arrival_range) {
  MonteCarloCase c{scenario, simulation};
  Scenario* s = &c.scenario;
  SimulationOptions* o = &c.simulation;
  PlantSpec& plant = s->plant;
  plant.sensors.noise = DefaultSensorNoise();
  ModelMismatch& m = plant.mismatch;
  const std::string& f = p.factor;
  if (f == "wind_error") {
    plant.wind_error_us = p.value;
  } else if (f.rfind("wind_change_at_", 0) == 0) {
    plant.wind_changes.push_back(WindChange{std::stod(f.substr(15)), 0.0, p.value, 0.0});
  } else if (f == "lift") {
    m.lift = p.value;
  } else if (f == "drag") {
    m.drag = p.value;
  } else if (f == "moment") {
    m.moment = p.value;
  } else if (f == "mass") {
    m.mass = p.value;
  } else if (f == "inertia") {
    m.inertia = p.value;
  } else if (f == "propeller") {
    m.propeller = p.value;
  } else if (f == "sensor_noise") {
    plant.sensors.noise = DefaultSensorNoise().Scaled(p.value);
  } else if (f == "turbulence") {
    s->gusts.noise_std = p.value;
  } else {
    throw std::invalid_argument("RobustnessPoint: unknown factor '" + f + "'");
  }
  o->estimate_state = true;
  o->abort.enabled = true;
  o->replanning.enabled = p.replanning;
  o->replanning.arrival_range = arrival_range;
  return c;
}

std::vector<RobustnessPointResult> RunRobustnessStudy(
    const AircraftParams& aircraft, const Scenario& scenario, const Trajectory& reference,
    const std::vector<RobustnessPoint>& points, const Interval& arrival_range,
    MonteCarloOptions options, const std::function<void(int done, int total)>& progress,
    const std::function<void(int, const Scenario&, MonteCarloOptions*)>& configure_point) {
  options.keep_logs = false;
  std::vector<MonteCarloCase> cases;
  for (const RobustnessPoint& p : points)
    cases.push_back(RobustnessCase(scenario, options.simulation, p, arrival_range));
  std::vector<MonteCarloSummary> summaries =
      RunMonteCarloCases(aircraft, reference, cases, options, progress, configure_point);
  std::vector<RobustnessPointResult> results;
  for (size_t i = 0; i < points.size(); ++i) {
    RobustnessPointResult r;
    r.point = points[i];
    r.summary = std::move(summaries[i]);
    const int n = r.summary.runs;
    if (n > 0) {
      WilsonInterval(r.summary.landed, n, 1.96, &r.landed_ci_lo, &r.landed_ci_hi);
      WilsonInterval(r.summary.aborted, n, 1.96, &r.aborted_ci_lo, &r.aborted_ci_hi);
      WilsonInterval(r.summary.missed, n, 1.96, &r.missed_ci_lo, &r.missed_ci_hi);
    }
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace perchland
