"""The ``ground_to_ground`` section: what it needs, in one line each."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from gcs.mission import MissionError, load_mission

ROOT = Path(__file__).resolve().parents[2]


def _variant(tmp_path: Path, name: str, **changes: object) -> Path:
    raw = yaml.safe_load((ROOT / "mission_configs" / f"{name}.yaml").read_text())
    raw.update(changes)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.mark.parametrize("changes,expected", [
    ({"load": None, "controller": {"kind": "free-flying-quad"}, "schedule": None},
     "ground_to_ground: needs a load"),
    ({"initial": {"ground_start": True}}, "leave initial.ground_start"),
    ({"initial": {"offset": [1.0, 0.0, 0.0]}}, "initial.offset"),
    ({"ground_to_ground": {"touchdown_speed_mps": 0.5}}, "touchdown_speed_mps"),
    ({"ground_to_ground": {"stand_ratio": 1.2}}, "stand_ratio"),
])
def test_a_bad_ground_to_ground_mission_is_one_line(tmp_path: Path, changes: dict,
                                                    expected: str) -> None:
    path = _variant(tmp_path, "paper-ground-to-ground", **changes)
    with pytest.raises(MissionError) as info:
        load_mission(path)
    assert expected in str(info.value) and "\n" not in str(info.value)


def test_a_load_mission_starts_on_the_ground_only_with_the_section(tmp_path: Path) -> None:
    path = _variant(tmp_path, "paper-circle", initial={"ground_start": True})
    with pytest.raises(MissionError, match="with a ground_to_ground section"):
        load_mission(path)


def test_check_covers_the_lift_and_the_set_down_not_only_the_carried_reference(
        tmp_path: Path) -> None:
    """A lift too quick for the tilt limit is refused by preflight at its own time."""
    from gcs.mission import views
    from gcs.mission.preflight import preflight

    path = _variant(tmp_path, "paper-ground-to-ground",
                    ground_to_ground={"target": [3.0, 0.0], "lift_s": 0.6,
                                      "lift_speed_mps": 30.0})
    spec = load_mission(path)
    report = preflight(spec)
    assert not report.feasible and "above the limit" in report.first_violation
    t = float(report.first_violation.rsplit("t = ", 1)[1].split(" s")[0])
    plan = views.pickup_plan(spec)
    assert plan.starts["lift"] <= t < plan.starts["carry"]  # in the lift segment
    assert preflight(load_mission(ROOT / "mission_configs" / "paper-ground-to-ground.yaml")
                     ).feasible
