"""pymavlink as MAVLink 2 (common dialect) for the ground station.

The v20 dialect module is imported directly, so the link speaks MAVLink 2 from
its first frame whatever ``MAVLINK20`` says (PX4 drops extensions sent as v1).
"""

from __future__ import annotations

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
                  allow_unsigned: Callable[[mavlink.MAVLink, int], bool] | None) -> None:
    """The fields pymavlink's ``mavfile.setup_signing`` sets, on a bare codec."""
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = allow_unsigned
    mav.signing.link_id = link_id
    mav.signing.timestamp = initial_timestamp


def allow_px4_unsigned(_mav: mavlink.MAVLink, msg_id: int) -> bool:
    """Unsigned-input policy mirroring PX4's: only HEARTBEAT and radio/traffic ids."""
    return msg_id in UNSIGNED_ALLOWED_IDS
