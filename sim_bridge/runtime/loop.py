"""The bridge's event loop: UDP endpoints around the engine, paced by the wall
clock (real time) or by the lockstep protocol (``docs/bridge.md``)."""

from __future__ import annotations

import select
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ..autopilot.mavlink_io import LinkCodec, MAVLinkMessage, mavlink
from ..autopilot.messages import heartbeat
from ..autopilot.rate_loop import RateLoopParams
from ..autopilot.signing import SIGNING_EPOCH_UNIX_S, SigningConfig
from ..clock import LockstepGate, StepClock
from ..physics import PhysicsParams
from .config import LOCKSTEP_USER_COMMAND, BridgeConfig
from .engine import Engine
from .udp import UdpEndpoint

M = mavlink
REALTIME, LOCKSTEP = "realtime", "lockstep"
LOCKSTEP_DISABLE, LOCKSTEP_ENABLE, LOCKSTEP_STEP = 0, 1, 2
IDLE_HEARTBEAT_S = 1.0
MAX_WAIT_S = 0.05  # the loop wakes at least this often (stop requests)
MAX_ERRORS_KEPT = 100


@dataclass
class Endpoints:
    vehicles: list[list[UdpEndpoint]] = field(default_factory=list)  # [vehicle][link]
    mocap: UdpEndpoint | None = None

    def all(self) -> list[UdpEndpoint]:
        eps = [ep for links in self.vehicles for ep in links]
        return eps + ([self.mocap] if self.mocap is not None else [])

    def close(self) -> None:
        for ep in self.all():
            ep.close()


