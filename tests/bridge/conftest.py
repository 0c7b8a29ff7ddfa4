"""Fixtures: embedded bridges on distinct loopback ports, and a GCS client."""

from __future__ import annotations

import itertools

import pytest
from bridge_gcs_client import Gcs

from sim_bridge.bridge import Bridge

# each bridge started in this session gets its own block of ports
_blocks = itertools.count()


def port_block() -> tuple[int, int]:
    """(bridge port base, GCS port base), 20 ports apart, away from PX4's defaults."""
    b = next(_blocks)
    return 24000 + 40 * b, 24020 + 40 * b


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
        started.append((bridge, gcs))
        return bridge, gcs, setup

    yield start
    for bridge, gcs in started:
        gcs.close()
        bridge.stop()
        assert bridge.runtime.handler_errors == []
