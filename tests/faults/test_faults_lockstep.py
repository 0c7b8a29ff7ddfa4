"""The proxy on an external clock (lockstep): real loopback sockets, exact timing, seeded."""

from __future__ import annotations

import math

import numpy as np
from faults_support import ManualClock, drain, lockstep_uplink, tagged

from sim_bridge.faults import LinkFaults


def binomial_bounds(n: int, p: float, sigmas: float = 5.0) -> tuple[float, float]:
    half = sigmas * math.sqrt(n * p * (1.0 - p))
    return n * p - half, n * p + half


def test_clean_link_passes_everything_in_order_both_ways(make_link):
    clock = ManualClock()
    link = make_link(clock=clock)
    got = lockstep_uplink(link, clock, n=200, dt=0.001)
    assert [k for _, k, _ in got] == list(range(200))
    assert all(t == k * 0.001 for t, k, _ in got)  # no delay: sent in the same pump
    link.down(b"reply")
    link.proxy.pump()
    assert drain(link.ground) == [b"reply"]  # back to the last ground peer, from listen
    c = link.proxy.counters()
    assert (c["uplink"].received, c["uplink"].sent) == (200, 200)
    assert (c["downlink"].received, c["downlink"].sent) == (1, 1)


def test_loss_rate_within_binomial_bounds(make_link):
    clock = ManualClock()
    n, p = 3000, 0.2
    link = make_link(uplink=LinkFaults(loss=p, seed=7), clock=clock)
    got = lockstep_uplink(link, clock, n=n, dt=0.001)
    lost = n - len(got)
    lo, hi = binomial_bounds(n, p)
    assert lo < lost < hi
    c = link.proxy.counters()["uplink"]
    assert c.dropped == lost and c.sent == len(got)
    assert link.proxy.counters()["downlink"].received == 0


def test_fixed_delay_is_exact_on_the_external_clock(make_link):
    clock = ManualClock()
    link = make_link(uplink=LinkFaults(delay_s=0.025), clock=clock)
    link.up(b"x")
    link.proxy.pump()  # arrives at t = 0
    for t in (0.0, 0.01, 0.0249):
        clock.t = t
        link.proxy.pump()
        assert drain(link.vehicle) == [], t
    clock.t = 0.025
    link.proxy.pump()
    assert drain(link.vehicle) == [b"x"]
    assert link.proxy.next_due() is None
    c = link.proxy.counters()["uplink"]
    assert c.delayed == 1 and c.delay_max_s == 0.025


def test_jitter_delay_distribution(make_link):
    clock = ManualClock()
    delay, jitter, dt, n = 0.02, 0.008, 0.0005, 1000
    link = make_link(uplink=LinkFaults(delay_s=delay, jitter_s=jitter, seed=3), clock=clock)
    got = lockstep_uplink(link, clock, n=n, dt=dt, t_end=n * dt + delay + jitter + dt)
    assert sorted(k for _, k, _ in got) == list(range(n))
    latency = np.array([t - k * dt for t, k, _ in got])
    # Delivered at the first pump at or after the due time: quantised up by < dt.
    assert latency.min() >= delay - jitter - 1e-12
    assert latency.max() <= delay + jitter + dt + 1e-12
    assert abs(latency.mean() - (delay + dt / 2)) < 0.001
    assert abs(latency.std() - jitter / math.sqrt(3.0)) < 0.001  # uniform spread
    # A spread wider than the gap between datagrams reorders some of them.
    assert link.proxy.counters()["uplink"].out_of_order > 0


def test_duplication_rate_and_copies_identical(make_link):
    clock = ManualClock()
    n, p = 2000, 0.1
    link = make_link(uplink=LinkFaults(duplicate=p, seed=11), clock=clock)
    got = lockstep_uplink(link, clock, n=n, dt=0.001)
    tags = [k for _, k, _ in got]
    extra = len(got) - n
    lo, hi = binomial_bounds(n, p)
    assert lo < extra < hi
    assert set(tags) == set(range(n))
    assert link.proxy.counters()["uplink"].duplicated == extra
    assert all(d == tagged(k) for _, k, d in got)


