// reference.csv: one row per node, header
//   t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha
// SI units, radians, full double precision; the last row repeats the last input.
#ifndef PERCHLAND_IO_TRAJECTORY_CSV_H_
#define PERCHLAND_IO_TRAJECTORY_CSV_H_

#include <string>

#include "perchland/model/aircraft_params.h"
#include "perchland/model/state.h"
#include "perchland/problem/trajectory.h"

namespace perchland {

// Writes atomically (a temporary file renamed into place). Throws InputError on I/O errors.
// With `aircraft`, three more columns follow: lift, drag [N] and pitching moment [N m] (for
// the figures; readers use the first eleven).
void WriteTrajectoryCsv(const std::string& path, const Trajectory& trajectory, const Wind& wind,
                        const AircraftParams* aircraft = nullptr);

// Reads a reference.csv. Checks the header columns, that every value is finite, that the
// time step is uniform; `tf` (when positive) sets tf_index. Throws InputError naming the
// file, line and column of the problem.
Trajectory ReadTrajectoryCsv(const std::string& path, double tf = -1.0);

}  // namespace perchland

#endif  // PERCHLAND_IO_TRAJECTORY_CSV_H_
