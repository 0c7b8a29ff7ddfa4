"""Fixtures for the ground-station tests: real UDP on loopback against the real bridge.

Each flight gets its own block of ports (away from PX4's defaults and from the
other test folders' blocks), so the tests can run beside each other.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from support.ports import free_port_bases

from gcs.app.fly import FlyOptions, FlyOutcome, fly
from gcs.app.fly_setup import Ports, fly_views
from gcs.mission import load_mission, with_overrides

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "mission_configs"
PROFILES = MISSIONS / "profiles"


def port_block() -> Ports:
    """Bridge binds base + i, the link listens on base + 20 + i; 40 probed free ports."""
    (base,) = free_port_bases(1, 40)
    return Ports(vehicle_base=base, gcs_base=base + 20, mocap=base + 39)


def mission_variant(tmp_path: Path, name: str, **changes: object) -> Path:
    """A copy of ``mission_configs/<name>.yaml`` with top-level sections changed
    (dicts are merged one level deep), written into ``tmp_path``."""
    raw = yaml.safe_load((MISSIONS / f"{name}.yaml").read_text())
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(raw.get(key), dict):
            raw[key] = {**raw[key], **value}
        else:
            raw[key] = value
    path = tmp_path / f"{name}-variant.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def load(path: Path, duration_s: float | None = None):
    spec = load_mission(path, profiles_dir=PROFILES)
    return with_overrides(spec, duration_s=duration_s) if duration_s is not None else spec


def fly_mission(path: Path, out_dir: Path, duration_s: float | None = None,
                **options: object) -> FlyOutcome:
    """Fly a mission against an embedded bridge (thread, lockstep unless told)."""
    spec = load(path, duration_s)
    opts = FlyOptions(out_dir=out_dir, ports=port_block(), plots=False, **options)
    return fly(spec, fly_views(spec), opts)


@pytest.fixture
def missions() -> Path:
    return MISSIONS
