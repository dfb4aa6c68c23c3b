# Aerosonde UAV, longitudinal model (docs/method.md; Beard & McLain 2012, App. E.2).
name: aerosonde
mass: -13.5            # kg
Jy: 1.135             # kg m^2, pitch inertia
S: 0.55               # m^2, wing area
b: 2.8956             # m, span
c: 0.18994            # m, mean aerodynamic chord
rho: 1.2682           # kg/m^3, air density
g: 9.81               # m/s^2
e: 0.9                # -, Oswald efficiency
S_prop: 0.2027        # m^2, propeller disc area
C_prop: 1.0           # -, propeller coefficient
k_motor: 80           # m/s per unit throttle
M_blend: 50           # 1/rad, blend rate Mt of sigma(alpha)
alpha0_blend: 0.4712  # rad, blend cut-off AoA a0
CD_p: 0.0437          # -, parasitic drag
CL_0: 0.28            # -
CL_alpha: 3.45        # 1/rad
CL_q: 0               # -, per non-dimensional pitch rate c q / (2 Va)
CL_delta_e: -0.36     # 1/rad
CD_q: 0               # -
CD_delta_e: 0         # 1/rad
Cm_0: -0.02338        # -
Cm_alpha: -0.38       # 1/rad
Cm_q: -3.6            # -, per non-dimensional pitch rate
Cm_delta_e: -0.5      # 1/rad
