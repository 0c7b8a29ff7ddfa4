"""The inner-loop rate laws on the paper circle (docs/controller.md, section 3.5):
the cascade law (the default) against Theorem 5's backstepping law with the
Lyapunov weight c = 1 (the paper's (20)) and larger, in ``cooplift sim``.

    python bench/inner_loop_laws.py [--weights 1,3,10,30] [--duration 30]

Prints the final load error (mean over the last 5 s) and the mean error of the
second half of each run; asserts nothing. The finding it reproduces: with c = 1 the
backstepping loop does not converge (about 1 m off on the circle), with c = 10 it
converges like the cascade law.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.app.simulate import build_sim_views, simulate  # noqa: E402
from gcs.mission import load_mission  # noqa: E402


def run(duration_s: float, law: str, weight: float | None = None) -> dict:
    spec = load_mission(ROOT / "mission_configs" / "paper-circle.yaml")
    c = spec.controller
    gains = c.gains if weight is None else c.gains.model_copy(update={"inner_weight": weight})
    spec = spec.model_copy(update={
        "duration_s": duration_s,
        "controller": c.model_copy(update={"inner_loop_law": law, "gains": gains})})
    out = simulate(spec, build_sim_views(spec), None, plots=False)
    return out.metrics


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--weights", default="1,3,10,30", help="backstepping weights c")
    p.add_argument("--duration", type=float, default=30.0, help="mission seconds")
    args = p.parse_args()
    rows = [("cascade (default)", run(args.duration, "cascade"))]
    for w in [float(x) for x in args.weights.split(",") if x.strip()]:
        rows.append((f"backstepping, c = {w:g}", run(args.duration, "backstepping", w)))
    print(f"{'rate law':26s} {'final (m)':>10s} {'mean 2nd half (m)':>18s}  outcome")
    for name, m in rows:
        outcome = "completed" if m.get("completed", True) and not m.get("abort_reason") \
            else f"aborted: {m.get('abort_reason')}"
        print(f"{name:26s} {m['final_load_error_m']:10.4f} {m['mean_load_error_m']:18.4f}  "
              f"{outcome}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
