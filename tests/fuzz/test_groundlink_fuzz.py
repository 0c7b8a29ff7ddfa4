"""The ground station's ports under fuzz: a running ``GroundLink`` (a vehicle port and a
load-tracker port, tlog on) takes seeded random and mutated datagrams (see
``mavlink_fuzz``) from the vehicle's own address and from a rogue one, interleaved
with good telemetry. It must never raise, never stall, and keep decoding the good
frames: after every round the vehicle's position and the load's position are the
values of that round's good frames. With signing on, frames with no signature, a
wrong key, a random signature, or a replayed old signature are all dropped (a
replay of an older good frame, sent last, would otherwise win).
"""

from __future__ import annotations

import socket
import time
from pathlib import Path

import numpy as np
import pytest
from mavlink_fuzz import (
    TRACKER_COMPID,
    TRACKER_SYSID,
    VEHICLE_SYSID,
    codec,
    datagrams,
    mav2,
    pack_all,
    tracker_messages,
    vehicle_messages,
)
from pymavlink import mavutil
from pymavlink.dialects.v10 import common as mav1
from support.ports import free_udp_port

from gcs.link import GroundLink, LinkConfig, LoadTrackerEndpoint, VehicleEndpoint
from gcs.link.mav import signing_timestamp

ROUNDS = 150
BURST = 60  # hostile datagrams per port and round, drained before the good frames
MIXED = 8  # hostile datagrams sent in the same breath as the good frames
ROUND_WALL_S = 3.0  # a round that takes longer than this is a stall
KEY = bytes(range(32))
WRONG_KEY = bytes(range(1, 33))




def _sender() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.setblocking(False)
    return s


class Scenario:
    """The link under test, its two ports and the senders (honest and rogue)."""

    def __init__(self, tmp_path: Path, key: bytes | None, seed: int,
                 replay_from_rogue: bool = False) -> None:
        self.rng = np.random.default_rng(seed)
        self.key = key
        self.replay_from_rogue = replay_from_rogue
        self.ports = (free_udp_port(), free_udp_port())
        self.tlog = tmp_path / "fuzz.tlog"
        config = LinkConfig(
            vehicles=(VehicleEndpoint(f"udpin://127.0.0.1:{self.ports[0]}", sysid=VEHICLE_SYSID),),
            load_tracker=LoadTrackerEndpoint(f"udpin://127.0.0.1:{self.ports[1]}",
                                             sysid=TRACKER_SYSID, compid=TRACKER_COMPID),
            signing_key=key, tlog_path=self.tlog, request_autopilot_version=False)
        self.link = GroundLink(config)
        self.honest = (_sender(), _sender())
        self.rogue = _sender()
        ts = signing_timestamp(time.time())
        self.vehicle_mav = codec(VEHICLE_SYSID, 1, key=key, timestamp=ts, link_id=3)
        self.tracker_mav = codec(TRACKER_SYSID, TRACKER_COMPID, key=key, timestamp=ts,
                                 link_id=4)
        unsigned = (pack_all(vehicle_messages(), codec(VEHICLE_SYSID, 1))
                    + pack_all(tracker_messages(), codec(TRACKER_SYSID, TRACKER_COMPID)))
        v1 = pack_all(vehicle_messages(mav1), codec(VEHICLE_SYSID, 1, mav1))
        # a wrong key with a timestamp far ahead: only the signature can reject these
        wrong = pack_all(vehicle_messages() + tracker_messages(),
                         codec(VEHICLE_SYSID, 1, key=WRONG_KEY, timestamp=ts + 10**9))
        self.fuzz = datagrams(self.rng, unsigned, v1, wrong, 10**9)
        self.replays: list[tuple[bytes, bytes]] = []

    def close(self) -> None:
        self.link.close()
        for s in (*self.honest, self.rogue):
            s.close()

    def good_frames(self, k: int) -> tuple[bytes, bytes]:
        x = float(k)
        # stamped after the hostile frames' 10 ms: the link keeps the newest by stamp
        pos = mav2.MAVLink_local_position_ned_message(1000 + k, x, 0.0, -5.0, 0.0, 0.0, 0.0)
        odo = tracker_messages()[1]
        odo.x = x
        return pos.pack(self.vehicle_mav), odo.pack(self.tracker_mav)

    def hostile(self, port_index: int, count: int) -> None:
        for _ in range(count):
            data = next(self.fuzz)
            if len(data) > 2000 and self.rng.random() < 0.9:
                data = data[:2000]  # few maximum-size datagrams: they cost parse time only
            sock = self.rogue if self.rng.random() < 0.5 else self.honest[port_index]
            try:
                sock.sendto(data, ("127.0.0.1", self.ports[port_index]))
            except BlockingIOError:
                pass

    def drain(self) -> None:
        deadline = time.monotonic() + ROUND_WALL_S
        while self.link.wait_readable(0.0):
            self.link.poll()
            assert time.monotonic() < deadline, "the link stalled on hostile input"

    def round(self, k: int) -> None:
        for i in (0, 1):
            self.hostile(i, BURST)
        self.drain()
        pos, odo = self.good_frames(k)
        for i, frame in ((0, pos), (1, odo)):
            self.hostile(i, MIXED)
            self.honest[i].sendto(frame, ("127.0.0.1", self.ports[i]))
        if self.key is not None and len(self.replays) > 5:
            # an older correctly signed frame, replayed last: must lose to the fresh one
            old_pos, old_odo = self.replays[-5]
            for i, frame in ((0, old_pos), (1, old_odo)):
                sock = self.rogue if self.replay_from_rogue else self.honest[i]
                sock.sendto(frame, ("127.0.0.1", self.ports[i]))
        self.replays.append((pos, odo))
        deadline = time.monotonic() + ROUND_WALL_S
        vehicle, load = self.link.vehicles[0], self.link.load
        while True:
            self.link.poll()
            vx = vehicle.telemetry.position.x[0] if vehicle.telemetry.position else None
            lx = load.position.x[0] if load.position else None
            if vx == k and lx == k:
                break
            assert time.monotonic() < deadline, f"round {k}: good frames lost ({vx}, {lx})"
            self.link.wait_readable(0.01)
        # the replay (if any) came after the good frames: let it arrive, then check again
        self.drain()
        assert vehicle.telemetry.position.x[0] == k and load.position.x[0] == k


