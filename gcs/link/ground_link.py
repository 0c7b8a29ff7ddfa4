"""GroundLink: every vehicle and the load tracker, pumped without blocking from one loop.

``poll()`` reads every pending datagram on every channel, routes each frame to the
vehicle (by channel + sysid/compid) or tracker it belongs to, sends heartbeats
when due and advances command retries. Blocking helpers (``connect``, ``set_mode``,
``arm``) pump the same way while they wait, and every wait has a timeout on the
link's clock and a wall-time guard (a stalled lockstep clock cannot hang them).
"""

from __future__ import annotations

import select
from collections.abc import Callable, Sequence

from gcs.clock import Clock, UnixClock, WallClock

from .channel import Channel, Signing
from .commands import CommandResult, CommandTiming, PendingCommand
from .config import LinkConfig
from .connection import open_transport, parse_url
from .discovery import DiscoveryReport, LinkError, TrackerReport, VehicleReport
from .load_tracker import LoadTrackerLink
from .mav import MAVLinkMessage, mavlink, signing_timestamp
from .px4_modes import set_mode_params
from .setpoints import RatesThrust, attitude_target_message, make_rates_thrust
from .snapshot import Measurements, build_measurements
from .vehicle import VehicleLink

FORCE_ARM_MAGIC = 21196  # PX4: param2 of ARM_DISARM that forces it


