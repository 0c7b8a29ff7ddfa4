"""``GroundLink`` with the blocking helpers that only tests use.

The ground station never blocks on a vehicle (its lifecycle sends a command and looks
for the ACK in later cycles), so these live here, not in ``gcs.link``: one command and
wait for its answer, wait for a mode or the armed state, thrust in newtons.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from gcs.link.commands import CommandResult
from gcs.link.ground_link import GroundLink
from gcs.link.px4_modes import custom_mode, mode_name


class BlockingLink(GroundLink):
    def set_mode(self, i: int, mode: str, while_waiting: Callable[[], None] | None = None,
                 ) -> CommandResult:
        """DO_SET_MODE, blocking until ACK/refusal/timeout; ``while_waiting`` runs every
        pump (e.g. keep streaming setpoints)."""
        return self.wait([self.set_mode_async(i, mode)], while_waiting)[0]

    def arm(self, i: int, force: bool = False,
            while_waiting: Callable[[], None] | None = None) -> CommandResult:
        return self.wait([self.arm_async(i, force)], while_waiting)[0]

    def disarm(self, i: int, force: bool = False,
               while_waiting: Callable[[], None] | None = None) -> CommandResult:
        return self.wait([self.disarm_async(i, force)], while_waiting)[0]

    def wait_until(self, cond: Callable[[], bool], timeout_s: float,
                   while_waiting: Callable[[], None] | None = None,
                   wait_step_s: float = 0.005) -> bool:
        """Pump until ``cond()`` holds or ``timeout_s`` passes (on the link clock, and
        at most ``timeout_s`` of wall time); True if it held."""
        start, wall_end = self.clock.now(), self.wall.now() + timeout_s
        while True:
            self.poll()
            if cond():
                return True
            if while_waiting is not None:
                while_waiting()
            if self.clock.now() - start >= timeout_s or self.wall.now() >= wall_end:
                return cond()
            self.wait_readable(wait_step_s)

    def wait_mode(self, i: int, mode: str, timeout_s: float,
                  while_waiting: Callable[[], None] | None = None) -> bool:
        """Wait until vehicle i's HEARTBEAT shows ``mode`` (an ACK only says it was taken)."""
        v = self._vehicle(i)
        want = mode_name(custom_mode(mode))  # canonical name; ValueError if unknown
        return self.wait_until(lambda: v.mode == want, timeout_s, while_waiting)

    def wait_armed(self, i: int, armed: bool, timeout_s: float,
                   while_waiting: Callable[[], None] | None = None) -> bool:
        v = self._vehicle(i)
        return self.wait_until(lambda: v.armed is armed, timeout_s, while_waiting)

    def send_rates_thrust_n(self, i: int, rates: Sequence[float], thrust_n: float) -> bool:
        """As ``send_rates_thrust`` with thrust in newtons, through the vehicle's thrust model."""
        if not 0 <= i < len(self.config.vehicles):
            raise ValueError(f"vehicle: index {i} out of range")
        model = self.config.vehicles[i].thrust_model
        if model is None:
            raise ValueError(f"vehicles[{i}].thrust_model: needed to send thrust in newtons")
        return self.send_rates_thrust(i, rates, float(model.normalized(thrust_n)))

    def lost(self, now: float | None = None) -> list[str]:
        """Vehicles (names) whose last HEARTBEAT is older than ``heartbeat_timeout_s``
        (never heard counts as lost): the data-link-loss view, as MAVSDK's 3 s."""
        t = self.clock.now() if now is None else now
        return [v.name for v in self.vehicles
                if v.heartbeat_age(t) > self.config.heartbeat_timeout_s]
