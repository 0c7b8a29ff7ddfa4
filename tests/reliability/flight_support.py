"""Flying a mission with ``cooplift fly`` (a subprocess, real time, ``--connect``) against
a ``FaultedBridge``: the support of the reliability tests and of bench/reliability.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from support.ports import free_port_bases

from gcs.app.fly_setup import Ports, bridge_setup, fly_views
from gcs.mission import MissionSpec, load_mission
from sim_bridge.faults import LinkFaults
from sim_bridge.faults.harness import FaultedBridge
from sim_bridge.faults.vehicle import VehicleFault

ROOT = Path(__file__).resolve().parents[2]
PAPER_CIRCLE = ROOT / "mission_configs" / "paper-circle.yaml"
FLY_MARGIN_S = 60.0  # beyond the mission's duration: a fly still running then has hung
WATCH_S = 0.01  # how often the events log is read for phase changes


class TriggerClock:
    """The proxies' clock for faults "t seconds into the flight": 0 until ``trigger()``,
    then monotonic seconds since (blackout windows are on this clock)."""

    def __init__(self) -> None:
        self.t0: float | None = None

    def trigger(self) -> None:
        if self.t0 is None:
            self.t0 = time.monotonic()

    def now(self) -> float:
        return 0.0 if self.t0 is None else time.monotonic() - self.t0


@dataclass
class Flight:
    """One ``cooplift fly`` run against a faulted bridge, and what came out of it."""

    out_dir: Path
    exit_code: int | None = None
    hung: bool = False
    stderr: str = ""
    metrics: dict = field(default_factory=dict)
    bridge: dict = field(default_factory=dict)
    wall_s: float = 0.0
    phase_walls: dict[str, float] = field(default_factory=dict)  # first seen, monotonic

    def setpoints_after(self, phase: str) -> tuple[int, float]:
        """(setpoints the autopilots received after ``phase`` began, how long after the
        last one arrived, s), from the phase's first sighting in the events log (the
        watcher polls every ``WATCH_S``, so times are late by up to that)."""
        t = self.phase_walls.get(phase)
        if t is None:
            return 0, 0.0
        walls = [w for v in self.bridge.get("audit", []) for w in v["setpoint_walls"] if w > t]
        return len(walls), (max(walls) - t if walls else 0.0)

    def events(self) -> list[dict]:
        path = self.out_dir / "events.jsonl"
        if not path.exists():
            return []
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def mission_setup(spec: MissionSpec) -> tuple[tuple, int]:
    """(bridge setup on free ports, vehicle port base) for ``spec``."""
    vb, mp = free_port_bases(2, span=spec.n)
    fv = fly_views(spec)
    return bridge_setup(spec, fv, Ports(vehicle_base=vb, gcs_base=vb + 1000, mocap=mp)), vb


def start_fly(mission: Path, fb: FaultedBridge, out_dir: Path, duration_s: float | None,
              extra: tuple[str, ...] = (), launcher: tuple[str, ...] | None = None
              ) -> subprocess.Popen:
    """``launcher``: the command that stands for ``python -m gcs`` (a diagnostic variant)."""
    prefix = list(launcher) if launcher is not None else [sys.executable, "-m", "gcs"]
    cmd = [*prefix, "fly", str(mission), "--quiet", "--no-plots", "--out", str(out_dir)]
    for url in fb.vehicle_urls:
        cmd += ["--connect", url]
    if fb.tracker_url:
        cmd += ["--tracker", fb.tracker_url]
    if duration_s is not None:
        cmd += ["--duration", str(duration_s)]
    return subprocess.Popen([*cmd, *extra], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def fly_faulted(out_dir: Path, mission: Path = PAPER_CIRCLE, duration_s: float | None = None,
                link_faults: list[tuple[LinkFaults, LinkFaults]] | None = None,
                vehicle_faults: tuple[VehicleFault, ...] = (), notify: bool = False,
                extra: tuple[str, ...] = (), signal_at_s: tuple[float, int] | None = None,
                spec: MissionSpec | None = None,
                during: Callable[[FaultedBridge, Flight], None] | None = None,
                key: bytes | None = None, proxy_clock: TriggerClock | None = None,
                tracker_faults: tuple[LinkFaults, LinkFaults] | None = None,
                launcher: tuple[str, ...] | None = None) -> Flight:
    """Fly ``mission`` through proxies with ``link_faults`` (None: none at all).

    ``signal_at_s``: (wall seconds after the flight phase began, signal) to send to the
    ground station, e.g. SIGINT or SIGKILL mid-flight. ``during(fb, flight)`` runs in a
    thread while fly runs (a rogue sender, a fault trigger). ``key``: the signing key
    of the bridge's autopilots (the mission's ``bridge.signing_key_file`` for fly).
    ``proxy_clock``: triggered when the flight phase is seen (link faults in flight time)."""
    spec = spec if spec is not None else load_mission(mission)
    if duration_s is not None:
        spec = spec.model_copy(update={"duration_s": float(duration_s)})
    setup, _ = mission_setup(spec)
    if key is not None:
        config = setup[0]
        aps = tuple(replace(ap, signing_key=key) for ap in config.autopilots)
        setup = (replace(config, autopilots=aps), *setup[1:])
    gcs_base, tracker = free_port_bases(2, span=spec.n)
    if link_faults is None:
        link_faults = [(LinkFaults(seed=2 * i + 1), LinkFaults(seed=2 * i + 2))
                       for i in range(spec.n)]
    fb = FaultedBridge(setup, [gcs_base + i for i in range(spec.n)], tracker,
                       link_faults=link_faults, vehicle_faults=vehicle_faults, notify=notify,
                       clock=proxy_clock, tracker_faults=tracker_faults)
    flight = Flight(out_dir)
    fb.start()
    t0 = time.monotonic()
    proc = start_fly(mission, fb, out_dir, duration_s, extra, launcher)
    watcher = threading.Thread(target=_watch_phases, daemon=True,
                               args=(proc, out_dir, flight.phase_walls, proxy_clock))
    watcher.start()
    helper = None
    if during is not None:
        helper = threading.Thread(target=during, args=(fb, flight), daemon=True)
        helper.start()
    limit = spec.duration_s + FLY_MARGIN_S
    try:
        if signal_at_s is not None:
            _signal_in_flight(proc, out_dir, *signal_at_s, limit=limit)
        try:
            _, flight.stderr = proc.communicate(timeout=limit)
        except subprocess.TimeoutExpired:
            flight.hung = True
            proc.kill()
            _, flight.stderr = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
        flight.wall_s = time.monotonic() - t0
        watcher.join(5.0)
        if helper is not None:
            helper.join(10.0)
        flight.bridge = fb.stop()
    flight.exit_code = proc.returncode
    metrics = out_dir / "metrics.json"
    if metrics.exists():
        flight.metrics = json.loads(metrics.read_text())
    return flight


def _watch_phases(proc: subprocess.Popen, out_dir: Path, seen: dict[str, float],
                  clock: TriggerClock | None) -> None:
    path = out_dir / "events.jsonl"
    offset = 0
    while True:
        done = proc.poll() is not None
        if path.exists():
            with path.open() as f:
                f.seek(offset)
                chunk = f.read()
            end = chunk.rfind("\n") + 1
            offset += len(chunk[:end].encode())
            now = time.monotonic()
            for line in chunk[:end].splitlines():
                try:
                    ev = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if ev.get("event") == "phase":
                    seen.setdefault(ev["phase"], now)
                    if ev["phase"] == "FLY" and clock is not None:
                        clock.trigger()
        if done:
            return
        time.sleep(WATCH_S)


def flight_started(out_dir: Path) -> bool:
    """True once the events log shows the flight phase (the controller streaming)."""
    path = out_dir / "events.jsonl"
    if not path.exists():
        return False
    for line in path.read_text().splitlines():
        if '"phase"' in line and '"FLY"' in line:
            return True
    return False


def _signal_in_flight(proc: subprocess.Popen, out_dir: Path, after_s: float, sig: int,
                      limit: float) -> None:
    deadline = time.monotonic() + limit
    while not flight_started(out_dir):
        if proc.poll() is not None or time.monotonic() > deadline:
            return
        time.sleep(0.05)
    time.sleep(after_s)
    if proc.poll() is None:
        os.kill(proc.pid, sig)
        if sig == signal.SIGKILL:
            proc.wait()
