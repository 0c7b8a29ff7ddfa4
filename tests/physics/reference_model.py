"""A second, independent formulation of the taut-cable dynamics for the tests.

Newton's law for every body with the cable forces as unknowns, solved as one
linear system together with the second time derivative of each constraint
``|x_l - x_Qi|^2 = l_i^2``. Unknowns: a_l (3), a_Qi (3n), T_i (n). It shares no
code with ``sim_bridge.physics``.
"""

from __future__ import annotations

import numpy as np


def newton_constraint_accelerations(x_l, v_l, x_q, v_q, F_quads, F_load, m_l, m_q):
    n = len(m_q)
    size = 3 + 4 * n
    A = np.zeros((size, size))
    b = np.zeros(size)
    t0 = 3 + 3 * n  # first tension unknown
    # Load: m_l a_l + sum_i T_i u_i = F_load, u_i = (x_l - x_Qi)/|x_l - x_Qi| (quad -> load).
    A[0:3, 0:3] = m_l * np.eye(3)
    b[0:3] = F_load
    for i in range(n):
        d = x_l - x_q[i]
        u = d / np.linalg.norm(d)
        rows = slice(3 + 3 * i, 6 + 3 * i)
        A[0:3, t0 + i] = u
        # Quad i: m_i a_Qi - T_i u_i = F_i.
        A[rows, rows] = m_q[i] * np.eye(3)
        A[rows, t0 + i] = -u
        b[rows] = F_quads[i]
        # Constraint: d . (a_l - a_Qi) + |v_l - v_Qi|^2 = 0.
        dv = v_l - v_q[i]
        A[t0 + i, 0:3] = d
        A[t0 + i, rows] = -d
        b[t0 + i] = -dv @ dv
    sol = np.linalg.solve(A, b)
    return sol[0:3], sol[3:t0].reshape(n, 3), sol[t0:]
