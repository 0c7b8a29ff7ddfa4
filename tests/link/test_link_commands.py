"""Commands against a scripted PX4-like peer: double ACKs, refusals with PX4's text,
retries, no-ACK timeouts, IN_PROGRESS."""

from __future__ import annotations

import time

import pytest
from link_px4_peer import OFFBOARD, Px4Peer
from pymavlink.dialects.v20 import common as mavlink
from support.blocking import BlockingLink
from support.ports import free_udp_port

from gcs.link import GroundLink, LinkConfig, VehicleEndpoint


@pytest.fixture
def one():
    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=20).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, request_autopilot_version=False))
    report = link.connect(timeout_s=3.0)
    assert report.ok, str(report)
    yield link, peer
    link.close()
    peer.stop()


def _stream(link: GroundLink, thrust: float = 0.3):
    def f() -> None:
        link.send_rates_thrust(0, (0.0, 0.0, 0.0), thrust)
    return f


def test_offboard_without_stream_then_arm_is_refused_with_px4_text(one) -> None:
    link, peer = one
    res = link.set_mode(0, "OFFBOARD")
    assert res.accepted and res.attempts == 1
    assert peer.custom_mode == OFFBOARD
    # the duplicate ACK must not answer the next DO_SET_MODE
    res2 = link.set_mode(0, "OFFBOARD")
    assert res2.accepted and len([c for c in peer.commands if c.command == 176]) == 2
    arm = link.arm(0)
    assert not arm.accepted and arm.result_name == "TEMPORARILY_REJECTED"
    assert arm.reason == ("TEMPORARILY_REJECTED: Arming denied: Resolve system health "
                          "failures first")
    assert "Arming denied" in str(arm) and not peer.armed
    assert link.vehicles[0].texts[-1].text.startswith("Arming denied")


def test_arm_with_a_setpoint_stream_is_accepted_and_heartbeat_shows_it(one) -> None:
    link, peer = one
    assert link.set_mode(0, "OFFBOARD").accepted
    stream = _stream(link)
    t_end = time.monotonic() + 0.3
    while time.monotonic() < t_end:  # PX4 needs a fresh keep-alive before arming
        stream()
        link.poll()
        link.wait_readable(0.02)
    res = link.arm(0, while_waiting=stream)
    assert res.accepted, str(res)
    assert peer.armed and peer.setpoints > 5
    sp = peer.last_setpoint[1]
    assert sp.type_mask == 128 and abs(sp.thrust - 0.3) < 1e-6 and sp.target_system == 1
    deadline = time.monotonic() + 2.5
    while not link.vehicles[0].armed and time.monotonic() < deadline:
        stream()
        link.poll()
        link.wait_readable(0.02)
    assert link.vehicles[0].armed and link.vehicles[0].mode == "OFFBOARD"
    peer.in_air = True
    res = link.disarm(0, while_waiting=stream)
    assert not res.accepted and res.reason.endswith("Disarming denied: not landed")
    assert link.disarm(0, force=True).accepted and not peer.armed


def test_a_lost_command_is_retried_with_an_incremented_confirmation(one) -> None:
    link, peer = one
    peer.drop_commands = 2
    res = link.set_mode(0, "POSCTL")
    assert res.accepted and res.attempts == 3
    confirmations = [c.confirmation for c in peer.commands if c.command == 176]
    assert confirmations == [0, 1, 2]
    assert 0.9 < res.elapsed_s < 1.5  # two 0.5 s timeouts before the third try


def test_no_ack_ends_after_the_retries(one) -> None:
    link, peer = one
    peer.drop_commands = 100
    t0 = time.monotonic()
    res = link.set_mode(0, "POSCTL")
    assert not res.accepted and res.result is None and res.attempts == 4
    assert res.reason.startswith("no COMMAND_ACK after 4 attempts")
    assert 1.9 < time.monotonic() - t0 < 3.0


def test_in_progress_stops_retries_and_waits_for_the_final_ack(one) -> None:
    link, peer = one
    peer.in_progress_command = mavlink.MAV_CMD_USER_1
    pc = link.command(0, mavlink.MAV_CMD_USER_1, (1.0,))
    [res] = link.wait([pc])
    assert res.accepted and res.attempts == 1 and res.progress == 50
    assert 0.7 < res.elapsed_s < 1.5  # the peer's final ACK comes 0.8 s later
    assert len([c for c in peer.commands if c.command == mavlink.MAV_CMD_USER_1]) == 1


