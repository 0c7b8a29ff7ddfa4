"""A bridge with faults, for reliability tests and benchmarks: the bridge runs in a
child process, each vehicle's offboard link passes through a ``LinkFaultProxy`` in
this process (wall clock), and the load tracker talks straight to the ground
station (a motion-capture network is not the vehicles' radio).

```
ground station udpin :gcs_port[i] <── proxy i (faults) ──> bridge vehicle i :bind_port
ground station udpin :tracker_port <────────────────────── bridge load tracker
```

    fb = FaultedBridge(setup, gcs_ports=[p0, p1], tracker_port=pt,
                       link_faults=[(LinkFaults(loss=0.1, seed=1), LinkFaults(seed=2))] * 2,
                       vehicle_faults=[VehicleFault("motor", 0, at_s=5.0)]).start()
    ... run the ground station against fb.vehicle_urls, fb.tracker_url ...
    # vehicle faults' at_s count from the first setpoint an autopilot received
    result = fb.stop()   # audit counts, the audit's report lines, faults applied, proxies

``setup`` is the tuple ``(BridgeConfig, PhysicsParams, rate loops, initial state)``
the command line builds from a mission; the harness only rewrites where the bridge
sends (to the proxies, and the tracker to ``tracker_port``).
"""

from __future__ import annotations

import multiprocessing as mp
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from ..clock import Clock, ElapsedClock
from ..runtime.loop import REALTIME
from .config import LinkFaults, ProxyConfig
from .proxy import LinkFaultProxy
from .vehicle import VehicleFault

LOOPBACK = "127.0.0.1"
READY_TIMEOUT_S = 60.0  # a spawned child imports numpy, numba and the compiled kernels
POLL_S = 0.1


def _serve(setup: tuple, clock_mode: str, faults: tuple[VehicleFault, ...], notify: bool,
           conn: Any) -> None:
    """The child: run the bridge with the audit and the fault injector until told."""
    from ..bridge import Bridge, opened_in_child
    from .audit import LinkAudit
    from .vehicle import VehicleFaultInjector

    bridge = Bridge(*setup, clock_mode=clock_mode)
    if not opened_in_child(bridge.start, conn):
        return
    # CLOCK_MONOTONIC is one clock for every process of the machine: setpoint arrivals
    # compare with the parent's (and the ground station's) event times
    audit = LinkAudit.install(bridge.runtime, notify=notify, wall=time.monotonic)
    def first_setpoint() -> float | None:  # vehicle faults count from the stream's start
        starts = [c.first_setpoint_s for c in audit.counts if c.first_setpoint_s is not None]
        return min(starts) if starts else None

    injector = VehicleFaultInjector(bridge.runtime, faults, origin=first_setpoint,
                                    wall=time.monotonic).install()
    conn.send(("ready", bridge.describe()))
    while True:
        if conn.poll(POLL_S) and conn.recv() == "stop":
            break
        thread = bridge._thread
        if thread is None or not thread.is_alive():
            break
    error = None
    try:
        bridge.stop()
    except RuntimeError as exc:
        error = str(exc)
    rt = bridge.runtime
    conn.send(("done", {"audit": audit.as_dict(), "report": audit.report(),
                        "applied": injector.applied, "handler_errors": rt.handler_errors,
                        "engine_fault": rt.engine.fault, "sim_time_s": rt.engine.now,
                        "modes": [(ap.mode.name, ap.armed) for ap in rt.engine.autopilots],
                        "error": error}))


