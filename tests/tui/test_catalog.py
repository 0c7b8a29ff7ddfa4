"""The mission list: summaries, preflight, and bad files kept as one-line errors."""

from __future__ import annotations

from pathlib import Path

from tui_support import short_mission

from gcs.tui.catalog import load_catalog, load_entry, mission_files, run_preflight


def test_summary_and_preflight_of_a_good_mission(missions_dir: Path) -> None:
    path = short_mission(missions_dir, 3.0)
    entry = load_entry(path)
    assert entry.error is None and entry.status == "pending" and not entry.startable
    summary = dict(entry.summary)
    assert summary["vehicles"].startswith("2: quad1, quad2")
    assert summary["load"] == "point mass 0.5 kg"
    assert summary["controller"] == "cooperative"
    assert summary["trajectory"].startswith("circle: radius 2 m")
    assert summary["duration"] == "3 s"
    run_preflight(entry)
    assert entry.feasible is True and entry.startable and "peak thrust" in entry.preflight


def test_duration_override_applies(missions_dir: Path) -> None:
    entry = load_entry(short_mission(missions_dir, 30.0), duration_s=2.0)
    assert entry.spec.duration_s == 2.0 and dict(entry.summary)["duration"] == "2 s"


def test_infeasible_mission_cannot_start(missions_dir: Path) -> None:
    path = short_mission(missions_dir, 2.0, edit=lambda t: t.replace(
        "max_thrust_n: 32.0", "max_thrust_n: 10.0"))
    entry = load_entry(path)
    run_preflight(entry)
    assert entry.feasible is False and entry.status == "infeasible" and not entry.startable
    assert "thrust" in entry.preflight and "above the limit 10 N" in entry.preflight
    assert entry.why_not_startable().startswith("paper-circle: infeasible: vehicle")


def test_bad_files_become_one_line_errors(missions_dir: Path) -> None:
    short_mission(missions_dir, 3.0)
    (missions_dir / "typo.yaml").write_text(
        (missions_dir / "paper-circle.yaml").read_text().replace("duration_s:", "duraton_s:"))
    (missions_dir / "broken.yaml").write_text("vehicles: [\n")
    entries = load_catalog([missions_dir, missions_dir / "nowhere.yaml"])
    by_name = {e.path.name: e for e in entries}
    assert set(by_name) == {"paper-circle.yaml", "typo.yaml", "broken.yaml", "nowhere.yaml"}
    for name in ("typo.yaml", "broken.yaml", "nowhere.yaml"):
        e = by_name[name]
        assert e.status == "error" and not e.startable
        assert "\n" not in e.error and name in e.error
    assert "duration_s: missing required key" in by_name["typo.yaml"].error
    assert by_name["paper-circle.yaml"].error is None


def test_mission_files_deduplicates(missions_dir: Path) -> None:
    path = short_mission(missions_dir, 3.0)
    assert mission_files([missions_dir, path]) == [path]
