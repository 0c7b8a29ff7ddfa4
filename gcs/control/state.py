"""What the controller is told about the system at one instant (measured, NED)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .state_kernel import all_finite2, cables_from_positions

_UNIT_TOL = 1e-6


def _arr(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {a.shape}")
    # one reduction instead of an elementwise test (the arrays are tiny, called per cycle)
    if not math.isfinite(float(np.add.reduce(a, axis=None))):
        raise ValueError(f"{name}: must be finite")
    return a


def quat_to_rotation(quat: np.ndarray) -> np.ndarray:
    """(n, 4) quaternions (w, x, y, z), body FRD -> NED, to (n, 3, 3) rotation matrices."""
    qn = np.asarray(quat, dtype=float)
    qn = qn / np.linalg.norm(qn, axis=-1, keepdims=True)
    w, x, y, z = qn[..., 0], qn[..., 1], qn[..., 2], qn[..., 3]
    R = np.empty(qn.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


@dataclass(frozen=True)
class ControllerState:
    """Measured state at time ``t`` (s), inertial NED, body FRD.

    x_l, v_l: load position (m) and velocity (m/s), (3,); None without a load.
    q, dq: cable directions (unit, quad -> load) and their rates (1/s), (n, 3);
    None without a load.
    R: (n, 3, 3) rotations body FRD -> NED. omega: (n, 3) body rates FRD, rad/s.
    x_Q, v_Q: (n, 3) vehicle positions / velocities; required for the free-flying
    kinds, derived from the load and cables (eq. 1) by the constructors otherwise.

    Build with ``from_cables`` (load + cable states, e.g. from the simulator),
    ``from_positions`` (load and vehicle positions from motion capture) or
    ``from_vehicles`` (no load).
    """

    t: float
    R: np.ndarray
    omega: np.ndarray
    x_l: np.ndarray | None = None
    v_l: np.ndarray | None = None
    q: np.ndarray | None = None
    dq: np.ndarray | None = None
    x_Q: np.ndarray | None = None  # noqa: N815 (paper symbol)
    v_Q: np.ndarray | None = None  # noqa: N815 (paper symbol)

    def __post_init__(self) -> None:
        t = float(self.t)
        if not np.isfinite(t):
            raise ValueError(f"t: must be finite, got {self.t!r}")
        object.__setattr__(self, "t", t)
        R = np.array(self.R, dtype=float)
        if R.ndim != 3 or R.shape[1:] != (3, 3):
            raise ValueError(f"R: expected shape (n, 3, 3), got {R.shape}")
        n = R.shape[0]
        object.__setattr__(self, "R", _arr("R", R, (n, 3, 3)))
        object.__setattr__(self, "omega", _arr("omega", self.omega, (n, 3)))
        has_load = self.x_l is not None
        for name in ("v_l", "q", "dq"):
            if (getattr(self, name) is not None) != has_load:
                raise ValueError(f"{name}: give x_l, v_l, q and dq together (or none)")
        if has_load:
            object.__setattr__(self, "x_l", _arr("x_l", self.x_l, (3,)))
            object.__setattr__(self, "v_l", _arr("v_l", self.v_l, (3,)))
            q = _arr("q", self.q, (n, 3))
            if np.abs(np.einsum("ij,ij->i", q, q) - 1.0).max() > 2.0 * _UNIT_TOL:
                raise ValueError("q: cable directions must be unit vectors")
            object.__setattr__(self, "q", q)
            object.__setattr__(self, "dq", _arr("dq", self.dq, (n, 3)))
        if (self.x_Q is None) != (self.v_Q is None):
            raise ValueError("x_Q: give x_Q and v_Q together (or none)")
        if self.x_Q is not None:
            object.__setattr__(self, "x_Q", _arr("x_Q", self.x_Q, (n, 3)))
            object.__setattr__(self, "v_Q", _arr("v_Q", self.v_Q, (n, 3)))
        if not has_load and self.x_Q is None:
            raise ValueError("x_Q: needed when there is no load state")

    @property
    def n(self) -> int:
        return self.R.shape[0]

    @property
    def has_load(self) -> bool:
        return self.x_l is not None

    @classmethod
    def from_cables(cls, t: float, x_l: np.ndarray, v_l: np.ndarray, q: np.ndarray,
                    dq: np.ndarray, R: np.ndarray, omega: np.ndarray,
                    cable_lengths: np.ndarray) -> ControllerState:
        """Load + cable state; vehicle positions from eq. (1), x_Qi = x_l - l_i q_i."""
        l = np.asarray(cable_lengths, dtype=float)[:, None]
        x_l = np.asarray(x_l, dtype=float)
        v_l = np.asarray(v_l, dtype=float)
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        return cls(t=t, R=R, omega=omega, x_l=x_l, v_l=v_l, q=q, dq=dq,
                   x_Q=x_l[None, :] - l * q, v_Q=v_l[None, :] - l * dq)

    @classmethod
    def from_positions(cls, t: float, x_l: np.ndarray, v_l: np.ndarray, x_Q: np.ndarray,
                       v_Q: np.ndarray, R: np.ndarray, omega: np.ndarray) -> ControllerState:
        """Load and vehicle positions (motion capture): q_i = normalize(x_l - x_Qi), and
        dq_i the tangent part of the relative velocity over the measured distance."""
        x_l = np.array(x_l, dtype=float)
        v_l = np.array(v_l, dtype=float)
        x_Q = np.array(x_Q, dtype=float)
        v_Q = np.array(v_Q, dtype=float)
        R = np.array(R, dtype=float)
        omega = np.array(omega, dtype=float)
        n = x_Q.shape[0] if x_Q.ndim == 2 else -1
        # per-cycle fast path: one compiled pass computes q, dq and checks finiteness;
        # anything unusual goes through the validated constructor for its precise error
        if (x_l.shape == v_l.shape == (3,) and x_Q.shape == v_Q.shape == omega.shape == (n, 3)
                and R.shape == (n, 3, 3) and math.isfinite(float(t))):
            q = np.empty((n, 3))
            dq = np.empty((n, 3))
            if cables_from_positions(x_l, v_l, x_Q, v_Q, R, omega, q, dq):
                return cls.trusted(t, R, omega, x_l, v_l, q, dq, x_Q, v_Q)
        rel = x_l[None, :] - x_Q
        dist = np.linalg.norm(rel, axis=1)
        if np.any(dist <= 0.0):
            raise ValueError("x_Q: a vehicle coincides with the load")
        q = rel / dist[:, None]
        drel = (v_l[None, :] - v_Q) / dist[:, None]
        dq = drel - np.sum(drel * q, axis=1)[:, None] * q
        return cls(t=t, R=R, omega=omega, x_l=x_l, v_l=v_l, q=q, dq=dq, x_Q=x_Q, v_Q=v_Q)

    @classmethod
    def trusted(cls, t: float, R: np.ndarray, omega: np.ndarray, x_l: np.ndarray | None,
                v_l: np.ndarray | None, q: np.ndarray | None, dq: np.ndarray | None,
                x_Q: np.ndarray | None, v_Q: np.ndarray | None) -> ControllerState:
        """Build without validation, for states the controller computed itself
        (the latency prediction); every array must already have the right shape."""
        obj = object.__new__(cls)
        # the frozen dataclass keeps its fields in __dict__: one update instead of nine
        # object.__setattr__ calls (this runs once or twice per control cycle)
        obj.__dict__.update(t=float(t), R=R, omega=omega, x_l=x_l, v_l=v_l, q=q, dq=dq,
                            x_Q=x_Q, v_Q=v_Q)
        return obj

    @classmethod
    def measured(cls, t: float, R: np.ndarray, omega: np.ndarray, x_Q: np.ndarray,
                 v_Q: np.ndarray, x_l: np.ndarray | None = None,
                 v_l: np.ndarray | None = None) -> ControllerState:
        """From what was measured: the vehicles' positions, and the load's when there
        is one (``from_positions``), else the vehicles alone (``from_vehicles``)."""
        if x_l is None:
            return cls.from_vehicles(t, x_Q, v_Q, R, omega)
        return cls.from_positions(t, x_l, v_l, x_Q, v_Q, R, omega)

    @classmethod
    def from_vehicles(cls, t: float, x_Q: np.ndarray, v_Q: np.ndarray, R: np.ndarray,
                      omega: np.ndarray) -> ControllerState:
        """No load (free-flying-quad)."""
        x_Q = np.array(x_Q, dtype=float)
        v_Q = np.array(v_Q, dtype=float)
        R = np.array(R, dtype=float)
        omega = np.array(omega, dtype=float)
        n = x_Q.shape[0] if x_Q.ndim == 2 else -1
        if (x_Q.shape == v_Q.shape == omega.shape == (n, 3) and R.shape == (n, 3, 3)
                and math.isfinite(float(t)) and all_finite2(x_Q, v_Q) and all_finite2(R, omega)):
            return cls.trusted(t, R, omega, None, None, None, None, x_Q, v_Q)
        return cls(t=t, R=R, omega=omega, x_Q=x_Q, v_Q=v_Q)
