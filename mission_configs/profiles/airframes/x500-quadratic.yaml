# The X500-class airframe with a quadratic thrust curve (PX4 THR_MDL_FAC = 1).
description: X500-class quad-X, 1.5 kg, 4 x 8 N rotors, quadratic thrust model
mass: 1.5
inertia: [0.017, 0.017, 0.030]
arm_length: 0.25
rotor_radius: 0.127           # m, 10-inch propellers
motor:
  thrust_max_n: 8.0
  time_constant_s: 0.025
  yaw_moment_coeff_m: 0.016
thrust_model:
  thr_mdl_fac: 1.0
rate_loop: {MC_ROLLRATE_P: 0.2, MC_PITCHRATE_P: 0.2}
rate_response_time_constant_s: 0.03
