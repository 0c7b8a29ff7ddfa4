# The paper's circle (paper-circle.yaml) in a 5 m/s wind from the south with gusts, and
# bodies that feel it: a linear drag of 0.15 N s/m on each vehicle and 0.1 N s/m on the
# load (the values of sweeps/load-mass-x-wind.yaml: about rho Cd A v for an X500 and a
# small load at a few m/s, chosen, not measured), so the wind pushes the system with
# 2 N, 0.5 N of it on the load. Gusts: 1 m/s standard deviation, 6 s correlation time
# (the Dryden low-altitude model, MIL-F-8785C, at 13 ft in a 5 m/s wind: sigma_u =
# 0.1 W20 / (0.177 + 0.000823 h)^0.4 = 1 m/s, L_u = 30 m and L_u / V = 6 s), the
# vertical half of that. The controller models no drag:
# its drag observer (disturbance_observer_hz, gcs/control/disturbance.py) learns each
# body's force and the load-mass estimate holds the vertical (docs/reliability.md).
name: paper-circle-wind
description: The paper circle in a 5 m/s wind with gusts, drag on every body
vehicles:
  - {name: quad1, airframe: {profile: x500, drag_coeff: 0.15}, cable_length: 1.0, yaw: 0.0}
  - {name: quad2, airframe: {profile: x500, drag_coeff: 0.15}, cable_length: 1.0, yaw: 0.0}
load: {profile: point-mass-500g, drag_coeff: 0.1}
controller:
  kind: cooperative
  gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0,  # the paper's
          disturbance_observer_hz: 1.0, load_mass_time_constant_s: 1.0}
schedule:
  beta: [0.7853981633974483, 0.7853981633974483]  # rad, pi/4 each
  gamma: 0.0
trajectory:
  kind: circle          # x_ld = c + [A sin(w t), A cos(w t), 0]
  center: [0.0, 0.0, -4.0]
  radius: 2.0           # m, A
  omega: 1.5707963267948966  # rad/s, pi/2
duration_s: 30.0
initial:
  offset: [3.0, -2.0, 2.0]  # m, NED, from x_ld(0)
safety:
  max_tilt_deg: 60.0
  min_tension_n: 0.5
  max_thrust_n: 32.0    # N per vehicle, 4 x 8 N
  geofence: {min: [-20.0, -20.0, -20.0], max: [20.0, 20.0, 0.0]}
simulation:
  physics_rate_hz: 1000.0
  control_rate_hz: 100.0
  seed: 0
  wind_velocity: [5.0, 0.0, 0.0]
  gusts: {std_mps: 1.0, time_constant_s: 6.0}
end: {action: hold}
monitor: {telemetry_timeout_s: 0.5, max_load_error_m: 6.0, saturation_time_s: 1.0}
abort: {action: land}