class GroundLink:
    """The ground station's MAVLink side. Use ``connect`` (or ``open``), then ``poll``
    every cycle; ``close`` at the end (also a context manager).

    clock: the time base of all logic (lockstep or wall); unix_clock: calendar time
    for tlog stamps and signing timestamps only; wall: bounds blocking waits.
    """

    def __init__(self, config: LinkConfig, clock: Clock | None = None,
                 unix_clock: Clock | None = None, wall: Clock | None = None) -> None:
        self.config = config
        self.clock: Clock = clock if clock is not None else WallClock()
        self._unix: Clock = unix_clock if unix_clock is not None else UnixClock()
        self.wall: Clock = wall if wall is not None else WallClock()  # bounds blocking waits
        self.channels: dict[str, Channel] = {}
        self.vehicles: list[VehicleLink] = []
        self.load: LoadTrackerLink | None = None
        self.tlog = None
        self._by_channel: dict[int, list[VehicleLink]] = {}
        self._t0 = 0.0
        self._next_heartbeat = 0.0
        self._next_timesync = 0.0
        self.unknown: dict[tuple[str, int, int], int] = {}
        self._setup_results: dict[int, tuple[CommandResult, ...]] = {}
        self._discovery_timeout = 0.0
        # listeners see each frame of a bound vehicle first; True consumes it (lockstep markers)
        self.listeners: list[Callable[[VehicleLink, MAVLinkMessage, float], bool]] = []
        self._timing = CommandTiming(config.command_timeout_s, config.command_retries,
                                     config.command_in_progress_timeout_s,
                                     config.ack_dedupe_s, config.statustext_grace_s)

    # -- lifecycle ------------------------------------------------------------
    def open(self) -> None:
        """Open every channel (one per distinct local resource) and the tlog."""
        if self.channels:
            return
        from .tlog import TlogWriter

        cfg = self.config
        if cfg.tlog_path is not None:
            self.tlog = TlogWriter(cfg.tlog_path, self._unix)
        try:
            urls = [v.url for v in cfg.vehicles]
            if cfg.load_tracker is not None:
                urls.append(cfg.load_tracker.url)
            for url in urls:
                ep = parse_url(url)
                if ep.key in self.channels:
                    continue
                signing = None
                if cfg.signing_key is not None:
                    signing = Signing(cfg.signing_key, signing_timestamp(self._unix.now()),
                                      link_id=len(self.channels),
                                      now_timestamp=lambda: signing_timestamp(self._unix.now()))
                self.channels[ep.key] = Channel(open_transport(ep, cfg.tcp_connect_timeout_s),
                                                cfg.own_sysid, cfg.own_compid, self.tlog,
                                                signing, cfg.max_datagrams_per_poll)
        except OSError as e:
            self.close()
            raise LinkError(str(e)) from e
        for i, ep in enumerate(cfg.vehicles):
            ch = self.channels[parse_url(ep.url).key]
            v = VehicleLink(i, cfg.vehicle_name(i), ep, ch, cfg.own_sysid, cfg.own_compid,
                            self._timing, cfg.statustext_chunk_timeout_s, self.wall,
                            cfg.statustext_history, cfg.shared_clock)
            self.vehicles.append(v)
            self._by_channel.setdefault(id(ch), []).append(v)
        if cfg.load_tracker is not None:
            self.load = LoadTrackerLink(cfg.load_tracker,
                                        self.channels[parse_url(cfg.load_tracker.url).key])
        self._t0 = self.clock.now()
        self._next_heartbeat = self._t0
        self._send_heartbeats(self._t0)

    def close(self) -> None:
        now = self.clock.now()
        for v in self.vehicles:
            v.commands.cancel_all(now)
        for ch in self.channels.values():
            ch.close()
        if self.tlog is not None:
            self.tlog.close()

    def __enter__(self) -> GroundLink:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    # -- pumping ----------------------------------------------------------------
    def receive(self, at: float | None = None) -> int:
        """Read and route everything pending, sending nothing. Never blocks. Returns the
        number of frames received. A lockstep wait uses this alone, so that whatever the
        link sends goes out at the start of a cycle, before the step's tick: the bridge
        then sees the same frames in the same step whatever the machine's speed.
        ``at``: the receive time to stamp the frames with (default the clock's now; a
        lockstep wait stamps what the step produced with the step's end)."""
        now = self.clock.now() if at is None else at
        n = 0
        for ch in self.channels.values():
            n += ch.poll(lambda m, _p, ch=ch: self._dispatch(ch, m, now))
        return n

    def send_due(self) -> None:
        """Send due heartbeats and TIMESYNC requests and advance the commands (retries,
        the next queued one)."""
        now = self.clock.now()
        if now >= self._next_heartbeat:
            self._send_heartbeats(now)
        self._send_timesync(now)
        for v in self.vehicles:
            v.tick(now)

    def poll(self) -> int:
        """``receive``, then ``send_due``. Never blocks. Returns the frames received."""
        n = self.receive()
        self.send_due()
        return n

    def wait_readable(self, timeout_s: float) -> bool:
        """Sleep until a frame is pending on any channel or ``timeout_s`` (wall) passes."""
        fds = [ch.transport for ch in self.channels.values() if not ch.transport.closed]
        if not fds:
            return False
        r, _, _ = select.select(fds, [], [], max(timeout_s, 0.0))
        return bool(r)

    @staticmethod
    def _gcs_heartbeat() -> MAVLinkMessage:
        return mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE, 3)

    def _send_heartbeats(self, now: float) -> None:
        hb = self._gcs_heartbeat()
        for ch in self.channels.values():
            ch.send(hb, ch.known_peers())
        period = 1.0 / self.config.heartbeat_hz
        self._next_heartbeat += period
        if self._next_heartbeat <= now:  # fell behind (a long stall): do not burst
            self._next_heartbeat = now + period

    def _send_timesync(self, now: float) -> None:
        """TIMESYNC requests to every bound vehicle when due. Sent before a cycle's
        setpoints where there are any (``send_rates_thrust``), so that a request takes
        the setpoints' path: in lockstep what follows the step's tick waits a step."""
        hz = self.config.timesync_hz
        if hz <= 0 or now < self._next_timesync:
            return
        for v in self.vehicles:
            if v.bound:
                v.send(v.timesync.request(now))
        self._next_timesync += 1.0 / hz
        if self._next_timesync <= now:  # fell behind (a long stall): do not burst
            self._next_timesync = now + 1.0 / hz

    def _dispatch(self, ch: Channel, msg: MAVLinkMessage, now: float) -> None:
        if self.load is not None and self.load.channel is ch and self.load.accepts(msg):
            self.load.handle(msg, now)
            return
        vehicles = self._by_channel.get(id(ch), [])
        for v in vehicles:
            if v.bound and v.claims(msg):
                for f in self.listeners:
                    if f(v, msg, now):
                        return
                v.handle(msg, now)
                return
        taken = {v.sysid for v in vehicles if v.bound}
        if self.load is not None and self.load.channel is ch:
            taken.add(self.load.sysid)
        for v in vehicles:
            if v.can_bind(msg, taken):
                v.bind(msg.get_srcSystem(), now)
                v.handle(msg, now)
                # PX4 answers commands only to a peer it has heard: say hello at once
                peer = ch.peer_for(msg.get_srcSystem())
                if peer is not None:
                    ch.send(self._gcs_heartbeat(), [peer])
                return
        key = (str(ch.transport.endpoint), msg.get_srcSystem(), msg.get_srcComponent())
        self.unknown[key] = self.unknown.get(key, 0) + 1

    def unknown_sources(self) -> list[tuple[str, int, int]]:
        """(url, sysid, compid) heard on our ports that no vehicle or tracker has claimed."""
        claimed = {(str(v.channel.transport.endpoint), v.sysid) for v in self.vehicles if v.bound}
        return [k for k in self.unknown if (k[0], k[1]) not in claimed]

    # -- discovery --------------------------------------------------------------
    def connect(self, timeout_s: float, wait_for_tracker: bool = True,
                wait_step_s: float = 0.01) -> DiscoveryReport:
        """Open, wait up to ``timeout_s`` for every vehicle's HEARTBEAT (and the tracker,
        unless ``wait_for_tracker`` is False: in lockstep it speaks only once time moves,
        see ``Lockstep.connect``), read AUTOPILOT_VERSION and request telemetry rates.
        Never raises for a missing vehicle: the report names it
        (``report.raise_for_missing()`` if that is fatal)."""
        self.open()
        start, wall0 = self.clock.now(), self.wall.now()
        wall_end = wall0 + timeout_s

        def all_found() -> bool:
            tracker_ok = self.load is None or self.load.found or not wait_for_tracker
            return all(v.found for v in self.vehicles) and tracker_ok

        while not all_found():
            self.poll()
            if self.clock.now() - start >= timeout_s or self.wall.now() >= wall_end:
                break
            self.wait_readable(wait_step_s)
        setup: dict[int, list[PendingCommand]] = {}
        for v in self.vehicles:
            if v.found:
                setup[v.index] = self._setup_vehicle(v)
        pcs = [p for ps in setup.values() for p in ps]
        by_pc = dict(zip([id(p) for p in pcs], self.wait(pcs), strict=True))
        self._setup_results = {i: tuple(by_pc[id(p)] for p in ps) for i, ps in setup.items()}
        self._discovery_timeout = timeout_s
        return self.report(self.wall.now() - wall0)

    def report(self, elapsed_s: float = 0.0) -> DiscoveryReport:
        """The discovery report as things stand now (``connect`` returns the first one)."""
        reports = []
        for v in self.vehicles:
            hb = v.heartbeat
            reports.append(VehicleReport(
                v.index, v.name, v.endpoint.url, v.found, v.sysid, v.compid, v.mode, v.armed,
                hb.system_status if hb else None, v.autopilot,
                self._setup_results.get(v.index, ())))
        tracker = None
        if self.load is not None:
            tracker = TrackerReport(self.load.endpoint.url, self.load.sysid, self.load.found)
        return DiscoveryReport(tuple(reports), tracker, self._discovery_timeout, elapsed_s,
                               tuple(self.unknown_sources()))

    def _setup_vehicle(self, v: VehicleLink) -> list[PendingCommand]:
        out = []
        if self.config.request_autopilot_version:
            out.append(self.request_message(v.index, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION))
        for name, hz in self.config.telemetry_rates_hz.items():
            out.append(self.set_message_interval(v.index, name, hz))
        return out

    # -- commands ---------------------------------------------------------------
    def _vehicle(self, i: int) -> VehicleLink:
        if not self.vehicles:
            raise LinkError("link: not open (call connect() or open() first)")
        if not 0 <= i < len(self.vehicles):
            raise ValueError(f"vehicle: index {i} out of range (0..{len(self.vehicles) - 1})")
        return self.vehicles[i]

    def command(self, i: int, command: int, params: Sequence[float] = ()) -> PendingCommand:
        """Queue a COMMAND_LONG to vehicle i (non-blocking; ``poll`` advances it)."""
        v = self._vehicle(i)
        if v.sysid is None:
            raise LinkError(f"{v.name}: not discovered yet, cannot send {command}")
        return v.commands.submit(self.clock.now(), command, v.sysid, v.compid, tuple(params))

    def set_mode_async(self, i: int, mode: str) -> PendingCommand:
        return self.command(i, mavlink.MAV_CMD_DO_SET_MODE, set_mode_params(mode))

    def arm_async(self, i: int, force: bool = False) -> PendingCommand:
        return self.command(i, mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                            (1.0, FORCE_ARM_MAGIC if force else 0.0))

    def disarm_async(self, i: int, force: bool = False) -> PendingCommand:
        return self.command(i, mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                            (0.0, FORCE_ARM_MAGIC if force else 0.0))

    def set_message_interval(self, i: int, message: str, hz: float) -> PendingCommand:
        """SET_MESSAGE_INTERVAL: hz > 0 sets, 0 restores PX4's default, -1 stops."""
        msg_id = getattr(mavlink, f"MAVLINK_MSG_ID_{message}", None)
        if msg_id is None:
            raise ValueError(f"message: unknown MAVLink message {message!r}")
        interval = 1e6 / hz if hz > 0 else float(hz)
        return self.command(i, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (msg_id, interval))

    def request_message(self, i: int, msg_id: int) -> PendingCommand:
        return self.command(i, mavlink.MAV_CMD_REQUEST_MESSAGE, (float(msg_id),))

    def wait_guard_s(self, pending: Sequence[PendingCommand]) -> float:
        """Wall-time bound of a blocking wait: each vehicle runs its commands one after
        another, each at most every retry + a progress timeout + grace + dedupe."""
        c = self.config
        per = ((c.command_retries + 1) * c.command_timeout_s + c.command_in_progress_timeout_s
               + c.statustext_grace_s + c.ack_dedupe_s)
        per_vehicle: dict[int, int] = {}
        for p in pending:
            per_vehicle[id(p.queue)] = per_vehicle.get(id(p.queue), 0) + 1
        return per * max(per_vehicle.values(), default=1)

    def wait(self, pending: Sequence[PendingCommand],
             while_waiting: Callable[[], None] | None = None,
             wait_step_s: float = 0.005) -> list[CommandResult]:
        """Pump until every pending command is done; results in the same order."""
        wall_end = self.wall.now() + self.wait_guard_s(pending)
        while not all(p.done for p in pending):
            self.poll()
            if while_waiting is not None:
                while_waiting()
            if all(p.done for p in pending) or self.wall.now() >= wall_end:
                break
            self.wait_readable(wait_step_s)
        now = self.clock.now()
        for p in pending:
            if not p.done and p.queue is not None:
                p.queue.abandon(p, now)
        return [p.result for p in pending]  # type: ignore[misc]

    # -- setpoints ----------------------------------------------------------------
    def send_rates_thrust(self, i: int, rates: Sequence[float], thrust: float,
                          attitude: Sequence[float] | None = None) -> bool:
        """SET_ATTITUDE_TARGET (type_mask 128): body rates FRD rad/s, normalized thrust
        in [0, 1] (ValueError outside it: ``ThrustModel.normalized`` clips); with
        ``attitude`` (w, x, y, z), the quaternion and thrust instead (type_mask 7). False
        if the vehicle has no known address yet."""
        v = self._vehicle(i)
        sp = make_rates_thrust(rates, thrust, attitude)
        now = self.clock.now()
        self._send_timesync(now)
        v.last_setpoint = (now, sp)
        if v.sysid is None:
            return False
        v.setpoints_sent += 1
        ms = int(round((now - self._t0) * 1000.0))
        return v.send(attitude_target_message(sp, ms, v.sysid, v.compid))

    # -- measurements -------------------------------------------------------------
    def snapshot(self, now: float | None = None) -> Measurements:
        """Newest sample of every source, vehicle positions in the tracker's frame, cables
        derived, and which sources are older than ``telemetry_timeout_s``."""
        t = self.clock.now() if now is None else now
        return build_measurements(t, self.vehicles, self.load, self.config.telemetry_timeout_s)

    def time_boot_ms(self) -> int:
        return int(round((self.clock.now() - self._t0) * 1000.0))


__all__ = ["GroundLink", "LinkError", "RatesThrust"]
