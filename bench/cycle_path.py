"""Which of the ground station's modules one ``cooplift fly`` cycle passes through.

    .venv/bin/python bench/cycle_path.py [--mission paper-circle] [--cycle 300]

Flies the mission in lockstep against the embedded bridge and, from one cycle's start
to the next (the runner's per-cycle hook, in the FLY phase), records every Python
function the ground station's thread enters (``sys.setprofile``; the bridge runs in
its own thread and is not counted). Prints the ``gcs`` modules by package with the
calls each took, and the count (issue 11 measured about 28 before its consolidation).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mission", default="paper-circle")
    p.add_argument("--cycle", type=int, default=300, help="the cycle traced (FLY phase)")
    args = p.parse_args()
    from gcs.app.fly import FlyOptions, fly
    from gcs.app.fly_setup import fly_views
    from gcs.mission import load_mission

    spec = load_mission(ROOT / "mission_configs" / f"{args.mission}.yaml")
    calls: Counter[str] = Counter()
    state = {"n": 0, "on": False}

    def profile(frame, event, _arg) -> None:
        if event == "call":
            calls[frame.f_code.co_filename] += 1

    def hook(runner) -> None:
        if runner.phase.value != "FLY":
            return
        state["n"] += 1
        if state["on"]:
            sys.setprofile(None)
            state["on"] = False
        elif state["n"] == args.cycle:
            sys.setprofile(profile)
            state["on"] = True

    with tempfile.TemporaryDirectory() as out:
        fly(spec, fly_views(spec), FlyOptions(out_dir=Path(out), plots=False, on_cycle=hook))
    ours = {f: c for f, c in calls.items() if f.startswith(str(ROOT / "gcs"))}
    print(f"one FLY cycle of {args.mission} (cycle {args.cycle}): "
          f"{len(ours)} gcs modules, {sum(ours.values())} calls into them; "
          f"{len(calls) - len(ours)} other files ({sum(calls.values()) - sum(ours.values())} "
          "calls: numpy, pymavlink, the standard library)")
    for f, c in sorted(ours.items()):
        print(f"  {Path(f).relative_to(ROOT)}: {c}")


if __name__ == "__main__":
    main()
