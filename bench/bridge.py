"""Bridge benchmarks (figures printed, nothing asserted).

1. Lockstep real-time factor: two vehicles, a trivial hover client at 100 Hz
   (one SET_ATTITUDE_TARGET per vehicle per 10 ms step, thrust from a PD on
   LOCAL_POSITION_NED; it decodes only that and the step markers), with PX4's
   default telemetry and with the client asking only for what it uses. Bridge and
   client run in separate processes.
2. Real-time mode: lateness of every timestamped telemetry message against its
   schedule (the simulated time it is stamped with, mapped to the wall clock),
   measured inside the bridge when the datagram is handed to the socket.

Usage: .venv/bin/python bench/bridge.py [--seconds S]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "bridge"))

PORT, REMOTE = 26580, 26540
HOVER = 9.80665 / 20.0  # SIH quad: m g / (4 T_max)


def _serve(mode: str, seconds: float, conn, record: bool) -> None:
    from sim_bridge.runtime.loop import BridgeRuntime
    from sim_bridge.runtime.presets import ground_vehicles

    setup = ground_vehicles(2, port_base=PORT, remote_base=REMOTE)
    rt = BridgeRuntime(*setup.args(), clock_mode=mode)
    rt.open()
    if record:
        rt.lateness = []
    stop = threading.Event()
    threading.Timer(seconds, stop.set).start()
    conn.send("ready")
    t0 = time.perf_counter()
    if os.environ.get("BRIDGE_PROFILE"):
        import cProfile

        cProfile.runctx("rt.run(stop)", globals(), locals(), os.environ["BRIDGE_PROFILE"])
    else:
        rt.run(stop)
    wall = time.perf_counter() - t0
    rt.close()
    lat = np.array(rt.lateness or [0.0])
    conn.send({"sim": rt.engine.now, "wall": wall, "lateness": lat})


def lockstep_rtf(seconds: float, reduced: bool) -> dict:
    from bridge_gcs_client import Gcs, M

    parent, child = mp.Pipe()
    proc = mp.Process(target=_serve, args=("lockstep", seconds + 30, child, False))
    proc.start()
    assert parent.recv() == "ready"
    gcs = Gcs([REMOTE, REMOTE + 1], [PORT, PORT + 1])
    gcs.only = {M.MAVLINK_MSG_ID_LOCAL_POSITION_NED, M.MAVLINK_MSG_ID_COMMAND_ACK}
    sysids = [1, 2]
    z = [0.0, 0.0]
    vz = [0.0, 0.0]
    if reduced:
        for i, s in enumerate(sysids):
            for msg_id in (30, 31, 105, 33, 331, 83, 1, 245, 2, 147, 242, 111):
                gcs.command(i, s, M.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, -1)
            gcs.command(i, s, M.MAV_CMD_SET_MESSAGE_INTERVAL, 32, 10000)
    for i, s in enumerate(sysids):
        gcs.command(i, s, M.MAV_CMD_DO_SET_MODE, 1, 6)
    sink: list = []

    def thrusts() -> dict[int, float]:
        for i, m in sink:
            if m.get_type() == "LOCAL_POSITION_NED":
                z[i], vz[i] = m.z, m.vz
        sink.clear()
        return {i: float(np.clip(HOVER + 0.1 * (z[i] + 2.0) + 0.1 * vz[i], 0, 1))
                for i in range(2)}

    for _ in range(20):
        gcs.step(sysids, thrusts(), sink)
    for i, s in enumerate(sysids):
        gcs.command(i, s, M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    steps = int(seconds / 0.01)
    t0 = time.perf_counter()
    t_start = gcs.time_ms
    for _ in range(steps):
        gcs.step(sysids, thrusts(), sink)
    wall = time.perf_counter() - t0
    sim = (gcs.time_ms - t_start) / 1000.0
    gcs.close()
    proc.terminate()
    proc.join()
    return {"sim_s": sim, "wall_s": wall, "rtf": sim / wall, "final_z": z}


def realtime_lateness(seconds: float) -> dict:
    from bridge_gcs_client import Gcs

    parent, child = mp.Pipe()
    proc = mp.Process(target=_serve, args=("realtime", seconds, child, True))
    proc.start()
    assert parent.recv() == "ready"
    gcs = Gcs([REMOTE, REMOTE + 1], [PORT, PORT + 1])
    n = 0
    end = time.monotonic() + seconds + 1.0
    while time.monotonic() < end and not parent.poll():
        n += len(gcs.poll(0.01))
    res = parent.recv()
    proc.join()
    gcs.close()
    lat = res["lateness"] * 1e3
    return {"messages": len(lat), "received": n, "p50_ms": np.percentile(lat, 50),
            "p99_ms": np.percentile(lat, 99), "max_ms": lat.max(),
            "sim_per_wall": res["sim"] / res["wall"]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3, help="lockstep runs (best and median)")
    args = ap.parse_args()
    print(f"bridge benchmark on {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    for reduced in (False, True):
        runs = [lockstep_rtf(args.seconds, reduced) for _ in range(args.repeat)]
        rtf = sorted(r["rtf"] for r in runs)
        label = "only LOCAL_POSITION_NED at 100 Hz" if reduced else "PX4 default telemetry"
        print(f"lockstep, 2 vehicles, hover client at 100 Hz, {label}: {runs[0]['sim_s']:.1f} s "
              f"simulated per run, best {rtf[-1]:.1f}x, median {rtf[len(rtf) // 2]:.1f}x real "
              f"time over {len(rtf)} runs (target >= 20x); z = {np.round(runs[0]['final_z'], 2)}")
    r = realtime_lateness(args.seconds)
    print(f"real time, 2 vehicles, PX4 default telemetry: {r['messages']} messages, lateness "
          f"p50 {r['p50_ms']:.3f} ms, p99 {r['p99_ms']:.3f} ms (target < 2 ms), "
          f"max {r['max_ms']:.3f} ms; simulated/wall = {r['sim_per_wall']:.4f}; "
          f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
