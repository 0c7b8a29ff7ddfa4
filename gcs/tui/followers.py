"""Tails of the files a flight process writes as it runs.

Each follower reads only what was appended since its last ``poll()`` and keeps an
incomplete last line (or record) for the next call, so a file being written is
never misread. A file that does not exist yet reads as empty; one that shrank
(rewritten) is read again from its start.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

_TLOG_STAMP = struct.Struct(">Q")
_V2_MAGIC, _V1_MAGIC = 0xFD, 0xFE
_V2_HEADER, _V1_HEADER, _CRC, _SIGNATURE = 10, 6, 2, 13
_IFLAG_SIGNED = 0x01


class _ByteTail:
    """New bytes of a growing file since the last read."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.offset = 0

    def read(self) -> tuple[bytes, bool]:
        """(new bytes, restarted): restarted when the file shrank under us."""
        try:
            size = self.path.stat().st_size
        except FileNotFoundError:
            return b"", False
        restarted = size < self.offset
        if restarted:
            self.offset = 0
        if size == self.offset:
            return b"", restarted
        with self.path.open("rb") as f:
            f.seek(self.offset)
            data = f.read(size - self.offset)
        self.offset += len(data)
        return data, restarted


class _LineTail:
    """Complete lines appended to a text file (the partial last one is kept)."""

    def __init__(self, path: Path) -> None:
        self._bytes = _ByteTail(path)
        self._partial = b""
        self.restarted = False

    def lines(self) -> list[str]:
        data, restarted = self._bytes.read()
        self.restarted = restarted
        if restarted:
            self._partial = b""
        data = self._partial + data
        *complete, self._partial = data.split(b"\n")
        return [ln.decode("utf-8", "replace").rstrip("\r") for ln in complete]


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


class CsvFollower:
    """Rows of a CSV with a header line (``timeseries.csv``) as dicts of floats.

    Unparsable cells read as NaN; rows shorter than the header lack the missing
    columns. ``header`` is empty until the header line has been written.
    """

    def __init__(self, path: Path) -> None:
        self._tail = _LineTail(path)
        self.header: list[str] = []

    def poll(self) -> list[dict[str, float]]:
        rows: list[dict[str, float]] = []
        lines = self._tail.lines()
        if self._tail.restarted:
            self.header = []
        for line in lines:
            if not line.strip():
                continue
            cells = line.split(",")
            if not self.header:
                self.header = [c.strip() for c in cells]
                continue
            rows.append({k: _number(v) for k, v in zip(self.header, cells, strict=False)})
        return rows


class JsonlFollower:
    """Objects of a JSON-lines file (``events.jsonl``); a line that is not a JSON
    object comes back as ``{"message": <the line>}`` rather than being lost."""

    def __init__(self, path: Path) -> None:
        self._tail = _LineTail(path)

    def poll(self) -> list[dict[str, Any]]:
        out: list[dict[str, Any]] = []
        for line in self._tail.lines():
            if not line.strip():
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError:
                obj = None
            out.append(obj if isinstance(obj, dict) else {"message": line.strip()})
        return out


@dataclass(frozen=True)
class TlogRecord:
    """One frame of a tlog: its Unix time stamp (s) and the decoded message (None
    when the frame did not decode: bad CRC or an unknown id)."""

    unix_time: float
    msg: Any


def _frame_length(buf: bytes, start: int) -> int | None:
    """Length of the MAVLink frame starting at ``start``, None if not enough bytes."""
    if len(buf) - start < 3:
        return None
    magic, payload_len = buf[start], buf[start + 1]
    if magic == _V2_MAGIC:
        signed = buf[start + 2] & _IFLAG_SIGNED
        return _V2_HEADER + payload_len + _CRC + (_SIGNATURE if signed else 0)
    return _V1_HEADER + payload_len + _CRC


class TlogFollower:
    """Frames of a growing ``flight.tlog`` (8-byte big-endian Unix microseconds,
    then the raw frame), decoded with pymavlink's common dialect."""

    def __init__(self, path: Path) -> None:
        self._bytes = _ByteTail(path)
        self._buf = b""
        self._codec = mavlink.MAVLink(None)
        self._codec.robust_parsing = True
        self.skipped_bytes = 0

    def _decode(self, frame: bytes) -> Any:
        try:
            return self._codec.decode(bytearray(frame))
        except Exception:  # noqa: BLE001 - pymavlink raises bare MAVError and others
            return None

    def poll(self) -> list[TlogRecord]:
        data, restarted = self._bytes.read()
        if restarted:
            self._buf = b""
        buf = self._buf + data
        out: list[TlogRecord] = []
        pos = 0
        while len(buf) - pos >= _TLOG_STAMP.size + 3:
            head = pos + _TLOG_STAMP.size
            if buf[head] not in (_V2_MAGIC, _V1_MAGIC):
                # lost sync (a torn write): look for the next frame start
                pos += 1
                self.skipped_bytes += 1
                continue
            length = _frame_length(buf, head)
            if length is None or len(buf) - head < length:
                break
            (usec,) = _TLOG_STAMP.unpack_from(buf, pos)
            out.append(TlogRecord(usec * 1e-6, self._decode(buf[head:head + length])))
            pos = head + length
        self._buf = buf[pos:]
        return out
