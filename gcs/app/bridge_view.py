"""``cooplift bridge --view``: the simulator's ground truth in the Rerun view.

The bridge knows the true state (vehicles, load, cable tensions, rotor thrusts) but not
the ground station's reference, whose clock it does not share: its view has the scene
and the tensions, thrust and tilt plots, without a reference or a load error (those
are in the ground station's own view, ``fly --view``). Sampled on the bridge's loop
thread every ``PERIOD_S`` of simulated time, between physics steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from gcs.mission import MissionSpec
from gcs.runner.cycle import rotations, tilt_deg
from gcs.view.rerun_log import RerunView
from gcs.view.scene import SceneSpec
from gcs.view.views import RunViews

PERIOD_S = 0.02  # 50 Hz of simulated time


@dataclass(frozen=True)
class TruthRecord:
    """The fields of ``gcs.runner.recorder.CycleRecord`` that a scene is built from."""

    t: float
    x_l: np.ndarray
    x_ld: np.ndarray
    x_quad: np.ndarray
    x_quad_ref: np.ndarray
    quat: np.ndarray
    thrust_n: np.ndarray
    tensions: np.ndarray
    tilt_deg: np.ndarray
    sample_age: np.ndarray | None = None


def truth_record(engine: object) -> TruthRecord:
    plant = engine.plant
    x_quads, _, quat, _, x_l, _ = plant.snapshot()
    n = plant.n
    unknown = np.full(3, math.nan)
    return TruthRecord(
        t=engine.now, x_l=x_l if x_l is not None else x_quads[0], x_ld=unknown,
        x_quad=x_quads, x_quad_ref=np.full((n, 3), math.nan), quat=quat,
        thrust_n=np.asarray(plant.state.motor_thrust, dtype=float).sum(axis=1),
        tensions=(np.array(plant.tensions, dtype=float) if plant.physics.has_load
                  else np.full(n, math.nan)),
        tilt_deg=tilt_deg(rotations(quat)))  # as the ground station's records


def attach_view(bridge: object, spec: MissionSpec, target: str) -> RunViews:
    """Open the view (``""``: the viewer; else an .rrd path) and feed it from the
    bridge's loop, batched as a run's views are; close it after the bridge stopped."""
    scene = replace(SceneSpec.of_mission(spec), reference_path=np.empty((0, 3)))
    views = RunViews.started(scene, [RerunView(scene, target, f"{spec.name}-bridge")])
    bridge.engine.observe(lambda engine: views.record(truth_record(engine)), PERIOD_S)
    return views
