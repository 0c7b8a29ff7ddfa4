"""Stream transports: TCP and serial (a pseudo-terminal), with frames split across reads."""

from __future__ import annotations

import os
import socket
import threading
import time

from link_px4_peer import pump_until
from pymavlink.dialects.v20 import common as mavlink

from gcs.link import GroundLink, LinkConfig, VehicleEndpoint


class _Null:
    def write(self, _b: bytes) -> None:
        return None


def _frames(sysid: int) -> bytes:
    mav = mavlink.MAVLink(_Null(), srcSystem=sysid, srcComponent=1)
    out = b""
    for m in (mavlink.MAVLink_heartbeat_message(2, 12, 1, 393216, 3, 3),
              mavlink.MAVLink_local_position_ned_message(5, 1.0, 2.0, -3.0, 0.1, 0.0, 0.0)):
        out += m.pack(mav)
        mav.seq += 1
    return out


def _check(link: GroundLink) -> None:
    assert pump_until(link, lambda: link.vehicles[0].telemetry.position is not None)
    v = link.vehicles[0]
    assert v.sysid == 7 and v.mode == "OFFBOARD"
    assert list(v.telemetry.position.x) == [1.0, 2.0, -3.0]


def test_tcp_client_reassembles_frames_split_across_segments() -> None:
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    port = srv.getsockname()[1]
    got = bytearray()

    def serve() -> None:
        conn, _ = srv.accept()
        data = _frames(7)
        for k in range(0, len(data), 7):  # 7-byte pieces: every frame straddles reads
            conn.sendall(data[k:k + 7])
            time.sleep(0.002)
        conn.settimeout(2.0)
        try:
            got.extend(conn.recv(4096))  # our heartbeat, sent on binding
        finally:
            conn.close()

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"tcp://127.0.0.1:{port}"),)))
    try:
        link.open()
        _check(link)
        t.join(timeout=3.0)
        assert got[:1] == b"\xfd"  # a MAVLink 2 frame came back
    finally:
        link.close()
        srv.close()


def test_serial_port_on_a_pty() -> None:
    master, slave = os.openpty()
    path = os.ttyname(slave)
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"{path}:921600"),)))
    try:
        link.open()
        data = _frames(7)
        os.write(master, data[:20])
        link.poll()
        os.write(master, data[20:])
        _check(link)
        assert os.read(master, 4096)[:1] == b"\xfd"  # our heartbeat went out
    finally:
        link.close()
        os.close(master)
        os.close(slave)
