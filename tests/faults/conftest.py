"""Real loopback sockets around a real proxy: a ground socket, a vehicle socket."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from faults_support import Link, udp_socket

from sim_bridge.faults import LinkFaultProxy, LinkFaults, ProxyConfig


@pytest.fixture
def make_link() -> Iterator:
    made: list[Link] = []

    def factory(uplink: LinkFaults | None = None, downlink: LinkFaults | None = None,
                clock: object | None = None, **config) -> Link:
        ground, vehicle = udp_socket(), udp_socket()
        config.setdefault("forward", vehicle.getsockname())
        cfg = ProxyConfig(listen=("127.0.0.1", 0), uplink=uplink or LinkFaults(),
                          downlink=downlink or LinkFaults(), **config)
        link = Link(LinkFaultProxy(cfg, clock=clock), ground, vehicle)
        made.append(link)
        return link

    yield factory
    for link in made:
        link.proxy.stop()
        link.ground.close()
        link.vehicle.close()
