"""Link delay is the ground station's normal operating condition: `cooplift fly` measures
it (TIMESYNC, the samples' own stamps) and predicts the state to the moment each
command acts (gcs.runner.latency), so the paper circle flies through delays that
aborted it or left it 20 cm off before. Lockstep: the fault proxies run on simulated
time, so each flight is exactly repeatable."""

from __future__ import annotations

import pytest
from conftest import MISSIONS, load, port_block

from gcs.app import sim_views
from gcs.app.fly import FlyOptions, fly
from gcs.app.fly_setup import fly_views
from gcs.mission.schema import FaultsSpec, LinkFaultsSpec


def _fly_delayed(tmp_path, delay_s: float, duration_s: float, **faults: float):
    spec = load(MISSIONS / "paper-circle.yaml", duration_s)
    vehicles = LinkFaultsSpec(delay_s=delay_s, seed=3, **faults)
    spec = spec.model_copy(update={"faults": FaultsSpec(vehicles=vehicles)})
    opts = FlyOptions(out_dir=tmp_path, ports=port_block(), plots=False,
                      link_faults=sim_views.link_faults(spec))
    return fly(spec, fly_views(spec), opts)


@pytest.mark.parametrize(("delay_s", "final_m"), [(0.02, 0.015), (0.05, 0.03)])
def test_paper_circle_flies_through_a_delayed_link(tmp_path, delay_s, final_m) -> None:
    """20 ms each way (aborted on tilt before: docs/reliability.md) ends within 1.5 cm,
    50 ms (a cable went slack within a second) within 3 cm; the metrics carry what
    TIMESYNC measured: the uplink delay, and samples as old as the downlink."""
    out = _fly_delayed(tmp_path, delay_s, 15.0)
    r = out.result
    assert r.completed, r.abort_reason
    assert out.metrics["final_load_error_m"] < final_m, out.metrics["final_load_error_m"]
    timing = out.metrics["link_timing"]
    for up, age in zip(timing["uplink_mean_s"], timing["sample_age_mean_s"], strict=True):
        assert up == pytest.approx(delay_s, abs=0.002)
        # the stream's own staleness (PX4's 50 Hz attitude, 30 Hz position) on top
        assert delay_s <= age < delay_s + 0.02


def test_a_hundred_ms_aborts_with_a_reason_and_every_vehicle_in_the_abort_mode(tmp_path
                                                                              ) -> None:
    from sim_bridge.autopilot.modes import Mode

    out = _fly_delayed(tmp_path, 0.1, 10.0)
    r = out.result
    if r.completed:  # the row allows either; say which it was
        assert out.metrics["final_load_error_m"] < 0.1
        return
    assert r.abort_reason
    cmds = out.events.of_kind("abort_command")
    assert [c["command"] for c in cmds] == ["AUTO.LOITER", "AUTO.LAND"]
    assert all(ap.mode is Mode.AUTO_LAND for ap in out.bridge.engine.autopilots)
