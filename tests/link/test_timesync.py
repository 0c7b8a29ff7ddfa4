"""TIMESYNC: the round trip, the autopilot's clock offset and the samples' ages, on
hand-made replies (the arithmetic) and through a delaying proxy to the emulated PX4
over real UDP (what a ground station measures on a slow link)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import LinkConfig, VehicleEndpoint
from gcs.link.timesync import TimeSync

bridge_mod = pytest.importorskip("sim_bridge.bridge")
presets = pytest.importorskip("sim_bridge.runtime.presets")
faults = pytest.importorskip("sim_bridge.faults")


def _reply(request, t_vehicle: float):
    return mavlink.MAVLink_timesync_message(int(round(t_vehicle * 1e9)), request.ts1)


def test_symmetric_link_gives_round_trip_offset_and_ages() -> None:
    sync = TimeSync()
    offset = 1234.5  # the autopilot booted long before us
    for k in range(5):
        t = 10.0 + k
        req = sync.request(t)
        # 30 ms up, answered at once, 30 ms down
        assert sync.on_message(_reply(req, t + 0.03 + offset), t + 0.06)
    assert sync.rtt_s == pytest.approx(0.06)
    assert sync.offset_s == pytest.approx(offset)
    assert sync.uplink_s == pytest.approx(0.03)
    # a sample the autopilot stamped 40 ms before our now (its clock)
    assert sync.age(20.0 + offset - 0.04, 20.0) == pytest.approx(0.04)


def test_offset_comes_from_the_fastest_reply_and_the_round_trip_is_the_median() -> None:
    sync = TimeSync()
    offset = -3.0
    rng = np.random.default_rng(1)
    for k in range(16):
        t = float(k)
        req = sync.request(t)
        up, down = 0.02 + rng.uniform(0, 0.03), 0.02 + rng.uniform(0, 0.03)
        sync.on_message(_reply(req, t + up + offset), t + up + down)
    # jitter biases each single reply's offset by (up - down) / 2; the fastest is least
    assert abs(sync.offset_s - offset) < 0.015
    assert 0.04 < sync.rtt_s < 0.1


def test_foreign_echoes_and_the_autopilots_own_requests_are_ignored() -> None:
    sync = TimeSync()
    sync.request(1.0)
    own_request = mavlink.MAVLink_timesync_message(0, 999)
    assert not sync.on_message(own_request, 1.01)
    foreign = mavlink.MAVLink_timesync_message(5, 123456789)  # another GCS's stamp
    assert not sync.on_message(foreign, 1.01)
    assert not sync.synced and sync.rejected == 1
    assert sync.uplink_s == 0.0 and math.isnan(sync.rtt_s) and math.isnan(sync.age(1.0, 1.0))


def test_a_shared_clock_measures_the_uplink_itself() -> None:
    sync = TimeSync(shared_clock=True)
    req = sync.request(2.0)
    # lockstep: asked at 2.0, 20 ms up, answered at 2.02, read a step later at 2.05
    assert sync.on_message(_reply(req, 2.02), 2.05)
    assert sync.uplink_s == pytest.approx(0.02)
    assert sync.offset_s == 0.0
    assert sync.rtt_s == pytest.approx(0.05)


@pytest.mark.timeout(60)
def test_a_delaying_proxy_shows_in_round_trip_and_sample_ages() -> None:
    """The emulated PX4 in real time behind 30 ms each way: TIMESYNC's round trip is
    60 ms, the uplink estimate 30 ms, and the samples arrive 30 ms old (plus at most
    one stream period of PX4's 50 Hz attitude)."""
    vehicle_port, proxy_port = free_udp_port(), free_udp_port()
    setup = presets.ground_vehicles(1, port_base=vehicle_port, remote_base=proxy_port)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.REALTIME).start()
    delay = faults.LinkFaults(delay_s=0.03, seed=1)
    proxy = faults.LinkFaultProxy(faults.ProxyConfig(
        listen=("127.0.0.1", proxy_port), forward=("127.0.0.1", vehicle_port),
        uplink=delay, downlink=faults.LinkFaults(delay_s=0.03, seed=2))).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpout://127.0.0.1:{proxy_port}"),),
                                   timesync_hz=20.0))
    try:
        assert link.connect(timeout_s=5.0).ok
        ages = []
        end = time.monotonic() + 3.0
        while time.monotonic() < end:
            link.poll()
            link.wait_readable(0.01)
            m = link.snapshot()
            if m.timing is not None and m.timing.synced[0]:
                ages.append(float(m.timing.attitude_age[0]))
        sync = link.vehicles[0].timesync
        assert sync.replies >= 20
        assert sync.rtt_s == pytest.approx(0.06, abs=0.008)
        assert sync.uplink_s == pytest.approx(0.03, abs=0.004)
        ages = np.array(ages)
        print(f"rtt {sync.rtt_s:.4f} uplink {sync.uplink_s:.4f} ages p5 "
              f"{np.percentile(ages, 5):.4f} median {np.median(ages):.4f}")
        assert 0.028 < np.percentile(ages, 5) and np.median(ages) < 0.03 + 0.02 + 0.005
    finally:
        link.close()
        proxy.stop()
        bridge.stop()
