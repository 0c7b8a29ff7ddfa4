"""``cooplift fly`` with link faults from the mission's ``faults`` section or the
``--link-*`` flags, on the embedded bridge in lockstep (``gcs.app.fly_faults``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as mav

from gcs.app.fly_faults import is_step_command, step_marker_ms
from gcs.runner.pacing import LOCKSTEP_COMMAND
from sim_bridge.faults import DOWNLINK, UPLINK, LinkFaultProxy, LinkFaults, ProxyConfig

ROOT = Path(__file__).resolve().parents[2]
PAPER_CIRCLE = ROOT / "mission_configs" / "paper-circle.yaml"


def _mission(tmp_path: Path, faults_yaml: str) -> Path:
    path = tmp_path / "mission.yaml"
    path.write_text(PAPER_CIRCLE.read_text() + "\nfaults:\n" + faults_yaml)
    return path


def _fly(mission: Path, out: Path, *flags: str, duration: float = 3.0):
    cmd = [sys.executable, "-m", "gcs", "fly", str(mission), "--out", str(out), "--no-plots",
           "--quiet", "--duration", str(duration), *flags]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=240)


def _phases(out: Path) -> list[str]:
    lines = (out / "events.jsonl").read_text().splitlines()
    return [e["phase"] for e in map(json.loads, lines) if e["event"] == "phase"]


@pytest.mark.timeout(300)
def test_mission_faults_lose_setpoints_and_the_run_ends_cleanly(tmp_path) -> None:
    mission = _mission(tmp_path, "  vehicles: {loss: 0.1, seed: 7}\n")
    out = tmp_path / "run"
    r = _fly(mission, out)
    assert r.returncode in (0, 1), r.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["completed"] == (r.returncode == 0)
    assert _phases(out)[-1] == "DONE"
    lf = m["link_faults"]
    assert lf["load_tracker"] is None and len(lf["vehicles"]) == 2
    for link in lf["vehicles"]:
        for d in (UPLINK, DOWNLINK):
            c = link[d]
            assert c["received"] > 100
            assert 0.04 < c["dropped"] / c["received"] < 0.18  # about 10 %
            assert c["sent"] == c["received"] - c["dropped"]
    assert lf["vehicle_uplink_dropped"] == sum(v[UPLINK]["dropped"] for v in lf["vehicles"])
    events = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    assert any(e["event"] == "link_faults" for e in events)
    # lockstep kept time: the ticks pass the proxy untouched, so no step ever stalled
    assert m["pacing"]["stalls"] == 0


@pytest.mark.timeout(300)
def test_flags_delay_and_a_blackout_in_lockstep(tmp_path) -> None:
    out = tmp_path / "run"
    r = _fly(PAPER_CIRCLE, out, "--link-delay-ms", "20", "--blackout", "1.5:1000",
             duration=6.0)
    # the vehicles' links go dark 1.5 s into simulated time: telemetry lost, abort
    assert r.returncode == 1, r.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert "telemetry lost" in m["abort_reason"]
    lf = m["link_faults"]
    for link in lf["vehicles"]:
        assert link[UPLINK]["blacked_out"] > 0 and link[DOWNLINK]["blacked_out"] > 0
        assert link[DOWNLINK]["delay_max_s"] == pytest.approx(0.02)
        assert link[UPLINK]["delayed"] > 0
    assert m["pacing"]["stalls"] == 0  # simulated time ran on through the blackout
    assert _phases(out)[-1] == "DONE"


@pytest.mark.timeout(300)
def test_realtime_faults_on_the_wall_clock(tmp_path) -> None:
    out = tmp_path / "run"
    r = _fly(PAPER_CIRCLE, out, "--realtime", "--link-loss", "0.1", "--link-delay-ms", "5")
    assert r.returncode in (0, 1), r.stderr
    m = json.loads((out / "metrics.json").read_text())
    for link in m["link_faults"]["vehicles"]:
        for d in (UPLINK, DOWNLINK):
            c = link[d]
            assert 0.04 < c["dropped"] / c["received"] < 0.18
            assert c["delay_max_s"] == pytest.approx(0.005, abs=1e-6)
            assert c["no_peer"] == 0  # the bridge sends to its proxy, which knows us
    assert _phases(out)[-1] == "DONE"


@pytest.mark.parametrize(("faults", "flags", "expected"), [
    ("  vehicles: {loss: 1.5}\n", (), "faults.vehicles.loss"),
    ("  vehicles: {los: 0.1}\n", (), "faults.vehicles.los: unknown key"),
    ("  per_vehicle: [{loss: 0.1}]\n", (), "faults.per_vehicle: expected 2 entries"),
    ("  load_tracker: {downlink: {delay_s: -1.0}}\n", (), "faults.load_tracker.downlink.delay_s"),
    ("  vehicles: {blackouts: [[3.0, 1.0]]}\n", (), "faults.vehicles"),
    ("  {}\n", ("--link-loss", "2"), "--link-loss"),
    ("  {}\n", ("--blackout", "3:1"), "--blackout"),
    ("  vehicles: {loss: 0.1}\n", ("--connect", "udpin://127.0.0.1:1", "--connect",
                                   "udpin://127.0.0.1:2"), "faults: only on the embedded"),
])
def test_bad_faults_exit_2_with_one_line(tmp_path, faults, flags, expected) -> None:
    r = _fly(_mission(tmp_path, faults), tmp_path / "run", *flags)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], r.stderr


def _frame(msg, seq: int = 0) -> bytes:
    link = mav.MAVLink(None, srcSystem=1, srcComponent=1)
    link.seq = seq
    return msg.pack(link)


def test_step_command_and_marker_are_recognised() -> None:
    tick = _frame(mav.MAVLink_command_long_message(1, 1, LOCKSTEP_COMMAND, 0, 2, 0, 0, 0, 0,
                                                   0, 0))
    other = _frame(mav.MAVLink_command_long_message(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
    assert is_step_command(UPLINK, tick)
    assert not is_step_command(DOWNLINK, tick)
    assert not is_step_command(UPLINK, other)
    assert not is_step_command(UPLINK, b"")
    marker = _frame(mav.MAVLink_command_ack_message(LOCKSTEP_COMMAND, 0, 100, 1230, 255, 190))
    ack = _frame(mav.MAVLink_command_ack_message(LOCKSTEP_COMMAND, 0, 0, 0, 255, 190))
    hb = _frame(mav.MAVLink_heartbeat_message(2, 12, 0, 0, 3, 3))
    assert step_marker_ms(hb + ack + hb + marker) == 1230
    assert step_marker_ms(hb + ack) is None
    assert step_marker_ms(b"\xfd\x09garbage") is None


def test_proxy_exempt_datagrams_pass_glued_behind_the_due_ones() -> None:
    import socket

    vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vehicle.bind(("127.0.0.1", 0))
    vehicle.settimeout(2.0)
    seen: list[tuple[str, bytes]] = []
    cfg = ProxyConfig(listen=("127.0.0.1", 0), forward=vehicle.getsockname(),
                      uplink=LinkFaults(delay_s=0.05, seed=1), downlink=LinkFaults(seed=2))
    with LinkFaultProxy(cfg, observer=lambda d, b: seen.append((d, b)),
                        exempt=lambda d, b: b.startswith(b"T")) as proxy:
        ground = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        ground.bind(("127.0.0.1", 0))
        ground.sendto(b"setpoint", proxy.listen_address)
        ground.sendto(b"TICK", proxy.listen_address)
        _wait_readable(proxy)
        assert proxy.pump(0.0, send=()) == 0  # read only: nothing leaves
        proxy.pump(0.0)  # the tick goes at once, the delayed setpoint does not
        assert vehicle.recv(100) == b"TICK"
        ground.sendto(b"TICK", proxy.listen_address)
        _wait_readable(proxy)
        proxy.pump(0.05)  # due now: the setpoint, and the new tick glued behind it
        assert vehicle.recv(100) == b"setpointTICK"
        assert [d for d, _ in seen] == [UPLINK] * 3 and proxy.exempted == 2
        assert proxy.counters()[UPLINK].received == 1
        ground.close()
    vehicle.close()


def _wait_readable(proxy: LinkFaultProxy) -> None:
    import select

    select.select([proxy._ground_sock], [], [], 2.0)


def test_faults_view_seeds_and_overrides(tmp_path) -> None:
    from gcs.app import sim_views
    from gcs.mission import load_mission

    spec = load_mission(_mission(tmp_path, "  vehicles: {loss: 0.1, seed: 7, downlink: "
                                           "{delay_s: 0.02}}\n  load_tracker: {loss: 0.0}\n"))
    vehicles, tracker = sim_views.link_faults(spec)
    assert tracker is None  # a clean link gets no proxy
    (up0, down0), (up1, down1) = vehicles
    assert (up0.seed, up1.seed) == (7, 8)  # one mapping, distinct streams
    assert up0.loss == down0.loss == 0.1  # the override keeps what it does not set
    assert (up0.delay_s, down0.delay_s) == (0.0, 0.02)
    spec = load_mission(_mission(tmp_path, "  per_vehicle: [{loss: 0.2}, {jitter_s: 0.01}]\n"
                                           "  load_tracker: {loss: 0.05}\n"))
    (a, _), (b, _) = sim_views.link_faults(spec)[0]
    seed = spec.simulation.seed
    assert (a.loss, a.seed, b.jitter_s, b.seed) == (0.2, seed, 0.01, seed + 1)
    assert sim_views.link_faults(spec)[1][0].seed == seed + spec.n
    assert sim_views.link_faults(load_mission(PAPER_CIRCLE)) == ([None, None], None)
