"""What a view of a flight shows, as plain arrays: no viewer, no file format.

``SceneSpec`` is what does not change during a run (the vehicles' size, the geofence,
the load's reference path, the tension scale); ``SceneBatch`` stacks a run of
``CycleRecord``s into per-entity arrays (positions, attitudes, thrust vectors, cables
coloured by tension). The Rerun recording (``rerun_log``) and the MCAP file
(``mcap_log``) are both written from these, so both show the same scene.

Frames: inertial NED (z down), body FRD, as everywhere in cooplift. A vehicle's
thrust acts along its body -z axis (``f_i`` along ``-R_i e_3``, the paper's eq. (1)
in NED); the arrow drawn is that force, ``THRUST_ARROW_M_PER_N`` metres per newton.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gcs.clock import Clock, WallClock
from gcs.mission.schema import MissionSpec
from gcs.mission.views import trajectory

THRUST_ARROW_M_PER_N = 0.02  # 10 N of thrust is drawn 0.2 m long
REFERENCE_PATH_POINTS = 400

# RGBA, 0..255: a cable at or below the monitor's minimum tension is drawn in the
# warning colour; above it the colour runs from amber (just above) to teal (twice
# the cable's share of the load's weight and more)
SLACK_RGBA = (230, 40, 40, 255)
LOW_RGBA = np.array([245, 170, 30, 255], dtype=float)
FULL_RGBA = np.array([30, 170, 160, 255], dtype=float)
# the vehicles' colours stay clear of the cables' amber-to-teal scale
VEHICLE_RGBA = [(70, 130, 230, 255), (230, 110, 60, 255), (170, 80, 200, 255),
                (200, 60, 120, 255), (110, 110, 110, 255), (40, 60, 160, 255)]
LOAD_RGBA = (240, 240, 240, 255)
REFERENCE_RGBA = (150, 150, 150, 255)
GEOFENCE_RGBA = (200, 60, 60, 255)


@dataclass(frozen=True)
class SceneSpec:
    """The run's constant geometry (SI, NED)."""

    n: int
    has_load: bool
    arm_length: tuple[float, ...]  # per vehicle, m: the body drawn spans the rotors
    min_tension_n: float  # the monitor's slack threshold
    full_tension_n: float  # colour scale top: twice a cable's share of the load's weight
    geofence: tuple[tuple[float, float, float], tuple[float, float, float]] | None
    reference_path: np.ndarray  # (k, 3) the load's (or vehicle 0's) reference over the run

    @staticmethod
    def of_mission(spec: MissionSpec) -> SceneSpec:
        traj = trajectory(spec)
        times = np.linspace(0.0, spec.duration_s, REFERENCE_PATH_POINTS)
        path = np.array([traj.jet(float(t))[0] for t in times])
        weight = (spec.load.mass * spec.simulation.gravity if spec.load is not None else 0.0)
        fence = spec.safety.geofence
        return SceneSpec(
            n=spec.n, has_load=spec.load is not None,
            arm_length=tuple(v.airframe.arm_length for v in spec.vehicles),
            min_tension_n=spec.safety.min_tension_n,
            full_tension_n=max(2.0 * weight / spec.n, 2.0 * spec.safety.min_tension_n, 1e-3),
            geofence=None if fence is None else (tuple(fence.min), tuple(fence.max)),
            reference_path=path)

    def vehicle_rgba(self, i: int) -> tuple[int, int, int, int]:
        return VEHICLE_RGBA[i % len(VEHICLE_RGBA)]


def tension_rgba(tensions: np.ndarray, spec: SceneSpec) -> np.ndarray:
    """(..., 4) uint8 colours of cables with these tensions (N); nan (not measured)
    is drawn as slack."""
    t = np.asarray(tensions, dtype=float)
    span = max(spec.full_tension_n - spec.min_tension_n, 1e-9)
    s = np.clip((np.nan_to_num(t, nan=-np.inf) - spec.min_tension_n) / span, 0.0, 1.0)
    rgba = LOW_RGBA + s[..., None] * (FULL_RGBA - LOW_RGBA)
    slack = ~(t > spec.min_tension_n)
    rgba[slack] = SLACK_RGBA
    return np.rint(rgba).astype(np.uint8)


def body_thrust_vectors(thrust_n: np.ndarray) -> np.ndarray:
    """(..., 3) the thrust arrows in each body's FRD frame: along -z, scaled."""
    t = np.asarray(thrust_n, dtype=float)
    out = np.zeros((*t.shape, 3))
    out[..., 2] = -THRUST_ARROW_M_PER_N * t
    return out


def quat_xyzw(quat_wxyz: np.ndarray) -> np.ndarray:
    """(..., 4) scalar-last quaternions (Rerun's and Foxglove's order) from cooplift's
    scalar-first (w, x, y, z), body FRD -> NED."""
    q = np.asarray(quat_wxyz, dtype=float)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


