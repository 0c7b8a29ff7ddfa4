"""Suite-wide set-up: compile the Numba kernels once before any test runs.

On a fresh clone Numba has no cache yet, and the first test to touch the plant or
the controller would spend tens of seconds compiling inside its own timing (a
lockstep or real-time test would then see a stalled peer). A short in-process
run of each kind of mission compiles and caches every kernel up front.

Being here (``tests/`` has no ``__init__.py``) it also puts ``tests/`` on sys.path in
pytest's default import mode: the shared helpers import as ``support.<module>``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WARM_UP_MISSIONS = ("paper-circle.yaml", "paper-circle-ideal-thrust.yaml",
                    "paper-circle-free-flying.yaml", "free-flying-quad.yaml")


def pytest_sessionstart(session) -> None:
    from gcs.app.cli import main

    start = time.perf_counter()
    print("compiling the Numba kernels (cached after the first run) ...", end="",
          file=sys.stderr, flush=True)
    with tempfile.TemporaryDirectory() as out:
        for name in WARM_UP_MISSIONS:
            code = main(["sim", str(ROOT / "mission_configs" / name), "--duration", "0.2",
                         "--out", str(Path(out) / name), "--no-plots", "--quiet"])
            if code != 0:
                raise RuntimeError(f"warm-up run of {name} exited {code}")
    print(f" {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)
