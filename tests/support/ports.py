"""Free loopback UDP ports for tests that run next to others probing ports too."""

from __future__ import annotations

from gcs.link.connection import free_udp_port_bases, udp_ports_free


def free_port_bases(count: int, span: int = 1) -> list[int]:
    """``count`` bases of ``span`` consecutive free loopback UDP ports, far apart."""
    return free_udp_port_bases(count, span)


def free_udp_port() -> int:
    """One free loopback UDP port, below the kernel's ephemeral range (a port bound to 0
    and released can be handed to another socket before the test binds it)."""
    return free_udp_port_bases(1)[0]


__all__ = ["free_port_bases", "free_udp_port", "udp_ports_free"]
