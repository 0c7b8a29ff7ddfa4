"""pymavlink endpoints on both sides of the proxy: what a MAVLink stack sees of the faults."""

from __future__ import annotations

import select

from faults_support import ManualClock
from pymavlink import mavutil

from sim_bridge.faults import LinkFaults


def received(conn: mavutil.mavudp) -> list:
    msgs = []
    while select.select([conn.port], [], [], 0)[0]:
        m = conn.recv_msg()
        # A hit message-id bit can name an id the dialect lacks: UNKNOWN_<id>, ignored.
        if m is not None and not m.get_type().startswith(("BAD_DATA", "UNKNOWN")):
            msgs.append(m)
    return msgs


def test_mavlink_sequence_numbers_reveal_the_injected_loss_and_corruption(make_link):
    vehicle = mavutil.mavlink_connection("udpin:127.0.0.1:0", source_system=1)
    try:
        clock = ManualClock()
        link = make_link(uplink=LinkFaults(loss=0.15, corrupt=0.05, seed=21), clock=clock,
                         forward=vehicle.port.getsockname())
        ground = mavutil.mavlink_connection(
            "udpout:{}:{}".format(*link.proxy.listen_address), source_system=255)
        n, got = 600, []
        for k in range(n):
            clock.t = k * 0.001
            ground.mav.heartbeat_send(6, 8, 0, 0, 0)  # a GCS heartbeat
            link.proxy.pump()
            got.extend(received(vehicle))
        c = link.proxy.counters()["uplink"]
        damaged = c.dropped + c.corrupted
        # A corrupted frame never parses; mavutil parses UDP as a byte stream, so a
        # frame whose length byte was hit can swallow the next one too.
        assert n - damaged - c.corrupted <= len(got) <= n - damaged
        assert all(m.get_type() == "HEARTBEAT" and m.type == 6 for m in got)
        # pymavlink's own gap count agrees (a loss after the last good frame is unseen).
        assert n - len(got) - 3 <= vehicle.mav_loss <= n - len(got)
        assert damaged > 100

        # And back: the vehicle answers the address it heard from, the proxy.
        vehicle.mav.heartbeat_send(2, 12, 0x81, 393216, 4)
        link.proxy.pump()
        back = received(ground)
        assert [m.get_srcSystem() for m in back] == [1]
        ground.close()
    finally:
        vehicle.close()
