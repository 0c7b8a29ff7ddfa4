description: point-mass load, 1 kg
mass: 1.0
drag_coeff: 0.0
