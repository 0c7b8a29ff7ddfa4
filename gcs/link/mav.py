"""pymavlink as MAVLink 2 (common dialect) for the ground station.

The v20 dialect module is imported directly, so the link speaks MAVLink 2 from
its first frame whatever ``MAVLINK20`` says (PX4 drops extensions sent as v1).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink

MAVLinkMessage = mavlink.MAVLink_message

# PX4 accepts these unsigned even when signing is on (px4-mavlink.md section 7).
UNSIGNED_ALLOWED_IDS = frozenset({
    mavlink.MAVLINK_MSG_ID_HEARTBEAT,
    mavlink.MAVLINK_MSG_ID_RADIO_STATUS,
    mavlink.MAVLINK_MSG_ID_ADSB_VEHICLE,
    mavlink.MAVLINK_MSG_ID_COLLISION,
})

# MAVLink signing timestamps count 10 us units from 2015-01-01 00:00 UTC.
SIGNING_EPOCH_UNIX_S = 1420070400.0
SIGNING_TICKS_PER_S = 100_000
NEW_STREAM_WINDOW = 6000 * 1000  # a new stream may start at most a minute in the past

StreamKey = tuple[int, int, int]  # (link id, sysid, compid)


class _NullFile:
    """pymavlink wants a file; frames are written by the channel instead."""

    def write(self, _data: bytes) -> None:
        return None


def signing_timestamp(unix_time_s: float) -> int:
    """Unix time (s) -> MAVLink 2 signing timestamp (10 us units since 2015)."""
    return int(max(unix_time_s - SIGNING_EPOCH_UNIX_S, 0.0) * SIGNING_TICKS_PER_S)


def new_codec(sysid: int, compid: int) -> mavlink.MAVLink:
    """A pymavlink MAVLink object used as encoder or decoder, never writing itself."""
    mav = mavlink.MAVLink(_NullFile(), srcSystem=sysid, srcComponent=compid)
    mav.robust_parsing = True
    return mav


def setup_signing(mav: mavlink.MAVLink, key: bytes, *, sign_outgoing: bool,
                  initial_timestamp: int, link_id: int,
                  allow_unsigned: Callable[[mavlink.MAVLink, int], bool] | None,
                  stream_timestamps: dict[StreamKey, int] | None = None) -> None:
    """The fields pymavlink's ``mavfile.setup_signing`` sets, on a bare codec.

    ``stream_timestamps`` shared between the decoders of one channel makes replay
    protection per (link, sysid, compid) stream whatever address a frame comes from.
    """
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = allow_unsigned
    mav.signing.link_id = link_id
    mav.signing.timestamp = initial_timestamp
    if stream_timestamps is not None:
        mav.signing.stream_timestamps = stream_timestamps
    mav.check_signature = _signature_before_timestamp(mav)


def _signature_before_timestamp(mav: mavlink.MAVLink) -> Callable[[bytearray, int, int], bool]:
    """``check_signature`` in the MAVLink C library's order (PX4's): verify the
    signature before looking at or moving the stream's timestamp.

    pymavlink records the timestamp first, so a single forged frame carrying a
    future timestamp would make every genuine later frame "old" and cut the link.
    The bridge carries its own copy of this check (sim_bridge never shares code
    with the ground station, so a bug on one side cannot hide in the other).
    """
    signing = mav.signing

    def check_signature(msgbuf: bytearray, src_system: int, src_component: int) -> bool:
        digest = hashlib.sha256(signing.secret_key + bytes(msgbuf[:-6])).digest()
        if digest[:6] != bytes(msgbuf[-6:]):
            return False
        timestamp = int.from_bytes(bytes(msgbuf[-12:-6]), "little")
        key = (msgbuf[-13], src_system, src_component)
        last = signing.stream_timestamps.get(key)
        if last is not None and timestamp <= last:
            return False  # replayed or out of order
        if last is None and timestamp + NEW_STREAM_WINDOW < signing.timestamp:
            return False  # a "new" stream from far in the past: a replay
        signing.stream_timestamps[key] = timestamp
        signing.timestamp = max(signing.timestamp, timestamp)
        return True

    return check_signature


def allow_px4_unsigned(_mav: mavlink.MAVLink, msg_id: int) -> bool:
    """Unsigned-input policy mirroring PX4's: only HEARTBEAT and radio/traffic ids."""
    return msg_id in UNSIGNED_ALLOWED_IDS
