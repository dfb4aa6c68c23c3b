// The one factory from a scenario to the multiple-shooting problem (transcription.h): the
// landing OCP from the scenario's trimmed start or from any state and input (a re-plan in
// flight), and the NMPC's short-horizon tracking OCP. Every solver of perchland solves what
// these build; the problem data (Scenario, AircraftParams) stay apart from it.
#ifndef PERCHLAND_OCP_OCP_FACTORY_H_
#define PERCHLAND_OCP_OCP_FACTORY_H_

#include <memory>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/model/trim.h"
#include "perchland/ocp/costs.h"
#include "perchland/ocp/transcription.h"
#include "perchland/problem/scenario.h"

namespace perchland {

// The scenario's start: trimmed level flight (`trim`, at the scenario's airspeed and steady
// wind) placed at (x0, z0).
LandingStart TrimmedStart(const Scenario& scenario, const TrimResult& trim);

// The landing OCP of docs/method.md, "Generation OCP", from `start`: the scenario's grid (or
// one `factor` times coarser, t_f kept on a node), its steady wind, the InputEffortCost of its
// weights, the phase constraint sets before, at and after t_f (node 1 and start.held's nodes
// widened to hold the states the aircraft passes through there: LandingNodeBounds), the input
// box. Preconditions: a scenario that passes ValidateScenario, factor >= 1 (start.held is used
// on the scenario's grid only, factor 1).
ShootingTranscription BuildLandingOcp(const AircraftParams& aircraft, const Scenario& scenario,
                                      const LandingStart& start, int factor = 1);

// The NMPC's OCP of docs/method.md, "NMPC tracking": nmpc.horizon arcs of the scenario's dt in
// its steady wind, X_MPC (AoA, pitch, pitch rate) with the line-of-sight corridors at nodes
// 1..N, U on every input (u_0 free: the input to apply now), and the TrackingErrorCost of
// Qx, terminal_factor Qx and Qu. `cost` is the problem's cost, for the tracker to move the
// reference window; x0 is left zero (the measured state is the solver's x_0).
// Precondition: nmpc.horizon >= 1.
struct TrackingOcp {
  ShootingTranscription ocp;
  std::shared_ptr<TrackingErrorCost> cost;
  // The problem's defect and node constraints (ocp shares them), for SetSteadyWind and
  // SetAircraft.
  std::shared_ptr<ShootingDefect> defect;
  std::shared_ptr<StateConstraints> node_constraints;

  // Moves the steady wind the problem predicts with (its gust terms ignored): the defect,
  // the air-data rows and the corridors of every node at once.
  void SetSteadyWind(const Wind& wind) const;
  // Moves the model the defect predicts with (an estimated one: its scale factors).
  void SetAircraft(const AircraftParams& aircraft) const;
};
TrackingOcp BuildTrackingOcp(const AircraftParams& aircraft, const Scenario& scenario);

}  // namespace perchland

#endif  // PERCHLAND_OCP_OCP_FACTORY_H_
