# The paper's Fig. 5 trajectory: the circle of paper-circle.yaml with a
# sinusoidal altitude, flown by the free-flying baseline on each vehicle
# (paper Fig. 5). The amplitude and rate of the altitude wave are not in
# the paper and are chosen here. Start offset [3, -2, 2] m as in Section 4.
name: paper-helix-free-flying
description: Free-flying baseline on the sinusoidal-altitude circle (paper Fig. 5)
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}
  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0}
load: point-mass-500g
controller:
  kind: free-flying  # load weight feed-forward only (paper Fig. 5)
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}  # docs/reproduction.md
schedule:
  beta: [0.7853981633974483, 0.7853981633974483]  # rad, pi/4 each
  gamma: 0.0
trajectory:
  kind: helix           # x_ld = c + [A sin(w t), A cos(w t), h sin(w_z t)]
  center: [0.0, 0.0, -4.0]
  radius: 2.0           # m, A
  omega: 1.5707963267948966  # rad/s, pi/2
  altitude_amplitude: 0.5    # m, h (the paper does not give it)
  altitude_omega: 1.5707963267948966  # rad/s, w_z
duration_s: 30.0
initial:
  offset: [3.0, -2.0, 2.0]  # m, NED, from x_ld(0)
safety:
  max_tilt_deg: 60.0
  min_tension_n: 0.5
  max_thrust_n: 32.0    # N per vehicle, 4 x 8 N
  geofence: {min: [-20.0, -20.0, -20.0], max: [20.0, 20.0, 0.0]}
  # not checked: the paper's baseline has point-mass vehicles; the cables pull them
  # inward to 0.50 m apart within 1.6 s, where two real x500 frames would touch
  separation_margin_m: null
simulation:
  physics_rate_hz: 1000.0
  control_rate_hz: 100.0
  seed: 0
  wind_velocity: [0.0, 0.0, 0.0]
end: {action: hold}
monitor: {telemetry_timeout_s: 0.5, max_load_error_m: 6.0, saturation_time_s: 1.0}
abort: {action: land}
