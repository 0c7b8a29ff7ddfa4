"""Benchmark of the ground link (gcs/link) over loopback UDP, against a pymavlink echo peer.

Two vehicles, each a peer in a separate process that answers every SET_ATTITUDE_TARGET
with ATTITUDE_QUATERNION + LOCAL_POSITION_NED (the setpoint's time_boot_ms echoed).
Prints:
  1. pump rate: frames/s that ``poll()`` decodes and routes (peers flooding telemetry),
  2. a 100 Hz control cycle (poll + snapshot + 2 setpoints): per-cycle CPU time of
     the link, and the round trip setpoint out -> echoed telemetry in,
  3. lockstep against the embedded bridge (2 vehicles on the ground, 10 ms steps,
     PX4's default telemetry): steps per wall second and x real time.

Run: .venv/bin/python bench/link.py [--seconds 3]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import socket
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from gcs.link import GroundLink, LinkConfig, VehicleEndpoint  # noqa: E402
from gcs.link.connection import free_udp_port_bases  # noqa: E402


class _Null:
    def write(self, _b: bytes) -> None:
        return None


def _free_port() -> int:
    return free_udp_port_bases(1, span=4)[0]


def echo_peer(sysid: int, gcs_port: int, flood_s: float, stop: mp.Event) -> None:
    """HEARTBEAT at 1 Hz; flood telemetry for ``flood_s``; then echo every setpoint."""
    mav = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
    rx = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    dest = ("127.0.0.1", gcs_port)

    def frame(m) -> bytes:
        b = m.pack(mav)
        mav.seq = (mav.seq + 1) % 256
        return b

    hb = lambda: frame(mavlink.MAVLink_heartbeat_message(2, 12, 1, 0, 3, 3))  # noqa: E731
    att = lambda ms: frame(mavlink.MAVLink_attitude_quaternion_message(  # noqa: E731
        ms, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, [0.0] * 4))
    pos = lambda ms: frame(mavlink.MAVLink_local_position_ned_message(  # noqa: E731
        ms, 0.0, float(sysid), -1.0, 0.0, 0.0, 0.0))
    t_end_flood = None
    next_hb = 0.0
    while not stop.is_set():
        now = time.monotonic()
        if now >= next_hb:
            sock.sendto(hb(), dest)
            next_hb = now + 1.0
        try:
            data, addr = sock.recvfrom(65535)
        except BlockingIOError:
            data = None
        if data:
            dest = addr
            for m in rx.parse_buffer(data) or ():
                if m.get_type() == "COMMAND_LONG" and m.command == 31010:  # start the flood
                    t_end_flood = time.monotonic() + flood_s
                    sock.sendto(frame(mavlink.MAVLink_command_ack_message(
                        m.command, 0, 0, 0, m.get_srcSystem(), m.get_srcComponent())), dest)
                elif m.get_type() == "SET_ATTITUDE_TARGET":
                    sock.sendto(att(m.time_boot_ms) + pos(m.time_boot_ms), dest)
            rx.buf = bytearray()
            rx.buf_index = 0
        if t_end_flood is not None and time.monotonic() < t_end_flood:
            burst = b"".join(att(0) + pos(0) for _ in range(4))  # 8 frames per datagram
            for _ in range(20):
                try:
                    sock.sendto(burst, dest)
                except BlockingIOError:
                    break
        elif data is None:
            time.sleep(0.0002)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="length of each phase")
    ap.add_argument("--no-lockstep", action="store_true", help="skip the bridge phase")
    args = ap.parse_args()
    ports = [_free_port(), _free_port()]
    stop = mp.Event()
    procs = [mp.Process(target=echo_peer, args=(i + 1, p, args.seconds, stop), daemon=True)
             for i, p in enumerate(ports)]
    for p in procs:
        p.start()
    link = GroundLink(LinkConfig(vehicles=tuple(VehicleEndpoint(f"udpin://:{p}") for p in ports),
                                 telemetry_rates_hz={}, request_autopilot_version=False,
                                 telemetry_timeout_s=0.1))
    try:
        report = link.connect(timeout_s=5.0)
        if not report.ok:
            print(report)
            return 1
        # 1. pump rate while both peers flood
        for i in range(2):
            link.wait([link.command(i, 31010)])
        frames, busy = 0, 0.0
        t_start = time.monotonic()
        t_end = t_start + args.seconds
        while time.monotonic() < t_end:
            t0 = time.perf_counter()
            n = link.poll()
            busy += time.perf_counter() - t0 if n else 0.0
            frames += n
            if not n:
                link.wait_readable(0.001)
        wall = time.monotonic() - t_start  # a poll drains its backlog, so wall > seconds
        print(f"pump: {frames} frames in {wall:.2f} s wall -> {frames / wall:,.0f} frames/s "
              f"decoded and routed; CPU in poll {1e6 * busy / max(frames, 1):.1f} us/frame "
              f"({max(frames, 1) / max(busy, 1e-9):,.0f} frames/s per core)")
        time.sleep(0.3)  # let the flood end, then drain it
        while link.poll():
            pass
        # 2. 100 Hz control cycle
        period = 0.01
        cycle_cpu, rtt = [], []
        sent_at: dict[int, float] = {}
        next_t = time.monotonic()
        last_att = [None, None]
        t_end = time.monotonic() + args.seconds

        def echoes() -> None:
            for i, v in enumerate(link.vehicles):
                a = v.telemetry.attitude
                if a is not None and a is not last_att[i]:
                    last_att[i] = a
                    ms = int(round(a.t_source * 1000))
                    if ms in sent_at:
                        rtt.append(time.perf_counter() - sent_at[ms])

        while time.monotonic() < t_end:
            t0 = time.perf_counter()
            link.poll()
            echoes()
            m = link.snapshot()
            ms = link.time_boot_ms()
            sent_at[ms] = time.perf_counter()
            for i in range(2):
                link.send_rates_thrust(i, (0.0, 0.0, 0.0), 0.5)
            cycle_cpu.append(time.perf_counter() - t0)
            next_t += period
            while (wait := next_t - time.monotonic()) > 0:
                link.wait_readable(wait)
                link.poll()
                echoes()
        q = statistics.quantiles([c * 1e6 for c in cycle_cpu], n=100)
        print(f"100 Hz cycle (poll + snapshot + 2 x SET_ATTITUDE_TARGET): {len(cycle_cpu)} cycles, "
              f"link CPU per cycle median {statistics.median(cycle_cpu) * 1e6:.0f} us, "
              f"p99 {q[98]:.0f} us, stale at end: {list(m.stale) or 'none'}")
        if rtt:
            r = sorted(x * 1e3 for x in rtt)
            print(f"round trip setpoint -> echoed telemetry: n={len(r)}, "
                  f"median {r[len(r) // 2]:.2f} ms, "
                  f"p99 {r[int(0.99 * (len(r) - 1))]:.2f} ms (both vehicles)")
    finally:
        stop.set()
        link.close()
        for p in procs:
            p.join(timeout=2.0)
    if not args.no_lockstep:
        bench_lockstep(args.seconds)
    return 0


def bench_lockstep(seconds: float) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from support.lockstep_client import Lockstep, LockstepClock

    from sim_bridge.bridge import LOCKSTEP, Bridge
    from sim_bridge.runtime.presets import ground_vehicles

    base = _free_port()
    setup = ground_vehicles(2, port_base=base + 2, remote_base=base)
    bridge = Bridge(*setup.args(), clock_mode=LOCKSTEP).start()
    clock = LockstepClock()
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{base}"),
                                           VehicleEndpoint(f"udpin://:{base + 1}")),
                                 telemetry_rates_hz={}, request_autopilot_version=False),
                      clock=clock)
    ls = Lockstep(link, clock)
    try:
        if not ls.connect(timeout_s=5.0).ok:
            print("lockstep: vehicles not found")
            return
        t0, sim0, steps, cpu = time.monotonic(), clock.now(), 0, 0.0
        while time.monotonic() - t0 < seconds:
            c0 = time.process_time()
            link.snapshot()
            for i in range(2):
                link.send_rates_thrust(i, (0.0, 0.0, 0.0), 0.0)
            r = ls.step()
            cpu += time.process_time() - c0
            if not r.ok:
                print(f"lockstep: step failed, missing {r.missing}")
                return
            steps += 1
        wall = time.monotonic() - t0
        print(f"lockstep (bridge in-process, 2 vehicles, 10 ms steps): {steps / wall:,.0f} steps/s"
              f" = {(clock.now() - sim0) / wall:.1f}x real time; process CPU per step "
              f"{1e6 * cpu / steps:.0f} us (link + the bridge thread)")
    finally:
        link.close()
        bridge.stop()


if __name__ == "__main__":
    raise SystemExit(main())
