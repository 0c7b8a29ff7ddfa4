"""Helpers for the closed-loop tests: build both views of a mission the way the
command line does, and run it in-process (a uniquely named module: every test
folder has its own conftest)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gcs.app.simulate import SimOutcome, build_sim_views, simulate
from gcs.mission import MissionSpec, load_mission
from gcs.mission.loader import validate_mission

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
    return simulate(spec, build_sim_views(spec), out_dir, plots=False)