def test_reorder_swaps_with_the_next_datagram(make_link):
    clock = ManualClock()
    link = make_link(uplink=LinkFaults(reorder=1.0), clock=clock)
    got = lockstep_uplink(link, clock, n=10, dt=0.001)
    assert [k for _, k, _ in got] == [1, 0, 3, 2, 5, 4, 7, 6, 9, 8]
    c = link.proxy.counters()["uplink"]
    assert c.reordered == 5 and c.out_of_order == 5


def test_reorder_rate_observed_and_held_datagram_released_alone(make_link):
    clock = ManualClock()
    link = make_link(uplink=LinkFaults(reorder=0.2, reorder_hold_s=0.004, seed=5), clock=clock)
    got = lockstep_uplink(link, clock, n=500, dt=0.001)
    tags = [k for _, k, _ in got]
    assert sorted(tags) == list(range(500))
    inversions = sum(a > b for a, b in zip(tags, tags[1:], strict=False))
    assert 50 < inversions < 120  # about n p (1 - p): a held one is never held again
    # The last datagram has no successor: held for reorder_hold_s, then sent alone.
    clock2 = ManualClock()
    lone = make_link(uplink=LinkFaults(reorder=1.0, reorder_hold_s=0.004), clock=clock2)
    lone.up(b"only")
    lone.proxy.pump()
    clock2.t = 0.0039
    lone.proxy.pump()
    assert drain(lone.vehicle) == []
    clock2.t = 0.004
    lone.proxy.pump()
    assert drain(lone.vehicle) == [b"only"]
    assert lone.proxy.counters()["uplink"].reordered == 0


def test_blackout_drops_everything_inside_the_window(make_link):
    clock = ManualClock()
    windows = [(0.1, 0.2), (0.35, 0.36)]
    link = make_link(uplink=LinkFaults(blackouts=windows, delay_s=0.004), clock=clock)
    got = lockstep_uplink(link, clock, n=500, dt=0.001, t_end=0.51)
    sent_at = {k: k * 0.001 for k in range(500)}

    def dark(t: float) -> bool:
        return any(a <= t < b for a, b in windows)

    delivered = {k for _, k, _ in got}
    assert all(not dark(t) for t, _, _ in got)  # nothing leaves during a blackout
    # Exactly the ones that arrived or would land inside a window are gone.
    expected = {k for k, t in sent_at.items() if not dark(t) and not dark(t + 0.004)}
    assert delivered == expected
    assert link.proxy.counters()["uplink"].blacked_out == 500 - len(expected)


def test_same_seed_same_run_other_seed_other_run(make_link):
    faults = dict(loss=0.1, jitter_s=0.003, delay_s=0.003, duplicate=0.05, reorder=0.05,
                  corrupt=0.05)

    def run(seed: int) -> list:
        clock = ManualClock()
        link = make_link(uplink=LinkFaults(seed=seed, **faults), clock=clock)
        return lockstep_uplink(link, clock, n=400, dt=0.001, t_end=0.41)

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_directions_are_independent(make_link):
    clock = ManualClock()
    link = make_link(uplink=LinkFaults(loss=1.0), clock=clock)
    link.up(b"hello")  # the ground is now a known peer, but its datagram is lost
    link.down(b"telemetry")
    link.proxy.pump()
    assert drain(link.vehicle) == []
    assert drain(link.ground) == [b"telemetry"]


def test_queue_is_bounded(make_link):
    clock = ManualClock()
    link = make_link(uplink=LinkFaults(delay_s=1.0), clock=clock, max_queue=10)
    for k in range(50):
        link.up(tagged(k))
    link.proxy.pump()
    c = link.proxy.counters()["uplink"]
    assert (c.received, c.overflow) == (50, 40)
    clock.t = 1.0
    link.proxy.pump()
    assert [int.from_bytes(d[:4], "little") for d in drain(link.vehicle)] == list(range(10))
