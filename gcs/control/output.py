"""What ``Controller.compute`` returns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

_T = TypeVar("_T")


def fast_frozen(cls: type[_T], **fields: Any) -> _T:
    """An instance of the frozen dataclass ``cls`` without its generated ``__init__``, whose
    one ``object.__setattr__`` per field costs ~0.2 us (several such objects per control
    cycle). Only for dataclasses without ``__post_init__``, with every field given
    (tests/sim/test_fast_paths.py checks the per-cycle objects)."""
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj


@dataclass(frozen=True)
class LyapunovValues:
    """Lyapunov function of Theorems 4 and 5 split by part (all >= 0).

    load: 1/2 (k_x |x~_l|^2 + |v~_l|^2) (for the free-flying kinds: the same on each
    vehicle's position error, summed). cable: sum_i k_q/2 |e_qi|^2 + 1/2 |e_wi|^2.
    inner: c * sum_i (1 - r_i . r*_i) (= c/2 |r~_i|^2; zero for the ideal-thrust kind).
    total: their sum.
    """

    load: float
    cable: float
    inner: float
    total: float


@dataclass(frozen=True)
class Reference:
    """The reference at the evaluated time: x_ld (3,), v_ld (3,) (for free-flying-quad
    the vehicle's own position reference), and desired vehicle positions x_Qd (n, 3)."""

    x_ld: np.ndarray
    v_ld: np.ndarray
    x_Qd: np.ndarray  # noqa: N815 (paper symbol)


@dataclass(frozen=True)
class ControlOutput:
    """Per-vehicle commands, as PX4 offboard rate mode takes them.

    body_rates: (n, 3) FRD rad/s. thrust_n: (n,) collective thrust, N.
    thrust_vectors: (n, 3) the commanded T_Qi r_Qi in NED (the force on quad i is
    minus this): the ideal-thrust variant's simulator applies these directly.
    lyapunov: see ``LyapunovValues``. reference: see ``Reference``.
    desired_tensions: (n,) T_id (N); desired_cable_directions: (n, 3) q_id
    (zeros for free-flying-quad). r_star: (n, 3) desired thrust directions.
    t_eval: s, the time the law was evaluated at (t + prediction horizon).
    r_star_rate: (n, 3) r*' as used by the rate law (analytic or filtered).
    cable_jets: (n, 3, 3) q_id, q_id', q_id'' as used by the law (analytic or
    filtered; the flat reference's for free-flying, zeros for free-flying-quad).
    """

    body_rates: np.ndarray
    thrust_n: np.ndarray
    thrust_vectors: np.ndarray
    lyapunov: LyapunovValues
    reference: Reference
    desired_tensions: np.ndarray
    desired_cable_directions: np.ndarray
    r_star: np.ndarray
    t_eval: float
    cable_jets: np.ndarray
    r_star_rate: np.ndarray
