"""Conformance replay: the ground-station side of the PX4 v1.16.0 SITL capture fed
to an emulated autopilot on a simulated clock; what comes back is compared with
what PX4 sent. Deliberate differences are listed in docs/bridge.md."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from sim_bridge.autopilot.params import wire_to_value
from sim_bridge.runtime.replay import (
    acks,
    heartbeat_transitions,
    replies_after,
    run_replay,
    statustexts,
)

TLOG = Path(__file__).resolve().parents[3] / "shared/reference/px4-sitl-1.16-offboard.tlog"
HB_TOLERANCE_S = 1.3  # heartbeats are 1 Hz on both sides, with different phases
LANDING_TOLERANCE_S = 5.0  # touchdown and land detection depend on the flown descent
LANDING_TEXTS = {"Landing detected\t", "Disarmed by landing\t"}

pytestmark = pytest.mark.skipif(not TLOG.exists(), reason="PX4 capture not available")


@pytest.fixture(scope="module")
def replay():
    return run_replay(TLOG)


def test_command_acks_match_in_order_and_count(replay):
    px4, ours = acks(replay.px4), acks(replay.ours)
    assert len(px4) == 36
    assert [(c, r) for _, c, r in ours] == [(c, r) for _, c, r in px4]
    for (t_px4, _, _), (t_ours, _, _) in zip(px4, ours, strict=True):
        assert abs(t_ours - t_px4) < 0.05  # PX4 answered within 1-13 ms


def test_statustexts_match(replay):
    px4, ours = statustexts(replay.px4), statustexts(replay.ours)
    assert [s for _, s in ours] == [s for _, s in px4]
    for (t_px4, s), (t_ours, _) in zip(px4, ours, strict=True):
        # PX4 disarmed 11.79 s after arming where COM_SPOOLUP_TIME + COM_DISARM_PRFLT = 11 s
        tol = LANDING_TOLERANCE_S if s in LANDING_TEXTS else 1.0 if "preflight" in s else 0.2
        assert abs(t_ours - t_px4) < tol, s


def test_heartbeat_transitions_match(replay):
    px4, ours = heartbeat_transitions(replay.px4), heartbeat_transitions(replay.ours)
    assert [k for _, k in ours] == [k for _, k in px4]
    landing_states = {(393216, 1, 3), (393216, 1, 0)}
    texts = statustexts(replay.px4)
    for (t_px4, k), (t_ours, _) in zip(px4, ours, strict=True):
        after_landing = k in landing_states and any(
            abs(t_px4 - t) < 6 for t, s in texts if s in LANDING_TEXTS)
        # the preflight auto-disarm came 0.79 s later in PX4 (see test_statustexts_match)
        after_preflight = any(0 < t_px4 - t < 1.5 for t, s in texts if "preflight" in s)
        tol = (LANDING_TOLERANCE_S if after_landing else
               HB_TOLERANCE_S + 0.8 if after_preflight else HB_TOLERANCE_S)
        assert abs(t_ours - t_px4) < tol, (t_px4, k, t_ours)


def test_offboard_loss_failsafe_mode_and_timing(replay):
    last_sp = max(t for t, m in replay.probe
                  if m.get_type() == "SET_ATTITUDE_TARGET" and t < 80.0)
    resume = min(t for t, m in replay.probe
                 if m.get_type() == "SET_ATTITUDE_TARGET" and t > 80.0)
    activated = [t for t, s in statustexts(replay.ours) if s == "Failsafe activated\t"]
    assert len(activated) == 1
    # COM_OF_LOSS_T was set to 0.5 s in the capture; PX4 reported after 0.56 s
    assert 0.5 <= activated[0] - last_sp <= 0.6
    hbs = [(t, m) for t, m in replay.ours if m.get_type() == "HEARTBEAT"]
    during = [m for t, m in hbs if last_sp + 1.3 < t < resume]
    assert during and all((m.custom_mode, m.base_mode, m.system_status) == (196608, 0xD1, 5)
                          for m in during)
    first_after = next(m for t, m in hbs if t > resume)
    assert (first_after.custom_mode, first_after.base_mode, first_after.system_status) == \
        (393216, 0x81, 4)


def test_failsafe_sink_is_slow_and_does_not_land(replay):
    # observed: about 0.8 m/s down with no stick input, still airborne after 20 s
    lpos = [(t, m) for t, m in replay.ours if m.get_type() == "LOCAL_POSITION_NED"]
    z0 = next(m.z for t, m in lpos if t > 72.0)
    z1 = next(m.z for t, m in lpos if t > 88.0)
    assert 0.6 * 16 < z1 - z0 < 1.0 * 16
    assert z1 < -1.0


def test_param_replies_match(replay):
    px4_values = {}
    for _, m in replay.px4:
        if m.get_type() == "PARAM_VALUE":
            px4_values[m.param_id] = (m.param_type, wire_to_value(m.param_value, m.param_type))
    for t, req in replay.probe:
        if req.get_type() not in ("PARAM_REQUEST_READ", "PARAM_SET"):
            continue
        theirs = [m for m in replies_after(replay.px4, "PARAM_VALUE", t, 0.1)
                  if m.param_id == req.param_id]
        mine = [m for m in replies_after(replay.ours, "PARAM_VALUE", t, 0.1)
                if m.param_id == req.param_id]
        assert len(mine) == len(theirs), req.param_id
        for a, b in itertools.product(mine[:1], theirs[:1]):
            assert (a.param_type, a.param_value) == pytest.approx((b.param_type, b.param_value))
    # every parameter the emulator has reads back with PX4's type and default
    ap = replay.engine.autopilots[0]
    for name in ap.params.names():
        if name in px4_values and name != "COM_OF_LOSS_T":
            assert (ap.params.ptype(name), ap.params[name]) == pytest.approx(px4_values[name]), name


def test_param_list_is_complete_and_ends_with_hash(replay):
    t_req = next(t for t, m in replay.probe if m.get_type() == "PARAM_REQUEST_LIST")
    mine = replies_after(replay.ours, "PARAM_VALUE", t_req, 1.0)
    ap = replay.engine.autopilots[0]
    assert sorted(m.param_id for m in mine) == sorted(ap.params.names() + ["_HASH_CHECK"])
    assert {m.param_count for m in mine} == {ap.params.count}


def test_request_and_interval_replies_match(replay):
    def replies(seq, t0):
        out = []
        for t, m in seq:
            if t0 <= t <= t0 + 0.1 and m.get_type() in ("AUTOPILOT_VERSION", "MESSAGE_INTERVAL",
                                                       "COMMAND_ACK"):
                out.append(m)
                if m.get_type() == "COMMAND_ACK":
                    break
        return out

    checked = 0
    for t, req in replay.probe:
        if req.get_type() != "COMMAND_LONG" or req.command not in (510, 512):
            continue
        theirs, mine = replies(replay.px4, t), replies(replay.ours, t)
        assert [m.get_type() for m in mine] == [m.get_type() for m in theirs], (t, req.command)
        for a, b in zip(mine, theirs, strict=True):
            if a.get_type() == "AUTOPILOT_VERSION":
                assert (a.capabilities, a.flight_sw_version, a.middleware_sw_version,
                        a.os_sw_version, a.board_version) == (
                    b.capabilities, b.flight_sw_version, b.middleware_sw_version,
                    b.os_sw_version, b.board_version)
            elif a.get_type() == "MESSAGE_INTERVAL":
                assert (a.message_id, a.interval_us) == (b.message_id, b.interval_us)
        checked += 1
    assert checked >= 6