@dataclass(frozen=True)
class SceneBatch:
    """``rows`` consecutive cycles stacked (vehicle arrays are (rows, n, ...))."""

    t: np.ndarray  # (rows,) s
    x_l: np.ndarray  # (rows, 3) the load (vehicle 0 without a load)
    x_ld: np.ndarray  # (rows, 3) its reference
    e_l_norm: np.ndarray  # (rows,)
    x_quad: np.ndarray  # (rows, n, 3)
    x_quad_ref: np.ndarray  # (rows, n, 3)
    quat_xyzw: np.ndarray  # (rows, n, 4) body FRD -> NED
    thrust_n: np.ndarray  # (rows, n)
    tensions: np.ndarray  # (rows, n), nan when not measured
    tilt_deg: np.ndarray  # (rows, n)
    sample_age: np.ndarray  # (rows, n) s, nan without a link
    cable_rgba: np.ndarray  # (rows, n, 4) uint8

    @property
    def rows(self) -> int:
        return len(self.t)

    @staticmethod
    def of_records(records: Sequence[object], spec: SceneSpec) -> SceneBatch:
        """From ``gcs.runner.recorder.CycleRecord``s (attitude from their ``quat``)."""
        n = spec.n
        x_l = np.array([r.x_l for r in records], dtype=float)
        x_ld = np.array([r.x_ld for r in records], dtype=float)
        tensions = np.array([r.tensions for r in records], dtype=float)
        quat = np.array([r.quat if r.quat is not None else np.tile([1.0, 0, 0, 0], (n, 1))
                         for r in records], dtype=float)
        ages = np.array([r.sample_age if r.sample_age is not None else np.full(n, math.nan)
                         for r in records], dtype=float)
        return SceneBatch(
            t=np.array([r.t for r in records], dtype=float), x_l=x_l, x_ld=x_ld,
            e_l_norm=np.linalg.norm(x_l - x_ld, axis=1),
            x_quad=np.array([r.x_quad for r in records], dtype=float),
            x_quad_ref=np.array([r.x_quad_ref for r in records], dtype=float),
            quat_xyzw=quat_xyzw(quat),
            thrust_n=np.array([r.thrust_n for r in records], dtype=float),
            tensions=tensions,
            tilt_deg=np.array([r.tilt_deg for r in records], dtype=float),
            sample_age=ages, cable_rgba=tension_rgba(tensions, spec))

    @staticmethod
    def of_columns(data: np.ndarray, header: Sequence[str], spec: SceneSpec) -> SceneBatch:
        """From the rows of a run's ``timeseries.csv`` (``gcs.runner.recorder.columns``)."""
        col = {name: k for k, name in enumerate(header)}
        n = spec.n

        def take(*names: str) -> np.ndarray:
            return data[:, [col[name] for name in names]]

        def per_vehicle(fmt: str, axes: str = "") -> np.ndarray:
            if not axes:
                return take(*(fmt.format(i=i) for i in range(n)))
            cols = [fmt.format(i=i, a=a) for i in range(n) for a in axes]
            return take(*cols).reshape(len(data), n, len(axes))

        if "q_0_w" in col:
            quat = per_vehicle("q_{i}_{a}", "wxyz")
        else:  # a run recorded before the attitude was logged: drawn level
            quat = np.tile([1.0, 0.0, 0.0, 0.0], (len(data), n, 1))
        tensions = per_vehicle("T_{i}")
        return SceneBatch(
            t=data[:, col["t"]], x_l=take("x_l_x", "x_l_y", "x_l_z"),
            x_ld=take("x_ld_x", "x_ld_y", "x_ld_z"), e_l_norm=data[:, col["e_l_norm"]],
            x_quad=per_vehicle("x_Q_{i}_{a}", "xyz"),
            x_quad_ref=per_vehicle("x_Qd_{i}_{a}", "xyz"),
            quat_xyzw=quat_xyzw(quat), thrust_n=per_vehicle("thrust_{i}"),
            tensions=tensions, tilt_deg=per_vehicle("tilt_{i}_deg"),
            sample_age=per_vehicle("age_{i}"), cable_rgba=tension_rgba(tensions, spec))

    def cable_strips(self) -> np.ndarray:
        """(rows, n, 2, 3): each cable from its vehicle to the load."""
        load = np.broadcast_to(self.x_l[:, None, :], self.x_quad.shape)
        return np.stack([self.x_quad, load], axis=2)


class RecordBuffer:
    """Cycle records gathered into a ``SceneBatch``: one is due once ``span_s`` of the
    run's time *and* ``wall_span_s`` of wall time have passed since the last. A viewer
    is fed in batches (one call per entity per batch, whose cost hardly depends on its
    rows), a human's refresh apart: a lockstep run several times faster than real
    time sends fewer, longer batches instead of more calls."""

    def __init__(self, spec: SceneSpec, span_s: float, wall_span_s: float = 0.0,
                 clock: Clock | None = None) -> None:
        self.spec = spec
        self.span_s = span_s
        self.wall_span_s = wall_span_s
        self.clock = clock or WallClock()
        self._rows: list[object] = []
        self._due: float | None = None
        self._wall_due = 0.0

    def add(self, record: object) -> SceneBatch | None:
        """Keep ``record``; return the batch when one is due."""
        self._rows.append(record)
        t = float(record.t)
        if self._due is None:
            self._due = t + self.span_s
            self._wall_due = self.clock.now() + self.wall_span_s
        elif t >= self._due and (self.wall_span_s <= 0.0
                                 or self.clock.now() >= self._wall_due):
            self._due = t + self.span_s
            self._wall_due = self.clock.now() + self.wall_span_s
            return self.take()
        return None

    def take(self) -> SceneBatch | None:
        """What is kept, as a batch (None when nothing is)."""
        if not self._rows:
            return None
        batch = SceneBatch.of_records(self._rows, self.spec)
        self._rows = []
        return batch


def geofence_edges(fence: tuple[Sequence[float], Sequence[float]]) -> np.ndarray:
    """(12, 2, 3): the edges of the axis-aligned box."""
    lo, hi = np.asarray(fence[0], dtype=float), np.asarray(fence[1], dtype=float)
    corners = np.array([[(hi if (k >> a) & 1 else lo)[a] for a in range(3)] for k in range(8)])
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if bin(a ^ b).count("1") == 1]
    return np.array([[corners[a], corners[b]] for a, b in edges])
