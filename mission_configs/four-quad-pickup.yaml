# Ground to ground with four vehicles and a 1 kg load: 1.5 m cables at beta = 0.6 rad,
# 90 deg apart, so that the rotors keep clear at the pick-up points (1.2 m apart);
# the tension split of four cables is the constrained one (schedule.min_tension_share).
# Carried once around a 1.5 m circle at 0.6 m/s, set down 2.5 m from its start.
name: four-quad-pickup
description: Four quads pick a 1 kg load up, carry it around a circle, set it down
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.5, yaw: 0.0}
  - {name: quad2, airframe: x500, cable_length: 1.5, yaw: 0.0}
  - {name: quad3, airframe: x500, cable_length: 1.5, yaw: 0.0}
  - {name: quad4, airframe: x500, cable_length: 1.5, yaw: 0.0}
load: point-mass-1kg
controller:
  kind: cooperative
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}
schedule:
  beta: [0.6, 0.6, 0.6, 0.6]  # rad
  azimuth: [0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469]  # 90 deg apart
trajectory:
  kind: circle
  center: [0.0, 0.0, -3.0]
  radius: 1.5
  omega: 0.4
duration_s: 15.707963267948966  # one lap
ground_to_ground:
  target: [2.5, 0.0]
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
