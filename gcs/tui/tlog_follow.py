"""Tail of a growing ``flight.tlog`` (8-byte big-endian Unix microseconds, then the
raw MAVLink frame), with frames decoded only when asked.

A lockstep flight logs thousands of frames a second; decoding each with pymavlink
costs more than the rest of the UI together. A record knows its sender and
message id from the frame header, and decodes itself (CRC checked) on first use
of ``msg``; ``fields()`` reads a few fields of the payload straight from the
bytes, for the frequent messages the UI only needs one number of.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from .tails import ByteTail

_STAMP = struct.Struct(">Q")
_V2_MAGIC, _V1_MAGIC = 0xFD, 0xFE
_V2_HEADER, _V1_HEADER, _CRC, _SIGNATURE = 10, 6, 2, 13
_IFLAG_SIGNED = 0x01
_TOKEN = re.compile(r"(\d*)([a-zA-Z?])")

_codec = mavlink.MAVLink(None)
_codec.robust_parsing = True


@cache
def field_reader(msg_id: int, names: tuple[str, ...]) -> Callable[[bytes], tuple[Any, ...]]:
    """A function payload -> values of ``names`` (wire order and offsets from
    pymavlink's struct format; MAVLink 2's truncated trailing zeros padded back)."""
    cls = mavlink.mavlink_map[msg_id]
    fmt = cls.unpacker.format
    tokens = _TOKEN.findall(fmt.lstrip("<"))
    offsets: dict[str, tuple[int, str]] = {}
    pos = 0
    for name, (count, code) in zip(cls.ordered_fieldnames, tokens, strict=True):
        token = f"{count}{code}"
        offsets[name] = (pos, "<" + token)
        pos += struct.calcsize("<" + token)
    size = pos
    picks = [offsets[n] for n in names]

    def read(payload: bytes) -> tuple[Any, ...]:
        if len(payload) < size:
            payload = payload + bytes(size - len(payload))
        return tuple(struct.unpack_from(f, payload, off)[0] for off, f in picks)

    return read


class TlogRecord:
    """One frame: Unix time stamp (s), sender system id, message id, raw bytes."""

    __slots__ = ("unix_time", "sysid", "msgid", "frame", "_msg", "_decoded")

    def __init__(self, unix_time: float, frame: bytes) -> None:
        self.unix_time = unix_time
        self.frame = frame
        if frame[0] == _V2_MAGIC:
            self.sysid = frame[5]
            self.msgid = frame[7] | frame[8] << 8 | frame[9] << 16
        else:
            self.sysid = frame[3]
            self.msgid = frame[5]
        self._msg: Any = None
        self._decoded = False

    @property
    def payload(self) -> bytes:
        start = _V2_HEADER if self.frame[0] == _V2_MAGIC else _V1_HEADER
        return self.frame[start:start + self.frame[1]]

    def fields(self, *names: str) -> tuple[Any, ...] | None:
        """Values of a few fields without decoding (None: unknown message id)."""
        if self.msgid not in mavlink.mavlink_map:
            return None
        return field_reader(self.msgid, names)(self.payload)

    @property
    def msg(self) -> Any:
        """The decoded message; None when it does not decode (bad CRC, unknown id)."""
        if not self._decoded:
            self._decoded = True
            try:
                self._msg = _codec.decode(bytearray(self.frame))
            except Exception:  # noqa: BLE001 - pymavlink raises bare MAVError and others
                self._msg = None
        return self._msg


def _frame_length(buf: bytes, start: int) -> int:
    magic, payload_len = buf[start], buf[start + 1]
    if magic == _V2_MAGIC:
        signed = buf[start + 2] & _IFLAG_SIGNED
        return _V2_HEADER + payload_len + _CRC + (_SIGNATURE if signed else 0)
    return _V1_HEADER + payload_len + _CRC


class TlogFollower:
    """Records of a growing tlog, complete frames only."""

    def __init__(self, path: Path) -> None:
        self._bytes = ByteTail(path)
        self._buf = b""
        self.skipped_bytes = 0

    def poll(self) -> list[TlogRecord]:
        data, restarted = self._bytes.read()
        if restarted:
            self._buf = b""
        buf = self._buf + data
        out: list[TlogRecord] = []
        pos = 0
        need = _STAMP.size + _V2_HEADER
        while len(buf) - pos >= need:
            head = pos + _STAMP.size
            if buf[head] not in (_V2_MAGIC, _V1_MAGIC):
                # lost sync (a torn write): look for the next frame start
                pos += 1
                self.skipped_bytes += 1
                continue
            length = _frame_length(buf, head)
            if len(buf) - head < length:
                break
            (usec,) = _STAMP.unpack_from(buf, pos)
            out.append(TlogRecord(usec * 1e-6, buf[head:head + length]))
            pos = head + length
        self._buf = buf[pos:]
        return out
