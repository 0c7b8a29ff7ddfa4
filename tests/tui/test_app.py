"""The app under Textual's headless pilot, with real flight processes
(``python -m gcs sim``): launching, live values, abort from the keyboard, quit
while flying, a bad mission, replay, and the 80x24 layout with a resize."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink
from textual.widgets import Input
from tui_support import fly_port_args, free_udp_base, short_mission, wait_until

from gcs.link.px4_modes import mode_name
from gcs.tui import CoopliftApp, TuiSettings
from gcs.tui.dialogs import ConfirmScreen, ConnectScreen, OpenRunScreen
from gcs.tui.followers import CsvFollower, TlogFollower
from gcs.tui.mission_screen import MissionScreen
from gcs.tui.process import AbortPolicy
from gcs.tui.run_screen import RunScreen
from gcs.tui.sources import ReplaySettings, UnixClock
from gcs.tui.widgets import LoadPanel, ResultPanel, SeriesPlot, StatusLine, VehicleTable

SIZE = (80, 24)
SLOW_S = 90.0  # bound on waits for a child process on a loaded 2-core machine


def _app(missions: Path, tmp: Path, **kw: object) -> CoopliftApp:
    return CoopliftApp(TuiSettings(paths=(missions,), runs_dir=tmp / "runs", plots=False,
                                   refresh_s=0.1, **kw))


def _status(app: CoopliftApp) -> str:
    return str(app.run_screen.query_one(StatusLine).content)


async def _ready(pilot: object, app: CoopliftApp) -> None:
    await wait_until(pilot, lambda: all(e.status != "pending" for e in app.entries), SLOW_S,
                     "preflight")


async def _simulating(pilot: object, app: CoopliftApp) -> None:
    """Preflight done, the selected mission's sim started and its first samples shown."""
    await _ready(pilot, app)
    await pilot.press("s")
    await wait_until(pilot, lambda: app.run_screen is not None
                     and app.run_screen.model.rows > 0, SLOW_S, "first samples")


def _inside(widget: object, width: int, height: int) -> bool:
    r = widget.region
    return r.width > 0 and r.height > 0 and r.right <= width and r.bottom <= height


async def test_sim_run_completes_then_replays(missions_dir: Path, tmp_path: Path,
                                             monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)  # the 3-D view is saved, not opened
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    short_mission(missions_dir, 3.0)
    app = _app(missions_dir, tmp_path, replay_pace=ReplaySettings(speed=16.0))
    async with app.run_test(size=SIZE) as pilot:
        await _ready(pilot, app)
        assert app.entries[0].startable
        await pilot.press("s")
        await wait_until(pilot, lambda: app.run_screen is not None, 5, "run screen")
        screen = app.run_screen
        await wait_until(pilot, lambda: screen.finished, SLOW_S, "the end of the run")
        out = screen.view.out_dir
        assert screen.model.exit_code == 0 and "COMPLETED" in _status(app)
        metrics = json.loads((out / "metrics.json").read_text())
        rows = CsvFollower(out / "timeseries.csv").poll()
        assert screen.model.rows == len(rows) > 0
        assert math.isclose(screen.model.elapsed, rows[-1]["t"])
        results = str(screen.query_one(ResultPanel).content)
        assert f"final error {metrics['final_load_error_m']:.3f} m" in results
        assert str(out) in results
        # the numbers shown are the last row's
        assert f"{rows[-1]['e_l_norm']:.3f}" in str(screen.query_one(LoadPanel).content)
        # v: the run as a Rerun recording (no display here: saved, its path shown)
        await pilot.press("v")
        await wait_until(pilot, lambda: any(n.startswith("3-D view saved to")
                                            for n in app.notices), SLOW_S, "the 3-D view")
        assert (out / "flight.rrd").stat().st_size > 0
        # layout at 80x24, then larger and back: nothing lost, nothing crashes
        for w, h in (SIZE, (132, 43), (100, 30), SIZE):
            await pilot.resize_terminal(w, h)
            await pilot.pause(0.2)
            for widget in (screen.query_one(StatusLine), screen.query_one(VehicleTable),
                           screen.query_one(LoadPanel), *screen.query(SeriesPlot)):
                assert _inside(widget, w, h), (widget, widget.region, (w, h))
        assert all(p.region.height >= 4 for p in screen.query(SeriesPlot))
        await pilot.resize_terminal(40, 12)  # too small to be useful, but no crash
        await pilot.pause(0.2)
        await pilot.resize_terminal(*SIZE)
        await pilot.pause(0.2)
        await pilot.press("escape")
        await wait_until(pilot, lambda: isinstance(app.screen, MissionScreen), 5, "back")
        # open that past run and replay it to the end
        await pilot.press("o")
        await wait_until(pilot, lambda: isinstance(app.screen, OpenRunScreen), 5, "open dialog")
        await pilot.pause(0.2)
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, RunScreen), 5, "replay screen")
        replay = app.screen
        assert replay.view.out_dir == out and not replay.live
        await wait_until(pilot, lambda: replay.finished, 30, "the end of the replay")
        assert replay.model.rows == len(rows) and "REPLAY DONE" in _status(app)


