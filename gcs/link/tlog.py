"""``flight.tlog`` writer: every frame in and out, as pymavlink/MAVProxy write it.

Each record is an 8-byte big-endian Unix time in microseconds followed by the raw
frame (signature included), so ``mavlogdump.py flight.tlog`` reads it back.
Records are flushed as they are written, a received datagram's frames together
before any of them is acted on: a crash loses nothing already seen.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path
from typing import BinaryIO

from gcs.clock import Clock

_STAMP = struct.Struct(">Q")


class TlogWriter:
    """Append frames to a tlog. ``unix_clock`` gives calendar seconds for the stamps."""

    def __init__(self, path: str | Path, unix_clock: Clock) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f: BinaryIO | None = open(self.path, "ab")  # noqa: SIM115 (kept open)
        self._clock = unix_clock
        self.records = 0

    def write(self, frame: bytes) -> None:
        self.write_frames((frame,))

    def write_frames(self, frames: Sequence[bytes]) -> None:
        """The frames of one datagram, stamped with one instant and flushed together
        (one write call per datagram, not per frame: a lockstep step brings a dozen)."""
        if self._f is None or not frames:
            return
        stamp = _STAMP.pack(int(self._clock.now() * 1e6))
        self._f.write(b"".join(stamp + bytes(f) for f in frames))
        self._f.flush()
        self.records += len(frames)

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None
