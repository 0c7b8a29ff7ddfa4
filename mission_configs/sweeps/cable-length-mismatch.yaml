# The paper circle with the two cables of different lengths (0.5 to 3 m each, the
# paper's are 1 m): the schedule beta = (pi/4, pi/4) is kept, so the vehicles fly at
# different heights and distances from the load. The controller is given the true
# lengths (a mission has no separate "believed" cable length). 6 x 6 grid = 36 runs.
name: cable-length-mismatch
description: Cable lengths of the two vehicles, 0.5 to 3 m each, paper circle
mission: ../paper-circle.yaml
mode: sim
seed: 4
parameters:
  vehicles[0].cable_length: {grid: [0.5, 0.75, 1.0, 1.5, 2.0, 3.0]}   # m
  vehicles[1].cable_length: {grid: [0.5, 0.75, 1.0, 1.5, 2.0, 3.0]}   # m
success:
  max_final_load_error_m: 0.1
plots: {x: "vehicles[0].cable_length", y: "vehicles[1].cable_length"}
worst: 5
