"""A forged signed frame must not lock a signed link out.

MAVLink 2 rejects a frame whose timestamp is not newer than its stream's last one
(link id, sysid, compid). The C library (PX4) checks the signature first and only
then moves the stream's timestamp; pymavlink's ``check_signature`` stores the
timestamp *before* comparing signatures. So one frame with a wrong signature, the
victim's stream id and a timestamp an hour ahead makes every later genuine frame
"old": the link is dead (the vehicle's offboard stream, or the ground station's
telemetry). Both the emulated autopilots and the ground station decode with
pymavlink. Both verify the signature before touching ``stream_timestamps`` (the MAVLink C
library's order), each with its own implementation.
"""

from __future__ import annotations

import time

from mavlink_fuzz import codec
from pymavlink.dialects.v20 import common as mav2

from gcs.link.mav import allow_px4_unsigned, new_codec, setup_signing, signing_timestamp
from sim_bridge.autopilot.mavlink_io import LinkCodec
from sim_bridge.autopilot.signing import SigningConfig

KEY = bytes(range(32))
WRONG = bytes(range(100, 132))
HOUR_TICKS = 3600 * 100_000


def _signer(key: bytes, link_id: int, timestamp: int, sysid: int = 255, compid: int = 190):
    return codec(sysid, compid, key=key, timestamp=timestamp, link_id=link_id)


def _frames(now: int, sysid: int = 255, compid: int = 190) -> tuple[bytes, bytes, bytes]:
    """(genuine, forged with the same stream and a future timestamp, genuine later)."""
    genuine = _signer(KEY, 3, now, sysid, compid)
    msg = mav2.MAVLink_set_attitude_target_message(0, 1, 1, 7, [1, 0, 0, 0], 0, 0, 0, 0.5)
    first = msg.pack(genuine)
    forged = msg.pack(_signer(WRONG, 3, now + HOUR_TICKS, sysid, compid))
    later = msg.pack(genuine)
    return first, forged, later


def test_forged_frame_is_rejected_and_genuine_ones_pass_before_it() -> None:
    # what does work: the genuine frame passes, the forged one is dropped
    now = signing_timestamp(time.time())
    codec = LinkCodec(1, 1, SigningConfig(KEY, 0, now))
    first, forged, _ = _frames(now)
    assert [m.get_type() for m in codec.decode(first)] == ["SET_ATTITUDE_TARGET"]
    assert codec.decode(forged) == []


def test_bridge_link_survives_a_forged_future_timestamp() -> None:
    now = signing_timestamp(time.time())
    codec = LinkCodec(1, 1, SigningConfig(KEY, 0, now))
    first, forged, later = _frames(now)
    codec.decode(first)
    codec.decode(forged)
    assert [m.get_type() for m in codec.decode(later)] == ["SET_ATTITUDE_TARGET"]


def test_ground_link_survives_a_forged_future_timestamp() -> None:
    now = signing_timestamp(time.time())
    dec = new_codec(255, 190)
    setup_signing(dec, KEY, sign_outgoing=False, initial_timestamp=now, link_id=0,
                  allow_unsigned=allow_px4_unsigned)
    first, forged, later = _frames(now, sysid=1, compid=1)

    def decoded(data: bytes) -> list[str]:
        return [m.get_type() for m in dec.parse_buffer(data) or ()]

    assert decoded(first) == ["SET_ATTITUDE_TARGET"]
    assert "SET_ATTITUDE_TARGET" not in decoded(forged)
    assert decoded(later) == ["SET_ATTITUDE_TARGET"]
