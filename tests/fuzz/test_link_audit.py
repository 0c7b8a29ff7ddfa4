"""The bridge's link audit on its own: real codecs, datagrams built by hand; every
rejected frame is counted once under its reason, accepted setpoints are counted, and
the report to the ground station is rate-limited."""

from __future__ import annotations

import time

from mavlink_fuzz import codec
from pymavlink.dialects.v20 import common as mav2

from sim_bridge.autopilot.mavlink_io import LinkCodec
from sim_bridge.autopilot.signing import SigningConfig
from sim_bridge.faults.audit import LinkAudit, _AuditedCodec, _frames

KEY = bytes(range(32))
WRONG = bytes(range(50, 82))


def _mav(key: bytes | None = None, link_id: int = 2, ts: int = 0):
    """The ground station's codec (sysid 255, compid 190), signing with ``key`` if given."""
    return codec(255, 190, key=key, timestamp=ts, link_id=link_id)


def _setpoint() -> mav2.MAVLink_set_attitude_target_message:
    return mav2.MAVLink_set_attitude_target_message(0, 1, 1, 7, [1, 0, 0, 0], 0, 0, 0, 0.5)


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def _audited(key: bytes | None, clock: _Clock, notes: list) -> tuple[LinkAudit, _AuditedCodec]:
    ts = int((time.time() - 1420070400) * 1e5)
    codec = LinkCodec(1, 1, SigningConfig(key, 0, ts) if key else None)
    audit = LinkAudit([key], clock, notify=lambda i, text: notes.append((i, text)),
                      notify_period_s=1.0, wall=clock)
    return audit, _AuditedCodec(codec, lambda d, m, r: audit.observe(0, d, m, r))


def test_signed_link_counts_each_rejection_by_reason() -> None:
    clock, notes = _Clock(), []
    audit, codec = _audited(KEY, clock, notes)
    ts = int((time.time() - 1420070400) * 1e5)
    good = _mav(KEY, ts=ts)
    frames = [_setpoint().pack(good) for _ in range(3)]
    for f in frames:
        assert [m.get_type() for m in codec.decode(f)] == ["SET_ATTITUDE_TARGET"]
    clock.t = 0.5
    assert codec.decode(_setpoint().pack(_mav())) == []  # unsigned
    assert codec.decode(_setpoint().pack(_mav(WRONG, ts=ts + 10))) == []  # wrong key
    assert codec.decode(frames[0]) == []  # replayed
    assert codec.decode(frames[1] + frames[2]) == []  # two replays in one datagram
    assert codec.decode(b"\xfd\x05garbage") == []
    # an unsigned HEARTBEAT passes (PX4's exception), and is not a rejection
    hb = mav2.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(_mav())
    assert [m.get_type() for m in codec.decode(hb)] == ["HEARTBEAT"]
    c = audit.counts[0]
    assert c.rejected == {"unsigned": 1, "bad_signature": 1, "replayed": 3, "malformed": 1}
    assert c.setpoints == 3 and c.setpoint_walls == [0.0, 0.0, 0.0]
    # one report at the first rejection, none again within the period
    assert len(notes) == 1 and notes[0][0] == 0 and "Rejected 1 MAVLink frames" in notes[0][1]
    clock.t = 2.0
    codec.decode(_setpoint().pack(_mav()))
    assert len(notes) == 2 and "Rejected 6 MAVLink frames" in notes[1][1]
    assert "rejected 7 frames (unsigned 2, bad signature 1, replayed 3, malformed 1)" in \
        audit.report()[0]


def test_unsigned_link_counts_malformed_and_setpoints() -> None:
    clock, notes = _Clock(), []
    audit, codec = _audited(None, clock, notes)
    plain = _mav()
    assert len(codec.decode(_setpoint().pack(plain) + _setpoint().pack(plain))) == 2
    frame = bytearray(_setpoint().pack(plain))
    frame[-1] ^= 0xFF  # wrong CRC
    assert codec.decode(bytes(frame)) == []
    assert audit.counts[0].setpoints == 2
    assert audit.counts[0].rejected["malformed"] >= 1
    assert audit.as_dict()[0]["ignored_datagrams"] == 0


def test_frame_splitter_never_loses_bytes() -> None:
    plain, v1 = _mav(), bytes([0xFE, 1, 0, 1, 1, 0, 7, 0, 0])
    data = _setpoint().pack(plain) + v1 + b"\x00junk"
    parts = _frames(data)
    assert b"".join(parts) == data and len(parts) == 3
