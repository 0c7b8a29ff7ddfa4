# The free-flying-quad circle for PX4 SITL's default vehicle (SIH quadx), from the ground:
#   PX4_SIM_MODEL=sihsim_quadx bin/px4 -i 0 -d etc    (in PX4's build folder)
#   cooplift fly mission_configs/px4-sitl-quad.yaml --connect udpin://0.0.0.0:14540
# Against the embedded bridge it flies SIH's physics as the profile states them.
name: px4-sitl-quad
description: PX4 SITL's SIH quadx from the ground, free-flying controller on a circle
vehicles:
  - {name: quad1, airframe: px4-sih-quadx, cable_length: 1.0, yaw: 0.0}
load: null
controller:
  kind: free-flying-quad
  gains: {k_x: 2.0, k_v: 2.5, k_Q: 25.0, disturbance_observer_hz: 1.0}  # SIH's drag: the drag observer
  # EKF2 on SIH's noisy IMU reports velocity errors of 12-18 cm/s where its position is
  # off by 7-9 cm: below 1 / 0.3 s the velocity is taken from the position (docs/px4.md)
  velocity_from_position_s: 0.3
trajectory:
  kind: circle
  center: [0.0, 0.0, -3.0]
  radius: 1.5
  omega: 0.5
duration_s: 20.0
initial:
  offset: [0.0, 0.0, 0.0]
  ground_start: true
safety:
  max_tilt_deg: 45.0
  max_thrust_n: 20.0
  geofence: {min: [-20.0, -20.0, -20.0], max: [20.0, 20.0, 0.0]}
simulation: {physics_rate_hz: 1000.0, control_rate_hz: 100.0, seed: 0}
