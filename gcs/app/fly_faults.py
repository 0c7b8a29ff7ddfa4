"""Link faults on the embedded bridge's links for ``cooplift fly`` (the mission's
``faults`` section or the ``--link-*`` flags): one ``sim_bridge.faults`` proxy per
vehicle link (and one for the load tracker when asked), between the ground link and
the bridge.

- Real time: each proxy runs its own thread on the run's wall clock.
- Lockstep: ``FaultedLockstepPacer`` pumps the proxies on the simulated clock, so a
  run is deterministic for a seed. The lockstep protocol is the simulator's time
  keeping, not part of the emulated radio: every vehicle is ticked by a step command
  that passes the proxy untouched (glued behind that pump's setpoints), and the step
  markers are read from the bridge's datagrams as they reach the proxy, before any
  fault; setpoints and telemetry meet the faults. Delays are rounded up to steps.
  Discovery (wall-clock heartbeats while simulated time stands still) passes
  untouched, so that the flight's datagram k meets the same fate in every run.
"""

from __future__ import annotations

import select
import threading
from dataclasses import replace

from gcs.link import GroundLink
from gcs.runner.pacing import LOCKSTEP_COMMAND, STEP_MARKER_PROGRESS, LockstepPacer
from sim_bridge.faults import DOWNLINK, UPLINK, LinkFaultProxy, LinkFaults, ProxyConfig

from .fly_setup import Ports

LinkPair = tuple[LinkFaults, LinkFaults]
COMMAND_LONG_ID, COMMAND_ACK_ID = 76, 77
MAVLINK2 = 0xFD
EPS_S = 1e-6  # release at t + EPS what was stamped t: a delay of k steps is k steps
DISCOVERY_POLL_S = 0.005


def is_step_command(direction: str, data: bytes) -> bool:
    """A MAVLink 2 datagram holding one COMMAND_LONG 31011 (the lockstep tick)."""
    return (direction == UPLINK and len(data) >= 40 and data[0] == MAVLINK2
            and data[1] >= 30 and data[7] | data[8] << 8 | data[9] << 16 == COMMAND_LONG_ID
            and data[38] | data[39] << 8 == LOCKSTEP_COMMAND)


def step_marker_ms(data: bytes) -> int | None:
    """The newest lockstep step marker (COMMAND_ACK 31011, progress 100) in a datagram
    of MAVLink 2 frames: its result_param2 (simulated ms), or None."""
    k, newest = 0, None
    while k + 12 <= len(data) and data[k] == MAVLINK2:
        n, p = data[k + 1], k + 10
        if data[k + 7] | data[k + 8] << 8 | data[k + 9] << 16 == COMMAND_ACK_ID:
            pl = data[p:p + n] + bytes(10)  # MAVLink 2 trims trailing zero bytes
            if pl[0] | pl[1] << 8 == LOCKSTEP_COMMAND and pl[3] == STEP_MARKER_PROGRESS:
                newest = int.from_bytes(pl[4:8], "little", signed=True)
        k = p + n + 2 + (13 if data[k + 2] & 1 else 0)
    return newest


