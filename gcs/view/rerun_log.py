"""A live 3-D view of a flight in Rerun (rerun-sdk): the scene of ``gcs.view.scene``
logged on the ``sim_time`` timeline (the run's time: the events' ``t``; a ``fly``'s rows,
which count from its engagement, are shifted by ``row_offset``), one row per cycle.

Entity paths (every one is written by every run; tests/view reads them back):

- ``world``: NED, z down (``ViewCoordinates.RIGHT_HAND_Z_DOWN``); ``world/geofence``
  (the mission's box, when it has one) and ``world/load/reference_path`` (static)
- ``world/vehicle/{i}``: the body's pose; under it ``body`` (a box spanning the rotors,
  static) and ``thrust`` (the thrust force as an arrow in the body frame)
- ``world/cables``: one strip per cable, coloured by tension (slack in red)
- ``world/load`` and ``world/load/target``: the load (or vehicle 0 without a load) and
  its reference point; ``world/load/trail``, ``world/vehicle_ref/{i}/trail``: the last
  ``TRAIL_S`` of the load and of each vehicle's reference
- ``plots/load_error``, ``plots/tension``, ``plots/thrust``, ``plots/tilt``,
  ``plots/telemetry_age`` (one series per vehicle), ``log/phase`` (the run's events)

Rows come in batches (``gcs.view.views``: at most every ``FLUSH_S`` of the run's time
and ``WALL_FLUSH_S`` of wall time) and go out as columns (``send_columns``): one call
per entity per batch instead of one per entity per cycle keeps logging a few percent
of a lockstep ``fly`` cycle (``bench/view.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .display import check_target
from .scene import (
    GEOFENCE_RGBA,
    LOAD_RGBA,
    REFERENCE_RGBA,
    SceneBatch,
    SceneSpec,
    body_thrust_vectors,
    geofence_edges,
)

TIMELINE = "sim_time"

TRAIL_S = 5.0
APPLICATION_ID = "cooplift"


def _eye(spec: SceneSpec) -> rrb.EyeControls3D | None:
    """A camera on the flight (the reference path), not on the geofence's box, which
    would fit the view and leave the vehicles specks: from the south-west, above."""
    path = spec.reference_path
    if not len(path):
        return None
    centre = path.mean(axis=0)
    reach = max(float(np.ptp(path[:, :2], axis=0).max()) / 2.0, 1.0) + 1.5
    eye = centre + reach * np.array([-1.6, -1.4, -1.1])  # NED: -z is up
    return rrb.EyeControls3D(position=eye, look_target=centre, eye_up=[0.0, 0.0, -1.0])


def blueprint(spec: SceneSpec) -> rrb.Blueprint:
    """The 3-D scene on the left, the time series stacked on the right, the phase log
    below them."""
    plots = [rrb.TimeSeriesView(origin=f"plots/{name}", name=title) for name, title in
             (("load_error", "load error (m)"), ("tension", "cable tension (N)"),
              ("thrust", "thrust (N)"), ("tilt", "tilt (deg)"),
              ("telemetry_age", "telemetry age (s)"))]
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(rrb.Spatial3DView(origin="world", name="flight",
                                             eye_controls=_eye(spec)),
                           rrb.Vertical(*plots), column_shares=[3, 2]),
            rrb.TextLogView(origin="log", name="phases"), row_shares=[5, 1]),
        collapse_panels=True)


class RerunView:
    """``log_batch(SceneBatch)`` (from ``gcs.view.views.RunViews`` or an export),
    ``event(dict)`` for each event, ``close()``."""

    def __init__(self, spec: SceneSpec, target: str, run_name: str) -> None:
        """``target``: ``""`` spawns the viewer, otherwise an .rrd path to write."""
        check_target(target)
        self.spec = spec
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=run_name)
        if target == "":
            self.rec.spawn(default_blueprint=blueprint(spec))
        else:
            self.rec.save(target, default_blueprint=blueprint(spec))
        self._trail: list[SceneBatch] = []
        self.frames = 0
        self.row_offset = 0.0  # run time of the rows' t = 0 (a fly's engagement)
        self._log_static()

    # ------------------------------------------------------------------ static
    def _log_static(self) -> None:
        rec, spec = self.rec, self.spec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        if len(spec.reference_path):
            rec.log("world/load/reference_path",
                    rr.LineStrips3D([spec.reference_path], colors=[REFERENCE_RGBA],
                                    radii=0.01), static=True)
        if spec.geofence is not None:
            rec.log("world/geofence", rr.LineStrips3D(geofence_edges(spec.geofence),
                                                      colors=[GEOFENCE_RGBA], radii=0.01),
                    static=True)
        for i in range(spec.n):
            a = spec.arm_length[i]
            rec.log(f"world/vehicle/{i}/body",
                    rr.Boxes3D(half_sizes=[[a, a, 0.04]], colors=[spec.vehicle_rgba(i)],
                               fill_mode="solid", labels=[f"vehicle {i + 1}"]), static=True)
            rec.log(f"world/vehicle/{i}/thrust",
                    rr.Arrows3D.from_fields(colors=[spec.vehicle_rgba(i)], radii=0.012),
                    static=True)
        rec.log("world/load", rr.Points3D.from_fields(colors=[LOAD_RGBA], radii=0.06),
                static=True)
        rec.log("world/load/target", rr.Points3D.from_fields(colors=[REFERENCE_RGBA], radii=0.03),
                static=True)
        names = [f"vehicle {i + 1}" for i in range(spec.n)]
        colors = [spec.vehicle_rgba(i) for i in range(spec.n)]
        rec.log("plots/load_error", rr.SeriesLines(names=["|x_l - x_ld|"]), static=True)
        for name in ("tension", "thrust", "tilt", "telemetry_age"):
            rec.log(f"plots/{name}", rr.SeriesLines(names=names, colors=colors), static=True)

    # ------------------------------------------------------------------ per cycle
    def event(self, event: dict[str, Any]) -> None:
        fields = " ".join(f"{k}={v}" for k, v in event.items() if k not in ("t", "event"))
        self.rec.set_time(TIMELINE, duration=float(event["t"]))
        level = "ERROR" if event["event"] in ("abort", "monitor_trip") else "INFO"
        self.rec.log("log/phase", rr.TextLog(f"{event['event']} {fields}".strip(),
                                             level=level))

    def log_batch(self, b: SceneBatch) -> None:
        """One ``send_columns`` per entity for the batch's rows."""
        rec, n, rows = self.rec, self.spec.n, b.rows
        times = [rr.TimeColumn(TIMELINE, duration=b.t + self.row_offset)]
        for i in range(n):
            rec.send_columns(f"world/vehicle/{i}", indexes=times, columns=rr.Transform3D.columns(
                translation=b.x_quad[:, i], quaternion=b.quat_xyzw[:, i]))
            rec.send_columns(f"world/vehicle/{i}/thrust", indexes=times,
                             columns=rr.Arrows3D.columns(
                                 vectors=body_thrust_vectors(b.thrust_n[:, i])))
        if self.spec.has_load:
            rec.send_columns("world/cables", indexes=times, columns=rr.LineStrips3D.columns(
                strips=b.cable_strips().reshape(rows * n, 2, 3),
                colors=b.cable_rgba.reshape(rows * n, 4)).partition([n] * rows))
        rec.send_columns("world/load", indexes=times,
                         columns=rr.Points3D.columns(positions=b.x_l))
        referenced = not np.isnan(b.x_ld).all()  # the bridge's view has no reference
        plots = [("tension", b.tensions), ("thrust", b.thrust_n), ("tilt", b.tilt_deg),
                 ("telemetry_age", b.sample_age)]
        if referenced:
            rec.send_columns("world/load/target", indexes=times,
                             columns=rr.Points3D.columns(positions=b.x_ld))
            plots.append(("load_error", b.e_l_norm[:, None]))
        for name, values in plots:
            rec.send_columns(f"plots/{name}", indexes=times,
                             columns=rr.Scalars.columns(scalars=values))
        self._log_trails(b)
        self.frames += rows

    def _log_trails(self, b: SceneBatch) -> None:
        """The last TRAIL_S as one strip per entity, at the batch's last instant."""
        self._trail.append(b)
        start = b.t[-1] - TRAIL_S
        while len(self._trail) > 1 and self._trail[0].t[-1] < start:
            self._trail.pop(0)
        t = np.concatenate([p.t for p in self._trail])
        keep = t >= start
        self.rec.set_time(TIMELINE, duration=float(b.t[-1]) + self.row_offset)
        load = np.concatenate([p.x_l for p in self._trail])[keep]
        self.rec.log("world/load/trail", rr.LineStrips3D([load], colors=[LOAD_RGBA],
                                                         radii=0.008))
        refs = np.concatenate([p.x_quad_ref for p in self._trail])[keep]
        if np.isnan(refs).all():
            return
        for i in range(self.spec.n):
            self.rec.log(f"world/vehicle_ref/{i}/trail",
                         rr.LineStrips3D([refs[:, i]], colors=[self.spec.vehicle_rgba(i)],
                                         radii=0.005))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
