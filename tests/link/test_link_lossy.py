"""Retries doing their job: commands to the emulated autopilot through the bridge's
fault-injecting UDP proxy (uplink and downlink loss)."""

from __future__ import annotations

import time

import pytest
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import LinkConfig, VehicleEndpoint

bridge_mod = pytest.importorskip("sim_bridge.bridge")
presets = pytest.importorskip("sim_bridge.runtime.presets")
faults = pytest.importorskip("sim_bridge.faults")


def test_commands_get_through_a_lossy_link_by_retrying() -> None:
    vehicle_port, proxy_port = free_udp_port(), free_udp_port()
    # the vehicle sends to the proxy's ground-side port until it hears the proxy
    setup = presets.ground_vehicles(1, port_base=vehicle_port, remote_base=proxy_port)
    bridge = bridge_mod.Bridge(*setup.args(), clock_mode=bridge_mod.REALTIME).start()
    proxy = faults.LinkFaultProxy(faults.ProxyConfig(
        listen=("127.0.0.1", proxy_port), forward=("127.0.0.1", vehicle_port),
        uplink=faults.LinkFaults(loss=0.3, seed=4),
        downlink=faults.LinkFaults(loss=0.1, seed=5))).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpout://127.0.0.1:{proxy_port}"),),
                                 telemetry_rates_hz={}, command_retries=5))
    try:
        report = link.connect(timeout_s=5.0)
        assert report.ok, str(report)
        modes = ["POSCTL", "AUTO.LOITER"] * 5
        results = [link.set_mode(0, m) for m in modes]
        assert all(r.accepted for r in results), [str(r) for r in results]
        assert sum(r.attempts for r in results) > len(results)  # some were lost and resent
        end = time.monotonic() + 3.0
        while link.vehicles[0].mode != modes[-1] and time.monotonic() < end:
            link.poll()
            link.wait_readable(0.02)
        assert link.vehicles[0].mode == modes[-1]
        c = proxy.counters()
        assert c["uplink"].dropped > 0
    finally:
        link.close()
        proxy.stop()
        bridge.stop()
