"""Which modules one ``cooplift fly`` control cycle passes through (prints the list).

Flies the paper circle against the embedded bridge in lockstep and, for one cycle in
the middle of the FLY phase, records every Python function the ground station's thread
enters (``sys.setprofile``; the bridge's own thread is not traced). Prints the distinct
project modules (gcs/, sim_bridge/) in first-call order and their count: the length of
the path from the wire to the controller and back, the figure of docs/architecture.md.

    .venv/bin/python bench/cycle_modules.py [--mission paper-circle] [--at 5.0]
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _import_first(*names: str):
    for name in names:
        try:
            return importlib.import_module(name)
        except ImportError:
            continue
    raise ImportError(f"none of {names}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mission", default="paper-circle")
    parser.add_argument("--at", type=float, default=5.0, help="mission time of the traced cycle")
    args = parser.parse_args()
    from gcs.mission import load_mission, with_overrides

    fly = _import_first("gcs.app.fly", "gcs.runner.fly")  # before and after gcs/app
    setup = _import_first("gcs.app.fly_setup", "gcs.runner.fly_setup")
    spec = with_overrides(load_mission(ROOT / "mission_configs" / f"{args.mission}.yaml"),
                          duration_s=args.at + 1.0)
    main_thread = threading.get_ident()
    seen: dict[str, None] = {}
    state = {"armed": False, "done": False}

    def profiler(frame, event, _arg) -> None:
        if event != "call" or threading.get_ident() != main_thread:
            return
        path = Path(frame.f_code.co_filename)
        try:
            rel = path.resolve().relative_to(ROOT)
        except ValueError:
            return
        if rel.parts[0] in ("gcs", "sim_bridge"):
            seen.setdefault(str(rel), None)

    def on_cycle(runner) -> None:
        # the hook runs at a cycle's end: trace from one end to the next
        if state["done"] or runner.t_engage is None or runner.tau < args.at:
            return
        if not state["armed"]:
            state["armed"] = True
            sys.setprofile(profiler)
        else:
            sys.setprofile(None)
            state["done"] = True

    ports = setup.Ports(vehicle_base=38880, gcs_base=38840, mocap=38900)
    with tempfile.TemporaryDirectory() as tmp:
        options = fly.FlyOptions(out_dir=Path(tmp), ports=ports, plots=False, on_cycle=on_cycle)
        fly.fly(spec, setup.fly_views(spec), options)
    sys.setprofile(None)
    modules = [m for m in seen if not m.endswith("__init__.py")] + [
        m for m in seen if m.endswith("__init__.py")]
    for m in modules:
        print(f"  {m}")
    print(f"{len(modules)} project modules in one FLY cycle of {args.mission} "
          f"(ground-station thread)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
