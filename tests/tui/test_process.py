"""The flight process launcher: argv, and the abort escalation on a child that
ignores SIGINT (a hung flight), on a real process with a manual clock."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from gcs.clock import ManualClock
from gcs.tui.process import AbortPolicy, FlightProcess, RunRequest

_STUBBORN = """
import signal, sys, time
from pathlib import Path
signal.signal(signal.SIGINT, lambda *a: Path(sys.argv[1]).open('a').write('INT\\n'))
Path(sys.argv[1]).write_text('ready\\n')
while True:
    time.sleep(0.05)
"""


def _wait(cond, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def _wait_terminated(proc: FlightProcess) -> None:
    """The escalation's SIGTERM ended the child (exit status -15)."""
    _wait(lambda: proc.poll() is not None)
    assert proc.poll() == -15


def _started_stubborn(tmp_path: Path, **policy: float
                      ) -> tuple[FlightProcess, Path, ManualClock]:
    """A started child that ignores SIGINT (it notes each in its marker file), under a
    manual clock and ``AbortPolicy(**policy)``."""
    clock = ManualClock()
    marker = tmp_path / "marker.txt"
    req = RunRequest("sim", Path("unused.yaml"), tmp_path / "out")
    proc = FlightProcess(req, clock, AbortPolicy(**policy),
                         argv=[sys.executable, "-c", _STUBBORN, str(marker)])
    proc.start()
    _wait(lambda: marker.exists())
    return proc, marker, clock


def test_argv_of_sim_and_fly(tmp_path: Path) -> None:
    sim = RunRequest("sim", Path("m.yaml"), tmp_path, duration_s=3.0, plots=False)
    assert sim.argv("py") == ["py", "-m", "gcs", "sim", "m.yaml", "--out", str(tmp_path),
                              "--duration", "3", "--quiet", "--no-plots"]
    fly = RunRequest("fly", Path("m.yaml"), tmp_path, connect=("udpin://0.0.0.0:14540",))
    assert fly.argv("py")[-2:] == ["--connect", "udpin://0.0.0.0:14540"]
    assert fly.real_vehicles and not sim.real_vehicles
    with pytest.raises(ValueError, match="mode"):
        RunRequest("hover", Path("m.yaml"), tmp_path)
    with pytest.raises(ValueError, match="connect"):
        RunRequest("sim", Path("m.yaml"), tmp_path, connect=("udp://x",))
    with pytest.raises(ValueError, match="AbortPolicy"):
        AbortPolicy(repeat_after_s=5.0, term_after_s=4.0)


def test_abort_escalates_on_a_hung_flight(tmp_path: Path) -> None:
    proc, marker, clock = _started_stubborn(tmp_path, repeat_after_s=1.0, term_after_s=2.0,
                                            kill_after_s=3.0)
    assert proc.poll() is None and proc.running
    proc.abort()
    _wait(lambda: marker.read_text().count("INT") == 1)
    clock.advance(0.5)
    proc.abort()  # pressing abort again does not restart the escalation
    assert proc.poll() is None and proc.signals_sent == ["SIGINT"]
    clock.advance(0.6)
    proc.poll()
    _wait(lambda: marker.read_text().count("INT") == 2)
    assert proc.signals_sent == ["SIGINT", "SIGINT"] and proc.running
    clock.advance(1.0)
    proc.poll()
    assert proc.signals_sent == ["SIGINT", "SIGINT", "SIGTERM"]
    _wait_terminated(proc)


def test_stderr_of_a_failed_child_is_kept(tmp_path: Path) -> None:
    req = RunRequest("sim", tmp_path / "missing.yaml", tmp_path / "out")
    proc = FlightProcess(req)
    proc.start()
    _wait(lambda: proc.poll() is not None, 60.0)
    assert proc.poll() == 2  # invalid mission
    tail = proc.stderr_tail()
    assert len(tail) == 1 and "missing.yaml" in tail[0]


def test_a_flight_still_writing_is_left_to_finish_its_abort(tmp_path: Path) -> None:
    proc, _marker, clock = _started_stubborn(tmp_path, repeat_after_s=1.0, term_after_s=2.0,
                                             kill_after_s=3.0, give_up_s=10.0)
    proc.abort()
    for _ in range(8):  # 8 s of output: alive and landing, no escalation
        clock.advance(1.0)
        proc.note_progress()
        proc.poll()
    assert proc.signals_sent == ["SIGINT"]
    clock.advance(2.5)  # past give_up_s: escalation goes on although it writes
    proc.note_progress()
    proc.poll()
    assert proc.signals_sent == ["SIGINT", "SIGINT"]
    proc.kill()


def test_pressing_abort_again_forces_the_next_step(tmp_path: Path) -> None:
    proc, _marker, clock = _started_stubborn(tmp_path, repeat_after_s=5.0, term_after_s=10.0,
                                             kill_after_s=15.0, force_interval_s=2.0)
    proc.abort()
    clock.advance(1.0)
    proc.abort()  # a double press: ignored
    assert proc.signals_sent == ["SIGINT"]
    clock.advance(1.5)
    proc.abort()
    assert proc.signals_sent == ["SIGINT", "SIGINT"]
    clock.advance(2.0)
    proc.abort()
    assert proc.signals_sent == ["SIGINT", "SIGINT", "SIGTERM"]
    _wait_terminated(proc)


def test_a_finished_flight_may_write_its_outputs_quietly(tmp_path: Path) -> None:
    proc, _marker, clock = _started_stubborn(tmp_path, repeat_after_s=1.0, term_after_s=2.0,
                                             kill_after_s=3.0, finishing_quiet_s=5.0)
    proc.abort()
    proc.note_finishing()  # its events said DONE: metrics and plots are being written
    clock.advance(4.0)
    proc.poll()
    assert proc.signals_sent == ["SIGINT"]
    clock.advance(1.5)  # silent longer than finishing_quiet_s: hung after all
    proc.poll()
    assert proc.signals_sent == ["SIGINT", "SIGINT"]
    proc.kill()


def test_a_first_run_says_it_is_compiling_while_it_does(tmp_path: Path, monkeypatch) -> None:
    """The launcher's event log shows the child's compile line while the child compiles
    (a fresh clone's first `s`/`f` is tens of seconds of it), not only after a failure."""
    from gcs.tui.model import RunModel
    from gcs.tui.sources import LiveSource

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "empty-cache"))
    mission = Path(__file__).resolve().parents[2] / "mission_configs" / "free-flying-quad.yaml"
    proc = FlightProcess(RunRequest("sim", mission, tmp_path / "out"))
    proc.start()
    source = LiveSource(RunModel(1, 20.0, ["quad1"], 255), proc)
    seen: list[str] = []
    try:
        def compiling_shown() -> bool:
            source.poll()
            seen.extend(source.model.take_new_events())
            return any("compiling the Numba kernels" in line for line in seen)

        _wait(compiling_shown, 120.0)
        assert proc.poll() is None  # shown while the child is still at it
        _wait(lambda: source.poll() or source.finished, 300.0)
    finally:
        proc.kill()
    seen.extend(source.model.take_new_events())
    assert any("kernels of free-flying-quad ready" in line for line in seen), seen
