"""A flight as MCAP, in the schemas Foxglove understands (foxglove-sdk writes them).

Channels (log times in ns of the run's time, the ``t`` of ``timeseries.csv``):

- ``/tf`` (foxglove.FrameTransform): ``world`` (Foxglove's z-up frame) -> ``ned``, the
  frame everything else is in (NED, z down)
- ``/scene`` (foxglove.SceneUpdate), one per control cycle: each vehicle (a box with
  its thrust arrow), the cables coloured by tension (slack in red), the load and its
  reference point; ``/scene/static``: the reference path and the geofence, once
- ``/poses`` (foxglove.PosesInFrame), per cycle: vehicle i's pose is the i-th, the
  load's the last
- ``/metrics`` (JSON, schema ``cooplift.CycleMetrics``), per cycle: load error,
  tensions, thrust, tilt, telemetry age, for Foxglove's plots
- ``/events`` (foxglove.Log): the run's events (phases, commands, aborts)
- ``/mavlink/{MESSAGE}`` (JSON, one channel per message type): every frame of
  ``flight.tlog``, decoded, with its system and component ids. The tlog stamps wall
  time; its span is stretched onto the events' (``gcs.view.timeline``, as the TUI's
  replay does), so in a lockstep flight the frames line up with the rest to within
  the pacing's unevenness.

Log times are the run's time (the events' ``t``): a ``fly``'s rows count from its
engagement and are shifted by ``row_offset`` (the ``engaged`` event's time).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove import channels as fc
from foxglove import messages as fm

from .scene import (
    GEOFENCE_RGBA,
    LOAD_RGBA,
    REFERENCE_RGBA,
    THRUST_ARROW_M_PER_N,
    SceneBatch,
    SceneSpec,
    geofence_edges,
)
from .timeline import Timeline

FRAME = "ned"
ROOT_FRAME = "world"
# NED -> Foxglove's z-up world: a half turn about (1, 1, 0) / sqrt(2) swaps x and y and
# flips z (x, y, z, w)
NED_IN_ENU = (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0)
# a Foxglove arrow points along its pose's +x; the thrust acts along body -z: a quarter
# turn about body y takes +x to -z (x, y, z, w)
X_TO_MINUS_Z = np.array([0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)])

METRICS_SCHEMA = {
    "type": "object",
    "properties": {
        "t": {"type": "number", "description": "run time, s"},
        "load_error": {"type": "number", "description": "|x_l - x_ld|, m"},
        "tension": {"type": "array", "items": {"type": "number"}, "description": "N"},
        "thrust": {"type": "array", "items": {"type": "number"}, "description": "N"},
        "tilt_deg": {"type": "array", "items": {"type": "number"}},
        "telemetry_age": {"type": "array", "items": {"type": "number"}, "description": "s"},
    },
}


def _ns(t: float) -> int:
    return int(round(t * 1e9))


def _stamp(t: float) -> fm.Timestamp:
    ns = _ns(t)
    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _color(rgba: Iterable[float]) -> fm.Color:
    r, g, b, a = (float(c) / 255.0 for c in rgba)
    return fm.Color(r=r, g=g, b=b, a=a)


def _point(p: list[float]) -> fm.Point3:
    return fm.Point3(x=p[0], y=p[1], z=p[2])


_LEVEL = (0.0, 0.0, 0.0, 1.0)


def _pose(p: list[float], q_xyzw: list[float] = _LEVEL) -> fm.Pose:
    return fm.Pose(position=fm.Vector3(x=p[0], y=p[1], z=p[2]),
                   orientation=fm.Quaternion(x=q_xyzw[0], y=q_xyzw[1], z=q_xyzw[2],
                                             w=q_xyzw[3]))


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) (x, y, z, w) quaternions."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def _finite_rows(values: np.ndarray) -> list[list[float | None]]:
    """Rows as lists, non-finite values as None (JSON has no NaN)."""
    return [[v if math.isfinite(v) else None for v in row] for row in values.tolist()]


class McapLog:
    """``log_batch(SceneBatch)`` (one message per channel per row), ``event(dict)``,
    ``log_tlog(path)``, ``close()``; messages go to the file as they come (a run's
    batches come from ``gcs.view.views.RunViews``, half a second apart)."""

    def __init__(self, spec: SceneSpec, path: Path) -> None:
        self.spec = spec
        self.path = Path(path)
        self._ctx = foxglove.Context()
        self._writer = foxglove.open_mcap(str(self.path), allow_overwrite=True,
                                          context=self._ctx)
        ctx = self._ctx
        self._tf = fc.FrameTransformChannel("/tf", context=ctx)
        self._scene = fc.SceneUpdateChannel("/scene", context=ctx)
        self._static = fc.SceneUpdateChannel("/scene/static", context=ctx)
        self._poses = fc.PosesInFrameChannel("/poses", context=ctx)
        self._metrics = foxglove.Channel("/metrics", context=ctx, schema=foxglove.Schema(
            name="cooplift.CycleMetrics", encoding="jsonschema",
            data=json.dumps(METRICS_SCHEMA).encode()), message_encoding="json")
        self._events = fc.LogChannel("/events", context=ctx)
        self._mavlink: dict[str, foxglove.Channel] = {}
        self.frames = 0
        self.row_offset = 0.0  # run time of the rows' t = 0 (a fly's engagement)
        self._started = False
        self._colors: dict[tuple[int, ...], fm.Color] = {}
        self._vehicle_color = [_color(spec.vehicle_rgba(i)) for i in range(spec.n)]
        self._body_size = [fm.Vector3(x=2 * a, y=2 * a, z=0.08) for a in spec.arm_length]
        self._load_color, self._target_color = _color(LOAD_RGBA), _color(REFERENCE_RGBA)
        self._load_size = fm.Vector3(x=0.12, y=0.12, z=0.12)
        self._target_size = fm.Vector3(x=0.06, y=0.06, z=0.06)

    # ------------------------------------------------------------------ scene
    def _start(self, t: float) -> None:
        """The frame transform and the static entities, at the first instant."""
        self._started = True
        self._tf.log(fm.FrameTransform(
            timestamp=_stamp(t), parent_frame_id=ROOT_FRAME, child_frame_id=FRAME,
            translation=fm.Vector3(x=0.0, y=0.0, z=0.0),
            rotation=fm.Quaternion(x=NED_IN_ENU[0], y=NED_IN_ENU[1], z=NED_IN_ENU[2],
                                   w=NED_IN_ENU[3])), log_time=_ns(t))
        spec = self.spec
        entities = [fm.SceneEntity(
            timestamp=_stamp(t), frame_id=FRAME, id="reference_path", frame_locked=True,
            lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, thickness=0.01,
                                    points=[_point(p) for p in spec.reference_path.tolist()],
                                    color=_color(REFERENCE_RGBA))])]
        if spec.geofence is not None:
            edges = geofence_edges(spec.geofence).reshape(-1, 3).tolist()
            entities.append(fm.SceneEntity(
                timestamp=_stamp(t), frame_id=FRAME, id="geofence", frame_locked=True,
                lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineList,
                                        thickness=0.01, points=[_point(p) for p in edges],
                                        color=_color(GEOFENCE_RGBA))]))
        self._static.log(fm.SceneUpdate(entities=entities), log_time=_ns(t))

    def log_batch(self, b: SceneBatch) -> None:
        spec, n = self.spec, self.spec.n
        # per batch, not per row: numpy over the rows, then plain lists (a row's
        # messages are built from Python floats, each numpy scalar access costs more)
        x_quad, quat = b.x_quad.tolist(), b.quat_xyzw.tolist()
        arrow_quat = _quat_mul(b.quat_xyzw, X_TO_MINUS_Z).tolist()
        shaft = (THRUST_ARROW_M_PER_N * b.thrust_n).tolist()
        strips = b.cable_strips().reshape(b.rows, 2 * n, 3).tolist() if spec.has_load else None
        cable_rgba = [[tuple(c) for c in row] for row in b.cable_rgba.tolist()]
        x_l, x_ld = b.x_l.tolist(), b.x_ld.tolist()
        metrics = np.column_stack([b.t, b.e_l_norm])
        tensions, thrust = _finite_rows(b.tensions), _finite_rows(b.thrust_n)
        tilt, age = _finite_rows(b.tilt_deg), _finite_rows(b.sample_age)
        for k in range(b.rows):
            t = float(metrics[k, 0]) + self.row_offset
            if not self._started:
                self._start(t)
            ns, stamp = _ns(t), _stamp(t)
            entities, poses = [], []
            for i in range(n):
                pose = _pose(x_quad[k][i], quat[k][i])
                poses.append(pose)
                entities.append(fm.SceneEntity(
                    timestamp=stamp, frame_id=FRAME, id=f"vehicle{i}",
                    cubes=[fm.CubePrimitive(pose=pose, size=self._body_size[i],
                                            color=self._vehicle_color[i])],
                    arrows=[fm.ArrowPrimitive(
                        pose=_pose(x_quad[k][i], arrow_quat[k][i]), shaft_length=shaft[k][i],
                        shaft_diameter=0.02, head_length=0.06, head_diameter=0.05,
                        color=self._vehicle_color[i])]))
            if strips is not None:
                colors = [self._color(c) for c in cable_rgba[k] for _ in (0, 1)]
                entities.append(fm.SceneEntity(
                    timestamp=stamp, frame_id=FRAME, id="cables",
                    lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineList,
                                            thickness=0.015,
                                            points=[_point(p) for p in strips[k]],
                                            colors=colors)]))
            load_pose = _pose(x_l[k])
            poses.append(load_pose)
            entities.append(fm.SceneEntity(
                timestamp=stamp, frame_id=FRAME, id="load",
                spheres=[fm.SpherePrimitive(pose=load_pose, size=self._load_size,
                                            color=self._load_color),
                         fm.SpherePrimitive(pose=_pose(x_ld[k]), size=self._target_size,
                                            color=self._target_color)]))
            self._scene.log(fm.SceneUpdate(entities=entities), log_time=ns)
            self._poses.log(fm.PosesInFrame(timestamp=stamp, frame_id=FRAME, poses=poses),
                            log_time=ns)
            self._metrics.log({
                "t": float(metrics[k, 0]), "load_error": float(metrics[k, 1]),
                "tension": tensions[k], "thrust": thrust[k], "tilt_deg": tilt[k],
                "telemetry_age": age[k]}, log_time=ns)
            self.frames += 1

    def _color(self, rgba: tuple[int, ...]) -> fm.Color:
        """Colours are few (a cable's is quantized to bytes): made once each."""
        c = self._colors.get(rgba)
        if c is None:
            c = self._colors[rgba] = _color(rgba)
        return c

    # ------------------------------------------------------------------ events, frames
    def event(self, event: dict[str, Any]) -> None:
        t = float(event["t"])
        fields = " ".join(f"{k}={v}" for k, v in event.items() if k not in ("t", "event"))
        level = (fm.LogLevel.Error if event["event"] in ("abort", "monitor_trip")
                 else fm.LogLevel.Info)
        self._events.log(fm.Log(timestamp=_stamp(t), level=level, name="cooplift",
                                message=f"{event['event']} {fields}".strip()),
                         log_time=_ns(t))

    def log_tlog(self, path: Path, event_times: list[float] | None = None,
                 engaged: float | None = None) -> int:
        """Every frame of a tlog, decoded, one channel per message type, its wall stamp
        put on the run's time (``gcs.view.timeline``: stretched onto the events' span
        when they are given, else rebased to the first frame); returns the number of
        frames written."""
        from pymavlink import mavutil

        log = mavutil.mavlink_connection(str(path), dialect="common", robust_parsing=True)
        frames = []
        while (msg := log.recv_match()) is not None:
            if msg.get_type() != "BAD_DATA":
                frames.append(msg)
        log.close()
        if not frames:
            return 0
        span = (float(frames[0]._timestamp), float(frames[-1]._timestamp))
        timeline = Timeline.of(event_times or [], engaged, span)
        for msg in frames:
            kind = msg.get_type()
            fields = {k: _json_safe(v) for k, v in msg.to_dict().items()
                      if k != "mavpackettype"}
            fields["sysid"], fields["compid"] = msg.get_srcSystem(), msg.get_srcComponent()
            channel = self._mavlink.get(kind)
            if channel is None:
                channel = foxglove.Channel(f"/mavlink/{kind}", context=self._ctx,
                                           message_encoding="json")
                self._mavlink[kind] = channel
            channel.log(fields, log_time=_ns(max(timeline.tlog_time(msg._timestamp), 0.0)))
        return len(frames)

    def close(self) -> None:
        self._writer.close()


def _json_safe(value: Any) -> Any:
    """JSON for what pymavlink's to_dict gives: bytes as hex, non-finite floats as null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, bytes | bytearray):
        return value.hex()
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value
