"""``--view FILE.rrd``: the recording read back with Rerun's own reader (rerun.chunk)."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from gcs.view.export import read_timeseries
from gcs.view.rerun_log import TRAIL_S
from gcs.view.views import FLUSH_S

PER_CYCLE = ["world/vehicle/0", "world/vehicle/1", "world/vehicle/0/thrust",
             "world/vehicle/1/thrust", "world/cables", "world/load", "world/load/target",
             "plots/load_error", "plots/tension", "plots/thrust", "plots/tilt",
             "plots/telemetry_age"]
STATIC = ["world", "world/load/reference_path", "world/geofence", "world/vehicle/0/body",
          "world/vehicle/1/body"]
PER_BATCH = ["world/load/trail", "world/vehicle_ref/0/trail", "world/vehicle_ref/1/trail"]


def _rows(path) -> tuple[dict[str, int], set[str], list]:
    timed: dict[str, int] = defaultdict(int)
    static: set[str] = set()
    chunks = list(RrdReader(path).stream())
    for c in chunks:
        name = c.entity_path.lstrip("/")
        if c.is_static:
            static.add(name)
        else:
            timed[name] += c.num_rows
    return timed, static, chunks


def _column(chunks, entity: str, component: str) -> tuple[np.ndarray, np.ndarray]:
    """(times s, values) of one component of an entity, in time order."""
    times, values = [], []
    for c in chunks:
        if c.entity_path == "/" + entity and not c.is_static:
            rb = c.to_record_batch()
            times += [v.value / 1e9 for v in rb.column(rb.schema.get_field_index("sim_time"))]
            values += rb.column(rb.schema.get_field_index(component)).to_pylist()
    order = np.argsort(times, kind="stable")
    return np.array(times)[order], np.array(values, dtype=object)[order]


@pytest.mark.parametrize("which", ["sim_run", "fly_run"])
def test_every_entity_is_recorded_once_per_cycle(which, request) -> None:
    run = request.getfixturevalue(which)
    assert run.exit_code == 0
    _, data = read_timeseries(run.out / "timeseries.csv")
    cycles = len(data)
    assert cycles > 250  # 3 s at 100 Hz
    timed, static, _ = _rows(run.rrd)
    for entity in PER_CYCLE:
        assert timed[entity] == cycles, entity
    assert set(STATIC) <= static
    batches = timed["world/load/trail"]  # at most every FLUSH_S of run time
    assert 1 <= batches <= data[-1, 0] / FLUSH_S + 2
    for entity in PER_BATCH:
        assert timed[entity] == batches, entity


def test_the_recorded_scene_is_the_flight(sim_run) -> None:
    header, data = read_timeseries(sim_run.out / "timeseries.csv")
    _, _, chunks = _rows(sim_run.rrd)
    t, translation = _column(chunks, "world/vehicle/1", "Transform3D:translation")
    np.testing.assert_allclose(t, data[:, 0], atol=1e-9)
    cols = [header.index(f"x_Q_1_{a}") for a in "xyz"]
    got = np.array([row[0] for row in translation], dtype=float)
    np.testing.assert_allclose(got, data[:, cols], atol=1e-5)  # stored as float32
    _, quat = _column(chunks, "world/vehicle/1", "Transform3D:quaternion")
    q = np.array([row[0] for row in quat], dtype=float)  # x y z w
    wxyz = data[:, [header.index(f"q_1_{a}") for a in "wxyz"]]
    np.testing.assert_allclose(q, np.column_stack([wxyz[:, 1:], wxyz[:, 0]]), atol=1e-6)
    # one strip per cable, from the vehicle to the load
    _, strips = _column(chunks, "world/cables", "LineStrips3D:strips")
    first = np.array(strips[0], dtype=float)
    assert first.shape == (2, 2, 3)
    np.testing.assert_allclose(first[0, 1], data[0, [header.index(f"x_l_{a}") for a in "xyz"]],
                               atol=1e-5)


def test_trails_cover_the_last_seconds(sim_run) -> None:
    _, _, chunks = _rows(sim_run.rrd)
    t, strips = _column(chunks, "world/load/trail", "LineStrips3D:strips")
    points = np.array(strips[-1][0], dtype=float)
    cycles_per_s = 100
    assert len(points) <= TRAIL_S * cycles_per_s + 1
    assert len(points) >= min(t[-1], TRAIL_S) * cycles_per_s * 0.9


def test_fly_logs_its_phases(fly_run) -> None:
    timed, _, chunks = _rows(fly_run.rrd)
    events = (fly_run.out / "events.jsonl").read_text().splitlines()
    assert timed["log/phase"] == len(events)
    _, texts = _column(chunks, "log/phase", "TextLog:text")
    assert any(str(x[0]).startswith("phase") for x in texts)


def test_a_trail_keeps_only_its_last_seconds(sim_run, tmp_path, monkeypatch) -> None:
    """Exported in FLUSH_S batches with a 1 s trail: each strip is the last second."""
    import gcs.view.rerun_log as rerun_log
    from gcs.view.export import export_run

    monkeypatch.setattr(rerun_log, "TRAIL_S", 1.0)
    export_run(sim_run.out, rrd=tmp_path / "trail.rrd")
    _, _, chunks = _rows(tmp_path / "trail.rrd")
    t, strips = _column(chunks, "world/load/trail", "LineStrips3D:strips")
    assert len(t) >= 5
    for when, strip in zip(t[2:], strips[2:], strict=True):
        assert len(strip[0]) in (100, 101), when  # 1 s at 100 Hz, both ends included
