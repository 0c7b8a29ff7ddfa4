# PX4's Iris, the vehicle of its none_iris SITL airframe (10016_none_iris) and of Gazebo
# Classic's iris.sdf (PX4-SITL_gazebo-classic, models/iris): 1.5 kg, inertia 0.029125 /
# 0.029125 / 0.055225 kg m^2, four 10-inch rotors of motorConstant 5.84e-6 N s^2 at
# 1100 rad/s, 7.07 N each, spin-up 12.5 ms and down 25 ms, moment constant 0.06 m. Its
# rotors are not on a square (Gazebo: x +-0.13, y +-0.20..0.22 m; PX4's CA_ROTOR*:
# x +-0.15, y 0.19..0.25 m); this profile's symmetric X puts them at the mean distance
# from the centre, 0.26 m, which gives roll and pitch the same lever (Iris: 0.21 and
# 0.15 m). PX4's default rate gains.
description: PX4 Iris (none_iris SITL, Gazebo Classic iris.sdf), 1.5 kg, 4 x 7.07 N
mass: 1.5
inertia: [0.029125, 0.029125, 0.055225]
arm_length: 0.26
rotor_radius: 0.128
motor:
  thrust_max_n: 7.07
  thrust_min_n: 0.0
  time_constant_s: 0.025
  yaw_moment_coeff_m: 0.06
thrust_model:
  thr_mdl_fac: 0.0
drag_coeff: 0.0
rate_loop: {}
# Closed-loop body-rate response of PX4's default rate loop on it as a first-order lag (s):
# the integral of (1 - w/w_sp) after a step, on the emulated PX4 loop.
rate_response_time_constant_s: 0.06
