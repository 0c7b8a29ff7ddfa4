"""The socket-free core of the bridge: the plant, one emulated PX4 per vehicle and
the load tracker on one simulated clock counted in physics steps.

``advance_to(step)`` runs the physics between events (control ticks of each
autopilot, telemetry due times, tracker samples) and queues the messages due;
``handle`` delivers a decoded message at the current simulated time. Who decides
how far to advance (the wall clock, or the lockstep protocol) is the runtime's
business, so the autopilot logic is the same in both modes and in replays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..autopilot.config import AutopilotConfig
from ..autopilot.estimate import EstimateErrors, rotated
from ..autopilot.mavlink_io import MAVLinkMessage
from ..autopilot.px4 import EmulatedPX4
from ..autopilot.rate_loop import RateLoopParams
from ..autopilot.statustext import SEVERITY_CRITICAL
from ..autopilot.vehicle import VehicleModel, VehicleSample
from ..mocap.tracker import LoadTracker
from ..physics import NonFiniteStateError, PhysicsParams
from ..plant import Plant
from .config import BridgeConfig
from .sampling import PlantSampler


class Engine:
    def __init__(self, config: BridgeConfig, physics: PhysicsParams,
                 rate_loops: Sequence[RateLoopParams], initial_state: object,
                 unix_epoch_us: int = 0) -> None:
        if len(config.autopilots) != physics.n:
            raise ValueError(f"bridge.autopilots: {len(config.autopilots)} configured for "
                             f"{physics.n} vehicles in the physics")
        self.config = config
        self.physics = physics
        self.plant = Plant(physics, list(rate_loops), initial_state)
        aps = config.autopilots
        if len({ap.gyro_cutoff_hz for ap in aps}) > 1:
            raise ValueError("autopilots: one gyro cutoff for every vehicle (the plant "
                             "filters them alike)")
        self.plant.set_gyro_noise(np.array([ap.gyro_noise_std_rad_s for ap in aps]),
                                  aps[0].gyro_cutoff_hz)
        self.dt = physics.dt
        self.step_us = int(round(physics.dt * 1e6))
        self.k = 0
        self.fault: str | None = None
        self.sampler = PlantSampler(self.plant)
        params = [ap.estimate_error for ap in aps]
        self._errors = (EstimateErrors(params, config.seed + 7919)
                        if any(p.active for p in params) else None)
        self._estimated: list[VehicleSample] = []
        self._weights = [q.mass * physics.gravity for q in physics.quads]
        self._estimated_k = -1
        samples = self.samples()
        self.autopilots: list[EmulatedPX4] = []
        self._ctrl_period: list[int] = []
        self._next_ctrl: list[int] = []
        self._act_version: list[int] = []
        for i, cfg in enumerate(config.autopilots):
            quad = physics.quads[i]
            model = VehicleModel(quad.mass, quad.motor_thrust_max, physics.gravity)
            n_links = 2 if cfg.gcs_port is not None else 1
            ap = EmulatedPX4(cfg, model, samples[i], rate_loops[i], n_links, unix_epoch_us)
            self.autopilots.append(ap)
            self._ctrl_period.append(max(1, int(round(1.0 / (cfg.control_rate_hz * self.dt)))))
            self._next_ctrl.append(0)
            self._act_version.append(-1)
        self.tracker = (LoadTracker(config.mocap, config.seed)
                        if config.mocap is not None and physics.has_load else None)
        for i in range(physics.n):
            self.autopilots[i].update(0.0, samples[i])
            self._sync(i)
        self._observer: Callable[[Engine], None] | None = None
        self.observer_error: str | None = None
        self._observe_period_k = 1
        self._next_observe = 0

    def observe(self, observer: Callable[[Engine], None] | None, period_s: float) -> None:
        """Call ``observer(engine)`` every ``period_s`` of simulated time, on the loop's
        thread between physics steps (a viewer of the ground truth; it must not change
        anything). An observer that raises is dropped (``observer_error`` says why) and
        the simulation goes on."""
        self._observer = observer
        self._observe_period_k = max(1, int(round(period_s / self.dt)))
        self._next_observe = self.k

    # ------------------------------------------------------------------ state
    @property
    def now(self) -> float:
        return self.k * self.dt

    @property
    def now_us(self) -> int:
        return self.k * self.step_us

    def samples(self) -> list[VehicleSample]:
        """Every vehicle's state as its estimator reports it now (the truth, plus the
        errors of ``estimate_error`` where set; computed once per physics step)."""
        truth = self.sampler.samples(self.k)
        if self._errors is None:
            return truth
        if self._estimated_k != self.k:
            self._errors.at(self.now)
            e = self._errors
            # the errors grow with the rotors' shaking (PX4 SIH's noise: at rest, little)
            w = [min(float(s.motor_thrust.sum()) / self._weights[i], 1.0)
                 for i, s in enumerate(truth)]
            self._estimated = [
                VehicleSample(s.position + w[i] * e.position[i],
                              s.velocity + w[i] * e.velocity[i],
                              rotated(s.quat, w[i] * e.attitude[i]), s.omega, s._sf,
                              s.motor_thrust, s.on_ground) for i, s in enumerate(truth)]
            self._estimated_k = self.k
        return self._estimated

    def _sync(self, i: int) -> None:
        """Push vehicle i's actuation and rate-loop parameters to the plant if changed."""
        ap = self.autopilots[i]
        if ap.rate_loop_dirty:
            self.plant.set_rate_loop(i, ap.rate_loop)
            ap.rate_loop_dirty = False
        if ap.actuation_version == self._act_version[i]:
            return
        self._act_version[i] = ap.actuation_version
        a = ap.actuation
        if a.motors_on and a.rates is not None:
            self.plant.set_rate_setpoint(i, a.rates, a.thrust, a.integrate)
        else:
            self.plant.set_motors_off(i)

    # ------------------------------------------------------------------ input
    def handle(self, i: int, link: int, msg: MAVLinkMessage) -> None:
        self.autopilots[i].handle(msg, link, self.now)
        self._sync(i)

    # ------------------------------------------------------------------ time
    def next_event_step(self) -> int:
        k_next = min(self._next_ctrl)
        for ap in self.autopilots:
            t = ap.next_telemetry_us()
            if t is not None:
                k_next = min(k_next, -(-t // self.step_us))
        if self.tracker is not None:
            k_next = min(k_next, -(-self.tracker.next_event_us() // self.step_us))
        return max(k_next, self.k)

    def advance_to(self, k_target: int) -> None:
        """Run to physics step ``k_target``, processing every event on the way."""
        while True:
            self._events()
            if self.k >= k_target:
                return
            k_next = min(k_target, max(self.next_event_step(), self.k + 1))
            self._physics(k_next - self.k)
            self.k = k_next
            if self._observer is not None and self.k >= self._next_observe:
                self._next_observe = self.k + self._observe_period_k
                try:
                    self._observer(self)
                except Exception as exc:  # a viewer's failure must not take the vehicles down
                    self._observer = None
                    self.observer_error = repr(exc)

    def _physics(self, steps: int) -> None:
        if self.fault is not None:
            return
        try:
            self.plant.advance(steps)
        except NonFiniteStateError as exc:
            # the integration diverged: freeze the plant, keep the links alive
            self.fault = str(exc)
            for ap in self.autopilots:
                ap.statustext(f"Simulation stopped: {exc}"[:100], SEVERITY_CRITICAL)

    def _events(self) -> None:
        k, now, now_us = self.k, self.now, self.now_us
        samples: list[VehicleSample] | None = None
        for i, ap in enumerate(self.autopilots):
            if k >= self._next_ctrl[i]:
                samples = samples or self.samples()
                ap.update(now, samples[i])
                self._sync(i)
                self._next_ctrl[i] = k + self._ctrl_period[i]
            t = ap.next_telemetry_us()
            if t is not None and t <= now_us:
                samples = samples or self.samples()
                ap.sample = samples[i]
                for link in range(len(ap.outbox)):
                    ap.telemetry(link, now)
        tr = self.tracker
        if tr is not None and tr.next_event_us() <= now_us:
            if tr.wants_sample(now_us) and self.fault is None:
                st = self.plant.state
                tr.update(now_us, st.x_l, st.v_l)
            else:
                tr.update(now_us, None, None)

    def autopilot_config(self, i: int) -> AutopilotConfig:
        return self.config.autopilots[i]
