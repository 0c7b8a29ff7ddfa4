"""pymavlink as MAVLink 2 (common dialect), and a socket-free codec per link.

``MAVLINK20`` must be set before pymavlink is imported, otherwise it speaks
MAVLink 1 until it hears MAVLink 2; every sim_bridge module imports pymavlink
through here.
"""

from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from .signing import SigningConfig, configure_signing  # noqa: E402

MAVLinkMessage = mavlink.MAVLink_message

try:  # pymavlink itself uses fastcrc when it is installed
    from fastcrc.crc16 import mcrf4xx as _mcrf4xx
except ImportError:  # pragma: no cover
    _mcrf4xx = None

V2_MAGIC = 0xFD
_SAT = mavlink.MAVLink_set_attitude_target_message
_SAT_ID = _SAT.id
_SAT_SIZE = _SAT.unpacker.size
_SAT_EXTRA = bytes([_SAT.crc_extra])


class _NullFile:
    """pymavlink wants a file to write to; the codec returns bytes instead."""

    def write(self, _data: bytes) -> None:
        return None


class LinkCodec:
    """One MAVLink endpoint: encodes our messages, decodes one peer's datagrams.

    Holds the outgoing sequence number and the signing state. ``decode`` never
    raises: a malformed frame is dropped and counted.
    """

    def __init__(self, sysid: int, compid: int, signing: SigningConfig | None = None) -> None:
        self._tx = mavlink.MAVLink(_NullFile(), srcSystem=sysid, srcComponent=compid)
        self._rx = mavlink.MAVLink(_NullFile(), srcSystem=sysid, srcComponent=compid)
        self._rx.robust_parsing = True
        self.dropped = 0
        if signing is not None:
            configure_signing(self._tx, signing, sign_outgoing=True)
            configure_signing(self._rx, signing, sign_outgoing=False)

    @property
    def source(self) -> tuple[int, int]:
        return self._tx.srcSystem, self._tx.srcComponent

    def set_source(self, sysid: int, compid: int) -> None:
        self._tx.srcSystem = sysid
        self._tx.srcComponent = compid

    def encode(self, msg: MAVLinkMessage) -> bytes:
        tx = self._tx
        data = msg.pack(tx)
        tx.seq = (tx.seq + 1) & 0xFF  # MAVLink.send would; pack alone does not
        return data

    def decode(self, data: bytes) -> list[MAVLinkMessage]:
        """Every valid frame in one datagram (a datagram holds whole frames).

        Like a robust byte-wise parser, it resynchronizes after garbage, but jumps
        from one candidate start byte to the next instead of feeding bytes one by one;
        frames failing their length, CRC or signature check are dropped and counted.
        """
        fast = self._decode_setpoint(data)
        if fast is not None:
            return [fast]
        out: list[MAVLinkMessage] = []
        i, n = 0, len(data)
        while i < n:
            j2, j1 = data.find(b"\xfd", i), data.find(b"\xfe", i)
            j = j2 if j1 < 0 or 0 <= j2 < j1 else j1
            if j < 0 or j + 8 > n:
                break
            if data[j] == V2_MAGIC:
                size = 12 + data[j + 1] + (13 if data[j + 2] & 1 else 0)
            else:
                size = 8 + data[j + 1]
            if j + size > n:
                self.dropped += 1
                i = j + 1
                continue
            try:
                msg = self._rx.decode(bytearray(data[j:j + size]))
            except Exception:  # bad CRC, signature, length: pymavlink raises MAVError
                msg = None
            if msg is None or isinstance(msg, mavlink.MAVLink_unknown):
                self.dropped += 1  # an unknown id cannot be CRC-checked: dropped, as PX4
                i = j + 1
                continue
            out.append(msg)
            i = j + size
        return out

    def _decode_setpoint(self, data: bytes) -> MAVLinkMessage | None:
        """The offboard stream's hot path: a datagram holding exactly one unsigned
        MAVLink 2 SET_ATTITUDE_TARGET, decoded without pymavlink's byte-wise parser.
        Anything else (or a signed link) returns None and takes the general path."""
        if (_mcrf4xx is None or len(data) < 12 or data[0] != 0xFD or data[2] != 0
                or self._rx.signing.secret_key is not None):
            return None
        n = data[1]
        if len(data) != 12 + n or (data[7] | data[8] << 8 | data[9] << 16) != _SAT_ID:
            return None
        if _mcrf4xx(data[1:10 + n] + _SAT_EXTRA, 0xFFFF) != (data[10 + n] | data[11 + n] << 8):
            return None
        payload = data[10:10 + n]
        if n < _SAT_SIZE:
            payload = payload + bytes(_SAT_SIZE - n)  # MAVLink 2 trims trailing zeros
        t, q0, q1, q2, q3, r, p, y, thrust, ts, tc, mask = _SAT.unpacker.unpack(
            payload[:_SAT_SIZE])
        msg = _SAT(t, ts, tc, mask, [q0, q1, q2, q3], r, p, y, thrust)
        msg._header = mavlink.MAVLink_header(_SAT_ID, 0, data[3], n, data[4], data[5], data[6])
        msg._msgbuf = bytearray(data)
        return msg
