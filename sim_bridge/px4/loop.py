"""The coupled physics stepped in lockstep with real PX4 SITL instances.

One HIL step (``step_us``, PX4's IMU rate of 250 Hz by default): every live
instance is sent HIL_SENSOR (and HIL_GPS when due) stamped with the step's time;
each answers one HIL_ACTUATOR_CONTROLS with the same ``time_usec`` (PX4's clock is
that time); its ``controls[0..3]`` become the rotors' thrust commands through the
airframe's thrust curve, ``T_max (f u^2 + (1 - f) u)`` with ``f = THR_MDL_FAC``
(PX4's output driver inverts the same curve; behaviour section 4); then the plant
advances one step and the load tracker sends what is due to the ground station.

Pacing: as fast as every instance answers, or capped at ``speed`` times real
time (1.0 when a ground station flies it on the wall clock). PX4 does not answer
its first few sensor messages while it boots, so an instance that never answered
is waited for ``boot_reply_s`` only; once it has answered, ``reply_timeout_s``. An
instance whose link closes (PX4 killed) is dead for good: its rotors stop.
"""

from __future__ import annotations

import select
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..autopilot.rate_loop import RateLoopParams
from ..mocap.tracker import LoadTracker
from ..physics import NonFiniteStateError, PhysicsParams
from ..plant import Plant
from ..runtime.config import MocapConfig
from ..runtime.sampling import PlantSampler
from .hil_link import HilLink
from .sensors import SensorConfig, Sensors

ARMED_FLAG = 128  # HIL_ACTUATOR_CONTROLS.mode bit (PX4 sets it by hand)


@dataclass(frozen=True)
class HilConfig:
    """step_us: HIL step (PX4 IMU_INTEG_RATE). port_base: instance i's TCP port is
    port_base + i. speed: cap on simulated / wall time (None: as fast as PX4 answers)."""

    step_us: int = 4000
    host: str = "127.0.0.1"
    port_base: int = 4560
    speed: float | None = 1.0
    reply_timeout_s: float = 2.0
    boot_reply_s: float = 0.02
    sensors: SensorConfig = field(default_factory=SensorConfig)
    seed: int = 0

    def __post_init__(self) -> None:
        if self.step_us <= 0 or self.step_us % 1000:
            raise ValueError("px4.step_us: a positive whole number of milliseconds in us")
        if self.speed is not None and not self.speed > 0:
            raise ValueError("--speed: must be > 0")


@dataclass
class HilStats:
    steps: int = 0
    missed: list[int] = field(default_factory=list)  # per vehicle: steps without an answer
    dead: list[str] = field(default_factory=list)  # why each dead vehicle died (in order)


