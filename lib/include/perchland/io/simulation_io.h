// Files of the tracking studies: run_NNN.csv (one row per control step) and the
// Monte Carlo summary.json.
#ifndef PERCHLAND_IO_SIMULATION_IO_H_
#define PERCHLAND_IO_SIMULATION_IO_H_

#include <string>

#include "perchland/scenario.h"
#include "perchland/simulation.h"

namespace perchland {

// Header: t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha, then the reference
// (x_ref ... delta_t_ref), gust_u, gust_w, solve_ms, status. Written atomically.
void WriteSimulationCsv(const std::string& path, const SimulationLog& log);

std::string MonteCarloSummaryJson(const MonteCarloSummary& summary, const Scenario& scenario,
                                  const std::string& reference_source);

// Checks that a reference read from a file fits the scenario: its dt, its length (at least
// t_f + T_p), its start at (x0, z0). Throws InputError naming the file and the mismatch.
void CheckReferenceFitsScenario(const std::string& path, const Trajectory& reference,
                                const Scenario& scenario);

}  // namespace perchland

#endif  // PERCHLAND_IO_SIMULATION_IO_H_
