"""MAVLink 2 message signing as PX4 (v1.18) applies it.

With a key, every outgoing frame is signed and only correctly signed input is
accepted, except the few messages PX4 lets through unsigned (HEARTBEAT,
RADIO_STATUS, ADSB_VEHICLE, COLLISION). pymavlink checks the signature, the link
id and the monotonic timestamp per (link, sysid, compid).
"""

from __future__ import annotations

from dataclasses import dataclass

# Message ids PX4 accepts unsigned on a signed link (mavlink_sign_control.cpp).
UNSIGNED_ALLOWED_IDS = frozenset({0, 109, 246, 247})

# Signing timestamps count 10 us since 2015-01-01 00:00:00 UTC.
SIGNING_EPOCH_UNIX_S = 1420070400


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


def configure_signing(mav: object, cfg: SigningConfig, sign_outgoing: bool) -> None:
    """Set up signing on a pymavlink ``MAVLink`` object."""
    mav.signing.secret_key = bytes(cfg.key)
    mav.signing.link_id = cfg.link_id
    mav.signing.timestamp = cfg.initial_timestamp
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = _allow_unsigned
