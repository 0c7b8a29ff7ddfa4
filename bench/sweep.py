"""Throughput of ``cooplift sweep`` on the paper circle, against a plain loop.

Each run is the 30 s paper circle (``mission_configs/paper-circle.yaml``) from a
random start offset (north, uniform in [-3, 3] m: the same work in every engine).

- ``plain loop``: one ``cooplift sim M --no-plots --quiet`` process per run, one
  after the other (what a shell loop over mission files does): runs per minute.
- ``sweep, N workers``: the sweep engine on an embedded ``LocalCluster`` of N
  worker processes (``gcs.sweep.engine.execute``, as ``cooplift sweep --workers N``
  runs it, without the result files): runs per minute over the whole command
  (cluster start and kernel warm-up included) and in the steady state (the n - N
  runs finished between the first row and the last), and the speed-up from 1 to N
  workers. Use enough runs (--runs 96) for the steady figures: a window ends with a
  worker's last run, an error of up to a run per worker.
- The ceiling of the speed-up the cores allow: N / 1 times the loop's own time with
  1 worker over its time with N (a run's loop is slower when every core is busy).
- Per-run overhead, as a share of a run's control loop (``wall_seconds`` of
  metrics.json): inside the run (``run_wall_s - wall_seconds``: the mission schema,
  preflight (memoised), views, kernel preparation, metrics) and in all (steady-state
  seconds per run per worker against the loop alone: adds Dask's dispatch).

On a shared machine the figures move with the neighbours' load: ``--repeat K`` runs
every configuration K times, interleaved, and keeps the fastest (the least disturbed).

Run: .venv/bin/python bench/sweep.py [--runs 24] [--loop-runs 6] [--workers 1,2]
     [--repeat 1] [--duration 30] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.sweep.engine import EngineOptions, execute  # noqa: E402
from gcs.sweep.sampling import load_sweep  # noqa: E402

CIRCLE = ROOT / "mission_configs" / "paper-circle.yaml"
SWEEP = """\
name: bench-sweep
mission: {mission}
seed: 20261217
samples: {runs}
overrides: {{duration_s: {duration}}}
parameters:
  initial.offset[0]: {{uniform: [-3.0, 3.0]}}
"""


def plain_loop(sweep, runs: int, tmp: Path) -> dict:
    """``cooplift sim`` processes one after the other, on the sweep's first runs."""
    import yaml

    from gcs.sweep.sampling import apply_overrides

    cooplift = Path(sys.executable).parent / "cooplift"
    start = time.perf_counter()
    for run in sweep.runs[:runs]:
        spec = apply_overrides(sweep.base_data, run.params, "bench")
        path = tmp / f"run-{run.run_id}.yaml"
        path.write_text(yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False))
        subprocess.run([str(cooplift), "sim", str(path), "--no-plots", "--quiet", "--out",
                        str(tmp / f"out-{run.run_id}")], check=True)
    wall = time.perf_counter() - start
    return {"runs": runs, "wall_s": round(wall, 2), "runs_per_min": round(60 * runs / wall, 1)}