def test_unsupported_command_reports_px4s_result(one) -> None:
    link, _ = one
    res = link.wait([link.command(0, mavlink.MAV_CMD_USER_2)])[0]
    assert res.result_name == "UNSUPPORTED" and res.reason == "UNSUPPORTED"


def test_commands_queue_one_at_a_time_and_all_complete(one) -> None:
    link, peer = one
    pcs = [link.set_mode_async(0, m) for m in ("POSCTL", "AUTO.LOITER", "OFFBOARD")]
    results = link.wait(pcs)
    assert [r.accepted for r in results] == [True, True, True]
    assert peer.custom_mode == OFFBOARD
    assert len([c for c in peer.commands if c.command == 176]) == 3


@pytest.mark.parametrize("dedupe_s", [0.1])  # with 0.0 this fails: the guard matters
def test_duplicate_ack_does_not_answer_the_next_identical_command(dedupe_s: float) -> None:
    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=20).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, request_autopilot_version=False,
                                 ack_dedupe_s=dedupe_s))
    try:
        assert link.connect(timeout_s=3.0).ok
        assert link.arm(0).accepted  # armed in AUTO.LOITER
        first = link.set_mode_async(0, "POSCTL")  # ACKed twice
        second = link.set_mode_async(0, "OFFBOARD")  # armed without a stream: refused, once
        r1, r2 = link.wait([first, second])
        assert r1.accepted
        assert r2.result_name == "TEMPORARILY_REJECTED", str(r2)
    finally:
        link.close()
        peer.stop()


def test_a_stalled_clock_cannot_hang_a_blocking_command() -> None:
    from gcs.link import ManualClock

    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=20).start()
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),),
                                 telemetry_rates_hz={}, request_autopilot_version=False,
                                 command_timeout_s=0.05, command_retries=1,
                                 command_in_progress_timeout_s=0.1), clock=ManualClock())
    try:
        link.open()
        end = time.monotonic() + 3.0
        while not link.vehicles[0].found and time.monotonic() < end:
            link.poll()
            link.wait_readable(0.01)
        peer.drop_commands = 100
        t0 = time.monotonic()
        res = link.set_mode(0, "POSCTL")  # the clock never moves: no retry ever falls due
        assert res.result is None and res.attempts == 1
        assert time.monotonic() - t0 < 1.5  # the wall guard (0.55 s here) ended it
    finally:
        link.close()
        peer.stop()


def test_thrust_in_newtons_goes_through_the_vehicle_thrust_model() -> None:
    from gcs.link import ThrustModel

    g = free_udp_port()
    peer = Px4Peer(1, 0, g, telemetry_hz=20).start()
    model = ThrustModel(max_thrust_n=20.0, thr_mdl_fac=0.5)
    link = BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}",
                                                           thrust_model=model),),
                                 telemetry_rates_hz={}, request_autopilot_version=False))
    try:
        assert link.connect(timeout_s=3.0).ok
        assert link.send_rates_thrust_n(0, (0.1, -0.2, 0.3), 9.0)
        end = time.monotonic() + 2.0
        while peer.setpoints == 0 and time.monotonic() < end:
            time.sleep(0.005)
        sp = peer.last_setpoint[1]
        u = sp.thrust
        # the bridge's per-rotor curve, 4 equal rotors: T = T_max (f u^2 + (1 - f) u)
        assert abs(20.0 * (0.5 * u * u + 0.5 * u) - 9.0) < 1e-4
        assert (sp.body_roll_rate, sp.body_yaw_rate) == pytest.approx((0.1, 0.3))
        with pytest.raises(ValueError, match=r"^vehicles\[0\]\.thrust_model"):
            BlockingLink(LinkConfig(vehicles=(VehicleEndpoint(f"udpin://:{g}"),))
                       ).send_rates_thrust_n(0, (0, 0, 0), 1.0)
    finally:
        link.close()
        peer.stop()
