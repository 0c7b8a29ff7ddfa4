"""``RunViews``: batches and events reach every view in order on its worker thread; a
view that fails is dropped and said, and the others go on."""

from __future__ import annotations

from pathlib import Path

from gcs.mission import load_mission
from gcs.view.scene import RecordBuffer, SceneSpec
from gcs.view.views import RunViews

MISSION = Path(__file__).resolve().parents[2] / "mission_configs" / "paper-circle.yaml"


class Recording:
    def __init__(self, fail_at: int | None = None) -> None:
        self.calls: list[tuple[str, object]] = []
        self.row_offset = 0.0
        self.fail_at = fail_at
        self.closed = False

    def log_batch(self, batch) -> None:
        if self.fail_at is not None and len(self.calls) >= self.fail_at:
            raise RuntimeError("disk full")
        self.calls.append(("batch", (float(batch.t[0]) + self.row_offset, batch.rows)))

    def event(self, event) -> None:
        self.calls.append(("event", event["event"]))

    def close(self) -> None:
        self.closed = True


class Record:
    def __init__(self, t: float, n: int) -> None:
        import numpy as np

        self.t, self.x_l, self.x_ld = t, np.zeros(3), np.zeros(3)
        self.x_quad = self.x_quad_ref = np.zeros((n, 3))
        self.quat = np.tile([1.0, 0, 0, 0], (n, 1))
        self.thrust_n = self.tensions = self.tilt_deg = np.ones(n)
        self.sample_age = None


def test_every_row_and_event_in_order_a_failing_view_dropped(capsys) -> None:
    spec = SceneSpec.of_mission(load_mission(MISSION))
    good, bad = Recording(), Recording(fail_at=1)
    views = RunViews(sinks=[good, bad], buffer=RecordBuffer(spec, 0.5)).start()
    views.event({"t": 0.0, "event": "phase"})
    views.event({"t": 2.0, "event": "engaged"})
    for k in range(300):
        views.record(Record(k * 0.01, spec.n))
    views.close()
    rows = sum(c[1][1] for c in good.calls if c[0] == "batch")
    assert rows == 300
    kinds = list(good.calls)
    assert kinds[0] == ("event", "phase") and kinds[1] == ("event", "engaged")
    starts = [c[1][0] for c in good.calls if c[0] == "batch"]
    assert starts[0] == 2.0 and starts == sorted(starts)  # shifted to the engagement
    assert good.closed and views.errors == ["Recording: disk full"]
    assert capsys.readouterr().err.strip() == "cooplift: a view stopped: Recording: disk full"
