"""Layout of the plant's flat state vector, shared by the compiled kernels.

``state_width(n)`` floats: the load block ``x_l(3) v_l(3) contact(1)``, then per
quadrotor ``q(3) dq(3) quat(4: w x y z, body FRD -> NED) omega(3, body FRD)
f(4, motor N) taut(1)``.

The hybrid cable model keeps each cable's mode in the state, so a state vector is a
complete snapshot: a taut cable (``taut`` = 1) holds its quad in reduced
coordinates, the unit direction q_i from the quad to the load and its rate (eq. 1:
``x_Qi = x_l - l_i q_i``); a slack one (``taut`` = 0) holds the quad's own position
and velocity in the same six slots, as a load-free vehicle does. ``contact`` is the
load's contact with the ground (z = 0): airborne, resting (static friction) or
sliding (kinetic friction). The mode slots have zero derivative, so RK4 carries them
unchanged through a step; they change only between steps.
"""

from __future__ import annotations

LOAD_WIDTH = 7
QUAD_WIDTH = 18
OFF_Q, OFF_DQ, OFF_QUAT, OFF_OMEGA, OFF_F, OFF_TAUT = 0, 3, 6, 10, 13, 17
OFF_CONTACT = 6  # in the load block
AIRBORNE, RESTING, SLIDING = 0, 1, 2


def state_width(n: int) -> int:
    return LOAD_WIDTH + QUAD_WIDTH * n
