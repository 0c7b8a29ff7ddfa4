"""The proxy on the wall clock (its own thread), and who talks to whom."""

from __future__ import annotations

import select
import time

import numpy as np
import pytest
from faults_support import ManualClock, drain, tag, tagged, udp_socket

from sim_bridge.faults import LinkFaults


def timed_uplink(link, n: int, gap_s: float) -> tuple[dict[int, float], dict[int, float]]:
    """Send n tagged datagrams gap_s apart; return send and receive instants."""
    sent, got = {}, {}
    for k in range(n):
        sent[k] = time.monotonic()
        link.up(tagged(k))
        deadline = sent[k] + gap_s
        while (left := deadline - time.monotonic()) > 0:
            if select.select([link.vehicle], [], [], left)[0]:
                got.setdefault(tag(link.vehicle.recv(65535)), time.monotonic())
    while select.select([link.vehicle], [], [], 0.3)[0]:
        got.setdefault(tag(link.vehicle.recv(65535)), time.monotonic())
    return sent, got


@pytest.mark.timeout(20)
def test_wall_clock_delay_is_real(make_link):
    delay = 0.03
    link = make_link(uplink=LinkFaults(delay_s=delay))
    link.proxy.start()
    sent, got = timed_uplink(link, n=40, gap_s=0.005)
    assert sorted(got) == list(range(40))
    latency = np.array([got[k] - sent[k] for k in got])
    assert latency.min() >= delay - 0.001  # never early (1 ms: the two clocks' reads)
    assert np.median(latency) < delay + 0.03  # generous: 2 shared cores
    assert link.proxy.counters()["uplink"].delayed == 40


@pytest.mark.timeout(20)
def test_wall_clock_jitter_spreads_latency(make_link):
    delay, jitter = 0.03, 0.02
    link = make_link(uplink=LinkFaults(delay_s=delay, jitter_s=jitter, seed=2))
    link.proxy.start()
    sent, got = timed_uplink(link, n=60, gap_s=0.004)
    latency = np.array([got[k] - sent[k] for k in got])
    assert len(latency) == 60
    assert latency.min() >= delay - jitter - 0.001
    assert np.percentile(latency, 90) - np.percentile(latency, 10) > jitter  # spread seen


@pytest.mark.timeout(20)
def test_wall_clock_blackout_then_recovery(make_link):
    link = make_link(uplink=LinkFaults(blackouts=[(0.0, 0.4)]))
    link.proxy.start()
    link.up(b"in the dark")
    assert drain(link.vehicle, wait_s=0.1) == []
    while link.proxy.clock.now() < 0.4:
        time.sleep(0.02)
    link.up(b"back")
    assert drain(link.vehicle, wait_s=0.2) == [b"back"]
    assert link.proxy.counters()["uplink"].blacked_out == 1


@pytest.mark.timeout(20)
def test_clean_stop_with_traffic_queued(make_link):
    link = make_link(uplink=LinkFaults(delay_s=5.0))
    link.proxy.start()
    for k in range(20):
        link.up(tagged(k))
    while link.proxy.counters()["uplink"].received < 20:
        time.sleep(0.01)
    link.proxy.stop()
    assert link.proxy.discarded_at_stop == 20
    assert link.proxy.pump() == 0
    link.proxy.stop()  # idempotent
    with pytest.raises(RuntimeError):
        link.proxy.start()
    assert drain(link.vehicle, wait_s=0.05) == []


def test_vehicle_talking_first_needs_a_known_ground(make_link):
    # PX4 sends to its remote port (here the proxy's listen port) before it hears anyone.
    clock = ManualClock()
    link = make_link(clock=clock)
    link.vehicle.sendto(b"hb", link.proxy.listen_address)
    link.proxy.pump()
    assert link.proxy.counters()["downlink"].no_peer == 1
    link.up(b"hello")
    link.proxy.pump()
    assert drain(link.vehicle) == [b"hello"]
    link.vehicle.sendto(b"hb2", link.proxy.listen_address)  # still to the listen port
    link.down(b"hb3")  # or to the peer it has now heard from
    link.proxy.pump()
    assert drain(link.ground) == [b"hb2", b"hb3"]

    fixed = udp_socket()
    try:
        configured = make_link(clock=clock, ground=fixed.getsockname())
        configured.vehicle.sendto(b"hb", configured.proxy.listen_address)
        configured.proxy.pump()
        assert drain(fixed) == [b"hb"]
    finally:
        fixed.close()


def test_downlink_goes_to_the_last_ground_peer_and_strays_are_ignored(make_link):
    clock = ManualClock()
    link = make_link(clock=clock)
    other, stranger = udp_socket(), udp_socket()
    try:
        link.up(b"a")
        other.sendto(b"b", link.proxy.listen_address)
        link.proxy.pump()
        assert drain(link.vehicle) == [b"a", b"b"]
        assert link.proxy.ground_peer == other.getsockname()
        link.down(b"reply")
        stranger.sendto(b"not the vehicle", link.proxy.vehicle_side_address)
        link.proxy.pump()
        assert drain(other) == [b"reply"] and drain(link.ground) == []
        assert drain(link.vehicle) == [] and link.proxy.stray == 1
    finally:
        other.close()
        stranger.close()


def test_send_failures_are_counted_not_raised(make_link):
    clock = ManualClock()
    gone = make_link(clock=clock)
    gone.vehicle.close()  # nobody at the forward address: the OS drops them silently
    # Broadcast without SO_BROADCAST: sendto fails with EACCES (nothing leaves the host).
    refused = make_link(clock=clock, forward=("255.255.255.255", 9))
    for k in range(10):
        gone.up(tagged(k))
        refused.up(tagged(k))
        gone.proxy.pump()
        refused.proxy.pump()
    assert gone.proxy.counters()["uplink"].sent == 10
    c = refused.proxy.counters()["uplink"]
    assert (c.received, c.sent, c.send_errors) == (10, 0, 10)
