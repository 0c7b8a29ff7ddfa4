# The paper circle flown by `cooplift fly` in lockstep over the embedded bridge, every
# vehicle link (both directions) through a fault proxy: one-way delay x datagram loss.
# 5 x 5 grid = 25 runs; the load tracker's link is clean. Seeds per link as in
# docs/reliability.md (simulation.seed + link index).
name: delay-x-loss
description: Link delay x loss on every vehicle link, paper circle flown in lockstep
mission: ../paper-circle.yaml
mode: fly
seed: 2
overrides:
  duration_s: 20.0
parameters:
  faults.vehicles.delay_s: {grid: [0.0, 0.01, 0.02, 0.05, 0.1]}   # s, one way
  faults.vehicles.loss: {grid: [0.0, 0.05, 0.1, 0.2, 0.3]}        # per datagram
success:
  max_final_load_error_m: 0.1
plots: {x: "faults.vehicles.delay_s", y: "faults.vehicles.loss"}
worst: 5
