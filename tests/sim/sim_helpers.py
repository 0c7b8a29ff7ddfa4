"""Helpers for the closed-loop tests: build both views of a mission the way the
command line does, and run it in-process (a uniquely named module: every test
folder has its own conftest)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gcs.control import make_controller
from gcs.mission import MissionSpec, load_mission, views
from gcs.mission.loader import validate_mission
from gcs.mission.preflight import flat_model
from gcs.runner.simulate import SimOutcome, SimViews, simulate

ROOT = Path(__file__).resolve().parents[2]


def mission(name: str, **changes: Any) -> MissionSpec:
    """A shipped mission with nested changes, e.g. controller={"load_mass_estimate": 0.6}."""
    spec = load_mission(ROOT / "mission_configs" / f"{name}.yaml")
    data = spec.model_dump()
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key].update(value)
        else:
            data[key] = value
    return validate_mission(data, f"{name} (test)")


def run(spec: MissionSpec, out_dir: Path | None = None) -> SimOutcome:
    physics = views.physics_params(spec)
    sim_views = SimViews(
        physics=physics,
        rate_loops=views.rate_loop_params(spec),
        initial_state=views.initial_state(spec, physics),
        controller=make_controller(views.controller_config(spec), views.trajectory(spec)),
        trajectory=views.trajectory(spec),
        thrust_models=views.thrust_models(spec),
        limits=views.safety_limits(spec),
        response=views.response_model(spec),
        flat_model=None if spec.load is None else flat_model(spec, believed=True),
    )
    return simulate(spec, sim_views, out_dir, plots=False)
