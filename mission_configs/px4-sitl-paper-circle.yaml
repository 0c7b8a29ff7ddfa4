# The paper's circle (A = 2 m at w = pi/2 rad/s: 3.1 m/s, paper-circle.yaml) with its
# 0.5 kg load, carried by two PX4 Irises from the ground, for PX4 SITL in the loop:
#   cooplift fly mission_configs/px4-sitl-paper-circle.yaml --px4 --px4-build DIR
# (docs/px4.md; two none_iris instances, the vehicle this profile states). PX4 boots on
# the ground, so the load does too: the vehicles take off beside it, take its weight in,
# lift it, fly two laps, set it down 3 m away, let go and land (docs/ground-to-ground.md).
# Against the embedded bridge (no --px4) it flies the same physics with the emulated PX4.
name: px4-sitl-paper-circle
description: Two PX4 Irises carry the paper's load around the paper's circle, ground to ground
vehicles:
  - {name: quad1, airframe: iris, cable_length: 1.0, yaw: 0.0}
  - {name: quad2, airframe: iris, cable_length: 1.0, yaw: 0.0}
load: point-mass-500g
controller:
  kind: cooperative
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}  # the paper's
schedule:
  beta: [0.7853981633974483, 0.7853981633974483]  # rad, pi/4 each
  gamma: 0.0
trajectory:
  kind: circle          # x_ld = c + [A sin(w t), A cos(w t), 0]
  center: [0.0, 0.0, -2.5]
  radius: 2.0           # m, A
  omega: 1.5707963267948966  # rad/s, pi/2
duration_s: 8.0         # two laps
ground_to_ground:
  target: [3.0, 0.0]    # set down here (x, y NED, m); it starts below (0, 2)
safety:
  max_tilt_deg: 45.0
  min_tension_n: 0.5
  max_thrust_n: 28.28   # N per vehicle, 4 x 7.07 N
  geofence: {min: [-10.0, -10.0, -8.0], max: [10.0, 10.0, 0.0]}
simulation:
  physics_rate_hz: 1000.0
  control_rate_hz: 100.0
  seed: 0
end: {action: land}
monitor: {telemetry_timeout_s: 0.5, max_load_error_m: 2.0, saturation_time_s: 1.0}
abort: {action: land}
