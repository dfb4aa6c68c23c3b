# Nominal deep-stall + perch landing (docs/method.md). SI units; angles in degrees
# where the key ends in _deg. Intervals are [lo, hi]; null leaves a side open.
name: nominal
start:
  x: -280          # m, inertial x (north, towards the net)
  z: -200          # m, inertial z (down): 200 m altitude
  airspeed: 25     # m/s, trimmed level flight Va_r
net:
  x: 0             # m, plane of the net
  z: [-4.7, -1.7]  # m, opening (3 m tall)
timing:
  tf: 24           # s, time at the net
  Tp: 0.5          # s, prediction horizon past t_f
  dt: 0.1          # s, shooting / sampling step
  headwind_stretch: 10  # s per m/s of headwind added to t_f (docs/method.md)
wind:
  us: 0            # m/s, steady inertial x wind (positive: tailwind)
  ws: 0            # m/s, steady inertial z wind (positive: down)
inputs:
  delta_e_deg: [-40, 40]  # deg, elevator
  delta_t: [0, 1]         # -, throttle PWM
generation:
  thrust_weight: 1000      # on delta_t^2, times dt
  input_rate_weight: 4000  # on |u_k - u_{k-1}|^2, times dt
  before_tf:               # X_g1, t0 < t < t_f
    x: [null, 0]           # m
    z: [null, -2.0]        # m (= -1.7 - 0.3)
    u: [-40, 40]           # m/s
    w: [-40, 40]           # m/s
    alpha_deg: [-10, 110]
    theta_deg: [0, 150]
    omega_y: [-1.46, 1.46] # rad/s
  at_tf:                   # X_f, t = t_f
    x: [0, 1.0e-4]
    z: [-4.2, -2.2]
    airspeed: [null, 7]    # m/s (the paper's table value)
    alpha_deg: [.nan, 110]
    theta_deg: [0, 90]
    omega_y: [-1.46, 1.46]
  after_tf:                # X_g2, t_f < t <= t_f + T_p
    x: [0, null]
    z: [-4.2, -2.2]
    airspeed: [null, 7]
    alpha_deg: [90, 110]
    theta_deg: [0, 90]
    omega_y: [-1.46, 1.46]
  initial_guess_end:       # last node of the linear initial guess (docs/method.md)
    x: 0
    z: -3.2
    airspeed: 7
    alpha_deg: 110
    theta_deg: 90
    omega_y: 0
nmpc:
  horizon: 5               # N' arcs of dt
  Qx: [200, 200, 10, 10, 1, 1]
  terminal_factor: 10      # Qxf = 10 Qx
  Qu: [20, 20]
  alpha_deg: [-10, 110]
  theta_deg: [-50, 180]
  omega_y: [-1.5707963267948966, 1.5707963267948966]  # rad/s, +-pi/2
  position_corridor:       # z >= z_floor + z_slope x (x < 0), z >= z_floor (x >= 0), z <= z_ceiling
    z_floor: -4.7
    z_slope: 0.9812
    z_ceiling: -1.7
  airspeed_corridor:       # Va <= va_max + va_slope x (x < 0), Va <= va_max (x >= 0)
    va_max: 7.5
    va_slope: -0.55
gusts:                     # bounded Dryden, low-altitude light turbulence (docs/method.md)
  sigma_u: 1.06            # m/s
  sigma_w: 0.7             # m/s
  L_u: 200                 # m
  L_w: 50                  # m
  airspeed: 25             # m/s, V of the filters
  noise_std: 0.5           # driving white noise standard deviation
  clip: 0.2                # m/s, |gust| bound
success:                   # requirements at t_f (docs/method.md)
  airspeed_fraction: 0.3   # Va(t_f) <= 0.3 Va_r
  z: [-4.7, -1.7]          # m
