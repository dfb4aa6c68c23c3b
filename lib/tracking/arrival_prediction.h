// The arrival a landing is heading for (docs/method.md, "Abort"): the NMPC flown on the model
// from the estimated state to t_f, without gusts, in a shadow loop of its own. The abort
// commands a go-around at the decision point when the predicted arrival misses the net.
#ifndef PERCHLAND_TRACKING_ARRIVAL_PREDICTION_H_
#define PERCHLAND_TRACKING_ARRIVAL_PREDICTION_H_

#include <vector>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"
#include "perchland/tracking/nmpc.h"
#include "perchland/tracking/requirements.h"

namespace perchland {

struct ArrivalPrediction {
  double t = 0.0;                   // predicted from [s] (step k's time)
  State at_tf = State::Zero();      // the predicted state at t_f
  std::vector<State> states;        // the predicted states from step k to t_f (the last: at_tf)
  RequirementsResult requirements;  // the success test of it (in the steady wind)
  int steps = 0;                    // NMPC steps flown
  double seconds = 0.0;             // wall-clock time of the prediction
};

// From step k (time k dt) at `state` to `final_step`: the NMPC of `nmpc` tracking `plan`
// (its node 0 at step plan_first_step) on `model` in the steady wind `wind` (its gust terms
// ignored), each step's input applied to the same model (RK4 over dt). `reference` is a
// landing the tracker can be built on (the run's first reference). Preconditions: those of
// NmpcTracker; k <= final_step.
ArrivalPrediction PredictArrival(const AircraftParams& model, const Scenario& scenario,
                                 const Trajectory& reference, const Trajectory& plan,
                                 int plan_first_step, const NmpcOptions& nmpc, int k,
                                 const State& state, const Wind& wind, int final_step);

// The same with the aircraft apart from the NMPC's model: the NMPC predicts with `model` in
// `wind` as above, and its inputs are applied to `plant` in `plant_wind` (e.g. the aircraft
// as a model monitor estimates it, state_estimator.h); the success test is in `plant_wind`.
ArrivalPrediction PredictArrival(const AircraftParams& model, const Wind& wind,
                                 const AircraftParams& plant, const Wind& plant_wind,
                                 const Scenario& scenario, const Trajectory& reference,
                                 const Trajectory& plan, int plan_first_step,
                                 const NmpcOptions& nmpc, int k, const State& state,
                                 int final_step);

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_ARRIVAL_PREDICTION_H_
