"""MAVLink 2 message signing as PX4 (v1.18) applies it.

With a key, every outgoing frame is signed and only correctly signed input is
accepted, except the few messages PX4 lets through unsigned (HEARTBEAT,
RADIO_STATUS, ADSB_VEHICLE, COLLISION). pymavlink checks the signature, the link
id and the monotonic timestamp per (link, sysid, compid).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

# Message ids PX4 accepts unsigned on a signed link (mavlink_sign_control.cpp).
UNSIGNED_ALLOWED_IDS = frozenset({0, 109, 246, 247})

# Signing timestamps count 10 us since 2015-01-01 00:00:00 UTC.
SIGNING_EPOCH_UNIX_S = 1420070400
NEW_STREAM_WINDOW = 6000 * 1000  # 1 min in 10 us units, as pymavlink and the C library


@dataclass(frozen=True)
class SigningConfig:
    """A 32-byte secret key, the link id we sign with, and the timestamp start.

    ``initial_timestamp`` is in 10 us units since 2015-01-01; the runtime passes
    one derived from its clock (the logic never reads the wall clock).
    """

    key: bytes
    link_id: int = 0
    initial_timestamp: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.key, bytes | bytearray) or len(self.key) != 32:
            raise ValueError("signing.key: must be 32 bytes")
        if not 0 <= self.link_id <= 255:
            raise ValueError(f"signing.link_id: must be 0..255, got {self.link_id}")


def _allow_unsigned(_mav: object, msg_id: int) -> bool:
    return msg_id in UNSIGNED_ALLOWED_IDS


def _signature_first(mav: object):
    """``check_signature`` in the order of the C library (PX4): the signature is
    verified before the stream's timestamp is looked at or moved. pymavlink stores
    the timestamp first, so one forged frame with a future timestamp would make
    every later genuine frame of that stream "old" and lock the link out."""
    signing = mav.signing

    def check_signature(msgbuf: bytearray, src_system: int, src_component: int) -> bool:
        h = hashlib.sha256()
        h.update(signing.secret_key)
        h.update(msgbuf[:-6])
        if h.digest()[:6] != bytes(msgbuf[-6:]):
            return False
        link_id = msgbuf[-13]
        timestamp = int.from_bytes(bytes(msgbuf[-12:-6]), "little")
        key = (link_id, src_system, src_component)
        last = signing.stream_timestamps.get(key)
        if last is not None and timestamp <= last:
            return False  # a replay, or out of order
        if last is None and timestamp + NEW_STREAM_WINDOW < signing.timestamp:
            return False  # a new stream far in the past
        signing.stream_timestamps[key] = timestamp
        signing.timestamp = max(signing.timestamp, timestamp)
        return True

    return check_signature


def configure_signing(mav: object, cfg: SigningConfig, sign_outgoing: bool) -> None:
    """Set up signing on a pymavlink ``MAVLink`` object."""
    mav.signing.secret_key = bytes(cfg.key)
    mav.signing.link_id = cfg.link_id
    mav.signing.timestamp = cfg.initial_timestamp
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = _allow_unsigned
    mav.check_signature = _signature_first(mav)
