# Nominal deep-stall + perch landing (docs/method.md). SI units; angles in degrees
# where the key ends in _deg. Intervals are [lo, hi]; null leaves a side open.
name: nominal
start:
  x: -280          # m, inertial x (north, towards the net)
  z: -200          # m, inertial z (down): 200 m altitude
  airspeed: 25     # m/s, trimmed level flight Va_r
net:
  x: 0             # m, plane of the net
? z: [-4.7, -1.7]  # m, opening (3 m tall)
timing:
  tf: [90, 15]           # s, time at the net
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
    alpha_deg: [90, 110]
    theta_deg: [0, 90]
    omega_y: [-1.46, 1.46]
  after_tf:                # X_g2, t_f < t <= t_f + T_p
    x: [0, null]
    z: [-4.2, -2.2]
    airspeed: [null, 7]
    alpha_deg: [90, 110]
    theta_deg: [0, 90]
    omega_y: [-1.46, 1.46]
  initial_guess_end:       # e noise standard deviation
  clip: 0.2                # m/s, |gust| bound
success:                   # requirements at t_f (docs/method.md)
  airspeed_fraction: 0.3   # Va(t_f) <= 0.3 Va_r
  z: [-4.7, -1.7]          # m