class FaultedBridge:
    """See the module docstring. ``link_faults``: per vehicle ``(uplink, downlink)``, or
    None for no proxies (the bridge sends straight to ``gcs_ports``). ``tracker_faults``:
    ``(uplink, downlink)`` of a proxy for the load tracker too (its ``proxies`` entry
    comes last), or None (straight)."""

    def __init__(self, setup: tuple, gcs_ports: Sequence[int], tracker_port: int | None,
                 link_faults: Sequence[tuple[LinkFaults, LinkFaults]] | None = None,
                 vehicle_faults: Sequence[VehicleFault] = (), clock_mode: str = REALTIME,
                 notify: bool = False, clock: Clock | None = None,
                 tracker_faults: tuple[LinkFaults, LinkFaults] | None = None) -> None:
        config, physics, rate_loops, state = setup
        n = len(config.autopilots)
        if len(gcs_ports) != n:
            raise ValueError(f"gcs_ports: expected {n} ports, got {len(gcs_ports)}")
        if link_faults is not None and len(link_faults) != n:
            raise ValueError(f"link_faults: expected {n} (uplink, downlink) pairs")
        # the proxies' time: blackout windows count from its zero
        self.clock: Clock = clock if clock is not None else ElapsedClock()
        self.proxies: list[LinkFaultProxy] = []
        remote = list(gcs_ports)
        if link_faults is not None:
            for i, (up, down) in enumerate(link_faults):
                ap = config.autopilots[i]
                proxy = LinkFaultProxy(ProxyConfig(
                    listen=(LOOPBACK, 0), forward=(LOOPBACK, ap.bind_port),
                    ground=(LOOPBACK, gcs_ports[i]), uplink=up, downlink=down), self.clock)
                self.proxies.append(proxy)
                remote[i] = proxy.listen_address[1]
        aps = tuple(replace(ap, host=LOOPBACK, offboard_remote_port=remote[i])
                    for i, ap in enumerate(config.autopilots))
        mocap = config.mocap
        if mocap is not None and tracker_port is not None:
            mocap_remote = tracker_port
            if tracker_faults is not None:  # the tracker's datagrams through a proxy too
                up, down = tracker_faults
                proxy = LinkFaultProxy(ProxyConfig(
                    listen=(LOOPBACK, 0), forward=(LOOPBACK, mocap.port),
                    ground=(LOOPBACK, tracker_port), uplink=up, downlink=down), self.clock)
                self.proxies.append(proxy)
                mocap_remote = proxy.listen_address[1]
            mocap = replace(mocap, remote_port=mocap_remote, host=LOOPBACK)
        keys = {ap.signing_key for ap in config.autopilots}
        if mocap is not None and mocap.signing_key is None and len(keys) == 1 and None not in keys:
            # a keyed ground station drops unsigned ODOMETRY: a signed lab signs its
            # motion-capture bridge with the vehicles' key too
            mocap = replace(mocap, signing_key=next(iter(keys)))
        self.setup = (replace(config, autopilots=aps, mocap=mocap), physics, rate_loops, state)
        self.vehicle_urls = [f"udpin://{LOOPBACK}:{p}" for p in gcs_ports]
        self.tracker_url = f"udpin://{LOOPBACK}:{tracker_port}" if tracker_port else None
        self.vehicle_faults = tuple(vehicle_faults)
        self.clock_mode = clock_mode
        self.notify = notify
        self.describe = ""
        self._process: Any = None
        self._conn: Any = None
        self.result: dict | None = None

    def start(self) -> FaultedBridge:
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._process = ctx.Process(target=_serve, name="faulted-bridge", daemon=True,
                                    args=(self.setup, self.clock_mode, self.vehicle_faults,
                                          self.notify, child))
        self._process.start()
        if not self._conn.poll(READY_TIMEOUT_S):
            self.stop()
            raise RuntimeError("faulted bridge: the child did not start")
        kind, payload = self._conn.recv()
        if kind != "ready":
            self.stop()
            raise OSError(f"faulted bridge: {payload}")
        self.describe = payload
        for proxy in self.proxies:
            proxy.start()
        return self

    def proxy_counters(self) -> list[dict]:
        return [{d: c.as_dict() for d, c in p.counters().items()} for p in self.proxies]

    def stop(self, timeout_s: float = 10.0) -> dict:
        """Stop the bridge and the proxies; the child's results (also ``self.result``)."""
        result: dict = {}
        if self._process is not None and self._process.is_alive():
            try:
                self._conn.send("stop")
                if self._conn.poll(timeout_s):
                    kind, payload = self._conn.recv()
                    if kind == "done":
                        result = payload
            except (OSError, EOFError):
                pass
            self._process.join(timeout_s)
            if self._process.is_alive():
                self._process.kill()
        result["proxies"] = self.proxy_counters()
        for proxy in self.proxies:
            proxy.close()
        self.result = result
        return result

    def __enter__(self) -> FaultedBridge:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        if self.result is None:
            self.stop()
