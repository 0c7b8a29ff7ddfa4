"""Nothing compiles, or even loads from the cache, once a run has prepared its kernels
(``gcs.app.kernels``): a ground station that stops to compile while its links and
the vehicles' clocks run aborts its flight (the first ``make demo`` on a fresh clone
did). And a fresh clone's first flight, on an empty cache, completes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

from gcs.app import kernels
from gcs.app.cli import main

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "mission_configs"


def _specializations() -> dict[str, int]:
    """Every compiled kernel of the project and how many type signatures it holds."""
    found: dict[str, int] = {}
    for name, module in list(sys.modules.items()):
        if module is None or not name.startswith(("gcs", "sim_bridge")):
            continue
        for attr, value in vars(module).items():
            if isinstance(value, CPUDispatcher):
                found[f"{name}.{attr}"] = len(value.overloads)
    return found


@pytest.fixture
def after_prepare(monkeypatch):
    """The kernels' signatures as they stood when the run finished preparing them."""
    seen: list[dict[str, int]] = []
    real = kernels.prepare

    def spy(*args, **kwargs):
        count = real(*args, **kwargs)
        seen.append(_specializations())
        return count

    for module in ("gcs.app.simulate", "gcs.app.fly", "gcs.app.fly_cli"):
        monkeypatch.setattr(f"{module}.prepare", spy, raising=False)
    return seen


def _late(seen: list[dict[str, int]]) -> list[str]:
    assert seen, "the run never prepared its kernels"
    now = _specializations()
    return sorted(k for k, n in now.items() if n > seen[-1].get(k, 0))


SIM_MISSIONS = ["paper-circle.yaml", "paper-circle-ideal-thrust.yaml",
                "paper-circle-free-flying.yaml", "paper-helix.yaml", "free-flying-quad.yaml",
                "single-quad-slung-load.yaml", "three-quad-circle.yaml"]


@pytest.mark.parametrize("mission", SIM_MISSIONS)
def test_sim_adds_no_kernel_after_preparing(mission, after_prepare, tmp_path) -> None:
    code = main(["sim", str(MISSIONS / mission), "--duration", "0.3", "--out", str(tmp_path),
                 "--no-plots", "--quiet"])
    assert code == 0
    assert _late(after_prepare) == []


@pytest.mark.parametrize("mission", ["paper-circle.yaml", "free-flying-quad.yaml",
                                     "three-quad-circle.yaml", "paper-circle-free-flying.yaml"])
def test_fly_adds_no_kernel_after_preparing(mission, after_prepare, tmp_path) -> None:
    from support.ports import free_port_bases

    (base,) = free_port_bases(1, span=40)
    code = main(["fly", str(MISSIONS / mission), "--duration", "0.5", "--out", str(tmp_path),
                 "--no-plots", "--quiet", "--port-base", str(base),
                 "--gcs-port-base", str(base + 10), "--mocap-port", str(base + 30)])
    assert code == 0
    assert _late(after_prepare) == []


def test_first_flight_on_an_empty_cache_completes(tmp_path) -> None:
    """The README's main command as a newcomer runs it: nothing cached yet."""
    from support.ports import free_port_bases

    (base,) = free_port_bases(1, span=40)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty-cache"))
    r = subprocess.run([sys.executable, "-m", "gcs", "fly", str(MISSIONS / "paper-circle.yaml"),
                        "--duration", "2", "--out", str(tmp_path / "run"), "--no-plots",
                        "--port-base", str(base), "--gcs-port-base", str(base + 10),
                        "--mocap-port", str(base + 30)],
                       capture_output=True, text=True, timeout=600, env=env, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    assert "compiling the Numba kernels" in r.stderr  # it said what it was doing
    assert "kernels of paper-circle ready" in r.stderr
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert m["completed"] and m["kernels_compiled"] > 0
    assert m["pacing"]["stalls"] == 0
