"""The ``fly`` and ``bridge`` subcommands (plugged into ``gcs.app.cli.COMMANDS``).

``cooplift fly MISSION [--connect URL ...] [--tracker URL] [--out DIR] [--link-loss P]
[--link-delay-ms D] [--link-jitter-ms J] [--blackout S:E ...]``: exit 0
completed, 1 aborted (a monitor, a refusal, an infeasible mission, Ctrl-C), 2
invalid mission or arguments, 3 a link could not be established.
``cooplift bridge MISSION [--realtime|--lockstep]``: the mission's simulator and
emulated PX4 autopilots on UDP until Ctrl-C (or SIGTERM).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from gcs.exit_codes import ExitCode
from gcs.mission import MissionError, load_mission, with_overrides
from gcs.mission.schema import FaultsSpec, LinkFaultsSpec, MissionSpec

from .fly_setup import Ports

PARENT_POLL_S = 0.5


def fail(message: object, code: int) -> int:
    """Print one ``cooplift:`` line on stderr; return ``code``."""
    print(f"cooplift: {' '.join(str(message).split())}", file=sys.stderr)
    return code


_fail = fail


def parsed_arg(text: str, convert: type, expected: str, ok) -> float:
    """argparse type helper: ``convert(text)``, refused in one line unless ``ok``."""
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def seconds_arg(text: str) -> float:
    """argparse type: a positive number of seconds."""
    return parsed_arg(text, float, "a positive number of seconds", lambda v: 0.0 < v < 1e6)


_seconds = seconds_arg


def _port(text: str) -> int:
    return parsed_arg(text, int, "a UDP port in 1..65535", lambda v: 1 <= v <= 65535)


def _probability(text: str) -> float:
    return parsed_arg(text, float, "a probability in [0, 1]", lambda v: 0.0 <= v <= 1.0)


def _milliseconds(text: str) -> float:
    return parsed_arg(text, float, "a number of milliseconds >= 0", lambda v: 0.0 <= v < 1e6)


def _window(text: str) -> tuple[float, float]:
    start, sep, end = text.partition(":")
    expected = "START:END seconds with 0 <= START < END"
    bounds = parsed_arg(start, float, expected, lambda v: 0.0 <= v < 1e6), parsed_arg(
        end, float, expected, lambda v: 0.0 <= v < 1e6)
    if not sep or not bounds[0] < bounds[1]:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return bounds


def _add_ports(p: argparse.ArgumentParser) -> None:
    d = Ports()
    p.add_argument("--port-base", type=_port, default=d.vehicle_base, metavar="PORT",
                   help=f"the bridge binds PORT + i for vehicle i (default {d.vehicle_base})")
    p.add_argument("--gcs-port-base", type=_port, default=d.gcs_base, metavar="PORT",
                   help=f"and sends to PORT + i, where the ground station listens "
                        f"(default {d.gcs_base}; the load tracker sends to PORT)")
    p.add_argument("--mocap-port", type=_port, default=d.mocap, metavar="PORT",
                   help=f"the load tracker binds PORT (default {d.mocap})")


def _ports(args: argparse.Namespace) -> Ports:
    return Ports(args.port_base, args.gcs_port_base, args.mocap_port)


# --- fly ---------------------------------------------------------------------------
def configure_fly(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", type=Path, help="mission file (YAML)")
    p.add_argument("--connect", action="append", metavar="URL",
                   help="a vehicle's connection string, once per vehicle in mission order "
                        "(udpin://0.0.0.0:14540, udpout://host:port, tcp://host:port, "
                        "/dev/ttyUSB0:921600); none: the mission's connections.vehicles, "
                        "and if it has none, fly the embedded bridge in lockstep")
    p.add_argument("--tracker", metavar="URL",
                   help="the load tracker's connection string (default: the mission's "
                        "connections.load_tracker, else vehicle 0's)")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output directory (default runs/<mission>-<UTC timestamp>)")
    p.add_argument("--duration", type=_seconds, metavar="S", help="override duration_s")
    p.add_argument("--realtime", action="store_true",
                   help="run the embedded bridge in real time instead of lockstep")
    p.add_argument("--bridge-process", action="store_true",
                   help="run the embedded bridge as a child process (default: a thread of "
                        "this one; lockstep alternates the two, so a thread is faster)")
    p.add_argument("--connect-timeout", type=_seconds, default=10.0, metavar="S",
                   help="how long to wait for every vehicle's heartbeat (default 10)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.add_argument("--px4", action="store_true",
                   help="fly real PX4 SITL firmware: start `cooplift bridge MISSION --px4` and "
                        "connect to PX4's offboard ports (docs/px4.md)")
    p.add_argument("--px4-build", type=Path, metavar="DIR",
                   help="with --px4: PX4's build folder (default $COOPLIFT_PX4_BUILD)")
    p.add_argument("--px4-imu", choices=("clean", "sih"), default="clean",
                   help="with --px4: the IMU noise sent to PX4 (cooplift bridge --px4-imu)")
    from .view_cli import add_view_args

    add_view_args(p)
    g = p.add_argument_group("link faults on every vehicle link of the embedded bridge "
                             "(override the mission's faults; docs/reliability.md)")
    g.add_argument("--link-loss", type=_probability, metavar="P",
                   help="probability a datagram is lost, each direction")
    g.add_argument("--link-delay-ms", type=_milliseconds, metavar="D",
                   help="one-way delay, each direction")
    g.add_argument("--link-jitter-ms", type=_milliseconds, metavar="J",
                   help="delay spread, uniform in [-J, +J]")
    g.add_argument("--blackout", type=_window, action="append", metavar="S:E",
                   help="nothing passes from S to E seconds of the run's clock (repeatable)")
    _add_ports(p)


def with_fault_flags(spec: MissionSpec, args: argparse.Namespace) -> MissionSpec:
    """The mission with the --link-* / --blackout flags set on every vehicle link."""
    flags = {k: v for k, v in (("loss", args.link_loss),
                               ("delay_s", _ms(args.link_delay_ms)),
                               ("jitter_s", _ms(args.link_jitter_ms)),
                               ("blackouts", args.blackout)) if v is not None}
    if not flags:
        return spec
    f = spec.faults
    entries = f.per_vehicle if f.per_vehicle is not None else [f.vehicles]
    entries = [LinkFaultsSpec.model_validate(
        {**(e.model_dump(exclude_unset=True) if e is not None else {}), **flags})
        for e in entries]
    faults = FaultsSpec(vehicles=None if f.per_vehicle is not None else entries[0],
                        per_vehicle=entries if f.per_vehicle is not None else None,
                        load_tracker=f.load_tracker)
    return spec.model_copy(update={"faults": faults})


def _ms(value: float | None) -> float | None:
    return None if value is None else value / 1000.0


def _link_faults(spec: MissionSpec) -> object:
    """The embedded bridge's link faults (None: none asked; the simulator's fault
    proxies are not even imported, as when flying real vehicles)."""
    f = spec.faults
    if f.vehicles is None and f.per_vehicle is None and f.load_tracker is None:
        return None
    from gcs.app import sim_views

    return sim_views.link_faults(spec)


def run_fly(args: argparse.Namespace) -> int:
    from .fly_setup import fly_views
    from .view_cli import check_view_args

    bad_view = check_view_args(args)
    if bad_view is not None:
        return _fail(bad_view, ExitCode.INVALID)
    try:
        spec = load_mission(args.mission)
        if args.duration is not None:
            spec = with_overrides(spec, duration_s=args.duration)
        spec = with_fault_flags(spec, args)
        link_faults = _link_faults(spec)
        fv = fly_views(spec)
    except (MissionError, ValueError, OSError) as exc:
        return _fail(exc, ExitCode.INVALID)
    if args.px4:
        return _fly_px4(args, spec, fv, link_faults)
    # the mission's own connection strings unless the command line gives some
    connect = args.connect or list(spec.connections.vehicles) or None
    if connect and len(connect) != spec.n:
        return _fail(f"--connect: {args.mission} has {spec.n} vehicles, got "
                     f"{len(connect)} connection strings", ExitCode.INVALID)
    if connect and args.realtime:
        return _fail("--realtime: only for the embedded bridge (real vehicles always are)",
                     ExitCode.INVALID)
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    out = args.out if args.out is not None else Path("runs") / f"{spec.name}-{stamp}"
    return _fly_and_report(args, spec, fv, link_faults, connect, out)


def _fly_and_report(args: argparse.Namespace, spec: MissionSpec, fv: object,
                    link_faults: object, connect: list[str] | None, out: Path) -> int:
    """Fly with the parsed options, print the summary, and return the exit code."""
    from .fly import FlyOptions, fly
    from .fly_ui import ProgressBar, print_summary

    tracker = args.tracker or spec.connections.load_tracker
    bar = ProgressBar(not args.quiet, "fly")
    options = FlyOptions(out_dir=out, connect=connect, tracker=tracker,
                         view=args.view, mcap=args.mcap,
                         realtime=args.realtime, ports=_ports(args), plots=not args.no_plots,
                         progress=bar.update,
                         mission_path=args.mission if args.bridge_process else None,
                         link_faults=link_faults,
                         plan_overrides={"connect_timeout_s": args.connect_timeout})
    try:
        outcome = fly(spec, fv, options)
    except (OSError, ValueError) as exc:
        bar.close()
        return _fail(exc, ExitCode.INVALID)
    finally:
        bar.close()
    if not args.quiet:
        print_summary(outcome.metrics, out)
    r = outcome.result
    if r.exit_code != ExitCode.OK:
        _fail(f"{args.mission}: {'' if r.exit_code == ExitCode.LINK else 'aborted: '}"
              f"{r.abort_reason}", r.exit_code)
    return r.exit_code


def _fly_px4(args: argparse.Namespace, spec: MissionSpec, fv: object,
             link_faults: object) -> int:
    """``fly --px4``: the PX4 bridge as a child process, then ``fly --connect`` to PX4's
    offboard ports; PX4's estimate against the simulator's truth into metrics.json."""
    from gcs.runner.metrics import write_metrics

    from .fly import BridgeProcess
    from .px4_bridge import PX4_GCS_PORT
    from .px4_estimate import estimate_errors

    if args.connect or args.realtime or args.bridge_process:
        return _fail("--px4: starts its own PX4 instances (not with --connect, --realtime "
                     "or --bridge-process)", ExitCode.INVALID)
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    out = args.out if args.out is not None else Path("runs") / f"{spec.name}-px4-{stamp}"
    out.mkdir(parents=True, exist_ok=True)
    truth = out / "truth.csv"
    bridge_args = ["--px4", "--truth", str(truth), "--px4-imu", args.px4_imu,
                   "--sim-tlog", str(out)]
    if args.px4_build is not None:
        bridge_args += ["--px4-build", str(args.px4_build)]
    try:
        bridge = BridgeProcess(args.mission, bridge_args, out / "bridge.log", 300.0)
    except OSError as exc:
        tail = (out / "bridge.log").read_text(errors="replace").strip().splitlines()[-1:]
        return _fail(f"--px4: {exc}{': ' + tail[0] if tail else ''}", ExitCode.LINK)
    connect = [f"udpin://0.0.0.0:{PX4_GCS_PORT + i}" for i in range(spec.n)]
    try:
        code = _fly_and_report(args, spec, fv, link_faults, connect, out)
    finally:
        try:
            bridge.stop()
        except RuntimeError as exc:
            print(f"cooplift: {exc}", file=sys.stderr)
    metrics_path = out / "metrics.json"
    if metrics_path.exists() and truth.exists():
        metrics = json.loads(metrics_path.read_text())
        metrics["px4_estimate"] = estimate_errors(out / "flight.tlog", truth,
                                                  [i + 1 for i in range(spec.n)])
        write_metrics(metrics_path, metrics)
    return code


# --- bridge ------------------------------------------------------------------------
def configure_bridge(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", type=Path, help="mission file (YAML)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--realtime", dest="mode", action="store_const", const="realtime",
                      help="simulated time follows the wall clock (default)")
    mode.add_argument("--lockstep", dest="mode", action="store_const", const="lockstep",
                      help="advance one step per tick of every vehicle (docs/bridge.md)")
    p.add_argument("--exit-with-parent", action="store_true",
                   help="stop when the process that started this one exits")
    _add_ports(p)
    px4 = p.add_argument_group("real PX4 SITL firmware in the loop (docs/px4.md)")
    px4.add_argument("--px4", action="store_true",
                     help="fly the physics with PX4 SITL instances (airframe none_iris, one per "
                          "vehicle) instead of the emulated autopilots")
    px4.add_argument("--px4-build", type=Path, metavar="DIR",
                     help="PX4's build folder (build/px4_sitl_default; default "
                          "$COOPLIFT_PX4_BUILD)")
    px4.add_argument("--px4-attach", action="store_true",
                     help="do not start PX4: serve instances started by hand")
    px4.add_argument("--speed", type=seconds_arg, default=1.0, metavar="X",
                     help="simulated time per wall second (default 1: a ground station on the "
                          "wall clock flies it)")
    px4.add_argument("--duration", type=seconds_arg, metavar="S",
                     help="stop after S simulated seconds (default: at Ctrl-C)")
    px4.add_argument("--sim-tlog", type=Path, metavar="DIR",
                     help="keep both directions of each PX4 instance's simulator link as "
                          "tlogs in DIR (sim-I-to-px4.tlog, sim-I-from-px4.tlog)")
    px4.add_argument("--truth", type=Path, metavar="CSV",
                     help="write the vehicles' true positions (50 Hz, simulated time)")
    px4.add_argument("--px4-imu", choices=("clean", "sih"), default="clean",
                     help="IMU noise sent to PX4: a good IMU's (default) or PX4 SIH's "
                          "vibration-like levels while thrusting")
    from .view_cli import add_view_args

    add_view_args(p, mcap=False)


def run_bridge(args: argparse.Namespace) -> int:
    """``cooplift bridge``: Ctrl-C is how a bridge stops (exit 0), also while it is still
    loading or compiling (a parent that starts and stops one at once, ``fly
    --bridge-process`` after a failed connect, must not see an error)."""
    try:
        return _run_bridge(args)
    except KeyboardInterrupt:
        return ExitCode.OK


def _run_bridge(args: argparse.Namespace) -> int:
    from sim_bridge.bridge import LOCKSTEP, REALTIME, Bridge

    from .fly_setup import bridge_setup, fly_views
    from .kernels import prepare, warm_plant
    from .view_cli import check_view_args

    bad_view = check_view_args(args)
    if bad_view is not None:
        return _fail(bad_view, ExitCode.INVALID)
    if args.view is not None and (args.px4 or args.px4_attach):
        return _fail("--view: not with --px4 (yet): view the flight from the ground station, "
                     "cooplift fly --view", ExitCode.INVALID)
    try:
        spec = load_mission(args.mission)
        fv = fly_views(spec)
        setup = bridge_setup(spec, fv, _ports(args))
    except (MissionError, ValueError, OSError) as exc:
        return _fail(exc, ExitCode.INVALID)
    if args.px4 or args.px4_attach:
        from .px4_bridge import Px4Options, run_px4_bridge

        return run_px4_bridge(spec, fv, Px4Options(
            build=args.px4_build, attach=args.px4_attach, speed=args.speed,
            duration_s=args.duration, truth=args.truth, sim_tlog=args.sim_tlog,
            exit_with_parent=args.exit_with_parent, imu=args.px4_imu), _ports(args))
    # compile before the ports are bound and the clock runs (the endpoints line, which
    # a parent process waits for, comes only once the bridge can step at full speed)
    prepare(f"of {spec.name}'s simulator",
            [lambda: warm_plant(fv.physics, fv.rate_loops, fv.initial_state)])
    bridge = Bridge(*setup, clock_mode=LOCKSTEP if args.mode == "lockstep" else REALTIME)
    try:
        bridge.start()
    except OSError as exc:
        return _fail(exc, ExitCode.LINK)
    view = None
    if args.view is not None:
        from .bridge_view import attach_view

        view = attach_view(bridge, spec, args.view)
    print(bridge.describe(), flush=True)
    parent = os.getppid()

    def on_term(_sig: int, _frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        while bridge._thread is not None and bridge._thread.is_alive():
            time.sleep(PARENT_POLL_S)  # the bridge runs in its thread; this one waits
            if args.exit_with_parent and os.getppid() != parent:
                break
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
    try:
        bridge.stop()
    except RuntimeError as exc:
        return _fail(exc, ExitCode.FAILED)
    finally:
        if view is not None:
            view.close()
    if bridge.engine.observer_error is not None:
        _fail(f"--view: the view stopped: {bridge.engine.observer_error}", ExitCode.OK)
    return ExitCode.OK
