#include "perchland/tracking/arrival_prediction.h"

#include <chrono>

#include "perchland/model/dynamics.h"

namespace perchland {

ArrivalPrediction PredictArrival(const AircraftParams& model, const Scenario& scenario,
                                 const Trajectory& reference, const Trajectory& plan,
                                 int plan_first_step, const NmpcOptions& nmpc, int k,
                                 const State& state, const Wind& wind, int final_step) {
  return PredictArrival(model, wind, model, wind, scenario, reference, plan, plan_first_step, nmpc,
                        k, state, final_step);
}

ArrivalPrediction PredictArrival(const AircraftParams& model, const Wind& wind,
                                 const AircraftParams& plant, const Wind& plant_wind,
                                 const Scenario& scenario, const Trajectory& reference,
                                 const Trajectory& plan, int plan_first_step,
                                 const NmpcOptions& nmpc, int k, const State& state,
                                 int final_step) {
  const auto start = std::chrono::steady_clock::now();
  const Wind steady{wind.us, wind.ws, 0.0, 0.0};
  const Wind plant_steady{plant_wind.us, plant_wind.ws, 0.0, 0.0};
  NmpcTracker shadow(model, scenario, reference, nmpc);
  shadow.SetReference(plan, plan_first_step);
  shadow.SetSteadyWind(steady);
  ArrivalPrediction p;
  p.t = k * scenario.dt;
  State x = state;
  p.states.push_back(x);
  for (int j = k; j < final_step; ++j, ++p.steps) {
    x = Rk4Step<double>(plant, x, shadow.Step(j, x).input, plant_steady, scenario.dt);
    p.states.push_back(x);
  }
  p.at_tf = x;
  p.requirements = CheckRequirements(scenario, x, plant_steady);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return p;
}

}  // namespace perchland
