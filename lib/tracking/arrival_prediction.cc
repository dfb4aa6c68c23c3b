#include "perchland/tracking/arrival_prediction.h"

#include <chrono>

#include "perchland/model/dynamics.h"

namespace perchland {

ArrivalPrediction PredictArrival(const AircraftParams& model, const Scenario& scenario,
                                 const Trajectory& reference, const Trajectory& plan,
                                 int plan_first_step, const NmpcOptions& nmpc, int k,
                                 const State& state, const Wind& wind, int final_step) {
  const auto start = std::chrono::steady_clock::now();
  const Wind steady{wind.us, wind.ws, 0.0, 0.0};
  NmpcTracker shadow(model, scenario, reference, nmpc);
  shadow.SetReference(plan, plan_first_step);
  shadow.SetSteadyWind(steady);
  ArrivalPrediction p;
  State x = state;
  for (int j = k; j < final_step; ++j, ++p.steps)
    x = Rk4Step<double>(model, x, shadow.Step(j, x).input, steady, scenario.dt);
  p.at_tf = x;
  p.requirements = CheckRequirements(scenario, x, steady);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return p;
}

}  // namespace perchland