class BridgeRuntime:
    """Owns the engine and the sockets; ``run(stop)`` blocks until ``stop`` is set."""

    def __init__(self, config: BridgeConfig, physics: PhysicsParams,
                 rate_loops: Sequence[RateLoopParams], initial_state: object,
                 clock_mode: str = LOCKSTEP,
                 time_source: Callable[[], float] = time.monotonic) -> None:
        if clock_mode not in (REALTIME, LOCKSTEP):
            raise ValueError(f"clock_mode: expected 'realtime' or 'lockstep', got {clock_mode!r}")
        self.mode = clock_mode
        self.config = config
        self.time_source = time_source
        self.engine = Engine(config, physics, rate_loops, initial_state,
                             unix_epoch_us=int(time.time() * 1e6))
        self.clock = StepClock(physics.dt, config.lockstep.free_run_rate if clock_mode == LOCKSTEP
                               else 1.0, time_source)
        step_k = max(1, int(round(config.lockstep.step_s / physics.dt)))
        self.gate = LockstepGate(physics.n, step_k)
        self.lockstep_active = clock_mode == LOCKSTEP
        self.endpoints = Endpoints()
        self.lateness: list[float] | None = None  # set to [] to record telemetry lateness (s)
        self.steps_done = 0
        self.handler_errors: list[str] = []
        self._last_step_wall = 0.0
        self._last_idle_hb = 0.0

    # ------------------------------------------------------------------ sockets
    def open(self) -> None:
        ts = int((time.time() - SIGNING_EPOCH_UNIX_S) * 1e5)
        try:
            for i, cfg in enumerate(self.config.autopilots):
                signing = SigningConfig(cfg.signing_key, 0, ts) if cfg.signing_key else None
                links = [UdpEndpoint(cfg.host, cfg.bind_port, cfg.remote_port,
                                     LinkCodec(cfg.sysid, cfg.compid, signing), f"vehicle {i}")]
                if cfg.gcs_port is not None:
                    links.append(UdpEndpoint(cfg.host, cfg.gcs_port, cfg.gcs_remote_port,
                                             LinkCodec(cfg.sysid, cfg.compid, signing),
                                             f"vehicle {i} GCS link"))
                self.endpoints.vehicles.append(links)
            mc = self.config.mocap
            if mc is not None and self.engine.tracker is not None:
                signing = SigningConfig(mc.signing_key, 0, ts) if mc.signing_key else None
                self.endpoints.mocap = UdpEndpoint(mc.host, mc.port, mc.remote_port,
                                                   LinkCodec(mc.sysid, mc.compid, signing),
                                                   "mocap")
        except OSError:
            self.endpoints.close()
            raise

    def describe(self) -> str:
        lines = [f"cooplift bridge ({self.mode}): {len(self.endpoints.vehicles)} vehicles"]
        for i, links in enumerate(self.endpoints.vehicles):
            cfg = self.config.autopilots[i]
            for ep in links:
                host, port = ep.address
                lines.append(f"  sysid {cfg.sysid}: {ep.name} binds udp://{host}:{port}, sends to "
                             f"{ep.remote[0]}:{ep.remote[1]} (connect with udpin://0.0.0.0:"
                             f"{ep.remote[1]})")
        if self.endpoints.mocap is not None:
            ep = self.endpoints.mocap
            lines.append(f"  load tracker sysid {self.config.mocap.sysid}: sends ODOMETRY to "
                         f"{ep.remote[0]}:{ep.remote[1]}")
        return "\n".join(lines)

    # ------------------------------------------------------------------ loop
    def run(self, stop: threading.Event) -> None:
        index = {}
        for i, links in enumerate(self.endpoints.vehicles):
            for link, ep in enumerate(links):
                index[ep] = (i, link)
        readable = self.endpoints.all()
        self.clock.start(self.engine.k)
        self._last_step_wall = self.time_source()
        self._flush()
        while not stop.is_set():
            timeout = self._pace()
            # select(2) waits to the microsecond; epoll rounds timeouts up to 1 ms
            ready, _, _ = select.select(readable, [], [], timeout)
            for ep in ready:
                msgs = ep.receive()
                if ep not in index or not msgs:
                    continue
                if not self.lockstep_active:
                    self.engine.advance_to(max(self.engine.k, self.clock.step_now()))
                i, link = index[ep]
                for m in msgs:
                    try:
                        self._deliver(i, link, m)
                    except Exception as exc:  # a bug must not take the vehicles down
                        if len(self.handler_errors) < MAX_ERRORS_KEPT:
                            self.handler_errors.append(f"{m.get_type()}: {exc!r}")
            self._flush()

    def _pace(self) -> float:
        """Advance simulated time as the clock mode allows; return the select timeout."""
        eng = self.engine
        if self.lockstep_active:
            if self.gate.ready():
                eng.advance_to(eng.k + self.gate.step_k)
                self.steps_done += 1
                self._step_markers(self.gate.consume())
                self._flush()  # one datagram per vehicle and step, its marker last
                self._last_step_wall = self.time_source()
                return 0.0
            now = self.time_source()
            timeout_s = self.config.lockstep.client_timeout_s
            if (timeout_s is not None and self.steps_done > 0
                    and now - self._last_step_wall > timeout_s):
                self._set_lockstep(False)  # the client went away: fall back to real time
                return 0.0
            if (now - self._last_idle_hb >= IDLE_HEARTBEAT_S
                    and now - self._last_step_wall >= IDLE_HEARTBEAT_S):
                self._last_idle_hb = now
                for ap in eng.autopilots:  # discovery while no step is taken
                    ap.send(heartbeat(ap, eng.now))
            return min(MAX_WAIT_S, IDLE_HEARTBEAT_S)
        eng.advance_to(max(eng.k, self.clock.step_now()))
        self._flush()
        wait = self.clock.wall_of(eng.next_event_step()) - self.time_source()
        return min(max(wait, 0.0), MAX_WAIT_S)

    def _set_lockstep(self, active: bool) -> None:
        active = active and bool(self.gate.gated)
        if active == self.lockstep_active:
            return
        self.lockstep_active = active
        if not active:
            self.clock.start(self.engine.k)
        self._last_step_wall = self.time_source()

    def _deliver(self, i: int, link: int, m: MAVLinkMessage) -> None:
        ap = self.engine.autopilots[i]
        mtype = m.get_type()
        source = (m.get_srcSystem(), m.get_srcComponent())
        if (self.mode == LOCKSTEP and mtype == "COMMAND_LONG"
                and m.command == LOCKSTEP_USER_COMMAND and m.target_system == ap.sysid):
            self._lockstep_command(i, link, m, source)
            return
        self.engine.handle(i, link, m)
        if self.mode == LOCKSTEP and mtype == "SET_ATTITUDE_TARGET" and m.target_system in (
                0, ap.sysid):
            self._set_lockstep(True)  # a tick resumes lockstep after a client timeout
            self.gate.tick(i, source)

    def _lockstep_command(self, i: int, link: int, m: MAVLinkMessage, source) -> None:
        ap = self.engine.autopilots[i]
        action = int(m.param1) if m.param1 == m.param1 else -1
        if action == LOCKSTEP_STEP:
            if not self.lockstep_active:
                self._set_lockstep(True)
            self.gate.tick(i, source)
            return  # acknowledged by the step marker
        if action in (LOCKSTEP_ENABLE, LOCKSTEP_DISABLE):
            self.gate.set_gated(i, action == LOCKSTEP_ENABLE)
            self._set_lockstep(bool(self.gate.gated))
            result = M.MAV_RESULT_ACCEPTED
        else:
            result = M.MAV_RESULT_DENIED
        ap.send(M.MAVLink_command_ack_message(LOCKSTEP_USER_COMMAND, result, 0, 0, *source), link)

    def _step_markers(self, done: list[tuple[int, tuple[int, int]]]) -> None:
        t_ms = int(round(self.engine.now * 1000)) & 0x7FFFFFFF
        for i, source in done:
            ack = M.MAVLink_command_ack_message(LOCKSTEP_USER_COMMAND, M.MAV_RESULT_ACCEPTED, 100,
                                                t_ms, *source)
            self.engine.autopilots[i].outbox[0].append(ack)

    def _flush(self) -> None:
        record = self.lateness is not None and not self.lockstep_active
        wall = self.time_source() if record else 0.0
        tr = self.engine.tracker
        if tr is not None and self.endpoints.mocap is not None:
            self.endpoints.mocap.send(tr.take_outbox())  # before the vehicles' step markers
        for i, ap in enumerate(self.engine.autopilots):
            for link, ep in enumerate(self.endpoints.vehicles[i]):
                msgs = ap.take_outbox(link)
                if msgs and ep.codec.source != (ap.sysid, ap.compid):
                    ep.codec.set_source(ap.sysid, ap.compid)  # MAV_SYS_ID was set
                if record:
                    for m in msgs:
                        t_ms = getattr(m, "time_boot_ms", None)
                        if t_ms is not None:
                            self.lateness.append(wall - self.clock.wall_of(t_ms / 1000 /
                                                                           self.engine.dt))
                ep.send(msgs)

    def close(self) -> None:
        self.endpoints.close()
