"""One transport with its MAVLink codecs: frames in and out, peers by sysid, tlog tee.

Datagram transports are parsed one datagram at a time (a datagram holds whole
frames; a trailing partial frame is garbage); streams keep their partial frame.
Each peer address has its own decoder so a stream's partial frame never mixes
between peers; signing's per-stream timestamps are shared by all the decoders, so
a signed frame replayed from another address is still a replay.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .connection import Addr, Transport
from .fast_decode import decode_datagram
from .mav import MAVLinkMessage, allow_px4_unsigned, mavlink, new_codec, setup_signing
from .tlog import TlogWriter


@dataclass(frozen=True)
class Signing:
    """Key and initial timestamp (10 us since 2015) for one channel; link_id per channel.

    now_timestamp: the current signing timestamp from calendar time; each send takes
    max(last + 1, now) so the stamps stay monotonic and never fall behind real time
    (pymavlink alone adds 1 per frame, which drifts back a second per second at 100
    frames/s, and a receiver rejects a new stream more than a minute behind)."""

    key: bytes
    initial_timestamp: int
    link_id: int
    now_timestamp: Callable[[], int] | None = None


class Channel:
    """MAVLink over one transport. ``poll`` decodes everything pending now."""

    def __init__(self, transport: Transport, own_sysid: int, own_compid: int,
                 tlog: TlogWriter | None, signing: Signing | None,
                 max_datagrams: int) -> None:
        self.transport = transport
        self.tlog = tlog
        self._signing = signing
        self._max = max_datagrams
        self._tx = new_codec(own_sysid, own_compid)
        if signing is not None:
            setup_signing(self._tx, signing.key, sign_outgoing=True,
                          initial_timestamp=signing.initial_timestamp,
                          link_id=signing.link_id, allow_unsigned=None)
        self._rx: dict[Addr, mavlink.MAVLink] = {}
        self._stream_timestamps: dict[tuple[int, int, int], int] = {}  # shared by the decoders
        # sysid -> address it was last heard from (several vehicles on one udpin port)
        self.peer_of: dict[int, Addr] = {}
        self.bad_frames = 0
        self.unknown_ids: dict[int, int] = {}
        self.frames_in = 0
        self.frames_out = 0

    def _decoder(self, peer: Addr) -> mavlink.MAVLink:
        dec = self._rx.get(peer)
        if dec is None:
            dec = new_codec(self._tx.srcSystem, self._tx.srcComponent)
            if self._signing is not None:
                setup_signing(dec, self._signing.key, sign_outgoing=False,
                              initial_timestamp=self._signing.initial_timestamp,
                              link_id=self._signing.link_id, allow_unsigned=allow_px4_unsigned,
                              stream_timestamps=self._stream_timestamps)
            self._rx[peer] = dec
        return dec

    def poll(self, on_message: Callable[[MAVLinkMessage, Addr], None]) -> int:
        """Read every pending datagram; call ``on_message`` per good frame; return the count."""
        if self.transport.closed:
            return 0
        n = 0
        fast = self._signing is None and not self.transport.is_stream
        for data, peer in self.transport.recv(self._max):
            msgs = decode_datagram(data) if fast else None
            if msgs is None:  # anything but the per-cycle frames: pymavlink's parser
                dec = self._decoder(peer)
                msgs = dec.parse_buffer(data) or ()
                if not self.transport.is_stream:
                    dec.buf = bytearray()
                    dec.buf_index = 0
                    dec.expected_length = mavlink.HEADER_LEN_V1 + 2
            if self.tlog is not None:  # logged before any is acted on
                self.tlog.write_frames([m.get_msgbuf() for m in msgs
                                        if not isinstance(m, mavlink.MAVLink_bad_data)])
            for m in msgs:
                if isinstance(m, mavlink.MAVLink_bad_data):
                    self.bad_frames += 1
                    continue
                if isinstance(m, mavlink.MAVLink_unknown):
                    # ids outside the common dialect (PX4's EVENT 410 and friends): pymavlink
                    # decodes no header for them (source 0/0), so they are logged, not routed
                    mid = int(m.get_type().rpartition("_")[2])  # "UNKNOWN_410"
                    self.unknown_ids[mid] = self.unknown_ids.get(mid, 0) + 1
                    continue
                self.peer_of[m.get_srcSystem()] = peer
                self.frames_in += 1
                n += 1
                on_message(m, peer)
        return n

    def known_peers(self) -> list[Addr]:
        """Where a broadcast (our heartbeat) goes: the fixed peer, or everyone heard."""
        if self.transport.default_peer is not None:
            return [self.transport.default_peer]
        return list(dict.fromkeys(self.peer_of.values()))

    def peer_for(self, sysid: int) -> Addr | None:
        if self.transport.default_peer is not None:
            return self.transport.default_peer
        return self.peer_of.get(sysid)

    def send(self, msg: MAVLinkMessage, peers: list[Addr]) -> bool:
        """Encode once (one sequence number) and send to every peer; tlog it once."""
        if not peers:
            return False
        if self._signing is not None and self._signing.now_timestamp is not None:
            sig = self._tx.signing
            sig.timestamp = max(sig.timestamp, self._signing.now_timestamp())
        buf = msg.pack(self._tx)
        self._tx.seq = (self._tx.seq + 1) % 256
        sent = False
        for p in peers:
            sent = self.transport.send(buf, p) or sent
        if sent:
            self.frames_out += 1
            if self.tlog is not None:
                self.tlog.write(buf)
        return sent

    def send_to(self, msg: MAVLinkMessage, sysid: int) -> bool:
        peer = self.peer_for(sysid)
        return self.send(msg, [peer]) if peer is not None else False

    def close(self) -> None:
        self.transport.close()
