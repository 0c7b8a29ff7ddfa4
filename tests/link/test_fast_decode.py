"""The per-cycle fast decoder gives what pymavlink's own parser gives, field for field.

Random field values (hypothesis) for each message it takes, packed by pymavlink with
random sources and sequence numbers, one to four frames a datagram; and every
datagram it must leave to pymavlink (another message, a signed frame, a bad CRC, a
truncated frame, MAVLink 1, garbage).
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from gcs.link.fast_decode import HOT_MESSAGES, decode_datagram
from gcs.link.mav import mavlink

F32 = st.floats(width=32, allow_nan=True, allow_infinity=True)


def _ints(bits: int, signed: bool = False):
    return st.integers(-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed \
        else st.integers(0, (1 << bits) - 1)


def _message(draw, cls):
    """Random constructor arguments from the message's own field types."""
    args = []
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))  # wire order
    for name, kind in zip(cls.fieldnames, cls.fieldtypes, strict=True):
        length = lengths[name]
        one = {"float": F32, "double": st.floats(), "uint8_t": _ints(8),
               "int8_t": _ints(8, True), "uint16_t": _ints(16), "int16_t": _ints(16, True),
               "uint32_t": _ints(32), "int32_t": _ints(32, True), "uint64_t": _ints(64),
               "int64_t": _ints(64, True)}[kind]
        if draw(st.booleans()):  # trailing zeros: MAVLink 2 trims them off the wire
            one = st.just(0.0 if "float" in kind or kind == "double" else 0)
        args.append([draw(one) for _ in range(length)] if length else draw(one))
    return cls(*args)


@st.composite
def datagrams(draw):
    frames, sent = bytearray(), []
    for _ in range(draw(st.integers(1, 4))):
        msg = _message(draw, draw(st.sampled_from(HOT_MESSAGES)))
        mav = mavlink.MAVLink(None, draw(_ints(8)), draw(_ints(8)))
        mav.seq = draw(_ints(8))
        frames += msg.pack(mav)
        sent.append(msg)
    return bytes(frames), sent


def _pymavlink(data: bytes) -> list:
    mav = mavlink.MAVLink(None, 255, 190)
    mav.robust_parsing = True  # as the link's decoders (bad frames become BAD_DATA)
    return mav.parse_buffer(data) or []


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(map(_same, a, b))
    return a == b and type(a) is type(b)


@settings(max_examples=300, deadline=None)
@given(datagrams())
def test_the_fast_path_decodes_as_pymavlink_does(datagram) -> None:
    data, _sent = datagram
    fast = decode_datagram(data)
    ref = _pymavlink(data)
    assert fast is not None and len(fast) == len(ref)
    for f, r in zip(fast, ref, strict=True):
        assert type(f) is type(r)
        for name in r.fieldnames:
            assert _same(getattr(f, name), getattr(r, name)), name
        assert (f.get_srcSystem(), f.get_srcComponent(), f.get_seq(), f.get_msgId()) == \
            (r.get_srcSystem(), r.get_srcComponent(), r.get_seq(), r.get_msgId())
        assert f.get_msgbuf() == r.get_msgbuf() and f._payload == r._payload
        assert f._crc == r._crc and f._signed is r._signed is False
        assert vars(f._header) == vars(r._header)


def _frame(msg, mav=None) -> bytes:
    return bytes(msg.pack(mav or mavlink.MAVLink(None, 1, 1)))


def test_anything_else_is_left_to_pymavlink() -> None:
    att = _frame(mavlink.MAVLink_attitude_quaternion_message(1, 1, 0, 0, 0, 0.1, 0.2, 0.3,
                                                             [0, 0, 0, 0]))
    heartbeat = _frame(mavlink.MAVLink_heartbeat_message(2, 12, 0, 0, 3, 3))
    assert decode_datagram(att) is not None
    assert decode_datagram(att + heartbeat) is None  # one frame of another message
    bad_crc = att[:-1] + bytes([att[-1] ^ 1])
    assert decode_datagram(bad_crc) is None and _pymavlink(bad_crc)[0].get_type() == "BAD_DATA"
    assert decode_datagram(att[:-3]) is None  # truncated
    assert decode_datagram(b"\x00" * 20) is None  # garbage
    signed = mavlink.MAVLink(None, 1, 1)
    signed.signing.secret_key = bytes(32)
    signed.signing.sign_outgoing = True
    assert decode_datagram(_frame(mavlink.MAVLink_command_ack_message(31011, 0), signed)) is None
    assert decode_datagram(b"\xfe" + att[1:]) is None


def _reframed(frame: bytes, payload: bytes, crc_extra: int) -> bytes:
    """``frame`` with another payload and a CRC that fits it (a peer's own framing)."""
    from fastcrc.crc16 import mcrf4xx

    head = bytes([frame[0], len(payload)]) + frame[2:10]
    crc = mcrf4xx(head[1:] + payload + bytes([crc_extra]), 0xFFFF)
    return head + payload + bytes([crc & 0xFF, crc >> 8])


def test_a_payload_longer_than_its_message_is_read_as_pymavlink_reads_it() -> None:
    """Found by tests/fuzz: a COMMAND_ACK id over 25 bytes with a good CRC."""
    ack = mavlink.MAVLink_command_ack_message
    base = _frame(ack(31011, 0, 100, 1230, 255, 190))
    forged = _reframed(base, bytes(range(1, 26)), ack.crc_extra)
    [fast], [ref] = decode_datagram(forged), _pymavlink(forged)
    assert type(fast) is type(ref) and fast.to_dict() == ref.to_dict()
