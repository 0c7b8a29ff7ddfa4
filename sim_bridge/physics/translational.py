"""The pure translational model that later checks are built on (a fixed contract)."""

from __future__ import annotations

import numpy as np

from .kernel import reduced_accelerations
from .params import STANDARD_GRAVITY

_LENGTH_TOL = 1e-6  # m: the positions must satisfy the taut-cable constraint (1)


def _array(name: str, value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    return arr


def translational_accelerations(
    x_load: np.ndarray,
    v_load: np.ndarray,
    x_quads: np.ndarray,
    v_quads: np.ndarray,
    thrust_forces: np.ndarray,
    m_load: float,
    m_quads: np.ndarray,
    cable_lengths: np.ndarray,
    *,
    gravity: float = STANDARD_GRAVITY,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Accelerations and tensions of the taut-cable system, model (3) of the paper.

    Inputs are inertial NED: ``x_quads``, ``v_quads`` and ``thrust_forces`` (force
    vectors in N, ``-T_Qi r_Qi``) have shape (n, 3). The quads must sit on their
    cables, ``|x_load - x_Qi| = l_i``, and the relative velocities be tangent.
    Returns ``(a_load (3,), a_quads (n, 3), tensions (n,))``; tensions may come out
    negative, which means the taut model no longer holds for that cable.
    """
    m_quads = np.atleast_1d(np.asarray(m_quads, dtype=float))
    n = m_quads.shape[0]
    if n < 1:
        raise ValueError("m_quads: need at least one quadrotor")
    x_load = _array("x_load", x_load, (3,))
    v_load = _array("v_load", v_load, (3,))
    x_quads = _array("x_quads", x_quads, (n, 3))
    v_quads = _array("v_quads", v_quads, (n, 3))
    thrust_forces = _array("thrust_forces", thrust_forces, (n, 3))
    cable_lengths = _array("cable_lengths", np.atleast_1d(cable_lengths), (n,))
    if not np.isfinite(m_load) or m_load <= 0.0:
        raise ValueError(f"m_load: must be > 0, got {m_load!r}")
    if np.any(~np.isfinite(m_quads)) or np.any(m_quads <= 0.0):
        raise ValueError("m_quads: every mass must be > 0")
    if np.any(cable_lengths <= 0.0):
        raise ValueError("cable_lengths: every length must be > 0")
    rel = x_load[None, :] - x_quads
    dist = np.linalg.norm(rel, axis=1)
    bad = np.flatnonzero(np.abs(dist - cable_lengths) > _LENGTH_TOL * np.maximum(cable_lengths, 1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"x_quads[{i}]: {dist[i]:.6g} m from the load, cable length "
                         f"{cable_lengths[i]:.6g} m")
    q = rel / cable_lengths[:, None]
    dq = (v_load[None, :] - v_quads) / cable_lengths[:, None]
    F_quads = thrust_forces + np.outer(m_quads, [0.0, 0.0, gravity])
    F_load = np.array([0.0, 0.0, m_load * gravity])
    a_l, ddq, T = np.empty(3), np.empty((n, 3)), np.empty(n)
    reduced_accelerations(q, dq, F_quads, F_load, float(m_load), m_quads, cable_lengths,
                          a_l, ddq, T)
    return a_l, a_l[None, :] - cable_lengths[:, None] * ddq, T
