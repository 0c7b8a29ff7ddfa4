"""The ``fly`` and ``bridge`` subcommands (plugged into ``gcs.cli.COMMANDS``).

``cooplift fly MISSION [--connect URL ...] [--tracker URL] [--out DIR]``: exit 0
completed, 1 aborted (a monitor, a refusal, an infeasible mission, Ctrl-C), 2
invalid mission or arguments, 3 a link could not be established.
``cooplift bridge MISSION [--realtime|--lockstep]``: the mission's simulator and
emulated PX4 autopilots on UDP until Ctrl-C (or SIGTERM).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from gcs.mission import MissionError, load_mission, with_overrides

from .fly_setup import Ports

EXIT_OK, EXIT_ABORTED, EXIT_INVALID, EXIT_LINK = 0, 1, 2, 3
FLY_EXIT_HELP = ("  fly:    0 completed, 1 aborted by a monitor (or refused, infeasible, Ctrl-C), "
                 "2 invalid mission/arguments, 3 a link could not be established\n"
                 "  bridge: 0 stopped by Ctrl-C/SIGTERM, 1 the simulation loop failed, "
                 "2 invalid mission/arguments, 3 a port could not be bound")
PARENT_POLL_S = 0.5


def _fail(message: object, code: int) -> int:
    print(f"cooplift: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not 0.0 < value < 1e6:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a UDP port, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a UDP port in 1..65535, got {text!r}")
    return value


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
    _add_ports(p)


def run_fly(args: argparse.Namespace) -> int:
    from .fly import FlyOptions, fly
    from .fly_setup import fly_views
    from .fly_ui import ProgressBar, print_summary

    try:
        spec = load_mission(args.mission)
        if args.duration is not None:
            spec = with_overrides(spec, duration_s=args.duration)
        fv = fly_views(spec)
    except (MissionError, ValueError, OSError) as exc:
        return _fail(exc, EXIT_INVALID)
    # the mission's own connection strings unless the command line gives some
    connect = args.connect or list(spec.connections.vehicles) or None
    tracker = args.tracker or spec.connections.load_tracker
    if connect and len(connect) != spec.n:
        return _fail(f"--connect: {args.mission} has {spec.n} vehicles, got "
                     f"{len(connect)} connection strings", EXIT_INVALID)
    if connect and args.realtime:
        return _fail("--realtime: only for the embedded bridge (real vehicles always are)",
                     EXIT_INVALID)
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    out = args.out if args.out is not None else Path("runs") / f"{spec.name}-{stamp}"
    bar = ProgressBar(not args.quiet, "fly")
    options = FlyOptions(out_dir=out, connect=connect, tracker=tracker,
                         realtime=args.realtime, ports=_ports(args), plots=not args.no_plots,
                         progress=bar.update,
                         mission_path=args.mission if args.bridge_process else None,
                         plan_overrides={"connect_timeout_s": args.connect_timeout})
    try:
        outcome = fly(spec, fv, options)
    except (OSError, ValueError) as exc:
        bar.close()
        return _fail(exc, EXIT_INVALID)
    finally:
        bar.close()
    if not args.quiet:
        print_summary(outcome.metrics, out)
    r = outcome.result
    if r.exit_code != EXIT_OK:
        _fail(f"{args.mission}: {'' if r.exit_code == EXIT_LINK else 'aborted: '}"
              f"{r.abort_reason}", r.exit_code)
    return r.exit_code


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


def run_bridge(args: argparse.Namespace) -> int:
    from sim_bridge.bridge import LOCKSTEP, REALTIME, Bridge

    from .fly_setup import bridge_setup, fly_views

    try:
        spec = load_mission(args.mission)
        fv = fly_views(spec)
        setup = bridge_setup(spec, fv, _ports(args))
    except (MissionError, ValueError, OSError) as exc:
        return _fail(exc, EXIT_INVALID)
    bridge = Bridge(*setup, clock_mode=LOCKSTEP if args.mode == "lockstep" else REALTIME)
    try:
        bridge.start()
    except OSError as exc:
        return _fail(exc, EXIT_LINK)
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
        return _fail(exc, EXIT_ABORTED)
    return EXIT_OK
