# The paper circle with the two cables of different lengths (0.6 to 1.4 m each, the
# paper's are 1 m): the schedule beta = (pi/4, pi/4) is kept, so the vehicles fly at
# different heights. 5 x 5 grid = 25 runs.
name: cable-length-mismatch
description: Cable lengths of the two vehicles, 0.6 to 1.4 m each, paper circle
mission: ../paper-circle.yaml
mode: sim
seed: 4
parameters:
  vehicles[0].cable_length: {grid: [0.6, 0.8, 1.0, 1.2, 1.4]}   # m
  vehicles[1].cable_length: {grid: [0.6, 0.8, 1.0, 1.2, 1.4]}   # m
success:
  max_final_load_error_m: 0.1
plots: {x: "vehicles[0].cable_length", y: "vehicles[1].cable_length"}
worst: 5
