"""Reading a telemetry log: records of an 8-byte big-endian Unix time in us
followed by one raw MAVLink frame (the format of MAVProxy/QGC ``.tlog``)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

from ..autopilot.mavlink_io import MAVLinkMessage, mavlink

V2_MAGIC, V1_MAGIC = 0xFD, 0xFE


@dataclass(frozen=True)
class Record:
    t: float  # s since the first record
    frame: bytes
    msg: MAVLinkMessage | None


def frame_length(data: bytes, i: int) -> int:
    if data[i] == V2_MAGIC:
        return 12 + data[i + 1] + (13 if data[i + 2] & 1 else 0)
    if data[i] == V1_MAGIC:
        return 8 + data[i + 1]
    raise ValueError(f"tlog: no MAVLink frame at byte {i}")


def read_tlog(path: str | Path) -> list[Record]:
    data = Path(path).read_bytes()
    parser = mavlink.MAVLink(None)
    parser.robust_parsing = True
    out: list[Record] = []
    i, t0 = 0, None
    while i + 8 < len(data):
        (ts,) = struct.unpack(">Q", data[i:i + 8])
        i += 8
        n = frame_length(data, i)
        frame = data[i:i + n]
        i += n
        t0 = ts if t0 is None else t0
        msgs = [m for m in (parser.parse_buffer(frame) or []) if m.get_type() != "BAD_DATA"]
        out.append(Record((ts - t0) / 1e6, frame, msgs[0] if msgs else None))
    return out
