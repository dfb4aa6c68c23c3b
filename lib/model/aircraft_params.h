// Aircraft parameters of the longitudinal model (docs/method.md, "Model", Beard & McLain App. E.2).
#ifndef PERCHLAND_MODEL_AIRCRAFT_PARAMS_H_
#define PERCHLAND_MODEL_AIRCRAFT_PARAMS_H_

#include <string>
#include <vector>

namespace perchland {

// Every number the longitudinal model needs. SI units, angles in radians.
struct AircraftParams {
  std::string name = "aerosonde";
  double mass = 13.5;            // m [kg]
  double Jy = 1.135;             // pitch inertia [kg m^2]
  double S = 0.55;               // wing area [m^2]
  double b = 2.8956;             // span [m]
  double c = 0.18994;            // mean chord [m]
  double rho = 1.2682;           // air density [kg/m^3]
  double g = 9.81;               // gravity [m/s^2]
  double e = 0.9;                // Oswald efficiency [-]
  double S_prop = 0.2027;        // propeller disc area [m^2]
  double C_prop = 1.0;           // propeller coefficient [-]
  double k_motor = 80.0;         // motor constant [m/s per unit throttle]
  double M_blend = 50.0;         // blend rate Mt of sigma(alpha) [1/rad]
  double alpha0_blend = 0.4712;  // cut-off AoA a0 of the blend [rad]
  double CD_p = 0.0437;
  double CL_0 = 0.28;
  double CL_alpha = 3.45;
  double CL_q = 0.0;
  double CL_delta_e = -0.36;
  double CD_q = 0.0;
  double CD_delta_e = 0.0;
  double Cm_0 = -0.02338;
  double Cm_alpha = -0.38;
  double Cm_q = -3.6;
  double Cm_delta_e = -0.5;
  // Scale factors of the lift, drag and pitching-moment coefficients as a whole (1: as
  // identified). The model is flown at 1; a plant apart from the model (problem/plant.h,
  // PlantAircraft) scales them.
  double lift_scale = 1.0;
  double drag_scale = 1.0;
  double moment_scale = 1.0;

  // Aspect ratio b^2 / S.
  double AspectRatio() const { return b * b / S; }
};

// Physical sanity of aircraft parameters: positive mass, areas, inertia, ... Returns one
// message per problem, naming the YAML key (empty when fine).
std::vector<std::string> ValidateAircraft(const AircraftParams& aircraft);

// The largest difference between the lift, drag and moment scale factors of a and b.
double ScaleChange(const AircraftParams& a, const AircraftParams& b);

}  // namespace perchland

#endif  // PERCHLAND_MODEL_AIRCRAFT_PARAMS_H_
