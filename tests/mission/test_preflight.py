"""Preflight feasibility: the first violation along the reference, with its time."""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.mission import load_mission
from gcs.mission.loader import validate_mission
from gcs.mission.preflight import preflight

ROOT = Path(__file__).resolve().parents[2]


def _spec(name: str, **section_changes):
    data = load_mission(ROOT / "mission_configs" / f"{name}.yaml").model_dump()
    for section, changes in section_changes.items():
        data[section].update(changes)
    return validate_mission(data, "test")


@pytest.mark.parametrize("name", ["paper-circle", "paper-helix", "paper-circle-free-flying",
                                  "single-quad-slung-load", "free-flying-quad"])
def test_shipped_missions_are_feasible(name: str) -> None:
    report = preflight(_spec(name))
    assert report.feasible, report.first_violation
    assert report.peak_thrust_n < 32.0


def test_nominal_values_of_the_paper_circle() -> None:
    report = preflight(_spec("paper-circle"))
    # hover alone needs (m_Q + m_l / 2) g / cos-ish > 17 N per vehicle; the circle more
    assert 17.0 < report.peak_thrust_n < 25.0
    assert 0.0 < report.min_tension_n < 0.5 * 9.81 / 2 ** 0.5 * 1.2
    assert report.samples == 3001


@pytest.mark.parametrize("changes, words", [
    ({"max_thrust_n": 15.0}, ["vehicle", "thrust", "above the limit 15 N", "t = 0.00 s"]),
    ({"max_tilt_deg": 20.0}, ["tilt", "above the limit 20 deg"]),
    ({"min_tension_n": 4.0}, ["cable", "tension", "below the limit 4 N"]),
    ({"geofence": {"min": [-1.5, -20.0, -20.0], "max": [20.0, 20.0, 0.0]}},
     ["outside the geofence"]),
])
def test_first_violation_is_named(changes, words) -> None:
    report = preflight(_spec("paper-circle", safety=changes))
    assert not report.feasible
    for w in words:
        assert w in report.first_violation, report.first_violation


def test_geofence_names_the_first_body_out() -> None:
    # everything must fly higher than 4.8 m (NED z <= -4.8); the load is at 4 m
    report = preflight(_spec("paper-circle", safety={
        "geofence": {"min": [-20.0, -20.0, -20.0], "max": [20.0, 20.0, -4.8]}}))
    assert not report.feasible
    assert report.first_violation.startswith("load: nominal position")
    assert "t = 0.00 s" in report.first_violation


def test_free_flying_quad_limits() -> None:
    report = preflight(_spec("free-flying-quad", safety={"max_thrust_n": 10.0}))
    assert not report.feasible and "thrust" in report.first_violation


def test_a_formation_whose_rotor_discs_would_touch_is_refused() -> None:
    """three-quad-circle: centres 0.98 m apart; x500 footprints 0.25 + 0.127 m each and
    a 0.1 m margin need 0.85 m. Narrower cable angles bring them to 0.51 m."""
    assert preflight(_spec("three-quad-circle")).feasible
    tight = preflight(_spec("three-quad-circle", schedule={"beta": [0.3, 0.3, 0.3]}))
    assert not tight.feasible
    assert tight.first_violation == ("vehicles 0 and 1: 0.51 m apart in formation, below the "
                                     "0.85 m their rotors and safety.separation_margin_m need")
    wide_margin = preflight(_spec("three-quad-circle", safety={"separation_margin_m": 0.3}))
    assert not wide_margin.feasible and "1.05 m" in wide_margin.first_violation


def test_a_formation_offset_with_a_load_is_refused_in_one_line() -> None:
    from gcs.mission import MissionError

    data = load_mission(ROOT / "mission_configs" / "paper-circle.yaml").model_dump()
    data["vehicles"][1]["formation_offset"] = (0.0, 1.0, 0.0)
    with pytest.raises(MissionError, match=r"vehicles\[1\].formation_offset: only without a load"):
        validate_mission(data, "test")
