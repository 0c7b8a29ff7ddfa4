"""A 3-D snapshot of the scene as a PNG (matplotlib): the same scene the Rerun view and
the MCAP file show (``gcs.view.scene``), at one instant, for documents and run folders.

Drawn with altitude up (NED's -z) and north and east as the paper's figures do: the
load's reference path, the load's trail over the last ``TRAIL_S``, each vehicle as its
rotor cross rotated by its attitude with its thrust arrow and its trail, the cables coloured by
tension (slack in red) and the geofence.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gcs.control.state import quat_to_rotation  # noqa: E402

from .scene import (  # noqa: E402
    GEOFENCE_RGBA,
    LOAD_RGBA,
    REFERENCE_RGBA,
    THRUST_ARROW_M_PER_N,
    SceneBatch,
    SceneSpec,
    geofence_edges,
)

SNAPSHOT_FILE = "scene_3d.png"
TRAIL_S = 6.0


def _rgb(rgba: object) -> tuple[float, ...]:
    return tuple(float(c) / 255.0 for c in np.asarray(rgba)[:3])


def _up(p: np.ndarray) -> np.ndarray:
    """NED points to the plot's (north, east, up)."""
    q = np.array(p, dtype=float)
    q[..., 2] = -q[..., 2]
    return q


def render_snapshot(batch: SceneBatch, spec: SceneSpec, path: Path, title: str,
                    row: int = -1) -> Path:
    """The scene at ``batch``'s row ``row`` (default: the last), written to ``path``."""
    k = row % batch.rows
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    if len(spec.reference_path):
        ref = _up(spec.reference_path)
        ax.plot(*ref.T, color=_rgb(REFERENCE_RGBA), lw=1.0, ls="--", label="load reference")
    trail = batch.t >= batch.t[k] - TRAIL_S
    trail[k + 1:] = False
    load_trail = _up(batch.x_l[trail])
    ax.plot(*load_trail.T, color="0.25", lw=1.4, label=f"load, last {TRAIL_S:g} s")
    load = _up(batch.x_l[k])
    ax.scatter(*load, s=90, color=_rgb(LOAD_RGBA), edgecolors="0.2", depthshade=False,
               label="load")
    if spec.has_load:
        for i in range(spec.n):
            seg = _up(np.array([batch.x_quad[k, i], batch.x_l[k]]))
            ax.plot(*seg.T, color=_rgb(batch.cable_rgba[k, i]), lw=2.2)
    rotations = quat_to_rotation(batch.quat_xyzw[k][:, [3, 0, 1, 2]])  # (w, x, y, z)
    for i in range(spec.n):
        color = _rgb(spec.vehicle_rgba(i))
        R = rotations[i]
        centre = batch.x_quad[k, i]
        a = spec.arm_length[i]
        for arm in (np.array([a, a, 0.0]), np.array([a, -a, 0.0])):  # the X of the rotors
            ends = _up(np.array([centre + R @ arm, centre - R @ arm]))
            ax.plot(*ends.T, color=color, lw=3.0)
        ax.plot(*_up(batch.x_quad[trail, i]).T, color=color, lw=0.8, alpha=0.6)
        thrust = R @ np.array([0.0, 0.0, -THRUST_ARROW_M_PER_N * batch.thrust_n[k, i]])
        c, t = _up(centre), thrust * np.array([1.0, 1.0, -1.0])
        ax.quiver(*c, *t, color=color, lw=1.5, arrow_length_ratio=0.2)
        ax.text(*(c + np.array([0.0, 0.0, 0.15])), f"{i + 1}", color=color, fontsize=9)
    if spec.geofence is not None:
        for edge in geofence_edges(spec.geofence):
            ax.plot(*_up(edge).T, color=_rgb(GEOFENCE_RGBA), lw=0.6, alpha=0.5)
    pts = np.vstack([_up(batch.x_quad[k]), load[None, :], load_trail,
                     _up(spec.reference_path) if len(spec.reference_path) else load[None, :]])
    centre, half = pts.mean(axis=0), max(np.ptp(pts, axis=0).max() / 2.0, 0.5) * 1.1
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half), xlabel="north [m]", ylabel="east [m]",
           zlabel="up [m]")
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(f"{title}\nt = {batch.t[k]:.2f} s; cables by tension "
                 f"(red: at or below {spec.min_tension_n:g} N); arrows: thrust", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_scene_snapshot(mission: object, header: list[str], data: np.ndarray, out_dir: Path,
                         title: str) -> Path | None:
    """``scene_3d.png`` of a run's last instant, from its rows (``timeseries.csv``
    columns); None for a run without rows."""
    if not len(data):
        return None
    spec = SceneSpec.of_mission(mission)
    return render_snapshot(SceneBatch.of_columns(data, header, spec), spec,
                           Path(out_dir) / SNAPSHOT_FILE, title)
