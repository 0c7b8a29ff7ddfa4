"""Benchmark of a user's first run and of what a user's fresh process sees (prints figures).

1. First run: ``cooplift sim`` and ``cooplift fly`` of the paper circle as fresh
   processes on an empty Numba cache (``NUMBA_CACHE_DIR`` set to a new folder, as a
   fresh clone has): the time to prepare the kernels before the mission starts
   (target <= 10 s on 2 cores), the whole overhead around the mission (imports,
   preflight, kernels, outputs), and whether the flight completed.
2. Warm cache, fresh processes (``--repeat`` each): the loop's real-time factor
   (metrics.json sim_seconds / wall_seconds, the figure in-process benchmarks give)
   next to the whole process's (mission seconds / the process's wall time, imports,
   kernel loading and outputs included). Targets: sim >= 50x, fly >= 10x.

    .venv/bin/python bench/firstrun.py [--repeat 3] [--duration 30] [--skip-cold]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "mission_configs" / "paper-circle.yaml"
PY = [sys.executable, "-m", "gcs"]
FLY_PORTS = ["--port-base", "36780", "--gcs-port-base", "36740", "--mocap-port", "36800"]


def run(command: str, duration: float, out: Path, cache: Path | None) -> tuple[dict, float]:
    """One fresh ``cooplift`` process; (its metrics.json, its wall time)."""
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    argv = PY + [command, str(MISSION), "--duration", f"{duration:g}", "--out", str(out),
                 "--no-plots", "--quiet"] + (FLY_PORTS if command == "fly" else [])
    t0 = time.perf_counter()
    r = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=ROOT)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} exited {r.returncode}: {r.stderr.strip()}")
    return json.loads((out / "metrics.json").read_text()), wall


def cold(duration: float) -> None:
    print("first run (empty kernel cache, fresh process each):")
    for command in ("sim", "fly"):
        with tempfile.TemporaryDirectory() as tmp:
            m, wall = run(command, duration, Path(tmp) / "out", Path(tmp) / "cache")
        before = wall - m["wall_seconds"]  # imports, preflight, kernels (and the outputs)
        print(f"  {command}: {before:.1f} s from the process start to the mission's end "
              f"minus the mission itself, of which {m['kernels_prepare_s']:.1f} s preparing "
              f"the kernels ({m['kernels_compiled']} compiled); whole process {wall:.1f} s; "
              f"completed {m['completed']}, final load error {m['final_load_error_m']:.4f} m")


def warm(duration: float, repeat: int) -> None:
    print(f"warm cache, fresh processes ({repeat} each, {duration:g} s paper circle):")
    for command, target in (("sim", 50.0), ("fly", 10.0)):
        loop, whole, prep = [], [], []
        with tempfile.TemporaryDirectory() as tmp:
            run(command, 0.5, Path(tmp) / "w", None)  # this clone's cache is warm
            for k in range(repeat):
                m, wall = run(command, duration, Path(tmp) / f"r{k}", None)
                loop.append(m["sim_seconds"] / m["wall_seconds"])
                whole.append(m["sim_seconds"] / wall)
                prep.append(m["kernels_prepare_s"])
        print(f"  {command}: loop {np.median(loop):.1f}x real time (best {max(loop):.1f}x), "
              f"whole process {np.median(whole):.1f}x (best {max(whole):.1f}x), kernels "
              f"loaded in {np.median(prep):.2f} s; target {target:g}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--skip-cold", action="store_true")
    args = ap.parse_args()
    if not args.skip_cold:
        cold(args.duration)
    warm(args.duration, args.repeat)


if __name__ == "__main__":
    main()