async def test_live_values_then_abort_from_the_keyboard(missions_dir: Path,
                                                         tmp_path: Path) -> None:
    # long enough to be still running when the keys come, however fast the machine
    # (the simulation runs at 100x real time and more)
    short_mission(missions_dir, 600.0)
    app = _app(missions_dir, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await _simulating(pilot, app)
        screen = app.run_screen
        t1, text1 = screen.model.elapsed, str(screen.query_one(LoadPanel).content)
        await wait_until(pilot, lambda: screen.model.elapsed > t1 + 0.5, SLOW_S, "more samples")
        await pilot.pause(0.3)
        assert str(screen.query_one(LoadPanel).content) != text1  # the numbers moved
        assert "RUNNING" in _status(app) and not screen.finished
        flight = app.flight
        await pilot.press("a")
        assert flight.signals_sent == ["SIGINT"]
        await wait_until(pilot, lambda: screen.finished, SLOW_S, "the aborted run's end")
        assert screen.model.exit_code == 1 and "ABORTED" in _status(app)
        assert screen.model.elapsed < 600.0 - 1.0  # stopped early, not completed
        assert any("ABORT requested" in e for e in screen.model.events)
        assert any("aborted by the operator" in e for e in screen.model.events)
        assert app.flight is None  # a new run may start


async def test_quit_while_flying_asks_then_aborts(missions_dir: Path, tmp_path: Path) -> None:
    # long enough that the (faster than real time) simulation outlasts the questions
    short_mission(missions_dir, 900.0)
    app = _app(missions_dir, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await _simulating(pilot, app)
        flight = app.flight
        await pilot.press("q")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        await pilot.press("n")
        await wait_until(pilot, lambda: isinstance(app.screen, RunScreen), 5, "no")
        assert flight.running and not flight.signals_sent
        await pilot.press("q")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        await pilot.press("y")
        assert flight.signals_sent == ["SIGINT"] and app.quit_pending
        await wait_until(pilot, lambda: not flight.running, SLOW_S, "the flight to end")
        await pilot.pause(0.5)
    assert flight.poll() == 1 and app.run_screen.model.elapsed < 150.0 - 1.0


async def test_bad_missions_show_as_errors(missions_dir: Path, tmp_path: Path) -> None:
    good = short_mission(missions_dir, 3.0, name="a-good")
    (missions_dir / "b-typo.yaml").write_text(good.read_text().replace("duration_s:", "x:"))
    # an error naming a list item: brackets that must show, not be taken as markup
    (missions_dir / "c-cable.yaml").write_text(good.read_text().replace(
        "cable_length: 1.0", "cable_length: -1.0", 1))
    app = _app(missions_dir, tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        await _ready(pilot, app)
        screen = app.screen
        assert isinstance(screen, MissionScreen)
        await pilot.press("down")
        await pilot.pause(0.2)
        detail = str(screen.query_one("#detail").content)
        assert "error" in detail and "b-typo.yaml" in detail
        assert "duration_s: missing required key" in detail
        await pilot.press("s")
        await pilot.pause(0.3)
        assert app.flight is None and isinstance(app.screen, MissionScreen)
        await pilot.press("down")
        await pilot.pause(0.2)
        shown = screen.query_one("#detail").visual.plain
        assert "c-cable.yaml: vehicles[0].cable_length" in shown
        await pilot.press("s")
        await pilot.pause(0.3)
        assert app.flight is None and isinstance(app.screen, MissionScreen)
        await pilot.press("up")
        assert any("b-typo.yaml" in n and "duration_s" in n for n in app.notices)
        # a file broken after the list was read: the flight process says why
        await pilot.press("up")
        good.write_text("vehicles: [\n")
        await pilot.press("s")
        await wait_until(pilot, lambda: app.run_screen is not None
                         and app.run_screen.finished, SLOW_S, "the failed run")
        assert app.run_screen.model.exit_code == 2
        assert "FAILED (exit 2)" in _status(app)
        assert any("a-good.yaml" in e for e in app.run_screen.model.events)


async def test_abort_from_the_keyboard_reaches_the_bridge_vehicles(missions_dir: Path,
                                                                   tmp_path: Path) -> None:
    short_mission(missions_dir, 300.0)  # a lockstep fly runs at 15x here: still flying
    app = _app(missions_dir, tmp_path, fly_args=fly_port_args(2))
    async with app.run_test(size=SIZE) as pilot:
        await _ready(pilot, app)
        await pilot.press("f")
        await wait_until(pilot, lambda: app.run_screen is not None
                         and app.run_screen.model.phase == "FLY", SLOW_S, "the FLY phase")
        screen, flight = app.run_screen, app.flight
        vehicles = screen.model.tracker.vehicles

        def flying() -> bool:
            return (sorted(vehicles) == [1, 2]
                    and all(v.armed and v.mode == "OFFBOARD" for v in vehicles.values())
                    and screen.model.rows > 0)

        await wait_until(pilot, flying, SLOW_S, "both vehicles armed in OFFBOARD")
        rows = screen.query_one(VehicleTable).row_count
        assert rows == 2
        pressed_at = UnixClock().now()
        await pilot.press("a")
        assert flight.signals_sent == ["SIGINT"]
        await wait_until(pilot, lambda: screen.finished, SLOW_S, "the aborted flight's end")
        assert screen.model.exit_code == 1 and "ABORTED" in _status(app)
        # what the vehicles said after the key press (the flight's own MAVLink log)
        out = screen.view.out_dir
        after = [r.msg for r in TlogFollower(out / "flight.tlog").poll()
                 if r.msg is not None and r.unix_time >= pressed_at]
        for sysid in (1, 2):
            acks = [m for m in after if m.get_type() == "COMMAND_ACK"
                    and m.get_srcSystem() == sysid
                    and m.command == mavlink.MAV_CMD_DO_SET_MODE
                    and m.result == mavlink.MAV_RESULT_ACCEPTED]
            assert acks, f"vehicle {sysid} acknowledged no mode change after the abort"
            modes = {mode_name(m.custom_mode) for m in after
                     if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == sysid}
            assert modes & {"AUTO.LOITER", "AUTO.LAND"}, modes
        assert any("abort" in e for e in screen.model.events)


async def test_connection_strings_need_a_confirmation(missions_dir: Path,
                                                      tmp_path: Path) -> None:
    short_mission(missions_dir, 3.0)
    base = free_udp_base(2)
    urls = (f"udpin://127.0.0.1:{base}", f"udpin://127.0.0.1:{base + 1}")  # nobody there
    app = _app(missions_dir, tmp_path, connect=urls, fly_args=("--connect-timeout", "1"))
    async with app.run_test(size=SIZE) as pilot:
        await _ready(pilot, app)
        await pilot.press("c")
        await wait_until(pilot, lambda: isinstance(app.screen, ConnectScreen), 5, "urls")
        field = app.screen.query_one(Input)
        assert field.value == " ".join(urls)
        field.value = urls[0]  # one string for two vehicles: refused in the dialog
        await pilot.press("enter")
        assert isinstance(app.screen, ConnectScreen)
        assert "expected 2 connection string(s)" in str(
            app.screen.query_one("#connect-error").content)
        field.value = " ".join(urls)
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        body = str(app.screen.query_one("#dialog-body").content)
        assert "2 real vehicle(s)" in body and all(u in body for u in urls)
        await pilot.press("enter")  # the focus is on cancel: Enter alone never arms
        await wait_until(pilot, lambda: isinstance(app.screen, MissionScreen), 5, "cancelled")
        assert app.flight is None
        await pilot.press("c")
        await wait_until(pilot, lambda: isinstance(app.screen, ConnectScreen), 5, "urls")
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        await pilot.press("y")
        await wait_until(pilot, lambda: app.run_screen is not None, 5, "launch")
        screen = app.run_screen
        assert screen.source.process.argv.count("--connect") == 2
        await wait_until(pilot, lambda: screen.finished, SLOW_S, "the link failure")
        assert screen.model.exit_code == 3 and "FAILED (exit 3)" in _status(app)
        assert any("link failure" in e for e in screen.model.events)


async def test_abort_and_quit_when_the_link_hangs(missions_dir: Path, tmp_path: Path) -> None:
    """A flight stuck on its link (vehicles that never answer, a long connect
    timeout) still aborts and the app still quits, well before that timeout."""
    short_mission(missions_dir, 3.0)
    base = free_udp_base(2)
    urls = (f"udpin://127.0.0.1:{base}", f"udpin://127.0.0.1:{base + 1}")
    hang_s = 120.0
    policy = AbortPolicy(repeat_after_s=1.0, term_after_s=2.0, kill_after_s=3.0)
    app = _app(missions_dir, tmp_path, connect=urls, abort=policy,
               fly_args=("--connect-timeout", f"{hang_s:g}"))
    async with app.run_test(size=SIZE) as pilot:
        await _ready(pilot, app)
        await pilot.press("c")
        await wait_until(pilot, lambda: isinstance(app.screen, ConnectScreen), 5, "urls")
        await pilot.press("enter")
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        await pilot.press("y")
        await wait_until(pilot, lambda: app.run_screen is not None
                         and app.run_screen.model.phase == "CONNECT", SLOW_S, "CONNECT")
        screen, flight = app.run_screen, app.flight
        started = time.monotonic()
        await pilot.press("a")
        await pilot.press("q")  # the UI answers while the flight is stuck
        await wait_until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5, "question")
        await pilot.press("y")
        await wait_until(pilot, lambda: not flight.running, 30, "the stuck flight to end")
        assert time.monotonic() - started < hang_s / 4
        await pilot.pause(0.5)
    assert flight.signals_sent[0] == "SIGINT" and flight.poll() != 0
    assert screen.model.exit_code is not None and screen.model.exit_code != 0
