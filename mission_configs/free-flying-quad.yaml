# One quadrotor without a load, the free-flying controller tracking a circle:
# the smallest mission, for the ground-station and bridge tests.
name: free-flying-quad
description: One quad, no load, free-flying controller on a circle
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}  # cable unused without a load
load: null
controller:
  kind: free-flying-quad
  gains: {k_x: 2.0, k_v: 2.5, k_Q: 25.0}
trajectory:
  kind: circle
  center: [0.0, 0.0, -3.0]
  radius: 1.5
  omega: 0.5
duration_s: 20.0
initial:
  offset: [0.5, -0.5, 0.5]
safety:
  max_tilt_deg: 45.0
  max_thrust_n: 32.0
  geofence: {min: [-20.0, -20.0, -20.0], max: [20.0, 20.0, 0.0]}
simulation: {physics_rate_hz: 1000.0, control_rate_hz: 100.0, seed: 0}
