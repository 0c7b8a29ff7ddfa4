"""The ground station never hangs and never keeps streaming setpoints on stale data.

- Telemetry cut, commands still flowing: vehicle 0's *downlink* is blacked out mid-
  flight while its uplink works, so every setpoint the ground station still sent
  would reach the autopilots. None may arrive later than the telemetry timeout
  (plus a margin) after the cut: the ground station stops streaming, to everyone.
- A lossy, delayed link (20 % loss, 20 ms each way): the run ends by itself, either
  completed within the mission's load-error limit or aborted, and then silent.
"""

from __future__ import annotations

import pytest
from flight_support import PAPER_CIRCLE, TriggerClock, fly_faulted

from gcs.mission import load_mission
from sim_bridge.faults import LinkFaults

SPEC = load_mission(PAPER_CIRCLE)
CUT_AT_S = 2.0
MARGIN_S = 0.3  # control periods, scheduling on a loaded machine


@pytest.mark.timeout(180)
def test_no_setpoint_after_telemetry_is_lost(tmp_path) -> None:
    links = [(LinkFaults(seed=1), LinkFaults(blackouts=[(CUT_AT_S, 1e6)], seed=2)),
             (LinkFaults(seed=3), LinkFaults(seed=4))]
    clock = TriggerClock()
    flight = fly_faulted(tmp_path / "run", duration_s=10.0, link_faults=links,
                         proxy_clock=clock)
    assert not flight.hung and flight.exit_code == 1, flight.stderr
    assert "quad1" in str(flight.metrics["abort_reason"])
    assert clock.t0 is not None
    t_cut = clock.t0 + CUT_AT_S
    deadline = t_cut + SPEC.monitor.telemetry_timeout_s + MARGIN_S
    for i, counts in enumerate(flight.bridge["audit"]):
        walls = counts["setpoint_walls"]
        assert any(w < t_cut for w in walls)  # it was streaming before
        late = [round(w - t_cut, 3) for w in walls if w > deadline]
        assert late == [], f"vehicle {i} got setpoints {late} s after the cut"


@pytest.mark.timeout(180)
def test_lossy_delayed_link_completes_or_aborts_cleanly(tmp_path) -> None:
    links = [(LinkFaults(loss=0.2, delay_s=0.02, seed=10 + 2 * i),
              LinkFaults(loss=0.2, delay_s=0.02, seed=11 + 2 * i)) for i in range(SPEC.n)]
    flight = fly_faulted(tmp_path / "run", duration_s=10.0, link_faults=links)
    assert not flight.hung
    assert flight.exit_code in (0, 1), flight.stderr
    if flight.exit_code == 0:
        assert flight.metrics["final_load_error_m"] <= SPEC.monitor.max_load_error_m
    else:
        after, _ = flight.setpoints_after("DONE")
        assert after == 0
    received = sum(c["setpoints"] for c in flight.bridge["audit"])
    sent = flight.metrics["setpoints_sent"]
    assert 0.6 * sent < received < sent  # about a fifth lost on the way
