"""Nothing listens beyond loopback unless the mission or a flag asks for it.

Every socket bound by the embedded bridge, the ground station's link and the fault
proxy with their defaults is on 127.0.0.1, and so is every socket of a real
``cooplift fly`` process tree (ground station + bridge child) in flight. Binding all
interfaces takes an explicit ``udpin://0.0.0.0:...`` connection string (the
mission's ``connections`` or ``--connect``) or the proxy's ``allow_remote``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bound_sockets import bound_sockets, children
from support.ports import free_port_bases

from gcs.app.fly_setup import Ports, bridge_setup, embedded_urls, fly_views, link_config
from gcs.link import GroundLink, LinkConfig, VehicleEndpoint
from gcs.mission import load_mission
from sim_bridge.bridge import LOCKSTEP, Bridge
from sim_bridge.faults import LinkFaultProxy, ProxyConfig

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "mission_configs" / "paper-circle.yaml"
LOOPBACK = {"127.0.0.1", "::1"}


def _not_loopback(pid: int) -> list:
    return [s for s in bound_sockets(pid) if s.host not in LOOPBACK]


def test_defaults_bind_loopback_only() -> None:
    spec = load_mission(MISSION)
    fv = fly_views(spec)
    vb, gb, mp = free_port_bases(3, span=spec.n)
    ports = Ports(vehicle_base=vb, gcs_base=gb, mocap=mp)
    bridge = Bridge(*bridge_setup(spec, fv, ports), clock_mode=LOCKSTEP).start()
    urls, tracker = embedded_urls(spec, ports)
    link = GroundLink(link_config(spec, fv, urls, tracker, None))
    proxy = LinkFaultProxy(ProxyConfig(listen=("127.0.0.1", 0), forward=("127.0.0.1", vb)))
    try:
        link.open()
        mine = bound_sockets(os.getpid())
        ports_seen = {s.port for s in mine}
        # the bridge's vehicles and tracker, the proxy's two sockets, the link's channels
        # (udpin or udpout from an ephemeral port, as the link chooses)
        assert {vb, vb + 1, mp, proxy.listen_address[1]} <= ports_seen
        assert len(mine) >= 3 + 2 + len(link.channels)
        assert _not_loopback(os.getpid()) == []
    finally:
        proxy.close()
        link.close()
        bridge.stop()


def test_all_interfaces_only_when_asked() -> None:
    (port,) = free_port_bases(1)
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://0.0.0.0:{port}"),)))
    try:
        link.open()
        assert any(s.host == "0.0.0.0" and s.port == port for s in bound_sockets(os.getpid()))
    finally:
        link.close()
    # a pymavlink-style string without a host still means loopback
    link = GroundLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{port}"),)))
    try:
        link.open()
        assert [s.host for s in bound_sockets(os.getpid()) if s.port == port] == ["127.0.0.1"]
    finally:
        link.close()
    with pytest.raises(ValueError, match="listen"):
        ProxyConfig(listen=("0.0.0.0", port), forward=("127.0.0.1", port + 1))
    config = ProxyConfig(listen=("0.0.0.0", port), forward=("127.0.0.1", port + 1),
                         allow_remote=True)
    with LinkFaultProxy(config) as proxy:
        assert proxy.listen_address[0] == "0.0.0.0"


@pytest.mark.timeout(120)
def test_cooplift_fly_process_tree_binds_loopback_only(tmp_path: Path) -> None:
    vb, gb, mp = free_port_bases(3, span=2)
    cmd = [sys.executable, "-m", "gcs", "fly", str(MISSION), "--duration", "3", "--quiet",
           "--no-plots", "--out", str(tmp_path / "run"), "--port-base", str(vb),
           "--gcs-port-base", str(gb), "--mocap-port", str(mp)]
    helptext = subprocess.run([sys.executable, "-m", "gcs", "fly", "--help"], cwd=ROOT,
                              capture_output=True, text=True).stdout
    child = "--bridge-process" in helptext
    if child:  # the bridge in its own process: both processes are audited
        cmd.append("--bridge-process")
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen: dict[int, list] = {}
    try:
        deadline = time.monotonic() + 60
        while proc.poll() is None and time.monotonic() < deadline:
            for pid in [proc.pid, *children(proc.pid)]:
                try:
                    socks = bound_sockets(pid)
                except OSError:
                    continue  # exited meanwhile
                if len(socks) >= len(seen.get(pid, [])):
                    seen[pid] = socks
            time.sleep(0.2)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err.decode()
    everything = [s for socks in seen.values() for s in socks]
    ports_seen = {s.port for s in everything}
    assert len(seen) >= (2 if child else 1), seen  # ground station (and its bridge child)
    assert {vb, vb + 1, mp} <= ports_seen, ports_seen  # the bridge's; the link's vary
    assert [s for s in everything if s.host not in LOOPBACK] == []
