"""STATUSTEXT as PX4 sends it: texts end with a TAB, longer than 50 characters are
split into chunks sharing one id (chunk_seq 0, 1, ...)."""

from __future__ import annotations

from .mavlink_io import mavlink

SEVERITY_CRITICAL = mavlink.MAV_SEVERITY_CRITICAL
SEVERITY_INFO = mavlink.MAV_SEVERITY_INFO
CHUNK = 50


class StatusTexts:
    def __init__(self) -> None:
        self._next_id = 0

    def make(self, text: str, severity: int) -> list[mavlink.MAVLink_statustext_message]:
        data = (text + "\t").encode()
        self._next_id = (self._next_id + 1) & 0xFFFF
        chunks = [data[i:i + CHUNK] for i in range(0, len(data), CHUNK)]
        ident = self._next_id
        return [mavlink.MAVLink_statustext_message(severity, c, ident, seq)
                for seq, c in enumerate(chunks)]
