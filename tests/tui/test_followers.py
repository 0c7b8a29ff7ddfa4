"""Followers read files that are being written: only complete lines / records come
out, nothing is lost or duplicated, and a rewritten file is read again."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from gcs.runner.recorder import columns
from gcs.tui.followers import CsvFollower, JsonlFollower, TlogFollower


def _append(path: Path, data: str | bytes) -> None:
    mode = "ab" if isinstance(data, bytes) else "a"
    with path.open(mode) as f:
        f.write(data)


def test_csv_rows_only_when_complete(tmp_path: Path) -> None:
    path = tmp_path / "timeseries.csv"
    f = CsvFollower(path)
    assert f.poll() == []  # not there yet
    header = columns(2)
    _append(path, ",".join(header[:5]))
    assert f.poll() == [] and f.header == []  # header line not finished
    _append(path, "," + ",".join(header[5:]) + "\n")
    assert f.poll() == [] and f.header == header
    row = [0.01 * k for k in range(len(header))]
    text = ",".join(f"{v:.9g}" for v in row) + "\n"
    cut = len(text) // 2
    _append(path, text[:cut])
    assert f.poll() == []
    _append(path, text[cut:] + text)
    rows = f.poll()
    assert len(rows) == 2
    assert rows[0]["t"] == 0.0 and math.isclose(rows[1]["e_l_norm"], row[header.index("e_l_norm")])
    assert f.poll() == []


def test_csv_tolerates_short_rows_and_bad_cells(tmp_path: Path) -> None:
    path = tmp_path / "timeseries.csv"
    path.write_text("t,e_l_norm,T_0\n1.0,nan,oops\n2.0\n", encoding="utf-8")
    rows = CsvFollower(path).poll()
    assert rows[0]["t"] == 1.0 and math.isnan(rows[0]["e_l_norm"]) and math.isnan(rows[0]["T_0"])
    assert rows[1] == {"t": 2.0}


def test_csv_rewritten_file_is_read_again(tmp_path: Path) -> None:
    path = tmp_path / "timeseries.csv"
    path.write_text("t,a\n1,2\n3,4\n", encoding="utf-8")
    f = CsvFollower(path)
    assert [r["t"] for r in f.poll()] == [1.0, 3.0]
    path.write_text("t,b\n5,6\n", encoding="utf-8")
    assert f.poll() == [{"t": 5.0, "b": 6.0}]


def test_jsonl_partial_lines_and_garbage(tmp_path: Path) -> None:
    path = tmp_path / "events.jsonl"
    f = JsonlFollower(path)
    first = json.dumps({"t": 0.5, "from": "IDLE", "to": "ARMING"})
    _append(path, first[:10])
    assert f.poll() == []
    _append(path, first[10:] + "\nnot json\n[1, 2]\n")
    out = f.poll()
    assert out[0] == {"t": 0.5, "from": "IDLE", "to": "ARMING"}
    assert out[1] == {"message": "not json"} and out[2] == {"message": "[1, 2]"}


def _frame(sysid: int, msg: object, signed_key: bytes | None = None) -> bytes:
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)
    if signed_key is not None:
        mav.signing.secret_key = signed_key
        mav.signing.sign_outgoing = True
        mav.signing.link_id = 0
        mav.signing.timestamp = 1
    return bytes(msg.pack(mav))


def test_tlog_records_split_anywhere(tmp_path: Path) -> None:
    path = tmp_path / "flight.tlog"
    hb = mavlink.MAVLink_heartbeat_message(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4,
                                           mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 6 << 16, 4, 3)
    att = mavlink.MAVLink_attitude_message(10, 0.1, -0.2, 0.0, 0, 0, 0)
    frames = [_frame(1, hb), _frame(2, att, signed_key=bytes(32)), _frame(1, att)]
    stamps = [1_700_000_000_000_000 + 1000 * k for k in range(3)]
    blob = b"".join(struct.pack(">Q", s) + fr for s, fr in zip(stamps, frames, strict=True))
    f = TlogFollower(path)
    got = []
    for k in range(0, len(blob), 7):  # a writer flushing 7 bytes at a time
        _append(path, blob[k:k + 7])
        got += f.poll()
    assert [r.msg.get_type() for r in got] == ["HEARTBEAT", "ATTITUDE", "ATTITUDE"]
    assert [r.msg.get_srcSystem() for r in got] == [1, 2, 1]
    assert math.isclose(got[0].unix_time, stamps[0] * 1e-6)
    assert math.isclose(got[1].msg.roll, 0.1, rel_tol=1e-6)
    assert f.skipped_bytes == 0


def test_tlog_resyncs_after_garbage(tmp_path: Path) -> None:
    path = tmp_path / "flight.tlog"
    att = mavlink.MAVLink_attitude_message(10, 0.1, -0.2, 0.0, 0, 0, 0)
    good = struct.pack(">Q", 1) + _frame(1, att)
    path.write_bytes(good + b"\x00\x01\x02" + good)
    recs = TlogFollower(path).poll()
    decoded = [r for r in recs if r.msg is not None]
    assert len(decoded) == 2


def test_records_read_fields_without_decoding_and_check_crc_when_decoding() -> None:
    from gcs.tui.followers import TlogRecord

    sp = mavlink.MAVLink_set_attitude_target_message(0, 2, 1, 0, [1, 0, 0, 0], 0.1, 0, 0, 0.625)
    frame = _frame(255, sp)
    assert frame[1] < 39  # MAVLink 2 dropped the zero type_mask: the payload is truncated
    rec = TlogRecord(1.0, frame)
    assert (rec.sysid, rec.msgid) == (255, mavlink.MAVLINK_MSG_ID_SET_ATTITUDE_TARGET)
    assert rec.fields("target_system", "thrust", "type_mask") == (2, 0.625, 0)
    assert rec.msg.get_type() == "SET_ATTITUDE_TARGET" and rec.msg.target_system == 2
    damaged = bytearray(frame)
    damaged[12] ^= 0xFF  # a payload byte: the CRC no longer matches
    assert TlogRecord(1.0, bytes(damaged)).msg is None
