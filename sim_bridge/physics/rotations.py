"""Rotation helpers (NumPy): quaternions are (w, x, y, z), body FRD -> NED."""

from __future__ import annotations

import numpy as np


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Shepperd's method; returns the quaternion with w >= 0."""
    tr = np.trace(R)
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        quat = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s,
                         (R[1, 0] - R[0, 1]) / s])
    else:
        k = int(np.argmax(np.diag(R)))
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
        v = np.empty(3)
        v[i] = 0.25 * s
        v[j] = (R[j, i] + R[i, j]) / s
        v[m] = (R[m, i] + R[i, m]) / s
        quat = np.array([(R[m, j] - R[j, m]) / s, *v])
    quat /= np.linalg.norm(quat)
    return quat if quat[0] >= 0.0 else -quat


def rotation_with_z_axis(r: np.ndarray, yaw: float) -> np.ndarray:
    """Rotation whose third column is ``r`` and whose heading is ``yaw`` (ZYX convention).

    The body x axis is the projection of the heading ``(cos yaw, sin yaw, 0)`` onto
    the plane normal to ``r``, as in Mellinger-Kumar; singular only for horizontal ``r``.
    """
    r = np.asarray(r, dtype=float) / np.linalg.norm(r)
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    y_b = np.cross(r, heading)
    y_b /= np.linalg.norm(y_b)
    x_b = np.cross(y_b, r)
    return np.column_stack([x_b, y_b, r])
