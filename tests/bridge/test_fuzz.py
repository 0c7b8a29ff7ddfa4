"""Robustness: 100,000 random and mutated datagrams into each bridge port (a seeded
fuzzer) neither crash nor stall the bridge, and the vehicles keep flying."""

from __future__ import annotations

import time

import numpy as np
from bridge_gcs_client import M

from sim_bridge.runtime.presets import carrying_formation

N_PER_PORT = 100_000
BURST = 500
SEED = 20261214


def formation2(base, remote):
    return carrying_formation(2, port_base=base, remote_base=remote, mocap_port=base + 10)


def crc_frame(frame: bytearray) -> bytes:
    """Recompute the CRC of an unsigned MAVLink 2 frame after its payload was mutated."""
    from pymavlink.generator.mavcrc import x25crc

    msgid = frame[7] | frame[8] << 8 | frame[9] << 16
    n = frame[1]
    crc = x25crc(bytes(frame[1:10 + n]))
    extra = M.mavlink_map[msgid].crc_extra if msgid in M.mavlink_map else 0
    crc.accumulate(bytes([extra]))
    return bytes(frame[:10 + n]) + bytes([crc.crc & 0xFF, crc.crc >> 8])


def valid_frames(sysid: int) -> list[bytes]:
    """Frames a ground station could send, none of which may disturb the flight."""
    mav = M.MAVLink(None, srcSystem=255, srcComponent=190)
    msgs = [
        M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3),
        M.MAVLink_timesync_message(0, 123456789),
        M.MAVLink_ping_message(1, 2, 0, 0),
        M.MAVLink_param_request_read_message(sysid, 1, b"COM_OF_LOSS_T", -1),
        M.MAVLink_param_request_read_message(sysid, 1, b"", 3),
        M.MAVLink_param_request_list_message(sysid, 1),
        M.MAVLink_command_long_message(sysid, 1, 512, 0, 148, 0, 0, 0, 0, 0, 0),
        M.MAVLink_command_long_message(sysid, 1, 510, 0, 32, 0, 0, 0, 0, 0, 0),
        M.MAVLink_command_long_message(sysid + 7, 1, 400, 0, 0, 21196, 0, 0, 0, 0, 0),
        M.MAVLink_command_long_message(sysid, 1, 31999, 0, 1, 0, 0, 0, 0, 0, 0),
        M.MAVLink_set_attitude_target_message(0, sysid + 9, 1, 128, [1, 0, 0, 0], 0, 0, 0, 0.0),
        M.MAVLink_mission_request_list_message(sysid, 1, 0),
        M.MAVLink_system_time_message(0, 0),
    ]
    return [m.pack(mav) for m in msgs]


def harmless_after_mutation(frame: bytes) -> bool:
    # a re-checksummed mutation must not turn into a command for this vehicle that
    # changes its flight: keep only those addressed elsewhere or read-only ones
    msgid = frame[7] | frame[8] << 8 | frame[9] << 16
    return msgid in (0, 2, 4, 20, 21, 43, 111)


def datagrams(rng: np.random.Generator, base: list[bytes], n: int):
    for _ in range(n):
        kind = rng.integers(0, 10)
        frame = bytearray(base[rng.integers(len(base))])
        if kind < 3:  # random bytes, sometimes starting like a frame
            data = bytearray(rng.bytes(int(rng.integers(1, 300))))
            if kind == 0:
                data[0] = 0xFD
            yield bytes(data)
        elif kind < 6:  # bit flips (the CRC catches them, or the parser must cope)
            for _ in range(int(rng.integers(1, 4))):
                frame[rng.integers(len(frame))] ^= 1 << int(rng.integers(8))
            yield bytes(frame)
        elif kind < 8:  # truncated, duplicated, length byte lies
            cut = bytes(frame[: rng.integers(1, len(frame))])
            if kind == 6:
                yield cut + bytes(frame)
            else:
                frame[1] = int(rng.integers(256))
                yield bytes(frame)
        else:  # payload mutated, checksum fixed: reaches the handlers
            for _ in range(int(rng.integers(1, 4))):
                frame[10 + rng.integers(max(frame[1], 1))] = int(rng.integers(256))
            out = crc_frame(frame)
            yield out if harmless_after_mutation(out) else bytes(frame)


def test_fuzzed_ports_neither_crash_nor_stall_and_vehicles_keep_flying(start_bridge):
    bridge, gcs, setup = start_bridge(formation2, mode="realtime")
    rt = bridge.runtime
    eps = [rt.endpoints.vehicles[0][0], rt.endpoints.vehicles[1][0], rt.endpoints.mocap]
    targets = [(gcs.socks[0], ep) for ep in eps[:1]] + [(gcs.socks[1], eps[1]),
                                                         (gcs.socks[0], eps[2])]
    gcs.collect(0.5)
    x0 = bridge.engine.plant.state.x_l.copy()
    rng = np.random.default_rng(SEED)
    t0 = time.monotonic()
    for k, (sock, ep) in enumerate(targets):
        sysid = 1 + min(k, 1)
        gen = datagrams(rng, valid_frames(sysid), N_PER_PORT)
        start = ep.received
        sent = 0
        while sent < N_PER_PORT:
            for data in (next(gen) for _ in range(BURST)):
                sock.sendto(data, ep.address)
            sent += BURST
            deadline = time.monotonic() + 5.0
            while ep.received - start < sent - BURST and time.monotonic() < deadline:
                gcs.poll(0.002)  # keep our own buffers drained while the bridge works
            assert ep.received - start >= sent - BURST, f"{ep.name} stalled"
        while ep.received - start < N_PER_PORT and time.monotonic() < deadline:
            gcs.poll(0.002)
        assert ep.received - start == N_PER_PORT
    elapsed = time.monotonic() - t0
    assert bridge._thread.is_alive() and rt.handler_errors == []
    got = gcs.collect(1.5)  # telemetry still comes, at its rates
    for sysid in (1, 2):
        hbs = [m for _, m in got if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == sysid]
        att = [m for _, m in got if m.get_type() == "ATTITUDE" and m.get_srcSystem() == sysid]
        assert hbs and hbs[-1].base_mode == 0x9D and hbs[-1].custom_mode == 50593792
        assert len(att) > 100
    assert np.linalg.norm(bridge.engine.plant.state.x_l - x0) < 0.3  # still holding the load
    assert bridge.engine.fault is None
    print(f"fuzz: {3 * N_PER_PORT} datagrams in {elapsed:.1f} s")
