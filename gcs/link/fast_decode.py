"""The per-cycle frames decoded without pymavlink's byte-wise parser.

Every control cycle brings each vehicle's ATTITUDE_QUATERNION and LOCAL_POSITION_NED,
the load's ODOMETRY and, in lockstep, the step markers (COMMAND_ACK). pymavlink's
parser costs about 30 us a frame in pure Python, a fifth of a lockstep cycle; this
path does what its ``MAVLink.decode`` does for those four messages (CRC with its
``crc_extra``, MAVLink 2's trimmed trailing zeros, field order, arrays, the header a
message carries) with ``fastcrc``, the CRC pymavlink itself uses when installed, in
a few microseconds. It takes a datagram only when every frame in it is an unsigned
MAVLink 2 frame of those types with a good CRC; anything else (signing, another
message, garbage) returns None and the whole datagram goes through pymavlink, so a
frame is never decoded two ways. ``tests/link/test_fast_decode.py`` holds it to
pymavlink's decoder field for field.
"""

from __future__ import annotations

from dataclasses import dataclass

from .mav import MAVLinkMessage, mavlink

try:
    from fastcrc.crc16 import mcrf4xx as _crc16
except ImportError:  # pragma: no cover - fastcrc is a dependency
    _crc16 = None

HOT_MESSAGES = (
    mavlink.MAVLink_attitude_quaternion_message,
    mavlink.MAVLink_local_position_ned_message,
    mavlink.MAVLink_odometry_message,
    mavlink.MAVLink_command_ack_message,
)
_V2 = 0xFD
_HEADER = 10


@dataclass(frozen=True)
class _Plan:
    """How to turn one message type's wire payload into its constructor's arguments."""

    cls: type
    extra: bytes  # crc_extra
    size: int  # the full (untrimmed) payload size
    fields: tuple[tuple[int, int], ...]  # per constructor argument: (first value, count)

    @classmethod
    def of(cls, msg: type) -> _Plan:
        lengths = msg.lengths
        fields = []
        for order in msg.orders:  # pymavlink's own mapping from wire order to arguments
            fields.append((sum(lengths[:order]), lengths[order]))
        return cls(msg, bytes([msg.crc_extra]), msg.unpacker.size, tuple(fields))

    def message(self, frame: bytes, n: int) -> MAVLinkMessage:
        payload = frame[_HEADER:_HEADER + n]
        if n < self.size:
            payload += bytes(self.size - n)  # MAVLink 2 trims trailing zero bytes
        elif n > self.size:
            payload = payload[:self.size]  # a longer payload: pymavlink reads its start
        values = self.cls.unpacker.unpack(payload)
        args = [values[tip] if count == 1 else list(values[tip:tip + count])
                for tip, count in self.fields]
        m = self.cls(*args)
        m._signed = False
        m._msgbuf = bytearray(frame)
        m._payload = frame[6:-2]  # as pymavlink slices it
        m._crc = frame[-2] | frame[-1] << 8
        m._header = mavlink.MAVLink_header(self.cls.id, frame[2], frame[3], n, frame[4],
                                           frame[5], frame[6])
        return m


_PLANS = {msg.id: _Plan.of(msg) for msg in HOT_MESSAGES}


def decode_datagram(data: bytes) -> list[MAVLinkMessage] | None:
    """Every frame of an unsigned datagram of hot messages, or None (pymavlink's turn)."""
    if _crc16 is None:
        return None
    out: list[MAVLinkMessage] = []
    i, end = 0, len(data)
    while i < end:
        if end - i < _HEADER + 2 or data[i] != _V2 or data[i + 2] != 0:  # v2, unsigned
            return None
        n = data[i + 1]
        stop = i + _HEADER + n + 2
        plan = _PLANS.get(data[i + 7] | data[i + 8] << 8 | data[i + 9] << 16)
        if plan is None or stop > end:
            return None
        frame = data[i:stop]
        if _crc16(frame[1:_HEADER + n] + plan.extra, 0xFFFF) != (frame[-2] | frame[-1] << 8):
            return None
        out.append(plan.message(frame, n))
        i = stop
    return out
