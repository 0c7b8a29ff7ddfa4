# One quadrotor carrying the 0.5 kg load on a 1 m cable around a slow circle,
# with the cooperative controller reduced to n = 1 (the cable follows the
# required tension direction; there is no flat-output angle to choose).
name: single-quad-slung-load
description: One quad with a slung load on a slow circle, full controller
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}
load: point-mass-500g
controller:
  kind: single-slung-load
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}  # docs/reproduction.md
trajectory:
  kind: circle
  center: [0.0, 0.0, -4.0]
  radius: 1.5
  omega: 0.5            # rad/s
duration_s: 20.0
initial:
  offset: [0.5, -0.5, 0.5]
safety:
  max_tilt_deg: 60.0
  min_tension_n: 0.5
  max_thrust_n: 32.0
  geofence: {min: [-20.0, -20.0, -20.0], max: [20.0, 20.0, 0.0]}
simulation: {physics_rate_hz: 1000.0, control_rate_hz: 100.0, seed: 0}
