"""Bit corruption (checked with a real MAVLink parser) and hostile input."""

from __future__ import annotations

import numpy as np
from faults_support import ManualClock, drain, tagged
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from sim_bridge.faults import FaultChannel, LinkFaults

UDP_MAX = 65507  # largest IPv4 UDP payload


def heartbeat_frames(n: int) -> list[bytes]:
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    return [
        mavlink.MAVLink_heartbeat_message(2, 12, 0x81, k, 4, 3).pack(mav) for k in range(n)
    ]


def decoded(frame: bytes) -> list:
    """Known messages a fresh pymavlink parser accepts from one datagram. A flipped
    message-id bit can name an id the dialect lacks: no CRC_EXTRA to check, so
    pymavlink yields UNKNOWN_<id>, which a ground station ignores like BAD_DATA."""
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True  # bad CRC -> BAD_DATA instead of an exception
    msgs = parser.parse_buffer(frame) or []
    return [m for m in msgs if not m.get_type().startswith(("BAD_DATA", "UNKNOWN"))]


def bit_distance(a: bytes, b: bytes) -> int:
    return sum(bin(x ^ y).count("1") for x, y in zip(a, b, strict=True))


def run_frames(make_link, frames: list[bytes], faults: LinkFaults) -> list[bytes]:
    clock = ManualClock()
    link = make_link(uplink=faults, clock=clock)
    got = []
    for k, frame in enumerate(frames):
        clock.t = k * 0.001
        link.up(frame)
        link.proxy.pump()
        got.extend(drain(link.vehicle))
    return got


def test_clean_frames_parse(make_link):
    frames = heartbeat_frames(50)
    got = run_frames(make_link, frames, LinkFaults())
    assert got == frames
    assert all(len(decoded(f)) == 1 for f in got)


def test_corruption_flips_bits_and_the_parser_rejects_the_frame(make_link):
    frames = heartbeat_frames(300)
    for bits in (1, 3):
        got = run_frames(make_link, frames, LinkFaults(corrupt=1.0, corrupt_bits=bits, seed=bits))
        assert len(got) == len(frames)
        assert all(bit_distance(a, b) == bits for a, b in zip(frames, got, strict=True))
        assert all(decoded(f) == [] for f in got)  # CRC (or framing) rejects every one


def test_corruption_rate_and_flipped_positions_spread(make_link):
    frames = [tagged(k, 64) for k in range(1000)]
    got = run_frames(make_link, frames, LinkFaults(corrupt=0.1, seed=4))
    damaged = [(a, b) for a, b in zip(frames, got, strict=True) if a != b]
    assert 50 < len(damaged) < 150
    positions = {
        8 * i + j for a, b in damaged for i in range(len(a)) for j in range(8)
        if (a[i] ^ b[i]) >> j & 1
    }
    assert len(positions) > 0.8 * len(damaged)  # not always the same bit


def test_hostile_datagrams_from_both_sides_never_break_it(make_link):
    rng = np.random.default_rng(0)
    clock = ManualClock()
    everything = LinkFaults(loss=0.1, delay_s=0.002, jitter_s=0.002, duplicate=0.2, reorder=0.2,
                            corrupt=0.5, corrupt_bits=8, blackouts=[(0.05, 0.06)], seed=9)
    link = make_link(uplink=everything, downlink=everything, clock=clock, max_queue=64)
    sizes = [0, 1, UDP_MAX, UDP_MAX - 1, *rng.integers(0, 2000, size=150)]
    for k, size in enumerate(sizes):
        clock.t = k * 0.001
        data = rng.bytes(int(size))
        link.up(data)
        link.down(data[::-1])
        link.proxy.pump()
        drain(link.vehicle)
        drain(link.ground)
    c = link.proxy.counters()
    assert c["uplink"].received == c["downlink"].received == len(sizes)
    clock.t += 1.0  # everything delayed or held is due now
    link.proxy.pump()
    drain(link.vehicle)
    for d in link.proxy.counters().values():  # every copy accounted for
        gone = d.sent + d.send_errors + d.no_peer + d.blacked_out + d.dropped + d.overflow
        assert gone == d.received + d.duplicated
    assert link.proxy.next_due() is None
    # Still a working link afterwards.
    clean = make_link(clock=clock)
    clean.up(b"")
    clean.up(bytes(UDP_MAX))
    clean.proxy.pump()
    assert [len(d) for d in drain(clean.vehicle, wait_s=0.05)] == [0, UDP_MAX]


fault_settings = st.builds(
    LinkFaults,
    loss=st.floats(0, 1),
    delay_s=st.floats(0, 0.05),
    jitter_s=st.floats(0, 0.05),
    duplicate=st.floats(0, 1),
    reorder=st.floats(0, 1),
    reorder_hold_s=st.floats(0, 0.05),
    corrupt=st.floats(0, 1),
    corrupt_bits=st.integers(1, 20),
    blackouts=st.lists(st.tuples(st.floats(0, 0.5), st.floats(0.001, 0.2)).map(
        lambda w: (w[0], w[0] + w[1])), max_size=3),
    seed=st.integers(0, 2**32),
)


@settings(max_examples=150, deadline=None)
@given(
    faults=fault_settings,
    max_queue=st.integers(1, 20),
    traffic=st.lists(st.tuples(st.binary(max_size=64), st.floats(0, 0.02)), max_size=60),
)
def test_channel_accounts_for_every_datagram(faults, max_queue, traffic):
    channel = FaultChannel(faults, max_queue=max_queue)
    t, delivered = 0.0, []
    originals = {}
    for seq, (data, dt) in enumerate(traffic):
        t += dt
        originals[seq] = data
        channel.submit(data, t)
        assert channel.pending <= max_queue
        delivered.extend(channel.pop_due(t))
    delivered.extend(channel.pop_due(t + 1.0))  # longer than any delay or hold
    assert channel.pending == 0 and channel.next_due() is None
    c = channel.counters
    assert len(delivered) + c.blacked_out + c.dropped + c.overflow == c.received + c.duplicated
    assert [d.due for d in delivered] == sorted(d.due for d in delivered)
    for d in delivered:
        flipped = bit_distance(originals[d.seq], d.payload)
        assert flipped == 0 or flipped == min(faults.corrupt_bits, 8 * len(d.payload))
        assert not faults.in_blackout(d.arrival) and not faults.in_blackout(d.due)
        assert d.due >= d.arrival
