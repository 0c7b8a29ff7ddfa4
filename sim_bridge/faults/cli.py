"""``python -m sim_bridge.faults``: run the link fault injector on its own.

Exit codes: 0 after Ctrl-C / SIGTERM / ``--duration``; 1 when a socket cannot be
bound; 2 for bad flags or values (one line on stderr).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from dataclasses import fields
from typing import NoReturn, TextIO

from .config import DIRECTIONS, DOWNLINK, UPLINK, LinkFaults, ProxyConfig, parse_address
from .proxy import LinkFaultProxy

PROG = "python -m sim_bridge.faults"
EXIT_OK, EXIT_RUNTIME, EXIT_USAGE = 0, 1, 2


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _blackout(text: str) -> tuple[float, float]:
    start, sep, end = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return (float(start), float(end))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:END seconds, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    p = _OneLineParser(
        prog=PROG,
        description="UDP proxy between a ground station and a vehicle that injects link faults.",
    )
    a = p.add_argument
    a("--listen", required=True, metavar="HOST:PORT", help="bind for the ground-station side")
    a("--forward", required=True, metavar="HOST:PORT", help="the vehicle's address")
    a("--bind-forward", default="127.0.0.1:0", metavar="HOST:PORT",
      help="local address of the vehicle-side socket (default: ephemeral loopback port)")
    a("--ground", default=None, metavar="HOST:PORT",
      help="fixed ground-station address for the downlink (default: last peer heard)")
    a("--loss", type=float, default=0.0, help="probability a datagram is dropped")
    a("--delay-ms", type=float, default=0.0, help="fixed one-way delay, ms")
    a("--jitter-ms", type=float, default=0.0, help="uniform delay spread +-, ms")
    a("--duplicate", type=float, default=0.0, help="probability of a second copy")
    a("--reorder", type=float, default=0.0, help="probability of a swap with the next datagram")
    a("--reorder-hold-ms", type=float, default=50.0,
      help="longest hold of a datagram waiting for one to swap with, ms")
    a("--corrupt", type=float, default=0.0, help="probability a datagram gets bits flipped")
    a("--corrupt-bits", type=int, default=1, help="bits flipped in a corrupted datagram")
    a("--blackout", type=_blackout, action="append", default=[], metavar="START:END",
      help="drop everything between START and END seconds after start (repeatable)")
    a("--seed", type=int, default=0, help="seed of the random streams")
    a("--direction", choices=("both", "up", "down"), default="both",
      help="which direction the faults apply to (up: ground->vehicle)")
    a("--max-queue", type=int, default=4096, help="most datagrams held per direction")
    a("--stats-interval", type=float, default=5.0,
      help="seconds between counter printouts (0: only at the end)")
    a("--duration", type=float, default=0.0, help="stop after this many seconds (0: never)")
    a("--allow-remote", action="store_true", help="permit binding non-loopback addresses")
    return p


def config_from_args(args: argparse.Namespace) -> ProxyConfig:
    """Flags -> ``ProxyConfig``; ``ValueError`` names the flag's field."""
    faults = LinkFaults(
        loss=args.loss,
        delay_s=args.delay_ms / 1e3,
        jitter_s=args.jitter_ms / 1e3,
        duplicate=args.duplicate,
        reorder=args.reorder,
        reorder_hold_s=args.reorder_hold_ms / 1e3,
        corrupt=args.corrupt,
        corrupt_bits=args.corrupt_bits,
        blackouts=args.blackout,
        seed=args.seed,
    )
    clean = LinkFaults(seed=args.seed)
    return ProxyConfig(
        listen=parse_address(args.listen, "--listen"),
        forward=parse_address(args.forward, "--forward"),
        forward_bind=parse_address(args.bind_forward, "--bind-forward"),
        ground=parse_address(args.ground, "--ground") if args.ground else None,
        uplink=faults if args.direction in ("both", "up") else clean,
        downlink=faults if args.direction in ("both", "down") else clean,
        max_queue=args.max_queue,
        allow_remote=args.allow_remote,
    )


def _report(proxy: LinkFaultProxy, out: TextIO, label: str) -> None:
    counters = proxy.counters()
    for name in DIRECTIONS:
        print(f"[{label}] {name:<8} {counters[name].summary()}", file=out, flush=True)


def main(argv: Sequence[str] | None = None, out: TextIO = sys.stdout) -> int:
    # Ctrl-C stops the proxy: started in the background by a script it inherits SIGINT
    # ignored, and Python then installs no handler (gcs.app.cli.restore_ctrl_c too)
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    parser = build_parser()
    args = parser.parse_args(argv)
    for flag in ("stats_interval", "duration"):
        if not getattr(args, flag) >= 0.0:
            parser.error(f"--{flag.replace('_', '-')}: must be >= 0")
    try:
        config = config_from_args(args)
    except ValueError as exc:
        parser.error(str(exc))
    try:
        proxy = LinkFaultProxy(config)
    except OSError as exc:
        print(f"{PROG}: error: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_RUNTIME

    stopping = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stopping.set())
    try:
        proxy.start()
        listen = "{}:{}".format(*proxy.listen_address)
        vehicle_side = "{}:{}".format(*proxy.vehicle_side_address)
        print(f"listening on {listen}, forwarding to {args.forward} from {vehicle_side}; "
              f"{UPLINK}: {_describe(config.uplink)}; {DOWNLINK}: {_describe(config.downlink)}",
              file=out, flush=True)
        _serve(proxy, args, out, stopping)
    except KeyboardInterrupt:
        pass
    finally:
        proxy.stop()
        signal.signal(signal.SIGTERM, previous)
    _report(proxy, out, "final")
    return EXIT_OK


def _serve(proxy: LinkFaultProxy, args: argparse.Namespace, out: TextIO,
           stopping: threading.Event) -> None:
    clock = proxy.clock
    next_report = args.stats_interval
    while not (args.duration and clock.now() >= args.duration):
        deadlines = [t for t in (next_report, args.duration) if t > 0]
        timeout = max(0.0, min(deadlines) - clock.now()) if deadlines else None
        if stopping.wait(timeout):
            return
        if args.stats_interval and clock.now() >= next_report:
            _report(proxy, out, f"{clock.now():7.1f}s")
            next_report += args.stats_interval


def _describe(faults: LinkFaults) -> str:
    if faults.is_clean:
        return "clean"
    default = LinkFaults()
    return " ".join(f"{f.name}={getattr(faults, f.name)}" for f in fields(LinkFaults)
                    if getattr(faults, f.name) != getattr(default, f.name))
