# Three quadrotors without a load flying the circle in a line abreast formation:
# each vehicle flies the reference plus its formation offset (what the vehicles of a
# ground-to-ground mission do before pick-up and after release).
name: three-quad-formation
description: Three quads, no load, a formation 1.5 m apart on a circle
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0, formation_offset: [0.0, -1.5, 0.0]}
  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0, formation_offset: [0.0, 0.0, 0.0]}
  - {name: quad3, airframe: x500, cable_length: 1.0, yaw: 0.0, formation_offset: [0.0, 1.5, 0.0]}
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
