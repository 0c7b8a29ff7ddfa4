"""``Controller``: one object per mission, dispatching on ``config.kind``."""

from __future__ import annotations

import numpy as np

from .cooperative import CooperativeLaw
from .freeflying import FreeFlyingLaw
from .output import ControlOutput
from .params import FREE_FLYING_KINDS, ControllerConfig
from .predict import predict
from .state import ControllerState


class Controller:
    """``compute(state) -> ControlOutput``; ``reset()`` clears filters and the held
    command. With ``prediction_horizon_s > 0`` the law is evaluated on the state
    predicted that far ahead (own model, command in effect = the previous output)."""

    def __init__(self, config: ControllerConfig, trajectory: object) -> None:
        if not isinstance(config, ControllerConfig):
            raise ValueError("config: expected a ControllerConfig")
        if not callable(getattr(trajectory, "jet", None)):
            raise ValueError("trajectory: needs a jet(t) -> (6, 3) method")
        self.config = config
        self.trajectory = trajectory
        if config.kind in FREE_FLYING_KINDS:
            self._law: CooperativeLaw | FreeFlyingLaw = FreeFlyingLaw(config, trajectory)
        else:
            self._law = CooperativeLaw(config, trajectory)
        self._mQ = np.array([v.mass for v in config.vehicles], dtype=float)
        self._l = None if config.load is None else \
            np.array([v.cable_length for v in config.vehicles], dtype=float)
        self._last: ControlOutput | None = None

    @property
    def kind(self) -> str:
        return self.config.kind

    @property
    def load_mass(self) -> float | None:
        """The load mass the law works with now: the mission's, or its online estimate
        (``gcs.control.load_mass``); None without a load."""
        if self.config.load is None:
            return None
        return getattr(self._law, "m_l", self.config.load.mass)  # the free-flying law's: fixed

    @property
    def load_drag(self) -> np.ndarray | None:
        """The observed forces (n + 1, 4) [d0_N, d0_E, d0_D, c], d = d0 - c v, on the load
        and each vehicle (``gcs.control.disturbance``); None where none is observed."""
        return getattr(self._law, "observed_drag", None)

    @property
    def vehicle_forces(self) -> np.ndarray | None:
        """(n, 3) N: the observed external force on each free-flying vehicle
        (``gcs.control.disturbance``); None where none is observed."""
        return getattr(self._law, "observed_forces", None)

    def reset(self) -> None:
        self._law.reset()
        self._last = None

    def predict(self, state: ControllerState, dt: float) -> ControllerState:
        """``state`` advanced ``dt`` s with the controller's own model under the last
        command (unchanged if there is none yet)."""
        last = self._last
        if last is None or dt <= 0.0:
            return state
        cfg = self.config
        ideal = cfg.kind == "cooperative-ideal-thrust"
        return predict(state, dt, load_mass=self.load_mass,
                       quad_masses=self._mQ, cable_lengths=self._l, gravity=cfg.gravity,
                       thrust_n=last.thrust_n, body_rates=last.body_rates,
                       thrust_vectors=last.thrust_vectors if ideal else None,
                       load_drag=self.load_drag)

    def compute(self, state: ControllerState) -> ControlOutput:
        if state.n != self.config.n:
            raise ValueError(f"state: {state.n} vehicles, controller configured for "
                             f"{self.config.n}")
        if self.config.kind != "free-flying-quad" and not state.has_load:
            raise ValueError(f"state.x_l: kind {self.config.kind!r} needs the load state")
        if self.config.kind in FREE_FLYING_KINDS and state.x_Q is None:
            raise ValueError("state.x_Q: the free-flying kinds need vehicle positions")
        st = self.predict(state, self.config.prediction_horizon_s)
        out = self._law.compute(st)
        self._last = out
        return out
