# Holybro X500-class quad-X, sized as in ../shared/reference/paper-notes.md
# (m_Q = 1.5 kg, 4 x 8 N). Values the paper does not give are chosen here.
description: X500-class quad-X, 1.5 kg, 4 x 8 N rotors
mass: 1.5                     # kg
inertia: [0.017, 0.017, 0.030]  # kg m^2, body FRD diagonal (PX4 gz x500 scaled to 1.5 kg)
arm_length: 0.25              # m, centre to rotor (500 mm diagonal)
rotor_radius: 0.127           # m, 10-inch propellers
motor:
  thrust_max_n: 8.0           # N per rotor
  thrust_min_n: 0.0
  time_constant_s: 0.025      # s, rotor spin-up lag (gz x500: 12.5 ms up, 25 ms down)
  yaw_moment_coeff_m: 0.016   # m, rotor drag torque per newton of thrust
thrust_model:
  thr_mdl_fac: 0.0            # PX4 THR_MDL_FAC: 0 = thrust linear in the command
drag_coeff: 0.0               # N s/m
rate_loop:                    # PX4 names; unset ones keep PX4's defaults
  MC_ROLLRATE_P: 0.2          # PX4 default 0.15, raised as usual for a light airframe
  MC_PITCHRATE_P: 0.2
# Closed-loop body-rate response of this rate loop as a first-order lag (s):
# the integral of (1 - w/w_sp) after a step, measured on the emulated PX4 loop.
rate_response_time_constant_s: 0.03
