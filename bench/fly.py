"""Benchmark of `cooplift fly` (prints figures; no assertion).

1. Lockstep: the 30 s paper circle flown by `cooplift fly` against the embedded
   bridge (child process, the default; and in a thread): wall time and real-time
   factor (target >= 10x).
2. Real time: two vehicles (the paper circle) against `cooplift bridge --realtime`
   in another process, at 100 Hz and 250 Hz: setpoint period jitter (p50/p99 of
   |period - nominal|) and late cycles over ``--seconds`` (default 60).

    .venv/bin/python bench/fly.py [--seconds 60] [--skip-lockstep] [--skip-realtime]
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.app.fly import FlyOptions, fly  # noqa: E402
from gcs.app.fly_setup import Ports, fly_views  # noqa: E402
from gcs.mission import load_mission, with_overrides  # noqa: E402

MISSION = ROOT / "mission_configs" / "paper-circle.yaml"
PORTS = Ports(vehicle_base=36580, gcs_base=36540, mocap=36600)


def lockstep(process: bool) -> None:
    spec = load_mission(MISSION)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        out = fly(spec, fly_views(spec), FlyOptions(out_dir=Path(tmp), ports=PORTS, plots=False,
                                                    mission_path=MISSION if process else None))
        wall = time.perf_counter() - t0
    m = out.metrics
    where = "child process" if process else "thread"
    print(f"lockstep, bridge in a {where}: {m['sim_seconds']:.2f} s of mission in "
          f"{wall:.2f} s wall (whole run, discovery included): {m['sim_seconds'] / wall:.1f}x "
          f"real time; final load error {m['final_load_error_m']:.4f} m; exit "
          f"{out.result.exit_code}")


def realtime(rate_hz: float, seconds: float) -> None:
    raw = yaml.safe_load(MISSION.read_text())
    raw["simulation"]["control_rate_hz"] = rate_hz
    raw["duration_s"] = seconds
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"paper-circle-{int(rate_hz)}hz.yaml"
        path.write_text(yaml.safe_dump(raw))
        bridge = subprocess.Popen(
            [sys.executable, "-m", "gcs", "bridge", str(path), "--realtime",
             "--port-base", str(PORTS.vehicle_base), "--gcs-port-base", str(PORTS.gcs_base),
             "--mocap-port", str(PORTS.mocap)], stdout=subprocess.DEVNULL, cwd=ROOT)
        try:
            spec = with_overrides(load_mission(path), duration_s=seconds)
            urls = [f"udpin://127.0.0.1:{PORTS.gcs_base + i}" for i in range(spec.n)]
            fly_times: list[float] = []

            def hook(runner) -> None:
                runner.pacer.stats.keep_send_times = True
                if runner.phase.value == "FLY":
                    fly_times.append(len(runner.pacer.stats.send_wall))

            out = fly(spec, fly_views(spec), FlyOptions(
                out_dir=Path(tmp) / "out", connect=urls, plots=False, on_cycle=hook,
                sysids=[spec.bridge.sysid_start + i for i in range(spec.n)]))
        finally:
            bridge.send_signal(signal.SIGINT)
            bridge.wait(20)
    stats = out.runner.pacer.stats
    sends = np.array(stats.send_wall[fly_times[0]:fly_times[-1]] if fly_times else [])
    if sends.size < 3:
        print(f"real time {rate_hz:g} Hz: no flight ({out.result.abort_reason})")
        return
    dev = np.abs(np.diff(sends) - 1.0 / rate_hz) * 1e6
    print(f"real time {rate_hz:g} Hz, 2 vehicles, {seconds:g} s: setpoint period jitter p50 "
          f"{np.percentile(dev, 50):.0f} us, p99 {np.percentile(dev, 99):.0f} us, max "
          f"{dev.max():.0f} us; late cycles {stats.late} of {stats.cycles}; exit "
          f"{out.result.exit_code} ({out.result.abort_reason or 'completed'}); final load "
          f"error {out.metrics['final_load_error_m']:.4f} m")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="real-time run length (s)")
    ap.add_argument("--skip-lockstep", action="store_true")
    ap.add_argument("--skip-realtime", action="store_true")
    args = ap.parse_args()
    if not args.skip_lockstep:
        lockstep(process=True)
        lockstep(process=False)
    if not args.skip_realtime:
        for rate in (100.0, 250.0):
            realtime(rate, args.seconds)


if __name__ == "__main__":
    main()
