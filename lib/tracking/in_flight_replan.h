// Re-planning in flight (docs/method.md, "Re-planning in flight"): when the closed loop
// re-plans (the wind estimate moved from the plan's wind by more than a threshold, or at
// given times), from where (the state the NMPC predicts at the hand-over, so that the plan
// starts where the aircraft will be when it takes over), and how the plan is handed to the
// NMPC without stalling the control loop (a second thread, or synchronously with the
// hand-over still after the latency budget).
#ifndef PERCHLAND_TRACKING_IN_FLIGHT_REPLAN_H_
#define PERCHLAND_TRACKING_IN_FLIGHT_REPLAN_H_

#include <future>
#include <optional>
#include <string>
#include <vector>

#include "perchland/generation/replan.h"
#include "perchland/generation/result.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

struct InFlightReplanOptions {
  bool enabled = false;
  // Re-plan when the steady-wind estimate is farther than this from the wind the plan
  // flown was made for [m/s].
  double wind_threshold = 0.2;
  // A "wind" re-plan is due only once the estimate has been past wind_threshold at every step
  // of this long [s] (ObserveWind). Why: the estimate's excursions past the threshold on a
  // plant in the wind planned for are short (the sensors' noise and the gusts passing through
  // the filter), and a re-plan made for one plans for its error; a wind the forecast did not
  // have stays. 0 (default): at once, since it also holds back the follow-up re-plans that a
  // tailwind error needs (docs/results.md, 2026-12-25, second part).
  double wind_persistence = 0.0;
  // With a threshold > 0, the vertical steady wind is taken from the estimate (and its change
  // triggers a re-plan) only when it is farther than this from the plan's [m/s]; else a
  // re-plan keeps the plan's. Why: the filter cannot tell a steady vertical wind from the
  // vertical gusts, and re-plans for an updraft that is not there time out; off by default
  // because it also drops what the vertical estimate carries in a horizontal wind error
  // (docs/results.md, "Re-plans for a vertical wind that is not there"). 0 (default): the
  // estimate's vertical wind as it is.
  double vertical_wind_threshold = 0.0;
  // A re-plan plans for the wind estimate moved from the plan's wind by at most this [m/s] in
  // u_s and in w_s (each clamped; a cut of the vector would also shorten the horizontal change
  // for a vertical estimate that is mostly gusts); the next re-plan, due while the estimate is
  // still past wind_threshold from the new plan's wind, goes on from there. Why: a re-plan
  // for a large change (a tailwind of 1 m/s the forecast did not have) is a hard problem warm
  // started from a landing far from it, and times out, where a chain of smaller changes each
  // start near their solution; in the wind-error study it lands more runs than the whole
  // change at once (docs/results.md, "Re-plans in wind steps"). Infinity: the whole change.
  double max_wind_step = 0.5;
  // And when a scale factor of the estimated model (lift, drag, moment: state_estimator.h)
  // is farther than this from the one of the model the plan was made with.
  double model_threshold = 0.05;
  // No "model" re-plan starts before this time [s]: through the pitch-up the scale factors'
  // estimates swing by up to 7 % before they settle (a drag of 1.067, then 0.96, on a plant
  // that is the model), and re-plans for those models landed fewer runs.
  double model_earliest_time = 5.0;
  // And at these times [s] (none by default).
  std::vector<double> times;
  // No re-plan starts before this time [s]: the estimator's wind settles first.
  double earliest_time = 1.0;
  // At least this long between two re-plan starts [s].
  double min_interval = 1.0;
  // No re-plan starts later than t_f minus this [s] (the last part is flown as planned).
  double latest_before_tf = 2.0;
  // The latency budget in steps of dt: a re-plan started at step k plans from the state
  // expected at step k + handover_steps (the NMPC's prediction over its horizon, then the
  // model in the estimated wind flying the plan's inputs) and takes over then.
  int handover_steps = 15;
  // true: the re-plan runs on a second thread while the NMPC keeps its rate; it takes over at
  // the first step after both the budget and its end (real time; the hand-over step then
  // depends on the machine). The simulated loop runs in real time while a re-plan is under
  // way (SimulateLanding). false: it runs at once and takes over after the budget; the
  // run is the same on every machine, and a re-plan longer than the budget is counted late.
  bool threaded = false;
  // The arrival time of the re-plans: within this interval [s from the run's start] when set
  // (a free t_f, generation/arrival_time.h), else the plan's t_f kept.
  std::optional<Interval> arrival_range;
  // The reference's multipliers (its GenerationResult::multipliers): the first re-plan is
  // warm-started from them as well as from the reference (later ones from their predecessor's).
  std::optional<Multipliers> reference_multipliers;
  // The re-plan's settings; by default one thread, at most the latency budget (1.5 s: a
  // re-plan that has not landed by then is dropped and tried again, not handed over late) and,
  // with a free t_f, a re-plan's arrival-time search (ArrivalTimeOptions::ForReplan) from
  // the wind-shifted t_f.
  ReplanOptions replan = DefaultReplanOptions();

