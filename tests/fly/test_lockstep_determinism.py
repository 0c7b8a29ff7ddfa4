"""A lockstep flight is a function of its mission alone, not of the machine's speed.

The link sends nothing while it waits for a step (``GroundLink.receive``) and times the
command queue's duplicate-ACK guard on the link's clock, so the bridge sees the same
frames in the same steps however slowly the ground station runs: a slow handshake
(connect, preflight, OFFBOARD, arming) and a slow flight give the same flight as a
fast one, bit for bit. Before, the handshake took a machine-dependent number of steps
and the error differed in its last digits from run to run.
"""

from __future__ import annotations

import time

from conftest import MISSIONS, fly_mission

MACHINE_KEYS = {"wall_seconds", "kernels_prepare_s", "kernels_compiled", "pacing"}


def _slow(seconds: float):
    def hook(_runner) -> None:
        time.sleep(seconds)

    return hook


def _flight(outcome) -> dict:
    return {k: v for k, v in outcome.metrics.items() if k not in MACHINE_KEYS}


def test_a_slow_ground_station_flies_the_same_flight_bit_for_bit(tmp_path) -> None:
    fast = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path / "fast", duration_s=2.0)
    slow = fly_mission(MISSIONS / "paper-circle.yaml", tmp_path / "slow", duration_s=2.0,
                       on_cycle=_slow(0.004))
    assert fast.result.completed and slow.result.completed
    assert _flight(slow) == _flight(fast)
    assert ((tmp_path / "slow" / "timeseries.csv").read_bytes()
            == (tmp_path / "fast" / "timeseries.csv").read_bytes())
    phases = [(e["t"], e["phase"]) for e in fast.events.of_kind("phase")]
    assert phases == [(e["t"], e["phase"]) for e in slow.events.of_kind("phase")]
