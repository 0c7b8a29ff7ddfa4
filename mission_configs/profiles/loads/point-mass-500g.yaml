# The paper's point-mass load (m_l = 0.5 kg, paper-notes.md).
description: point-mass load, 0.5 kg
mass: 0.5        # kg
drag_coeff: 0.0  # N s/m
