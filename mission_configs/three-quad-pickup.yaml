# Ground to ground with three vehicles: the 0.5 kg load picked up from the ground,
# carried once around a 1.5 m circle at 0.75 m/s, set down 2 m from its start; the
# cables at beta = 0.6 rad, 120 deg apart (eq. 22), as three-quad-circle.yaml.
name: three-quad-pickup
description: Three quads pick a load up, carry it around a circle, set it down
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}
  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0}
  - {name: quad3, airframe: x500, cable_length: 1.0, yaw: 0.0}
load: point-mass-500g
controller:
  kind: cooperative
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}
schedule:
  beta: [0.6, 0.6, 0.6]  # rad
  azimuth: [0.0, 2.0943951023931953, 4.1887902047863905]  # rad, 120 deg apart
trajectory:
  kind: circle
  center: [0.0, 0.0, -2.5]
  radius: 1.5
  omega: 0.5
duration_s: 12.566370614359172  # one lap
ground_to_ground:
  target: [-2.0, 0.0]
safety:
  max_tilt_deg: 45.0
  min_tension_n: 0.5
  max_thrust_n: 32.0
  geofence: {min: [-10.0, -10.0, -8.0], max: [10.0, 10.0, 0.0]}
simulation:
  physics_rate_hz: 1000.0
  control_rate_hz: 100.0
  seed: 0
end: {action: land}
monitor: {telemetry_timeout_s: 0.5, max_load_error_m: 2.0, saturation_time_s: 1.0}
abort: {action: land}