def _run(tmp_path: Path, key: bytes | None, seed: int, rounds: int = ROUNDS,
         replay_from_rogue: bool = False) -> Scenario:
    sc = Scenario(tmp_path, key, seed, replay_from_rogue)
    sc.link.open()
    hb = mav2.MAVLink_heartbeat_message(2, 12, 0x9D, 0, 4, 3)
    sc.honest[0].sendto(hb.pack(sc.vehicle_mav), ("127.0.0.1", sc.ports[0]))
    try:
        for k in range(1, rounds + 1):
            sc.round(k)
    finally:
        sc.close()
    return sc


def _tlog_frames(path: Path) -> int:
    log = mavutil.mavlink_connection(str(path), robust_parsing=True)
    n = 0
    while log.recv_match(blocking=False) is not None:
        n += 1
    return n


@pytest.mark.timeout(120)
def test_unsigned_ports_survive_fuzz_and_keep_decoding(tmp_path: Path) -> None:
    sc = _run(tmp_path, None, seed=20261214)
    vehicle = sc.link.vehicles[0]
    assert vehicle.bound and vehicle.sysid == VEHICLE_SYSID
    assert sc.link.load is not None and sc.link.load.found
    bad = sum(ch.bad_frames for ch in sc.link.channels.values())
    assert bad > ROUNDS  # the fuzz reached the parser, and was recognised as bad
    assert vehicle.telemetry.counts["LOCAL_POSITION_NED"] >= ROUNDS
    assert _tlog_frames(sc.tlog) >= 2 * ROUNDS  # the log of it all reads back


@pytest.mark.timeout(120)
def test_signed_ports_drop_unsigned_wrong_key_and_replayed_frames(tmp_path: Path) -> None:
    sc = _run(tmp_path, KEY, seed=7)
    vehicle = sc.link.vehicles[0]
    assert vehicle.bound and sc.link.load is not None and sc.link.load.found
    # Only the good frames were decoded as positions: ROUNDS of them (plus none of the
    # thousands of unsigned, wrongly signed or replayed LOCAL_POSITION_NED frames).
    assert vehicle.telemetry.counts["LOCAL_POSITION_NED"] == ROUNDS
    assert sum(ch.bad_frames for ch in sc.link.channels.values()) > ROUNDS


@pytest.mark.timeout(60)
def test_signed_frame_replayed_from_another_address_is_dropped(tmp_path: Path) -> None:
    _run(tmp_path, KEY, seed=8, rounds=12, replay_from_rogue=True)
