"""Runs with views on, shared by the view tests: a 3 s paper circle in ``sim`` and in
lockstep ``fly`` (so there are events and a tlog), each with ``--view FILE.rrd`` and
``--mcap FILE``, through the command line."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from support.ports import free_port_bases

from gcs.app.cli import main

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "mission_configs" / "paper-circle.yaml"


@dataclass(frozen=True)
class ViewedRun:
    out: Path
    rrd: Path
    mcap: Path
    exit_code: int


def _run(tmp: Path, command: str) -> ViewedRun:
    out = tmp / command
    rrd, mcap = tmp / f"{command}.rrd", tmp / f"{command}.mcap"
    args = [command, str(MISSION), "--duration", "3", "--out", str(out), "--quiet",
            "--no-plots", "--view", str(rrd), "--mcap", str(mcap)]
    if command == "fly":
        (base,) = free_port_bases(1, 40)
        args += ["--port-base", str(base), "--gcs-port-base", str(base + 20),
                 "--mocap-port", str(base + 39)]
    return ViewedRun(out, rrd, mcap, main(args))


@pytest.fixture(scope="session")
def sim_run(tmp_path_factory: pytest.TempPathFactory) -> ViewedRun:
    return _run(tmp_path_factory.mktemp("view"), "sim")


@pytest.fixture(scope="session")
def fly_run(tmp_path_factory: pytest.TempPathFactory) -> ViewedRun:
    return _run(tmp_path_factory.mktemp("view"), "fly")