def sweep_engine(sweep, workers: int) -> dict:
    stamps: list[float] = []
    rows: list[dict] = []

    def on_row(row: dict) -> None:
        stamps.append(time.perf_counter())
        rows.append(row)

    start = time.perf_counter()
    cpu0 = time.process_time()  # this process: the client and the embedded scheduler
    used = execute(sweep, sweep.runs, on_row, EngineOptions(workers=workers))
    wall = time.perf_counter() - start
    client_cpu = time.process_time() - cpu0
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    n = len(rows)
    loop = statistics.mean(r["wall_seconds"] for r in rows)
    in_run = statistics.mean(r["run_wall_s"] - r["wall_seconds"] for r in rows)
    # steady state: from the first row to the last, every worker's first run is done
    # (they finish together) and the n - W others are: W / steady rate per worker
    w = max(used, 1)
    steady = (stamps[-1] - stamps[0]) / (n - w) if n > w else float("nan")
    per_run_per_worker = steady * w
    return {"workers": used, "runs": n, "wall_s": round(wall, 2),
            "runs_per_min": round(60 * n / wall, 1),
            "steady_runs_per_min": round(60 / steady, 1),
            "first_row_after_s": round(stamps[0] - start, 2),
            "client_cpu_s_per_run": round(client_cpu / n, 4),
            "loop_s_mean": round(loop, 3), "in_run_overhead_s": round(in_run, 4),
            "in_run_overhead_pct": round(100 * in_run / loop, 2),
            "steady_s_per_run_per_worker": round(per_run_per_worker, 3),
            "total_overhead_pct": round(100 * (per_run_per_worker - loop) / loop, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=24, help="runs per sweep (default 24)")
    ap.add_argument("--loop-runs", type=int, default=6,
                    help="runs of the plain loop of cooplift sim processes (default 6)")
    ap.add_argument("--workers", default="1,2", help="worker counts (default 1,2)")
    ap.add_argument("--duration", type=float, default=30.0, help="mission seconds (30)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs of each configuration, the fastest kept (default 1)")
    ap.add_argument("--json", type=Path, help="also write the figures here")
    args = ap.parse_args()
    out: dict = {"cpus": os.cpu_count(), "duration_s": args.duration,
                 "load_before": round(os.getloadavg()[0], 2)}
    print(f"{os.cpu_count()} cores, load average {out['load_before']} before (others' "
          "processes slow every figure)", flush=True)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        path = tmp / "bench.yaml"
        path.write_text(SWEEP.format(mission=CIRCLE, runs=args.runs, duration=args.duration))
        sweep = load_sweep(path)
        counts = [int(x) for x in args.workers.split(",")]
        best: dict[int, dict] = {}
        for _ in range(args.repeat):
            for w in counts:
                r = sweep_engine(sweep, w)
                if w not in best or r["wall_s"] < best[w]["wall_s"]:
                    best[w] = r
        results = [best[w] for w in counts]
        for r in results:
            w = r["workers"]
            print(f"sweep, {w} worker(s): {r['runs']} runs in {r['wall_s']} s = "
                  f"{r['runs_per_min']} runs/min (steady {r['steady_runs_per_min']}/min, "
                  f"first row after {r['first_row_after_s']} s); loop {r['loop_s_mean']} s/run, "
                  f"overhead in the run {r['in_run_overhead_pct']} %, "
                  f"in all {r['total_overhead_pct']} %; client + scheduler CPU "
                  f"{1000 * r['client_cpu_s_per_run']:.0f} ms/run", flush=True)
        out["sweep"] = results
        if len(results) > 1:
            base = results[0]
            for r in results[1:]:
                r["speedup_whole"] = round(r["runs_per_min"] / base["runs_per_min"], 2)
                r["speedup_steady"] = round(r["steady_runs_per_min"]
                                            / base["steady_runs_per_min"], 2)
                # what the cores allow: each run's own loop is slower when every core
                # is busy (shared caches, the hypervisor, neighbours), whatever runs them
                r["speedup_ceiling"] = round(r["workers"] / base["workers"]
                                             * base["loop_s_mean"] / r["loop_s_mean"], 2)
                print(f"speed-up {base['workers']} -> {r['workers']} workers: "
                      f"{r['speedup_steady']}x steady, {r['speedup_whole']}x whole command "
                      f"(the cores' ceiling, from the loop's own slow-down: "
                      f"{r['speedup_ceiling']}x)")
        if args.loop_runs > 0:
            loop = min((plain_loop(sweep, args.loop_runs, tmp) for _ in range(args.repeat)),
                       key=lambda r: r["wall_s"])
            out["plain_loop"] = loop
            print(f"plain loop of cooplift sim processes: {loop['runs']} runs in "
                  f"{loop['wall_s']} s = {loop['runs_per_min']} runs/min")
    out["load_after"] = round(os.getloadavg()[0], 2)
    print(f"load average {out['load_after']} after")
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":  # the Dask workers are spawned processes: this guard is needed
    main()
