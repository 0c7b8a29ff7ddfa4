"""Seeded MAVLink datagram fuzzer for the ground station's ports (helpers of the tests).

``valid_frames`` are frames a PX4 vehicle and a motion-capture tracker send; the
generator mutates them the ways a bad link or a hostile sender would: random bytes,
bit flips, truncation, lying length bytes, wrong CRC, payloads rewritten with a
correct CRC (so they reach the decoders with arbitrary values, NaN and inf among
them), MAVLink 1 frames, frames signed with a wrong key or a random signature,
several frames in one datagram, empty and maximum-size datagrams.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator

import numpy as np
from pymavlink.dialects.v20 import common as mav2
from pymavlink.generator.mavcrc import x25crc

VEHICLE_SYSID = 1
TRACKER_SYSID = 100
TRACKER_COMPID = 197
MAX_UDP = 65507


class _Null:
    def write(self, _data: bytes) -> None:
        return None


def codec(sysid: int, compid: int, module=mav2, key: bytes | None = None,
          timestamp: int = 0, link_id: int = 0):
    mav = module.MAVLink(_Null(), srcSystem=sysid, srcComponent=compid)
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.sign_outgoing = True
        mav.signing.link_id = link_id
        mav.signing.timestamp = timestamp
    return mav


def vehicle_messages(module=mav2) -> list:
    """Messages of a PX4 vehicle, in ``module``'s protocol (v20, or v10 for MAVLink 1)."""
    m = module
    msgs = [
        m.MAVLink_heartbeat_message(2, 12, 0x9D, 4 << 16 | 3 << 24, 4, 3),
        m.MAVLink_sys_status_message(0, 0, 0, 500, 16000, -1, 90, 0, 0, 0, 0, 0, 0),
        m.MAVLink_attitude_message(10, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0),
        m.MAVLink_local_position_ned_message(10, 1.0, 2.0, -3.0, 0.1, 0.2, 0.3),
        m.MAVLink_statustext_message(4, b"Failsafe activated\t"),
        m.MAVLink_command_ack_message(176, 0),
        m.MAVLink_param_value_message(b"COM_OF_LOSS_T", 1.0, 9, 100, 3),
    ]
    if module is mav2:
        msgs += [
            m.MAVLink_attitude_quaternion_message(10, 1.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3),
            m.MAVLink_extended_sys_state_message(0, 2),
            m.MAVLink_command_ack_message(31011, 0, 100, 0, 255, 190),
            m.MAVLink_autopilot_version_message(0xFFFF, 0x01100000, 0, 0, 0, b"\0" * 8,
                                                b"\0" * 8, b"\0" * 8, 0, 0, 0),
            m.MAVLink_battery_status_message(0, 0, 0, 2500, [16000] + [65535] * 9, -1, -1,
                                             -1, 90),
            m.MAVLink_timesync_message(0, 1234),
        ]
    return msgs


def tracker_messages() -> list:
    m = mav2
    nan = float("nan")
    return [
        m.MAVLink_heartbeat_message(18, 8, 0, 0, 4, 3),
        m.MAVLink_odometry_message(10, 1, 1, 0.5, 0.5, -3.0, [1, 0, 0, 0], 0, 0, 0, nan, nan,
                                   nan, [nan] * 21, [nan] * 21, 0, 6, 100),
    ]


def pack_all(msgs: list, mav) -> list[bytes]:
    return [msg.pack(mav) for msg in msgs]


def recrc_v2(frame: bytearray) -> bytes:
    """An unsigned MAVLink 2 frame with its CRC made right again after a mutation."""
    n = frame[1]
    msgid = frame[7] | frame[8] << 8 | frame[9] << 16
    crc = x25crc(bytes(frame[1:10 + n]))
    extra = mav2.mavlink_map[msgid].crc_extra if msgid in mav2.mavlink_map else 0
    crc.accumulate(bytes([extra]))
    return bytes(frame[:10 + n]) + struct.pack("<H", crc.crc)


def datagrams(rng: np.random.Generator, unsigned: list[bytes], mav1_frames: list[bytes],
              wrong_key: list[bytes], n: int) -> Iterator[bytes]:
    """n hostile datagrams built from the given valid frames."""
    for _ in range(n):
        kind = int(rng.integers(0, 14))
        frame = bytearray(unsigned[rng.integers(len(unsigned))])
        if kind == 0:  # random bytes
            yield rng.bytes(int(rng.integers(1, 400)))
        elif kind == 1:  # random bytes behind a v2 or v1 start marker
            data = bytearray(rng.bytes(int(rng.integers(2, 300))))
            data[0] = 0xFD if rng.random() < 0.5 else 0xFE
            yield bytes(data)
        elif kind == 2:  # bit flips
            for _ in range(int(rng.integers(1, 5))):
                frame[rng.integers(len(frame))] ^= 1 << int(rng.integers(8))
            yield bytes(frame)
        elif kind == 3:  # truncated
            yield bytes(frame[: rng.integers(1, len(frame))])
        elif kind == 4:  # a truncated frame, then a whole one, in one datagram
            yield bytes(frame[: rng.integers(1, len(frame))]) + bytes(frame)
        elif kind == 5:  # the length byte lies
            frame[1] = int(rng.integers(256))
            yield bytes(frame)
        elif kind == 6:  # wrong CRC
            frame[-2:] = rng.bytes(2)
            yield bytes(frame)
        elif kind == 7:  # payload rewritten, CRC right: arbitrary values reach the decoders
            for _ in range(int(rng.integers(1, 6))):
                frame[10 + rng.integers(max(frame[1], 1))] = int(rng.integers(256))
            yield recrc_v2(frame)
        elif kind == 8:  # header fields rewritten (ids, flags, message id), CRC right
            frame[2 + rng.integers(8)] = int(rng.integers(256))
            frame[2] &= 0xFE  # stay unsigned so the CRC stands for the whole frame
            yield recrc_v2(frame)
        elif kind == 9:  # MAVLink 1, valid or mutated
            v1 = bytearray(mav1_frames[rng.integers(len(mav1_frames))])
            if rng.random() < 0.5:
                v1[rng.integers(len(v1))] ^= 1 << int(rng.integers(8))
            yield bytes(v1)
        elif kind == 10:  # signed with a wrong key, or a random signature
            signed = bytearray(wrong_key[rng.integers(len(wrong_key))])
            if rng.random() < 0.5:
                signed[-6:] = rng.bytes(6)
            yield bytes(signed)
        elif kind == 11:  # unsigned frame with the signed flag set and a made-up signature
            frame[2] |= 0x01
            yield bytes(frame) + rng.bytes(13)
        elif kind == 12:  # many frames, some broken, in one datagram
            parts = [unsigned[rng.integers(len(unsigned))] for _ in range(rng.integers(2, 40))]
            blob = bytearray(b"".join(parts))
            for _ in range(int(rng.integers(0, 4))):
                blob[rng.integers(len(blob))] ^= 0xFF
            yield bytes(blob)
        else:  # empty or maximum size
            yield b"" if rng.random() < 0.5 else rng.bytes(MAX_UDP)
