"""One direction of a faulty link, without sockets: datagrams in, due datagrams out.

``FaultChannel`` decides each datagram's fate when it arrives and keeps a heap of
what is due when; the proxy feeds it arrival times from its clock and asks what is
due at ``now``. Nothing here reads a clock or touches the network, so the same
seed and the same arrivals give the same deliveries.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from .config import LinkFaults
from .counters import FaultCounters

# Uniform draws per datagram, always all consumed (fate of datagram k = f(seed, k)).
_U_LOSS, _U_CORRUPT, _U_JITTER, _U_DUP, _U_DUP_JITTER, _U_REORDER = range(6)
_N_DRAWS = 6


@dataclass(frozen=True)
class Delivery:
    """A copy of a datagram that is due: ``seq`` is its arrival index in this direction."""

    payload: bytes
    seq: int
    arrival: float
    due: float


class FaultChannel:
    """The faults of one direction (see ``LinkFaults`` for what each does).

    ``submit(data, now)`` at arrival; ``pop_due(now)`` returns the copies due by
    ``now`` in delivery order; ``next_due()`` tells a scheduler when to wake.
    At most ``max_queue`` datagrams are held; beyond that arrivals are dropped
    and counted ``overflow``. ``salt`` separates the random streams of two
    directions that share a seed.
    """

    def __init__(self, faults: LinkFaults, max_queue: int, salt: int = 0) -> None:
        if not isinstance(faults, LinkFaults):
            raise ValueError(f"faults: must be a LinkFaults, got {faults!r}")
        if not isinstance(max_queue, int) or max_queue < 1:
            raise ValueError(f"max_queue: must be an integer >= 1, got {max_queue!r}")
        self.faults = faults
        self.max_queue = max_queue
        self.counters = FaultCounters()
        self._draws = np.random.default_rng([faults.seed, salt, 0])
        self._bits = np.random.default_rng([faults.seed, salt, 1])
        self._heap: list[tuple[float, int, Delivery]] = []
        self._order = 0  # tie-break: equal due times leave in scheduling order
        self._seq = 0
        self._held: tuple[Delivery, float] | None = None  # (copy, release deadline)
        self._max_seq_sent = -1

    @property
    def pending(self) -> int:
        return len(self._heap) + (self._held is not None)

    def next_due(self) -> float | None:
        """Earliest time something is due (a copy, or a held datagram's deadline)."""
        times = []
        if self._heap:
            times.append(self._heap[0][0])
        if self._held is not None:
            times.append(self._held[1])
        return min(times) if times else None

    def submit(self, data: bytes, now: float) -> None:
        """Take one datagram that arrived at ``now`` and decide what happens to it."""
        f = self.faults
        u = self._draws.random(_N_DRAWS)
        seq = self._seq
        self._seq += 1
        self.counters.received += 1
        self._release_expired(now)
        if f.in_blackout(now):
            self.counters.blacked_out += 1
            return
        if u[_U_LOSS] < f.loss:
            self.counters.dropped += 1
            return
        if self.pending >= self.max_queue:
            self.counters.overflow += 1
            return
        payload = bytes(data)
        if u[_U_CORRUPT] < f.corrupt and payload:
            payload = self._flip_bits(payload)
            self.counters.corrupted += 1
        first = Delivery(payload, seq, now, now + self._latency(u[_U_JITTER]))
        if first.due > now:
            self.counters.delayed += 1
        if self._held is None and u[_U_REORDER] < f.reorder:
            self._held = (first, now + f.reorder_hold_s)
        else:
            self._push(first)
            if self._held is not None:
                # The held datagram goes right behind this one: a swap.
                held, _ = self._held
                self._held = None
                self._push(Delivery(held.payload, held.seq, held.arrival, max(held.due, first.due)))
                self.counters.reordered += 1
        if u[_U_DUP] < f.duplicate and self.pending < self.max_queue:
            self._push(Delivery(payload, seq, now, now + self._latency(u[_U_DUP_JITTER])))
            self.counters.duplicated += 1

    def pop_due(self, now: float) -> list[Delivery]:
        """Copies due by ``now``, earliest first; counts out-of-order deliveries."""
        self._release_expired(now)
        out = []
        while self._heap and self._heap[0][0] <= now:
            delivery = heapq.heappop(self._heap)[2]
            if self.faults.in_blackout(delivery.due):
                # In flight when the link went dark: nothing leaves during a blackout.
                self.counters.blacked_out += 1
                continue
            if delivery.seq < self._max_seq_sent:
                self.counters.out_of_order += 1
            self._max_seq_sent = max(self._max_seq_sent, delivery.seq)
            out.append(delivery)
        return out

    def mark_sent(self, delivery: Delivery) -> None:
        c = self.counters
        c.sent += 1
        latency = delivery.due - delivery.arrival
        c.delay_total_s += latency
        c.delay_max_s = max(c.delay_max_s, latency)

    def clear(self) -> int:
        """Forget everything pending (at stop); returns how many copies were dropped."""
        n = self.pending
        self._heap.clear()
        self._held = None
        return n

    def _latency(self, u: float) -> float:
        f = self.faults
        return max(0.0, f.delay_s + f.jitter_s * (2.0 * u - 1.0))

    def _push(self, delivery: Delivery) -> None:
        heapq.heappush(self._heap, (delivery.due, self._order, delivery))
        self._order += 1

    def _release_expired(self, now: float) -> None:
        # No successor came in time: the held datagram leaves in order, late.
        if self._held is not None and self._held[1] <= now:
            held, deadline = self._held
            self._held = None
            self._push(Delivery(held.payload, held.seq, held.arrival, max(held.due, deadline)))

    def _flip_bits(self, payload: bytes) -> bytes:
        n_bits = 8 * len(payload)
        k = min(self.faults.corrupt_bits, n_bits)
        chosen: list[int] = []
        seen: set[int] = set()
        while len(chosen) < k:
            for p in self._bits.integers(0, n_bits, size=k):
                if int(p) not in seen and len(chosen) < k:
                    seen.add(int(p))
                    chosen.append(int(p))
        buf = bytearray(payload)
        for p in chosen:
            buf[p >> 3] ^= 1 << (p & 7)
        return bytes(buf)
