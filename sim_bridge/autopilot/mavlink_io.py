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

    def set_source(self, sysid: int, compid: int) -> None:
        self._tx.srcSystem = sysid
        self._tx.srcComponent = compid

    def encode(self, msg: MAVLinkMessage) -> bytes:
        return msg.pack(self._tx)

    def decode(self, data: bytes) -> list[MAVLinkMessage]:
        out: list[MAVLinkMessage] = []
        try:
            msgs = self._rx.parse_buffer(data)
        except Exception:  # pymavlink raises assorted errors on hostile input
            self.dropped += 1
            self._rx.buf = bytearray()
            self._rx.buf_index = 0
            return out
        # a datagram holds whole frames: a trailing partial frame is garbage
        self._rx.buf = bytearray()
        self._rx.buf_index = 0
        for m in msgs or ():
            if m.get_type() == "BAD_DATA":
                self.dropped += 1
            else:
                out.append(m)
        return out
