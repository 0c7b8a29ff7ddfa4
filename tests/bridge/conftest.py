"""Fixtures: embedded bridges on distinct loopback ports, and a GCS client."""

from __future__ import annotations

import pytest
from bridge_gcs_client import Gcs
from support.ports import free_port_bases

from sim_bridge.bridge import Bridge


def port_block() -> tuple[int, int]:
    """(bridge port base, GCS port base): two probed blocks of 20 free ports."""
    base, remote = free_port_bases(2, 20)
    return base, remote


@pytest.fixture
def start_bridge():
    """start_bridge(setup_fn, mode, **kw) -> (bridge, gcs): setup_fn(port_base, remote_base)."""
    started = []

    def start(setup_fn, mode="lockstep", gcs_key=None, **kw):
        base, remote = port_block()
        setup = setup_fn(base, remote, **kw)
        bridge = Bridge(*setup.args(), clock_mode=mode).start()
        n = setup.physics.n
        gcs = Gcs([remote + i for i in range(n)], [base + i for i in range(n)], key=gcs_key)
        mocap = bridge.runtime.config.mocap
        if mocap is not None and remote <= mocap.remote_port < remote + n:
            gcs.accept_from(mocap.remote_port - remote, (mocap.host, mocap.port))
        started.append((bridge, gcs))
        return bridge, gcs, setup

    yield start
    for bridge, gcs in started:
        gcs.close()
        bridge.stop()
        assert bridge.runtime.handler_errors == []
