"""Same metrics before and after a refactor: every shipped mission through ``cooplift sim``
and ``cooplift fly`` (embedded bridge, lockstep), compared to the last digit.

    python bench/metrics_compare.py snapshot before.json   # on the old commit
    python bench/metrics_compare.py snapshot after.json    # on the new one
    python bench/metrics_compare.py compare before.json after.json

``snapshot`` runs each mission as a fresh ``python -m gcs`` process of this checkout and
keeps its metrics.json without the keys that measure the machine rather than the flight
(wall time, kernel preparation, pacing counters of the wall clock). ``compare`` prints
every key that differs and exits 1 if any does, 0 if all are equal.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MISSIONS = sorted((ROOT / "mission_configs").glob("*.yaml"))
# Keys that depend on the machine and its load, not on the flight.
MACHINE_KEYS = {"wall_seconds", "kernels_prepare_s", "kernels_compiled", "pacing"}
# Fresh ports per run, away from PX4's and the demo's (14540...).
FLY_PORTS = ["--port-base", "36880", "--gcs-port-base", "36840", "--mocap-port", "36900"]


def _run(command: str, mission: Path, out: Path) -> dict:
    argv = [sys.executable, "-m", "gcs", command, str(mission), "--out", str(out),
            "--no-plots", "--quiet"] + (FLY_PORTS if command == "fly" else [])
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    metrics_path = out / "metrics.json"
    if not metrics_path.exists():
        return {"exit_code": proc.returncode, "error": proc.stderr.strip()[-300:]}
    metrics = json.loads(metrics_path.read_text())
    metrics["process_exit_code"] = proc.returncode
    return {k: v for k, v in metrics.items() if k not in MACHINE_KEYS}


def snapshot(path: Path) -> None:
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i, mission in enumerate(MISSIONS):
            for command in ("sim", "fly"):
                key = f"{command} {mission.name}"
                print(f"[{i + 1}/{len(MISSIONS)}] {key}", file=sys.stderr, flush=True)
                results[key] = _run(command, mission, Path(tmp) / f"{command}-{mission.stem}")
    path.write_text(json.dumps(results, indent=1, sort_keys=True) + "\n")
    print(f"{len(results)} runs written to {path}")


def compare(before_path: Path, after_path: Path) -> int:
    before = json.loads(before_path.read_text())
    after = json.loads(after_path.read_text())
    differences = 0
    for run in sorted(set(before) | set(after)):
        old, new = before.get(run), after.get(run)
        if old is None or new is None:
            print(f"{run}: only in {'after' if old is None else 'before'}")
            differences += 1
            continue
        for key in sorted(set(old) | set(new)):
            if old.get(key) != new.get(key):
                print(f"{run}: {key}: {old.get(key)!r} -> {new.get(key)!r}")
                differences += 1
    same = len(set(before) & set(after))
    print(f"{same} runs compared, {differences} differences")
    return 1 if differences else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    sub.add_parser("snapshot").add_argument("out", type=Path)
    cmp = sub.add_parser("compare")
    cmp.add_argument("before", type=Path)
    cmp.add_argument("after", type=Path)
    args = parser.parse_args()
    if args.what == "snapshot":
        snapshot(args.out)
        return 0
    return compare(args.before, args.after)


if __name__ == "__main__":
    sys.exit(main())