class Px4InTheLoop:
    def __init__(self, physics: PhysicsParams, rate_loops: Sequence[RateLoopParams],
                 initial_state: object, cfg: HilConfig, mocap: MocapConfig | None = None) -> None:
        if physics.dt * 1e6 * round(cfg.step_us / (physics.dt * 1e6)) != cfg.step_us:
            raise ValueError("px4.step_us: must be a whole number of physics steps")
        self.cfg = cfg
        self.physics = physics
        self.plant = Plant(physics, list(rate_loops), initial_state)
        self.sampler = PlantSampler(self.plant)
        n = physics.n
        self._substeps = int(round(cfg.step_us / (physics.dt * 1e6)))
        self._tmax = np.array([q.motor_thrust_max for q in physics.quads])
        self._fac = np.array([r.thr_mdl_fac for r in rate_loops])
        self.sensors = [Sensors(cfg.sensors, np.random.default_rng([cfg.seed, i]))
                        for i in range(n)]
        self.links: list[HilLink] = []
        self.mocap_endpoint = None
        try:
            for i in range(n):
                self.links.append(HilLink(f"vehicle {i}", cfg.host, cfg.port_base + i))
        except OSError:
            self.close()
            raise
        self.tracker = (LoadTracker(mocap, cfg.seed)
                        if mocap is not None and physics.has_load else None)
        if self.tracker is not None:
            from ..autopilot.mavlink_io import LinkCodec
            from ..runtime.udp import UdpEndpoint

            self.mocap_endpoint = UdpEndpoint(mocap.host, mocap.port, mocap.remote_port,
                                              LinkCodec(mocap.sysid, mocap.compid), "mocap")
        self.t_us = 0
        self.k = 0
        self.answered = [False] * n
        self.dead = [False] * n
        self.armed = [False] * n
        self.fault: str | None = None
        self.stats = HilStats(missed=[0] * n)
        self._wall0: float | None = None

    @property
    def now(self) -> float:
        return self.t_us * 1e-6

    def record(self, folder: Path) -> None:
        """Keep both directions of every instance's link as tlogs in ``folder``:
        ``sim-{i}-to-px4.tlog`` and ``sim-{i}-from-px4.tlog``, stamped with the
        simulator's time (the replay tests' fixtures)."""
        folder.mkdir(parents=True, exist_ok=True)
        for i, link in enumerate(self.links):
            link.record((folder / f"sim-{i}-to-px4.tlog").open("wb"),
                        (folder / f"sim-{i}-from-px4.tlog").open("wb"))

    def connect(self, timeout_s: float) -> list[int]:
        """Wait for every instance to connect; the indices still missing after it."""
        end = time.monotonic() + timeout_s
        for link in self.links:
            link.accept(max(end - time.monotonic(), 0.0))
        return [i for i, link in enumerate(self.links) if link.conn is None]

    def step(self) -> None:
        """One HIL step: sensors out, every live instance's answer in, physics on."""
        t = self.t_us + self.cfg.step_us
        samples = self.sampler.samples(self.k)
        for i, link in enumerate(self.links):
            link.stamp_us = t
            if self.dead[i]:
                continue
            out = [self.sensors[i].hil_sensor(t, samples[i])]
            gps = self.sensors[i].hil_gps(t, samples[i])
            if gps is not None:
                out.append(gps)
            link.send(out)
        self._collect(t)
        if self.fault is None:
            try:
                self.plant.advance(self._substeps)
            except NonFiniteStateError as exc:
                self.fault = str(exc)  # the integration diverged: stop stepping
        self.k += self._substeps
        self.t_us = t
        self.stats.steps += 1
        if self.tracker is not None and self.mocap_endpoint is not None:
            st = self.plant.state
            self.tracker.update(t, np.asarray(st.x_l), np.asarray(st.v_l))
            self.mocap_endpoint.send(self.tracker.take_outbox())
        self._pace()

    def _collect(self, t_us: int) -> None:
        waiting = {i for i in range(len(self.links)) if not self.dead[i]}
        start = time.monotonic()
        while waiting:
            for i in list(waiting):
                link = self.links[i]
                for msg in link.receive():
                    if msg.get_type() == "HIL_ACTUATOR_CONTROLS" and msg.time_usec >= t_us:
                        self._actuate(i, msg)
                        self.answered[i] = True
                        waiting.discard(i)
                if link.closed:
                    self._kill(i, f"vehicle {i}: PX4 closed its simulator link at "
                                  f"t = {t_us * 1e-6:.3f} s")
                    waiting.discard(i)
            if not waiting:
                return
            limit = (self.cfg.reply_timeout_s if any(self.answered[i] for i in waiting)
                     else self.cfg.boot_reply_s)
            left = start + limit - time.monotonic()
            if left <= 0.0:
                for i in waiting:
                    self.stats.missed[i] += 1
                return
            select.select([self.links[i] for i in waiting], [], [], left)

    def _actuate(self, i: int, msg: object) -> None:
        self.armed[i] = bool(msg.mode & ARMED_FLAG)
        if not self.armed[i]:
            self.plant.set_motors_off(i)
            return
        u = np.clip(np.asarray(msg.controls[:4], dtype=float), 0.0, 1.0)
        f = self._fac[i]
        self.plant.set_motor_thrusts(i, self._tmax[i] * (f * u * u + (1.0 - f) * u))

    def _kill(self, i: int, why: str) -> None:
        self.dead[i] = True
        self.plant.set_motors_off(i)
        self.stats.dead.append(why)

    def _pace(self) -> None:
        if self.cfg.speed is None:
            return
        now = time.monotonic()
        if self._wall0 is None:
            self._wall0 = now - self.now / self.cfg.speed
        ahead = self._wall0 + self.now / self.cfg.speed - now
        if ahead > 0.0:
            time.sleep(ahead)
        elif ahead < -0.5:  # fell behind (a slow machine): do not burst to catch up
            self._wall0 = now - self.now / self.cfg.speed

    def close(self) -> None:
        for link in self.links:
            link.close()
        if self.mocap_endpoint is not None:
            self.mocap_endpoint.close()
