"""Bad view flags and bad run folders: one line naming what, exit code 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.app.cli import main

MISSION = Path(__file__).resolve().parents[2] / "mission_configs" / "paper-circle.yaml"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("command", ["sim", "fly"])
def test_a_live_view_without_a_display_is_refused(command, monkeypatch, capsys, tmp_path):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main([command, str(MISSION), "--view", "--out", str(tmp_path / "r")]) == 2
    assert "no display" in _one_line(capsys)
    assert not (tmp_path / "r").exists()  # refused before anything ran


@pytest.mark.parametrize(("flag", "value", "says"), [
    ("--view", "flight.txt", "must end in .rrd"),
    ("--view", "no/such/folder/flight.rrd", "does not exist"),
    ("--mcap", "flight.rrd", "must end in .mcap"),
    ("--mcap", "no/such/folder/flight.mcap", "does not exist"),
])
def test_bad_view_files_are_refused(flag, value, says, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["sim", str(MISSION), flag, value]) == 2
    line = _one_line(capsys)
    assert says in line and value in line


def test_export_refuses_what_is_not_a_run(capsys, tmp_path, sim_run):
    assert main(["export", str(tmp_path / "nothing"), "--mcap"]) == 2
    assert "not a run folder" in _one_line(capsys)
    assert main(["export", str(tmp_path), "--mcap"]) == 2
    assert "no timeseries.csv" in _one_line(capsys)
    assert main(["export", str(sim_run.out)]) == 2
    assert "give --mcap, --rrd and/or --png" in _one_line(capsys)
    assert main(["export", str(sim_run.out), "--mcap", str(tmp_path / "x.rrd")]) == 2
    assert "must end in .mcap" in _one_line(capsys)


def test_export_of_an_old_run_asks_for_its_mission(capsys, tmp_path, sim_run):
    old = tmp_path / "old"
    old.mkdir()
    (old / "timeseries.csv").write_bytes((sim_run.out / "timeseries.csv").read_bytes())
    assert main(["export", str(old), "--mcap"]) == 2
    assert "--mission FILE" in _one_line(capsys)
    assert main(["export", str(old), "--mcap", "--mission", str(MISSION)]) == 0
    assert (old / "flight.mcap").exists()


def test_export_keeps_the_rows_of_a_killed_run(capsys, tmp_path, sim_run):
    cut = tmp_path / "cut"
    cut.mkdir()
    text = (sim_run.out / "timeseries.csv").read_text()
    (cut / "timeseries.csv").write_text(text[: len(text) // 2])  # a row torn in half
    (cut / "mission.yaml").write_text((sim_run.out / "mission.yaml").read_text())
    assert main(["export", str(cut), "--mcap"]) == 0
    complete = len(text[: len(text) // 2].splitlines()) - 2  # header and the torn row
    assert f"{complete} cycles" in capsys.readouterr().out


def test_a_run_without_views_loads_neither_rerun_nor_foxglove(tmp_path) -> None:
    """The flags are checked without the viewers' libraries (half a second of imports
    every ``sim`` and ``fly`` would otherwise pay)."""
    import subprocess
    import sys

    code = ("import sys\nfrom gcs.app.cli import main\n"
            f"rc = main(['sim', {str(MISSION)!r}, '--duration', '0.1', '--out', "
            f"{str(tmp_path / 'r')!r}, '--quiet', '--no-plots', '--mcap', "
            f"{str(tmp_path / 'no-such-folder' / 'f.mcap')!r}])\n"
            "rc2 = main(['sim', " + repr(str(MISSION)) + ", '--duration', '0.1', '--out', "
            + repr(str(tmp_path / 'r')) + ", '--quiet', '--no-plots'])\n"
            "print(rc, rc2, sorted(m for m in sys.modules "
            "if m.split('.')[0] in ('rerun', 'foxglove')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.stdout.strip() == "2 0 []", out.stdout + out.stderr
