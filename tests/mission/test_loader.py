"""Mission files: every shipped one loads; every kind of bad input is one line naming
the file and the key path (in-process here; through the real CLI in tests/cli)."""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.mission import CONTROLLER_KINDS, MissionError, load_mission, with_overrides

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = sorted((ROOT / "mission_configs").glob("*.yaml"))
BASE = (ROOT / "mission_configs" / "paper-circle.yaml").read_text()
REQUIRED_NAMES = {"paper-circle", "paper-circle-ideal-thrust", "paper-circle-free-flying",
                  "paper-helix", "paper-helix-free-flying", "single-quad-slung-load",
                  "free-flying-quad"}


def test_the_paper_missions_exist() -> None:
    assert REQUIRED_NAMES <= {p.stem for p in MISSIONS}


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_shipped_missions_load(path: Path) -> None:
    spec = load_mission(path)
    assert spec.name == path.stem
    assert spec.controller.kind in CONTROLLER_KINDS
    assert spec.duration_s > 0


def test_profile_values_reach_the_mission() -> None:
    spec = load_mission(ROOT / "mission_configs" / "paper-circle.yaml")
    assert spec.load is not None and spec.load.mass == 0.5
    assert [v.airframe.mass for v in spec.vehicles] == [1.5, 1.5]
    assert spec.vehicles[0].airframe.max_thrust_n == 32.0
    assert spec.initial.offset == (3.0, -2.0, 2.0)
    # sections the ground station uses later default sensibly
    assert spec.monitor.telemetry_timeout_s == 0.5
    assert spec.bridge.sysid_start == 1


def _replace(old: str, new: str) -> str:
    assert old in BASE, old
    return BASE.replace(old, new)


TWO_VEHICLES = ("vehicles:\n  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}\n"
                "  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0}")

# (text, substring the message must contain: the key path or the cause)
BAD = {
    "unknown-top-key": (BASE + "\nfoo: 1\n", "foo: unknown key"),
    "unknown-nested-key": (_replace("max_tilt_deg: 60.0", "max_tilt_deg: 60.0\n  max_tlit: 3"),
                           "safety.max_tlit: unknown key"),
    "unknown-trajectory-key": (_replace("radius: 2.0 ", "radius: 2.0\n  radus: 2.0 "),
                               "trajectory.radus: unknown key"),
    "wrong-type": (_replace("duration_s: 30.0", "duration_s: long"), "duration_s: expected"),
    "string-number": (_replace("radius: 2.0 ", "radius: '2.0' "), "trajectory.radius"),
    "bool-number": (_replace("radius: 2.0 ", "radius: true "), "trajectory.radius"),
    "negative-mass": (_replace("load: point-mass-500g", "load: {mass: -0.5}"),
                      "load.mass: expected greater than 0"),
    "zero-cable": (_replace("airframe: x500, cable_length: 1.0", "airframe: x500, cable_length: 0"),
                   "vehicles[0].cable_length"),
    "beta-too-big": (_replace("beta: [0.7853981633974483, 0.7853981633974483]",
                              "beta: [1.6, 0.7]"), "schedule.beta[0]: expected an angle"),
    "beta-zero": (_replace("beta: [0.7853981633974483, 0.7853981633974483]",
                           "beta: [0.7, 0.0]"), "schedule.beta[1]"),
    "beta-count": (_replace("beta: [0.7853981633974483, 0.7853981633974483]", "beta: [0.7]"),
                   "schedule.beta: expected 2 angles"),
    "missing-field": (_replace("duration_s: 30.0\n", ""), "duration_s: missing required key"),
    "missing-nested": (_replace("  radius: 2.0           # m, A\n", ""),
                       "trajectory.radius: missing"),
    "bad-kind": (_replace("kind: circle ", "kind: square "), "trajectory.kind: expected one of"),
    "bad-controller": (_replace("  kind: cooperative\n", "  kind: magic\n"), "controller.kind"),
    "nan": (_replace("duration_s: 30.0", "duration_s: .nan"), "duration_s: expected a finite"),
    "inf": (_replace("radius: 2.0 ", "radius: .inf "), "trajectory.radius: expected a finite"),
    "huge": (_replace("radius: 2.0 ", "radius: 1e300 "), "trajectory.radius"),
    "huge-int": (_replace("seed: 0", "seed: 1" + "0" * 400), "simulation.seed"),
    "yaml-syntax": (_replace("vehicles:", "vehicles: [\n"), "YAML error"),
    "top-level-list": ("- 1\n- 2\n", "top level must be a mapping"),
    "empty-file": ("", "top level must be a mapping"),
    "alias": ("a: &x [1, 2]\nb: *x\n", "aliases"),
    "alias-bomb": ("a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a]\n"
                   "c: [*b, *b, *b, *b, *b, *b, *b, *b]\n", "aliases"),
    "duplicate-key": (BASE + "\nduration_s: 5.0\n", "duplicate key 'duration_s'"),
    "python-tag": (BASE + "\nx: !!python/object/apply:os.system ['true']\n", "constructor"),
    "deep-nesting": ("a: " + "[" * 3000 + "]" * 3000 + "\n", "nesting"),
    "unknown-profile": (_replace("load: point-mass-500g", "load: nonexistent"),
                        "load: no load profile 'nonexistent'"),
    "path-traversal": (_replace("load: point-mass-500g", "load: ../../etc/passwd"),
                       "expected a profile name"),
    "bad-override": (_replace("airframe: x500, cable",
                              "airframe: {profile: x500, mass: -1}, cable"),
                     "mass: expected greater than 0"),
    "short-vector": (_replace("offset: [3.0, -2.0, 2.0]", "offset: [3.0, -2.0]"),
                     "initial.offset: too few items"),
    "geofence-order": (_replace("min: [-20.0, -20.0, -20.0]", "min: [30.0, -20.0, -20.0]"),
                       "safety.geofence"),
    "rates": (_replace("control_rate_hz: 100.0", "control_rate_hz: 300.0"), "simulation"),
    "vehicles-not-list": (_replace(TWO_VEHICLES, "vehicles: 2"), "vehicles: expected a valid list"),
    "no-load-cooperative": (_replace("load: point-mass-500g", "load: null"), "load: required"),
    "bad-motor-limits": (_replace("airframe: x500, cable",
                                  "airframe: {profile: x500, motor: {thrust_min_n: 9.0}}, cable"),
                         "motor"),
    "binary": ("\x00\x01", "binary.yaml"),
    "derivative-combination": (_replace("  kind: cooperative\n",
                                        "  kind: cooperative\n"
                                        "  cable_direction_derivative: filtered\n"),
                               "controller.r_star_derivative"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_mission_is_one_line_naming_file_and_key(name: str, tmp_path: Path) -> None:
    text, expected = BAD[name]
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    with pytest.raises(MissionError) as info:
        load_mission(path)
    message = str(info.value)
    assert "\n" not in message
    assert expected in message
    assert str(path) in message or "profiles" in message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MissionError, match="cannot read"):
        load_mission(tmp_path / "nope.yaml")


def test_overrides_are_validated() -> None:
    spec = load_mission(ROOT / "mission_configs" / "paper-circle.yaml")
    short = with_overrides(spec, controller="cooperative-ideal-thrust", duration_s=5.0)
    assert short.controller.kind == "cooperative-ideal-thrust" and short.duration_s == 5.0
    assert spec.duration_s == 30.0  # the original is untouched
    with pytest.raises(MissionError, match="controller.kind"):
        with_overrides(spec, controller="free-flying-quad")  # needs load: null
