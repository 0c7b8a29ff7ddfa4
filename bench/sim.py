"""Speed and error budget of ``cooplift sim`` on the paper's missions.

    python bench/sim.py            # real-time factor of the 30 s paper circle (target 50x)
    python bench/sim.py --repeat 5 # best and median of 5 runs per mission (default 3)
    python bench/sim.py --budget   # also the load-error budget of docs/reproduction.md

The real-time factor is simulated seconds over wall seconds of the closed loop
(controller at 100 Hz, emulated PX4 rate loop, motors and physics at 1 kHz, the
time-series log), after one warm-up run that loads the compiled kernels.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.app.simulate import build_sim_views, simulate  # noqa: E402
from gcs.mission import load_mission  # noqa: E402
from gcs.mission.loader import validate_mission  # noqa: E402


def _spec(name: str, changes: dict[str, Any] | None = None):
    spec = load_mission(ROOT / "mission_configs" / f"{name}.yaml")
    if not changes:
        return spec
    data = spec.model_dump()

    def merge(dst: dict, src: dict) -> None:
        for k, v in src.items():
            if isinstance(v, dict) and isinstance(dst.get(k), dict):
                merge(dst[k], v)
            else:
                dst[k] = v

    merge(data, changes)
    for vehicle in data["vehicles"]:  # airframe changes apply to every vehicle
        merge(vehicle["airframe"], changes.get("airframe", {}))
    data.pop("airframe", None)
    return validate_mission(data, f"{name} (bench)")


def run(name: str, changes: dict[str, Any] | None = None) -> dict[str, Any]:
    spec = _spec(name, changes)
    return simulate(spec, build_sim_views(spec), None, plots=False).metrics


def speed(repeat: int) -> None:
    run("paper-circle", {"duration_s": 1.0})  # warm-up: compiled kernels, imports
    print(f"load average {os.getloadavg()[0]:.2f} (2 shared cores: the best of {repeat} runs is "
          "the least disturbed)")
    print("mission                     controller                 sim s   best wall s"
          "   x real time (best, median)")
    for name in ("paper-circle", "paper-circle-ideal-thrust", "paper-circle-free-flying"):
        runs = [run(name) for _ in range(repeat)]
        m = runs[0]
        walls = sorted(r["wall_seconds"] for r in runs)
        sim_s = m["sim_seconds"]
        print(f"{name:27s} {m['controller']:25s} {sim_s:6.1f} {walls[0]:13.2f}"
              f" {sim_s / walls[0]:11.1f} {sim_s / statistics.median(walls):8.1f}")


STIFF = {"rate_loop": {"MC_ROLLRATE_P": 0.6, "MC_PITCHRATE_P": 0.6, "MC_ROLLRATE_D": 0.0,
                       "MC_PITCHRATE_D": 0.0}, "rate_response_time_constant_s": 0.008}
BUDGET = [
    ("ideal thrust vectors (Fig. 3): the 100 Hz hold only", "paper-circle-ideal-thrust", {}),
    ("  same, no hold compensation", "paper-circle-ideal-thrust",
     {"controller": {"latency_compensation": "none"}}),
    ("full: rate loop + motors, no compensation", "paper-circle",
     {"controller": {"latency_compensation": "none"}}),
    ("full: controller's own prediction (command applied at once)", "paper-circle",
     {"controller": {"latency_compensation": "controller"}}),
    ("full: ground-station response model (default)", "paper-circle", {}),
    ("  same, the paper's r*' by a filter (tau 20 ms)", "paper-circle",
     {"controller": {"r_star_derivative": "filtered"}}),
    ("  same, backstepping rate law (c = 10)", "paper-circle",
     {"controller": {"inner_loop_law": "backstepping"}}),
    ("  same, PX4 default rate gains (P 0.15, tau 40 ms)", "paper-circle",
     {"airframe": {"rate_loop": {"MC_ROLLRATE_P": 0.15, "MC_PITCHRATE_P": 0.15},
                   "rate_response_time_constant_s": 0.04}}),
    ("  same, stiff rate loop (rotor lag 25 ms left)", "paper-circle", {"airframe": STIFF}),
    ("  same, stiff rate loop and 2 ms rotors", "paper-circle",
     {"airframe": {**STIFF, "motor": {"thrust_max_n": 8.0, "time_constant_s": 0.002}}}),
]


def budget() -> None:
    print("\nload-error budget, paper circle (final = mean over the last 5 s of 30 s)")
    print(f"{'variant':62s} {'final mm':>9s} {'max thrust N':>13s}")
    for label, name, changes in BUDGET:
        m = run(name, changes)
        status = "" if m["completed"] else f"  aborted: {m['abort_reason']}"
        print(f"{label:62s} {1000 * m['final_load_error_m']:9.2f} {m['max_thrust_n']:13.1f}"
              f"{status}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", action="store_true", help="also print the error budget")
    parser.add_argument("--repeat", type=int, default=3, help="runs per mission (default 3)")
    args = parser.parse_args()
    speed(max(1, args.repeat))
    if args.budget:
        budget()


if __name__ == "__main__":
    main()
