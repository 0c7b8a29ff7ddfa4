# The paper circle (30 s) with a load heavier or lighter than the controller believes
# (it keeps the nominal 0.5 kg in its model) in a steady wind blowing north.
# The paper's bodies have no drag (the profiles' drag_coeff is 0, so wind would do
# nothing): here the load and both airframes get a linear drag, values chosen (not
# measured: about rho Cd A v for a small load and an X500 at a few m/s) so that 5 m/s
# pushes the load with 0.5 N and each vehicle with 0.75 N. The controller models no drag.
# 6 x 6 grid = 36 runs. cooplift sweep mission_configs/sweeps/load-mass-x-wind.yaml
name: load-mass-x-wind
description: True load mass (controller believes 0.5 kg) x steady north wind, paper circle
mission: ../paper-circle.yaml
mode: sim
seed: 1
overrides:
  controller.load_mass_estimate: 0.5   # kg: the controller's belief, whatever the truth
  load.drag_coeff: 0.1                 # N s/m
  vehicles[0].airframe.drag_coeff: 0.15
  vehicles[1].airframe.drag_coeff: 0.15
parameters:
  load.mass: {grid: [0.25, 0.5, 0.75, 1.0, 1.5, 2.0]}                  # kg
  simulation.wind_velocity[0]: {grid: [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]}  # m/s, NED north
success:
  max_final_load_error_m: 0.5   # m, mean load error over the last 5 s
plots: {x: "load.mass", y: "simulation.wind_velocity[0]"}
worst: 5