class FaultRig:
    """The proxies and the bridge setup rewritten to send through them.

    vehicles: per vehicle (uplink, downlink) or None; in lockstep every vehicle gets
    a proxy (a clean one for None) so that all step markers are read the same way.
    tracker: the load tracker's pair or None (straight)."""

    def __init__(self, vehicles: list[LinkPair | None], tracker: LinkPair | None,
                 ports: Ports, lockstep: bool) -> None:
        host = ports.host
        self.lockstep = lockstep
        self.discovering = lockstep  # until the lockstep pacer's first flight cycle
        self.markers: dict[int, int] = {}
        self.vehicle_proxies: list[LinkFaultProxy | None] = []
        clean = (LinkFaults(), LinkFaults())
        for i, pair in enumerate(vehicles):
            if pair is None and not lockstep:
                self.vehicle_proxies.append(None)
                continue
            up, down = pair if pair is not None else clean
            self.vehicle_proxies.append(LinkFaultProxy(
                ProxyConfig(listen=(host, 0), forward=(host, ports.vehicle_base + i),
                            uplink=up, downlink=down),
                observer=self._observer(i) if lockstep else None,
                exempt=self._exempt if lockstep else None))
        self.tracker_proxy = None
        if tracker is not None:
            self.tracker_proxy = LinkFaultProxy(ProxyConfig(
                listen=(host, 0), forward=(host, ports.mocap), ground=(host, ports.gcs_base),
                uplink=tracker[0], downlink=tracker[1]))
        self.proxies = [p for p in [*self.vehicle_proxies, self.tracker_proxy] if p is not None]

    def _exempt(self, direction: str, data: bytes) -> bool:
        return self.discovering or is_step_command(direction, data)

    def _observer(self, i: int):
        def observe(direction: str, data: bytes) -> None:
            if direction == DOWNLINK:
                ms = step_marker_ms(data)
                if ms is not None:
                    self.markers[i] = max(self.markers.get(i, -1), ms)
        return observe

    def urls(self, urls: list[str], ports: Ports) -> list[str]:
        """The ground link's vehicle URLs: a proxied vehicle is reached at its proxy."""
        return [u if p is None else f"udpout://{ports.host}:{p.listen_address[1]}"
                for u, p in zip(urls, self.vehicle_proxies, strict=True)]

    def setup(self, setup: tuple) -> tuple:
        """The bridge's setup with the vehicles and the tracker sending to the proxies."""
        config, *rest = setup
        aps = tuple(ap if p is None else replace(ap, offboard_remote_port=p.listen_address[1])
                    for ap, p in zip(config.autopilots, self.vehicle_proxies, strict=True))
        mocap = config.mocap
        if mocap is not None and self.tracker_proxy is not None:
            mocap = replace(mocap, remote_port=self.tracker_proxy.listen_address[1])
        return (replace(config, autopilots=aps, mocap=mocap), *rest)

    def start_wall(self, clock) -> None:
        for p in self.proxies:
            p.clock = clock  # blackout windows in the run's seconds
            p.start()

    def pump(self, now: float, send: tuple[str, ...], ahead_s: float = 0.0) -> None:
        """Arrivals stamped ``now``; what is due by ``now + ahead_s`` goes out."""
        for p in self.proxies:
            p.pump(now, send=())
        for p in self.proxies:
            p.pump(now + ahead_s + EPS_S, send=send)

    def counters(self) -> dict:
        """For metrics.json (``link_faults``): per proxy and direction, and totals."""
        def one(p: LinkFaultProxy) -> dict:
            return {d: c.as_dict() for d, c in p.counters().items()}
        out = {"vehicles": [None if p is None else one(p) for p in self.vehicle_proxies],
               "load_tracker": None if self.tracker_proxy is None else one(self.tracker_proxy)}
        links = [d for d in out["vehicles"] if d is not None]
        out["vehicle_uplink_dropped"] = sum(d[UPLINK]["dropped"] for d in links)
        out["vehicle_downlink_dropped"] = sum(d[DOWNLINK]["dropped"] for d in links)
        return out

    def close(self) -> None:
        for p in self.proxies:
            p.close()


class FaultedLockstepPacer(LockstepPacer):
    """``LockstepPacer`` through a ``FaultRig``'s proxies (see the module docstring):
    the step markers are those the proxies saw; the proxies are pumped at the cycle's
    time (the ground station's setpoints and ticks), while waiting (the step's
    telemetry, stamped at the step's end) and once the step is known (what is due
    then, before the ground station computes). Discovery (``link.connect`` blocks)
    pumps from a thread until the first cycle."""

    def __init__(self, step_s: float, rig: FaultRig, **kw) -> None:
        super().__init__(step_s, **kw)
        self.rig = rig
        self._markers = rig.markers
        self._bg_stop = threading.Event()
        self._bg: threading.Thread | None = None
        self._priming = False

    def prime(self, link: GroundLink) -> None:
        self._priming = True
        super().prime(link)
        self._priming = False
        self._bg = threading.Thread(target=self._discovery_pump, daemon=True,
                                    name="fault-proxies-discovery")
        self._bg.start()

    def _discovery_pump(self) -> None:
        # simulated time stands still until the flight's cycles: delays run on the wall
        w0 = self.wall.now()
        while not self._bg_stop.wait(DISCOVERY_POLL_S):
            self.rig.pump(self.clock.now(), (UPLINK, DOWNLINK), self.wall.now() - w0)

    def _stop_discovery(self) -> None:
        if self._bg is not None:
            self._bg_stop.set()
            self._bg.join()
            self._bg = None

    def end_cycle(self, link: GroundLink, ticked: set[int]) -> None:
        if not self._priming:
            self._stop_discovery()
            self.rig.discovering = False
        t = self.clock.now()
        # every vehicle gets the exempt tick (set()): a lost setpoint must not stop time
        super().end_cycle(_PumpingLink(link, self.rig, t, t + self.step_s), set())
        self.rig.pump(self.clock.now(), (DOWNLINK,))  # what is due now, before the next compute
        link.receive()


class _PumpingLink:
    """The ground link as ``LockstepPacer.end_cycle`` sees it: its first receive sends
    the cycle's setpoints and ticks through the proxies, later ones the step's telemetry
    (stamped at the step's end); waits also wake on the proxies' sockets."""

    def __init__(self, link: GroundLink, rig: FaultRig, t: float, end_of_step: float) -> None:
        self.link, self.rig = link, rig
        self.vehicles = link.vehicles
        self.t, self.end_of_step = t, end_of_step
        self.sent = False
        self.socks = [s for p in rig.proxies for s in (p._ground_sock, p._vehicle_sock)]

    def send_due(self) -> None:
        self.link.send_due()

    def receive(self, at: float | None = None) -> None:
        if not self.sent:
            self.rig.pump(self.t, (UPLINK, DOWNLINK))
            self.sent = True
        else:
            self.rig.pump(self.end_of_step, (DOWNLINK,))
        self.link.receive(at)

    def wait_readable(self, timeout_s: float) -> bool:
        r, _, _ = select.select(self.socks, [], [], max(timeout_s, 0.0))
        return bool(r)
