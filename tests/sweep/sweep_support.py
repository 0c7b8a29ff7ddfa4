"""Small sweeps of 2 s paper circles for the tests of ``cooplift sweep`` (fixtures in
``conftest.py``)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CIRCLE = ROOT / "mission_configs" / "paper-circle.yaml"

# 2 x 2 grid x 2 samples = 8 runs of 2 s: one per worker warm-up and a few each.
SMALL = f"""\
name: small
mission: {CIRCLE}
seed: 11
samples: 2
overrides: {{duration_s: 2.0}}
parameters:
  load.mass: {{grid: [0.4, 0.6]}}
  simulation.wind_velocity[0]: {{grid: [0.0, 1.5]}}
  initial.offset[0]: {{uniform: [-1.0, 1.0]}}
  vehicles[1].cable_length: {{choice: [0.9, 1.1]}}
success: {{max_final_load_error_m: 5.0}}
"""

# Runs that fail in every way a real mission does: aborted (the load starts below the
# ground: geofence / load error), infeasible (a 6 kg load), invalid (negative gains).
FAILING = f"""\
name: failing
mission: {CIRCLE}
seed: 1
overrides: {{duration_s: 2.0}}
parameters:
  load.mass: {{grid: [0.5, 6.0]}}
  initial.offset[2]: {{grid: [0.0, 5.0]}}
  controller.gains.k_x: {{normal: {{mean: 0.3, std: 1.0}}}}
samples: 2
"""


def write(tmp_path: Path, text: str, name: str = "sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path
