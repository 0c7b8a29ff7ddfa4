# the mission as this run flew it (cooplift)
name: free-flying-quad
description: One quad, no load, free-flying controller on a circle
vehicles:
- name: quad1
  airframe:
    description: X500-class quad-X, 1.5 kg, 4 x 8 N rotors
    mass: 1.5
    inertia:
    - 0.017
    - 0.017
    - 0.03
    arm_length: 0.25
    rotor_radius: 0.127
    motor:
      thrust_max_n: 8.0
      thrust_min_n: 0.0
      time_constant_s: 0.025
      yaw_moment_coeff_m: 0.016
    thrust_model:
      thr_mdl_fac: 0.0
    drag_coeff: 0.0
    rate_loop:
      MC_ROLLRATE_P: 0.2
      MC_ROLLRATE_I: null
      MC_ROLLRATE_D: null
      MC_ROLLRATE_FF: null
      MC_ROLLRATE_K: null
      MC_PITCHRATE_P: 0.2
      MC_PITCHRATE_I: null
      MC_PITCHRATE_D: null
      MC_PITCHRATE_FF: null
      MC_PITCHRATE_K: null
      MC_YAWRATE_P: null
      MC_YAWRATE_I: null
      MC_YAWRATE_D: null
      MC_YAWRATE_FF: null
      MC_YAWRATE_K: null
      MC_RR_INT_LIM: null
      MC_PR_INT_LIM: null
      MC_YR_INT_LIM: null
      IMU_DGYRO_CUTOFF: null
    rate_response_time_constant_s: 0.03
    imu:
      gyro_noise_std_rad_s:
      - 0.0
      - 0.0
      - 0.0
      gyro_cutoff_hz: 40.0
    estimate_error:
      position_std_m:
      - 0.0
      - 0.0
      - 0.0
      position_tau_s: 2.0
      velocity_std_mps:
      - 0.0
      - 0.0
      - 0.0
      velocity_tau_s: 2.0
      attitude_std_deg:
      - 0.0
      - 0.0
      - 0.0
      attitude_tau_s: 2.0
  cable_length: 1.0
  yaw: 0.0
  formation_offset:
  - 0.0
  - 0.0
  - 0.0
load: null
controller:
  kind: free-flying-quad
  gains:
    k_x: 2.0
    k_v: 2.5
    k_q: 16.0
    k_w: 8.0
    k_Q: 25.0
    k_yaw: 2.0
    inner_weight: 10.0
    disturbance_observer_hz: 0.0
    k_i: 0.0
    integral_limit_mps2: 2.0
    integral_zone_m: 0.5
    load_mass_time_constant_s: 0.0
    min_tension_command_n: null
  load_mass_estimate: null
  prediction_horizon_s: null
  latency_compensation: response-model
  r_star_derivative: analytic
  cable_direction_derivative: analytic
  filter_time_constant_s: 0.02
  inner_loop_law: cascade
  setpoint_mode: rates
schedule: null
trajectory:
  kind: circle
  center:
  - 0.0
  - 0.0
  - -3.0
  radius: 1.5
  omega: 0.5
duration_s: 3.0
initial:
  offset:
  - 0.5
  - -0.5
  - 0.5
  ground_start: false
safety:
  max_tilt_deg: 45.0
  min_tension_n: 0.5
  max_thrust_n: 32.0
  geofence:
    min:
    - -20.0
    - -20.0
    - -20.0
    max:
    - 20.0
    - 20.0
    - 0.0
  separation_margin_m: 0.1
simulation:
  physics_rate_hz: 1000.0
  control_rate_hz: 100.0
  seed: 0
  gravity: 9.80665
  wind_velocity:
  - 0.0
  - 0.0
  - 0.0
  gusts:
    std_mps: 0.0
    time_constant_s: 2.0
    vertical_ratio: 0.5
connections:
  vehicles: []
  load_tracker: null
  own_sysid: 255
  own_compid: 190
end:
  action: hold
monitor:
  telemetry_timeout_s: 0.5
  max_load_error_m: 5.0
  saturation_time_s: 1.0
abort:
  action: land
bridge:
  mocap_rate_hz: 100.0
  mocap_noise_m: 0.0
  mocap_latency_s: 0.0
  sysid_start: 1
  signing_key_file: null
  heartbeat_timeout_s: 1.0
faults:
  vehicles: null
  per_vehicle: null
  load_tracker: null
ground_to_ground: null