  static ReplanOptions DefaultReplanOptions();
  // True when every field is usable; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

// One re-plan of a run.
struct ReplanEvent {
  double t = 0.0;           // started [s]
  double handover_t = 0.0;  // when it took over (or was dropped) [s]
  double seconds = 0.0;     // its wall-clock time
  // Longer than the latency budget, or stopped by its own time limit (max_seconds, which may be
  // shorter) before a verdict.
  bool late = false;
  std::string trigger;  // "wind", "model" or "time"
  Wind wind;            // the steady wind it planned for
  // The scale factors of the model it planned with (lift, drag, moment).
  double lift_scale = 1.0, drag_scale = 1.0, moment_scale = 1.0;
  GenerationStatus status = GenerationStatus::kInvalidInput;
  bool handed_over = false;         // feasible, and the NMPC took it
  bool time_limit_reached = false;  // stopped by its max_seconds, not by a verdict
  double tf = 0.0;                  // its arrival time [s]
  double objective = 0.0;
  std::string reason;  // GenerationResult::reason when it was not handed over
};

// The re-planning of one closed-loop run. Time is in control steps k (t = k dt) from the
// run's start; the plan flown starts at step plan_first_step().
class InFlightReplanner {
 public:
  // `reference`: the plan the run starts with, made for the scenario's steady wind.
  InFlightReplanner(const AircraftParams& model, const Scenario& scenario,
                    const Trajectory& reference, const InFlightReplanOptions& options);
  ~InFlightReplanner();
  InFlightReplanner(const InFlightReplanner&) = delete;
  InFlightReplanner& operator=(const InFlightReplanner&) = delete;

  // Tells the re-planner the wind estimate at step k (every step, before Due; needed only with
  // wind_persistence > 0): how long it has been past wind_threshold from the plan's wind.
  void ObserveWind(int k, const Wind& wind);
  // The trigger of a re-plan due at step k with the wind estimate `wind` and the estimated
  // model `model` ("wind", "model", "time"), or empty: none due, one under way, or past the
  // latest start.
  std::string Due(int k, const Wind& wind, const AircraftParams& model) const;
  // Starts a re-plan at step k from `predicted` (the state expected at step k +
  // handover_steps) flying `input` then, in the steady wind `wind` (its vertical part the
  // plan's unless beyond vertical_wind_threshold), with `model`.
  void Start(int k, const State& predicted, const Input& input, const Wind& wind,
             const AircraftParams& model, const std::string& trigger);
  // True when a re-plan ends at step k (Poll returns its event).
  bool Ready(int k) const;
  // At step k: the event of a re-plan that ends now (handed over or failed), if any. When
  // handed over, plan() is the new plan, from plan_first_step(). `lost`: its result is lost
  // (a fault injected, faults.h): not handed over, the plan kept.
  std::optional<ReplanEvent> Poll(int k, bool lost = false);
  bool Busy() const { return pending_.has_value(); }

  const Trajectory& plan() const { return plan_.trajectory; }
  int plan_first_step() const { return plan_first_step_; }
  // The last step of the landing (t_f / dt from the run's start), moved by free-t_f re-plans.
  int final_step() const { return plan_first_step_ + plan_.trajectory.tf_index; }
  const Wind& plan_wind() const { return plan_wind_; }
  // The steady wind the estimate `estimate` means to a re-plan: its horizontal part, and its
  // vertical part only beyond vertical_wind_threshold from the plan's.
  Wind ReplanWind(const Wind& estimate) const;
  // The steady wind a re-plan started now is made for: ReplanWind(estimate), each part's change
  // from the plan's wind limited to max_wind_step.
  Wind StepWind(const Wind& estimate) const;
  // The model the plan flown was made with.
  const AircraftParams& plan_model() const { return plan_model_; }

 private:
  // True when the estimate `wind` is past wind_threshold from the plan's wind.
  bool WindPast(const Wind& wind) const;

  struct Pending {
    int start_step = 0, handover_step = 0;
    ReplanEvent event;
    Scenario scenario;  // the re-plan's own (ReplanScenario)
    AircraftParams model;
    std::future<GenerationResult> future;
    std::optional<GenerationResult> result;  // synchronous: already here
  };
  AircraftParams plan_model_;
  InFlightReplanOptions options_;
  double dt_;
  Scenario plan_scenario_;  // the scenario of the plan flown (its start at plan_first_step_)
  GenerationResult plan_;
  int plan_first_step_ = 0;
  Wind plan_wind_;
  std::optional<int> last_start_;
  // The first step of the estimate's current stretch past wind_threshold (ObserveWind).
  std::optional<int> wind_past_since_;
  std::vector<double> times_done_;
  std::optional<Pending> pending_;
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_IN_FLIGHT_REPLAN_H_
