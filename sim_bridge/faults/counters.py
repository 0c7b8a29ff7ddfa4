"""What the fault injector did to one direction: the raw figures of the reliability table."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass
class FaultCounters:
    """Counts of datagrams (and seconds) for one direction of a link.

    A datagram is counted once in ``received`` and then in at most one of
    ``blacked_out``, ``dropped``, ``overflow`` (it is gone) or it is scheduled;
    ``corrupted``, ``delayed``, ``duplicated`` and ``reordered`` count what was done
    to scheduled ones. ``sent`` counts datagrams handed to the OS (duplicates
    included); ``send_errors`` and ``no_peer`` count copies that could not go.
    ``out_of_order`` is measured at delivery: a datagram sent after one that
    arrived later than it (jitter or reordering). ``delay_total_s`` and
    ``delay_max_s`` are the scheduled latencies of sent copies.
    """

    received: int = 0
    sent: int = 0
    blacked_out: int = 0
    dropped: int = 0
    overflow: int = 0
    corrupted: int = 0
    delayed: int = 0
    duplicated: int = 0
    reordered: int = 0
    out_of_order: int = 0
    send_errors: int = 0
    no_peer: int = 0
    delay_total_s: float = 0.0
    delay_max_s: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def copy(self) -> FaultCounters:
        return FaultCounters(**asdict(self))

    def summary(self) -> str:
        """One line for progress output."""
        mean_ms = 1e3 * self.delay_total_s / self.sent if self.sent else 0.0
        return (
            f"rx={self.received} tx={self.sent} blackout={self.blacked_out} "
            f"drop={self.dropped} overflow={self.overflow} corrupt={self.corrupted} "
            f"delayed={self.delayed} dup={self.duplicated} reorder={self.reordered} "
            f"ooo={self.out_of_order} err={self.send_errors} no_peer={self.no_peer} "
            f"delay_mean={mean_ms:.1f}ms delay_max={1e3 * self.delay_max_s:.1f}ms"
        )
