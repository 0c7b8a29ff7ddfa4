"""``--mcap FILE`` and ``cooplift export RUN_DIR --mcap``: read back with the mcap
library's reader (and its protobuf decoder for Foxglove's schemas)."""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from pymavlink import mavutil

from gcs.app.cli import main
from gcs.view.export import read_events, read_timeseries
from gcs.view.timeline import engaged_time

SCHEMAS = {"/tf": "foxglove.FrameTransform", "/scene": "foxglove.SceneUpdate",
           "/scene/static": "foxglove.SceneUpdate", "/poses": "foxglove.PosesInFrame",
           "/metrics": "cooplift.CycleMetrics", "/events": "foxglove.Log"}
PER_CYCLE = ["/scene", "/poses", "/metrics"]


class JsonDecoderFactory(McapDecoderFactory):
    """The JSON channels (metrics, MAVLink frames) as dicts."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def _read(path: Path) -> tuple[dict[str, str], dict[str, list[int]], dict[str, list]]:
    """topic -> schema name, topic -> log times, topic -> decoded messages (first 3)."""
    schemas: dict[str, str] = {}
    times: dict[str, list[int]] = defaultdict(list)
    decoded: dict[str, list] = defaultdict(list)
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        for schema, channel, message, proto in reader.iter_decoded_messages(log_time_order=False):
            schemas[channel.topic] = schema.name if schema is not None else ""
            times[channel.topic].append(message.log_time)
            if len(decoded[channel.topic]) < 3 or channel.topic == "/scene":
                decoded[channel.topic].append(proto)
    return schemas, times, decoded


def _tlog_frames(path: Path) -> int:
    log = mavutil.mavlink_connection(str(path), dialect="common", robust_parsing=True)
    count = 0
    while (msg := log.recv_match()) is not None:
        count += msg.get_type() != "BAD_DATA"
    return count


@pytest.mark.parametrize("which", ["sim_run", "fly_run"])
def test_every_channel_present_monotonic_one_message_per_cycle(which, request) -> None:
    run = request.getfixturevalue(which)
    _, data = read_timeseries(run.out / "timeseries.csv")
    schemas, times, _ = _read(run.mcap)
    for topic, name in SCHEMAS.items():
        if topic == "/events" and which == "sim_run":
            continue  # sim has no events
        assert schemas.get(topic) == name, topic
    for topic, stamps in times.items():
        assert np.all(np.diff(stamps) >= 0), f"{topic}: log times go back"
    for topic in PER_CYCLE:
        assert len(times[topic]) == len(data), topic
    # on the run's time: a fly's rows count from its engagement
    events = read_events(run.out / "events.jsonl")
    offset = engaged_time(events) or 0.0
    assert (offset > 0) == (which == "fly_run")
    np.testing.assert_array_equal(times["/scene"],
                                  np.rint((data[:, 0] + offset) * 1e9).astype(np.int64))
    assert len(times["/scene/static"]) == 1
    if events:  # the MAVLink frames span the run, as the events do
        frames = np.concatenate([v for k, v in times.items() if k.startswith("/mavlink/")])
        assert frames.min() == 0
        assert abs(frames.max() / 1e9 - max(e["t"] for e in events)) < 1e-6


def test_fly_mcap_has_every_tlog_frame_and_event(fly_run) -> None:
    _, times, decoded = _read(fly_run.mcap)
    mavlink = {t: len(v) for t, v in times.items() if t.startswith("/mavlink/")}
    assert {"/mavlink/HEARTBEAT", "/mavlink/SET_ATTITUDE_TARGET",
            "/mavlink/ATTITUDE_QUATERNION", "/mavlink/ODOMETRY"} <= set(mavlink)
    assert sum(mavlink.values()) == _tlog_frames(fly_run.out / "flight.tlog")
    events = (fly_run.out / "events.jsonl").read_text().splitlines()
    assert len(times["/events"]) == len(events)
    hb = decoded["/mavlink/HEARTBEAT"][0]
    assert {"sysid", "compid", "custom_mode"} <= set(hb)


def test_the_scene_is_the_flight(sim_run) -> None:
    header, data = read_timeseries(sim_run.out / "timeseries.csv")
    _, _, decoded = _read(sim_run.mcap)
    k = 100
    scene = decoded["/scene"][k]
    by_id = {e.id: e for e in scene.entities}
    assert set(by_id) == {"vehicle0", "vehicle1", "cables", "load"}
    p = by_id["vehicle1"].cubes[0].pose.position
    np.testing.assert_allclose([p.x, p.y, p.z],
                               data[k, [header.index(f"x_Q_1_{a}") for a in "xyz"]])
    arrow = by_id["vehicle1"].arrows[0]
    assert arrow.shaft_length == pytest.approx(0.02 * data[k, header.index("thrust_1")])
    cable = by_id["cables"].lines[0]
    assert len(cable.points) == 4 and len(cable.colors) == 4
    load = by_id["load"].spheres[0].pose.position
    np.testing.assert_allclose([load.x, load.y, load.z],
                               data[k, [header.index(f"x_l_{a}") for a in "xyz"]])


def test_export_rebuilds_the_live_file(sim_run, tmp_path) -> None:
    out = tmp_path / "again.mcap"
    assert main(["export", str(sim_run.out), "--mcap", str(out), "--rrd",
                 str(tmp_path / "again.rrd")]) == 0
    _, live, _ = _read(sim_run.mcap)
    _, again, _ = _read(out)
    for topic in PER_CYCLE:
        assert again[topic] == live[topic], topic
    assert (tmp_path / "again.rrd").stat().st_size > 0


def test_export_of_a_fly_run_defaults_into_the_run_folder(fly_run, capsys) -> None:
    assert main(["export", str(fly_run.out), "--mcap"]) == 0
    line = capsys.readouterr().out
    assert "MAVLink frames" in line and str(fly_run.out / "flight.mcap") in line
    _, times, _ = _read(fly_run.out / "flight.mcap")
    assert len(times["/scene"]) == len(read_timeseries(fly_run.out / "timeseries.csv")[1])
