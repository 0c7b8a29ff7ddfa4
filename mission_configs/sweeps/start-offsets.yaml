# The paper's claim that the cooperative controller converges from any start offset
# (Section 4): 1000 random offsets of the whole system from the reference's start
# point, paper circle (30 s). A run succeeds when the load error settles below the
# convergence threshold (0.05 m, metrics.json convergence_time_s) and the last 5 s
# average under 0.05 m. Offsets reach 6.4 m, above the mission's load-error abort
# (monitor.max_load_error_m, 6 m): that limit is raised to 15 m here so that the
# monitor does not cut off a run for its starting error (the geofence, tilt, thrust
# and tension limits stay as they are).
name: start-offsets
description: 1000 random start offsets (x, y in [-4, 4] m, z in [-3, 3] m), paper circle
mission: ../paper-circle.yaml
mode: sim
seed: 3
samples: 1000
overrides:
  monitor.max_load_error_m: 15.0
parameters:
  initial.offset[0]: {uniform: [-4.0, 4.0]}   # m, north
  initial.offset[1]: {uniform: [-4.0, 4.0]}   # m, east
  initial.offset[2]: {uniform: [-3.0, 3.0]}   # m, down
success:
  max_final_load_error_m: 0.05
  require_convergence: true
plots: {x: "initial.offset[0]", y: "initial.offset[1]"}
worst: 10
