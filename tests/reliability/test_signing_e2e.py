"""MAVLink 2 signing end to end.

- ``cooplift fly`` with a key (the mission's ``bridge.signing_key_file``) flies the
  embedded bridge, and the key (raw or hex) appears in none of its outputs.
- Through the fault proxy (what a shared radio link looks like to a vehicle: every
  frame comes from the same peer), a rogue sends unsigned setpoints and a forced
  disarm, frames signed with a wrong key, and replays of the ground station's own
  signed frames read from its tlog: the autopilots reject every one (the audit names
  why), the vehicles keep flying and the mission completes, and each vehicle reports
  the attempt to the ground station (a STATUSTEXT, in its tlog). Datagrams straight
  to a vehicle's port from another address are ignored by the link's peer lock.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from pathlib import Path

import pytest
from flight_support import PAPER_CIRCLE, ROOT, flight_started, fly_faulted, free_port_bases
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mav2

N_EACH = 40  # rogue frames of each kind per vehicle
GCS_SYSID, GCS_COMPID = 255, 190
SAT_TARGET_OFFSET = 36  # SET_ATTITUDE_TARGET.target_system: after 9 four-byte fields


class _Null:
    def write(self, _b: bytes) -> None:
        return None


def _keyed_mission(tmp_path: Path, key: bytes, as_hex: bool, base: Path = PAPER_CIRCLE) -> Path:
    key_file = tmp_path / "signing.key"
    key_file.write_bytes(key.hex().encode() + b"\n" if as_hex else key)
    os.chmod(key_file, 0o600)
    mission = tmp_path / f"{base.stem}-signed.yaml"
    text = base.read_text()
    assert "bridge:" not in text
    mission.write_text(text + f"bridge: {{signing_key_file: {key_file}}}\n")
    return mission


def _assert_key_nowhere(key: bytes, out_dir: Path, *texts: str) -> None:
    needles = [key, key.hex().encode(), key.hex().upper().encode()]
    for path in out_dir.rglob("*"):
        if path.is_file():
            data = path.read_bytes()
            assert not any(n in data for n in needles), f"the key is in {path}"
    for text in texts:
        assert not any(n.decode("latin-1") in text for n in needles)


@pytest.mark.timeout(120)
@pytest.mark.parametrize("base", [ROOT / "mission_configs" / "free-flying-quad.yaml",
                                  PAPER_CIRCLE],
                         ids=["free-flying-quad", "paper-circle"])
def test_fly_with_a_key_flies_and_never_logs_it(tmp_path: Path, base: Path) -> None:
    import subprocess

    key = os.urandom(32)
    mission = _keyed_mission(tmp_path, key, as_hex=True, base=base)
    vb, gb, mp = free_port_bases(3, span=2)
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "gcs", "fly", str(mission), "--duration", "3", "--no-plots",
         "--out", str(out), "--port-base", str(vb), "--gcs-port-base", str(gb),
         "--mocap-port", str(mp)], cwd=ROOT, capture_output=True, text=True, timeout=100)
    assert proc.returncode == 0, proc.stderr
    frames = _tlog_frames(out / "flight.tlog")
    signed = [b for b in frames if b[0] == 0xFD and b[2] & 0x01]
    assert len(signed) > 0.99 * len(frames) > 100  # everything signed, both ways
    _assert_key_nowhere(key, out, proc.stdout, proc.stderr)


def _tlog_frames(path: Path) -> list[bytes]:
    log = mavutil.mavlink_connection(str(path), robust_parsing=True)
    out = []
    while (m := log.recv_match(blocking=False)) is not None:
        if m.get_type() != "BAD_DATA":
            out.append(bytes(m.get_msgbuf()))
    return out


def _rogue_frames(target: int, wrong_key: bytes) -> tuple[list[bytes], list[bytes]]:
    """(unsigned, wrongly signed) frames claiming to be the ground station."""
    plain = mav2.MAVLink(_Null(), srcSystem=GCS_SYSID, srcComponent=GCS_COMPID)
    forged = mav2.MAVLink(_Null(), srcSystem=GCS_SYSID, srcComponent=GCS_COMPID)
    forged.signing.secret_key = wrong_key
    forged.signing.sign_outgoing = True
    forged.signing.link_id = 7  # a stream of its own (see the xfail test below)
    forged.signing.timestamp = int((time.time() - 1420070400) * 1e5)
    cut = mav2.MAVLink_set_attitude_target_message(0, target, 1, 7, [1, 0, 0, 0], 0, 0, 0, 0.0)
    kill = mav2.MAVLink_command_long_message(target, 1, 400, 0, 0, 21196, 0, 0, 0, 0, 0)
    unsigned = [(kill if k % 8 == 0 else cut).pack(plain) for k in range(N_EACH)]
    wrong = [(kill if k % 8 == 0 else cut).pack(forged) for k in range(N_EACH)]
    return unsigned, wrong


def _rogue(out_dir: Path, wrong_key: bytes, log: dict):
    def attack(fb, _flight) -> None:
        deadline = time.monotonic() + 60
        while not flight_started(out_dir) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)  # the ground station has streamed for a while: frames to replay
        captured = [b for b in _tlog_frames(out_dir / "flight.tlog")
                    if b[0] == 0xFD and b[2] & 0x01 and b[5] == GCS_SYSID]
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.bind(("127.0.0.1", 0))
        for i, proxy in enumerate(fb.proxies):
            target = fb.setup[0].autopilots[i].sysid
            setpoints = [b for b in captured if (b[7] | b[8] << 8 | b[9] << 16) == 82
                         and b[10 + SAT_TARGET_OFFSET] == target]
            replays = setpoints[:N_EACH]
            unsigned, wrong = _rogue_frames(target, wrong_key)
            log[i] = {"unsigned": len(unsigned), "bad_signature": len(wrong),
                      "replayed": len(replays)}
            for batch in zip(unsigned, wrong, replays, strict=False):
                for frame in batch:
                    sock.sendto(frame, proxy.listen_address)
                time.sleep(0.01)
            # and straight at the vehicle's own port, from an address it never locked on
            bind_port = fb.setup[0].autopilots[i].bind_port
            for frame in unsigned[:10]:
                sock.sendto(frame, ("127.0.0.1", bind_port))
        sock.close()
    return attack


FREE_FLYING = ROOT / "mission_configs" / "free-flying-quad.yaml"


@pytest.mark.timeout(180)
def test_rogue_frames_are_rejected_and_reported(tmp_path: Path) -> None:
    # load-free: the cable monitors of the slung-load missions can abort a real-time
    # flight on a loaded machine, and this test is about the link (the harness signs
    # the tracker too, for the slung-load missions)
    key = os.urandom(32)
    mission = _keyed_mission(tmp_path, key, as_hex=False, base=FREE_FLYING)
    out = tmp_path / "run"
    sent: dict[int, dict[str, int]] = {}
    flight = fly_faulted(out, mission=mission, duration_s=6.0, notify=True,
                         during=_rogue(out, os.urandom(32), sent))
    assert flight.exit_code == 0, (flight.stderr, flight.metrics.get("abort_reason"))
    assert set(sent) == {0} and all(s["replayed"] == N_EACH for s in sent.values())
    for counts in flight.bridge["audit"]:
        # every rogue frame rejected, for its reason; no frame of the ground station
        assert counts["rejected"] == {"unsigned": N_EACH, "bad_signature": N_EACH,
                                      "replayed": N_EACH, "malformed": 0}, counts["rejected"]
        assert counts["ignored_datagrams"] == 10
    report = flight.bridge["report"]
    assert all(f"rejected {3 * N_EACH} frames" in line for line in report), report
    texts = [(m.get_srcSystem(), m.text) for m in _tlog_messages(out / "flight.tlog",
                                                                  "STATUSTEXT")]
    assert any(s == 1 and "Rejected" in t for s, t in texts), texts
    _assert_key_nowhere(key, out, flight.stderr)


def _tlog_messages(path: Path, kind: str) -> list:
    log = mavutil.mavlink_connection(str(path), robust_parsing=True)
    out = []
    while (m := log.recv_match(type=kind, blocking=False)) is not None:
        out.append(m)
    return out
