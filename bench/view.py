"""Benchmark of the views' cost (prints figures; no assertion).

The 30 s paper circle flown by ``cooplift fly`` in lockstep against the embedded bridge
(in a thread, so both share one interpreter, the case where logging costs most),
without a view, with ``--view FILE.rrd`` (Rerun), with ``--mcap FILE`` and with both,
interleaved ``--repeat`` times. Figures: the flight loop's wall time (first to last
control cycle, from the progress hook) and its ratio to no view; target: a view
slows the lockstep loop by at most 10 %.

    .venv/bin/python bench/view.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.app.fly import FlyOptions, fly  # noqa: E402
from gcs.app.fly_setup import Ports, fly_views  # noqa: E402
from gcs.link.connection import free_udp_port_bases  # noqa: E402
from gcs.mission import load_mission  # noqa: E402

MISSION = ROOT / "mission_configs" / "paper-circle.yaml"
VARIANTS = ("none", "rerun", "mcap", "both")


def flight_loop_s(variant: str) -> tuple[float, float]:
    """(loop wall s, final load error m) of one lockstep flight."""
    spec = load_mission(MISSION)
    (base,) = free_udp_port_bases(1, 40)
    stamps: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        options = FlyOptions(
            out_dir=out, ports=Ports(vehicle_base=base, gcs_base=base + 20, mocap=base + 39),
            plots=False, progress=lambda _t, _d: stamps.append(time.perf_counter()),
            view=str(out / "v.rrd") if variant in ("rerun", "both") else None,
            mcap=out / "v.mcap" if variant in ("mcap", "both") else None)
        outcome = fly(spec, fly_views(spec), options)
    return stamps[-1] - stamps[0], outcome.metrics["final_load_error_m"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    flight_loop_s("both")  # warm: kernels compiled, rerun and foxglove imported
    loops: dict[str, list[float]] = {v: [] for v in VARIANTS}
    for k in range(args.repeat):
        for v in VARIANTS:
            wall, err = flight_loop_s(v)
            loops[v].append(wall)
            print(f"  round {k + 1} {v:5s}: loop {wall:.2f} s ({30.0 / wall:.1f}x real time), "
                  f"final load error {err:.4f} m", flush=True)
    base, best = statistics.median(loops["none"]), min(loops["none"])
    print(f"lockstep fly loop over {args.repeat} rounds (median; best, the figure least "
          f"disturbed by the rest of the machine):")
    for v in VARIANTS:
        med, low = statistics.median(loops[v]), min(loops[v])
        print(f"  {v:5s}: median {med:.2f} s ({30.0 / med:.1f}x real time, {med / base:.3f}x "
              f"no view); best {low:.2f} s ({low / best:.3f}x no view)")


if __name__ == "__main__":
    main()
