"""Replaying the ground-station side of a PX4 capture against an emulated autopilot.

The probe's frames are decoded and delivered to the engine at their capture
times on a simulated clock (no sockets, no wall clock), with a ground-start SIH
quadrotor without load, as in the capture. Whatever the emulated autopilot sends
is stamped with the simulated time it was queued at (to ``resolution_s``).

The probe flew closed loops on PX4's altitude, so its thrusts replayed open loop
would let the emulated vehicle drift away from where PX4 was when the probe
decided what to send next (landing, disarm in the air). With ``track`` the
replay adds a PD correction to each recorded thrust that makes the emulated
vehicle follow PX4's recorded altitude; type masks, timing and every other field
are the capture's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..autopilot.mavlink_io import LinkCodec, MAVLinkMessage
from .engine import Engine
from .presets import ground_vehicles
from .tlog import read_tlog

TRACK_KP = 0.1  # normalized thrust per m of altitude error
TRACK_KD = 0.1  # per m/s


@dataclass
class Replay:
    px4: list[tuple[float, MAVLinkMessage]]  # what PX4 sent
    probe: list[tuple[float, MAVLinkMessage]]  # what the probe sent
    ours: list[tuple[float, MAVLinkMessage]]  # what the emulated autopilot sent
    engine: Engine


def run_replay(path: str | Path, px4_sysid: int = 1, ready_delay_s: float = 4.42,
               track: bool = True, resolution_s: float = 0.01) -> Replay:
    records = read_tlog(path)
    px4 = [(r.t, r.msg) for r in records
           if r.msg is not None and r.msg.get_srcSystem() == px4_sysid]
    probe_frames = [(r.t, r.frame) for r in records
                    if r.msg is not None and r.msg.get_srcSystem() not in (px4_sysid, 0)]
    setup = ground_vehicles(1, ready_delay_s=ready_delay_s)
    engine = Engine(setup.config, setup.physics, setup.rate_loops, setup.state)
    ap = engine.autopilots[0]
    rx = LinkCodec(ap.sysid, ap.compid)
    lpos = [(t, m) for t, m in px4 if m.get_type() == "LOCAL_POSITION_NED"]
    lt = np.array([t for t, _ in lpos])
    lz = np.array([m.z for _, m in lpos])
    lvz = np.array([m.vz for _, m in lpos])
    ours: list[tuple[float, MAVLinkMessage]] = []
    probe: list[tuple[float, MAVLinkMessage]] = []
    step = max(1, int(round(resolution_s / engine.dt)))

    def run_to(t: float) -> None:
        k_end = int(np.ceil(t / engine.dt - 1e-9))  # never answer before the request
        while engine.k < k_end:
            engine.advance_to(min(engine.k + step, k_end))
            stamp = engine.now
            ours.extend((stamp, m) for m in ap.take_outbox(0))

    for t, frame in probe_frames:
        run_to(t)
        for msg in rx.decode(frame):
            probe.append((t, msg))
            if track and msg.get_type() == "SET_ATTITUDE_TARGET":
                z_ref = float(np.interp(t, lt, lz))
                vz_ref = float(np.interp(t, lt, lvz))
                s = ap.sample
                msg.thrust = float(np.clip(msg.thrust + TRACK_KP * (s.position[2] - z_ref)
                                           + TRACK_KD * (s.velocity[2] - vz_ref), 0.0, 1.0))
            engine.handle(0, 0, msg)
        ours.extend((engine.now, m) for m in ap.take_outbox(0))
    run_to(records[-1].t)
    return Replay(px4, probe, ours, engine)


def _texts(seq: list[tuple[float, MAVLinkMessage]]) -> list[tuple[float, str]]:
    """STATUSTEXT chunks joined by id, the PX4 logger's lines left out."""
    out: list[tuple[float, str]] = []
    open_id: dict[int, int] = {}
    for t, m in seq:
        if m.get_type() != "STATUSTEXT":
            continue
        text = m.text if isinstance(m.text, str) else m.text.decode(errors="replace")
        if m.chunk_seq > 0 and m.id in open_id:
            i = open_id[m.id]
            out[i] = (out[i][0], out[i][1] + text)
            continue
        open_id[m.id] = len(out)
        out.append((t, text))
    return [(t, s) for t, s in out if not s.startswith("[logger]")]


def statustexts(seq: list[tuple[float, MAVLinkMessage]]) -> list[tuple[float, str]]:
    return _texts(seq)


def acks(seq: list[tuple[float, MAVLinkMessage]]) -> list[tuple[float, int, int]]:
    return [(t, m.command, m.result) for t, m in seq if m.get_type() == "COMMAND_ACK"]


def heartbeat_transitions(seq: list[tuple[float, MAVLinkMessage]]
                          ) -> list[tuple[float, tuple[int, int, int]]]:
    out = []
    prev = None
    for t, m in seq:
        if m.get_type() != "HEARTBEAT":
            continue
        key = (m.custom_mode, m.base_mode, m.system_status)
        if key != prev:
            out.append((t, key))
        prev = key
    return out


def replies_after(seq: list[tuple[float, MAVLinkMessage]], mtype: str, t0: float,
                  window: float) -> list[MAVLinkMessage]:
    return [m for t, m in seq if m.get_type() == mtype and t0 <= t <= t0 + window]


__all__ = ["Replay", "acks", "heartbeat_transitions", "replies_after", "run_replay", "statustexts"]
