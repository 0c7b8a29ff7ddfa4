"""STATUSTEXT reassembly: PX4 splits texts over 50 characters into chunks.

A chunked text has a non-zero ``id``; chunk_seq counts from 0 and the last chunk
is shorter than 50 characters (observed: "Arming denied: ..." in two chunks).
PX4 ends every text with a TAB, stripped here.
"""

from __future__ import annotations

from dataclasses import dataclass

CHUNK_LEN = 50


@dataclass(frozen=True)
class StatusText:
    """One reassembled text from a vehicle. t: receive time (clock s)."""

    t: float
    severity: int
    text: str

    def __str__(self) -> str:
        return self.text


def _as_str(text: str | bytes) -> str:
    if isinstance(text, bytes | bytearray):
        return bytes(text).split(b"\x00", 1)[0].decode("utf-8", "replace")
    return text.split("\x00", 1)[0]


class StatusTextAssembler:
    """Feed STATUSTEXT fields; get whole texts back (a stalled chunk set is flushed
    by ``expire`` after ``chunk_timeout_s``)."""

    def __init__(self, chunk_timeout_s: float) -> None:
        self._timeout = chunk_timeout_s
        self._parts: dict[int, tuple[float, int, dict[int, str]]] = {}

    def feed(self, t: float, severity: int, text: str | bytes, text_id: int,
             chunk_seq: int) -> StatusText | None:
        s = _as_str(text)
        if text_id == 0:
            return StatusText(t, severity, s.rstrip())
        t0, sev, parts = self._parts.get(text_id, (t, severity, {}))
        parts[chunk_seq] = s
        if len(s) < CHUNK_LEN:
            self._parts.pop(text_id, None)
            return StatusText(t0, sev, "".join(parts[k] for k in sorted(parts)).rstrip())
        self._parts[text_id] = (t0, sev, parts)
        return None

    def expire(self, now: float) -> list[StatusText]:
        out = []
        for text_id, (t0, sev, parts) in list(self._parts.items()):
            if now - t0 > self._timeout:
                del self._parts[text_id]
                out.append(StatusText(t0, sev, "".join(parts[k] for k in sorted(parts)).rstrip()))
        return out
