"""Vehicle faults injected into a running bridge at a given simulated time.

``VehicleFaultInjector(runtime, faults).install()`` wraps the engine's
``advance_to`` (called by the bridge loop, in the bridge's thread), so each fault is
applied by that thread at the first step at or after its ``at_s``, between two
physics steps, through the runtime's public objects (``Plant.set_motor_failure``
for the motor).

Kinds:
- ``restart``: the autopilot process restarts in flight. From ``at_s`` its motors are
  off and it is silent (nothing sent, nothing read) for ``boot_s``; then a fresh
  autopilot (disarmed, initial mode, parameters from its configuration) comes up and
  its link locks onto the next peer it hears, as a restarted PX4 SITL instance does.
  Its boot-time stamps keep the bridge's clock (a real PX4 restarts them at 0).
- ``motor``: rotor ``rotor`` (PX4 quad-X order, 0-based) keeps only ``thrust_scale``
  of its maximum thrust from ``at_s`` on; the autopilot's mixer does not know.
- ``battery``: the battery drops to ``remaining`` of its capacity and the autopilot
  runs PX4's emergency-battery failsafe: STATUSTEXT (wording UNCERTAIN), AUTO.LAND,
  and no return to OFFBOARD when setpoints keep coming.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from ..autopilot.modes import Mode
from ..autopilot.px4 import EmulatedPX4

FAULT_KINDS = ("restart", "motor", "battery")
ROTORS = 4
SEVERITY_CRITICAL = 2
BATTERY_FAILSAFE_TEXT = "Failsafe activated: battery level emergency, landing"


@dataclass(frozen=True)
class VehicleFault:
    """One fault: ``kind`` in FAULT_KINDS, for vehicle index ``vehicle``, at ``at_s``
    (simulated seconds of the bridge). ``rotor``, ``thrust_scale``: motor fault.
    ``boot_s``: restart, how long the autopilot is down. ``remaining``: battery, the
    charge left (fraction of capacity)."""

    kind: str
    vehicle: int
    at_s: float
    rotor: int = 0
    thrust_scale: float = 0.0
    boot_s: float = 2.0
    remaining: float = 0.04

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"kind: expected one of {FAULT_KINDS}, got {self.kind!r}")
        if not isinstance(self.vehicle, int) or self.vehicle < 0:
            raise ValueError(f"vehicle: must be an index >= 0, got {self.vehicle!r}")
        for name in ("at_s", "boot_s"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")
        if not 0 <= self.rotor < ROTORS:
            raise ValueError(f"rotor: must be 0..{ROTORS - 1}, got {self.rotor!r}")
        for name in ("thrust_scale", "remaining"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}: must be in [0, 1], got {value!r}")


class VehicleFaultInjector:
    """Applies ``faults`` to ``runtime`` (a ``BridgeRuntime`` after ``open()``)."""

    def __init__(self, runtime, faults: tuple[VehicleFault, ...] | list[VehicleFault],
                 origin: Callable[[], float | None] | None = None,
                 wall: Callable[[], float] | None = None) -> None:
        """``origin()``: the simulated time the faults' ``at_s`` count from (None: not yet,
        e.g. "the first setpoint"); default 0. ``wall``: a clock to stamp each applied
        fault with as well."""
        n = len(runtime.engine.autopilots)
        for f in faults:
            if f.vehicle >= n:
                raise ValueError(f"vehicle: {f.vehicle} out of range for {n} vehicles")
        self.runtime = runtime
        self.origin = origin if origin is not None else (lambda: 0.0)
        self.wall = wall if wall is not None else (lambda: math.nan)
        self.pending = sorted(faults, key=lambda f: f.at_s)
        # (kind, vehicle, simulated time, wall time) of each fault applied
        self.applied: list[tuple[str, int, float, float]] = []
        self._booting: dict[int, float] = {}  # vehicle -> time its restart completes
        self._advance = None

    def install(self) -> VehicleFaultInjector:
        engine = self.runtime.engine
        self._advance = engine.advance_to

        def advance_to(k_target: int) -> None:
            self._apply_due(engine.now)
            self._advance(k_target)
            self._silence()

        engine.advance_to = advance_to
        return self

    # -- scheduling --------------------------------------------------------------------
    def _apply_due(self, now: float) -> None:
        t0 = self.origin()
        while t0 is not None and self.pending and t0 + self.pending[0].at_s <= now:
            f = self.pending.pop(0)
            getattr(self, f"_{f.kind}")(f, now)
            self.applied.append((f.kind, f.vehicle, now, self.wall()))
        for i, t_up in list(self._booting.items()):
            if now >= t_up:
                del self._booting[i]
                self._boot(i, now)

    def _silence(self) -> None:
        for i in self._booting:
            ap = self.runtime.engine.autopilots[i]
            for link in range(len(ap.outbox)):
                ap.take_outbox(link)  # a rebooting autopilot sends nothing

    # -- faults -----------------------------------------------------------------------
    def _restart(self, f: VehicleFault, now: float) -> None:
        self._replace_autopilot(f.vehicle)
        self._booting[f.vehicle] = now + f.boot_s
        for ep in self.runtime.endpoints.vehicles[f.vehicle]:
            inner = type(ep).receive.__get__(ep)

            def receive(limit: int = 4096, inner=inner, i=f.vehicle) -> list:
                msgs = inner(limit)
                return [] if i in self._booting else msgs  # down: reads nothing

            ep.receive = receive

    def _boot(self, i: int, _now: float) -> None:
        self._replace_autopilot(i)
        for ep in self.runtime.endpoints.vehicles[i]:
            ep.locked = None  # a restarted PX4 locks onto the next peer it hears

    def _replace_autopilot(self, i: int) -> None:
        engine = self.runtime.engine
        old: EmulatedPX4 = engine.autopilots[i]
        cfg = replace(old.cfg, initial_armed=False, ground_start=False)
        new = EmulatedPX4(cfg, old.vehicle, engine.samples()[i], old.rate_loop,
                          len(old.outbox), old.unix_epoch_us)
        engine.autopilots[i] = new
        engine._act_version[i] = -1  # push the new autopilot's actuation (motors off)
        engine._sync(i)

    def _motor(self, f: VehicleFault, _now: float) -> None:
        self.runtime.engine.plant.set_motor_failure(f.vehicle, f.rotor, f.thrust_scale)

    def _battery(self, f: VehicleFault, now: float) -> None:
        ap = self.runtime.engine.autopilots[f.vehicle]
        b = ap.cfg.battery
        ap.battery_used_ah = max(b.initial_charge - f.remaining, 0.0) * b.capacity_ah
        ap.statustext(BATTERY_FAILSAFE_TEXT, SEVERITY_CRITICAL)
        if ap.armed:
            ap.set_mode(Mode.AUTO_LAND, now, user=True)  # user: no return to OFFBOARD
            ap.failsafe_active = True
        self.runtime.engine._sync(f.vehicle)
