# Ground to ground with the paper's two vehicles and 0.5 kg load: the load rests on
# the ground with the vehicles standing beside it on slack cables; they take off,
# take its weight in, lift it, carry it once around a 2 m circle at 1 m/s, set it
# down 3 m from where it started, let go and land beside it (docs/controller.md,
# "Ground to ground"). Masses, cables and the carry's gains as paper-circle.yaml.
name: paper-ground-to-ground
description: Two quads pick the paper's load up, carry it around a circle, set it down
vehicles:
  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}
  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0}
load: point-mass-500g
controller:
  kind: cooperative
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}
schedule:
  beta: [0.7853981633974483, 0.7853981633974483]  # rad, pi/4 each
  gamma: 0.0
trajectory:
  kind: circle          # x_ld = c + [A sin(w t), A cos(w t), 0]
  center: [0.0, 0.0, -2.0]
  radius: 2.0
  omega: 0.5            # rad/s: 1 m/s along the circle
duration_s: 12.566370614359172  # one lap, 4 pi s
ground_to_ground:
  target: [3.0, 0.0]    # set down here (x, y NED, m); it starts below (0, 2)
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
