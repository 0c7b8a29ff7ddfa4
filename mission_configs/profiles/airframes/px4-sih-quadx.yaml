# PX4 SITL's default vehicle: the SIH simulator's quad-X (airframe 10040_sihsim_quadx),
# with SIH's default physics (PX4 v1.16 src/modules/simulation/simulator_sih/sih_params.c):
# SIH_MASS 1.0 kg, SIH_IXX = SIH_IYY 0.025, SIH_IZZ 0.030 kg m^2, SIH_T_MAX 5 N per rotor,
# SIH_L_ROLL = SIH_L_PITCH 0.2 m (the roll and pitch lever of each rotor), SIH_Q_MAX
# 0.1 N m at full thrust, SIH_T_TAU 0.05 s, SIH_KDV 1.0 N s/m. SIH's thrust and torque are
# linear in the command (no THR_MDL_FAC); PX4's rate gains are its defaults.
# Not modelled here: SIH_KDW (0.025 N m s/rad angular damping).
description: PX4 SIH quadx (SITL default), 1.0 kg, 4 x 5 N rotors, 1 N s/m drag
mass: 1.0
inertia: [0.025, 0.025, 0.030]
arm_length: 0.2828427       # m: rotors at (+-0.2, +-0.2), SIH_L_ROLL = SIH_L_PITCH = 0.2
rotor_radius: 0.1             # m (SIH models no propeller; chosen for a 0.4 m frame)
motor:
  thrust_max_n: 5.0         # SIH_T_MAX
  thrust_min_n: 0.0
  time_constant_s: 0.05     # SIH_T_TAU
  yaw_moment_coeff_m: 0.02  # SIH_Q_MAX / SIH_T_MAX
thrust_model:
  thr_mdl_fac: 0.0
drag_coeff: 1.0             # SIH_KDV
rate_loop: {}               # PX4's defaults
rate_response_time_constant_s: 0.068  # identified on the emulated loop (tests/mission/test_profiles.py)
# SIH's gyro noise while the rotors turn (sih.cpp: 0.14, 0.07, 0.03 rad/s per 4 ms sample),
# for the embedded bridge's emulated gyro: real SIH's rate loop and EKF see it (docs/px4.md)
imu: {gyro_noise_std_rad_s: [0.14, 0.07, 0.03], gyro_cutoff_hz: 40.0}
# EKF2's errors on that IMU, identified with the real firmware in the loop on this
# profile's physics (fly px4-sitl-quad.yaml --px4 --px4-imu sih against the simulator's
# truth, docs/px4.md): the estimate the embedded bridge reports
estimate_error:
  position_std_m: [0.071, 0.093, 0.054]
  position_tau_s: 1.9
  velocity_std_mps: [0.124, 0.182, 0.070]
  velocity_tau_s: 1.6
  attitude_std_deg: [0.99, 0.45, 5.4]
  attitude_tau_s: 2.4
