"""The flight process: ``python -m gcs sim|fly MISSION --out DIR`` as a child.

Running the flight in its own process means a hung link can never freeze the UI,
and the abort is a signal: ``fly`` (and ``sim``) turn SIGINT into the abort to all
vehicles. A flight that is carrying out its abort keeps writing its files
(``note_progress``), and is left to finish it; one that has gone quiet for
``AbortPolicy.repeat_after_s`` gets SIGINT again (fly: hard exit, the abort sent
once), then SIGTERM, then SIGKILL (to its whole process group, so an embedded
bridge goes too); past ``give_up_s`` the escalation goes on even if it still
writes. Pressing abort again forces the next step, at most every
``force_interval_s``. Escalation advances in ``poll()``, driven by the UI's timer,
with time read from a clock object.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from gcs.clock import Clock, WallClock

# Exit codes of ``cooplift sim|fly`` (the ground-station issue).


@dataclass(frozen=True)
class AbortPolicy:
    """Seconds without output from the aborting flight before each escalation step,
    the bound after which it escalates regardless, and the least interval between
    two forced steps (a double key press must not hard-exit a landing)."""

    repeat_after_s: float = 5.0  # second SIGINT
    term_after_s: float = 10.0  # SIGTERM to the process group
    kill_after_s: float = 15.0  # SIGKILL to the process group
    give_up_s: float = 120.0
    force_interval_s: float = 2.0
    # Once the flight reports its end (phase DONE) it is only writing metrics and
    # plots: silence is then expected for this long before the first step.
    finishing_quiet_s: float = 60.0

    def __post_init__(self) -> None:
        if not 0.0 < self.repeat_after_s < self.term_after_s < self.kill_after_s:
            raise ValueError("AbortPolicy: expected 0 < repeat_after_s < term_after_s "
                             "< kill_after_s")
        if self.give_up_s <= 0.0 or self.force_interval_s < 0.0:
            raise ValueError("AbortPolicy: give_up_s must be positive and "
                             "force_interval_s not negative")


@dataclass(frozen=True)
class RunRequest:
    """What to launch. mode: 'sim' or 'fly'; connect: connection strings (fly
    against given vehicles; empty: the embedded bridge)."""

    mode: str
    mission: Path
    out_dir: Path
    duration_s: float | None = None
    connect: tuple[str, ...] = ()
    plots: bool = True
    extra_args: tuple[str, ...] = ()  # passed through to fly (e.g. --realtime, ports)

    def __post_init__(self) -> None:
        if self.mode not in ("sim", "fly"):
            raise ValueError(f"mode: expected 'sim' or 'fly', got {self.mode!r}")
        if self.connect and self.mode != "fly":
            raise ValueError("connect: connection strings are for mode 'fly'")

    @property
    def real_vehicles(self) -> bool:
        return bool(self.connect)

    def argv(self, python: str = sys.executable) -> list[str]:
        args = [python, "-m", "gcs", self.mode, str(self.mission), "--out", str(self.out_dir)]
        if self.duration_s is not None:
            args += ["--duration", f"{self.duration_s:g}"]
        args.append("--quiet")
        if not self.plots:
            args.append("--no-plots")
        for url in self.connect:
            args += ["--connect", url]
        if self.mode == "fly":
            args += list(self.extra_args)
        return args


class FlightProcess:
    """One child process and its abort escalation."""

    def __init__(self, request: RunRequest, clock: Clock | None = None,
                 policy: AbortPolicy | None = None, argv: list[str] | None = None) -> None:
        self.request = request
        self.clock = clock or WallClock()
        self.policy = policy or AbortPolicy()
        self.argv = argv if argv is not None else request.argv()
        self.proc: subprocess.Popen[bytes] | None = None
        self.abort_started: float | None = None
        self.last_progress: float | None = None
        self.last_signal: float | None = None
        self.finishing = False  # the flight said it is done (only outputs left)
        self.signals_sent: list[str] = []
        self._logs: list[IO[bytes]] = []

    @property
    def stderr_path(self) -> Path:
        return self.request.out_dir / "stderr.txt"

    @property
    def stdout_path(self) -> Path:
        return self.request.out_dir / "stdout.txt"

    def start(self) -> None:
        self.request.out_dir.mkdir(parents=True, exist_ok=True)
        out = self.stdout_path.open("wb")
        err = self.stderr_path.open("wb")
        self._logs = [out, err]
        # Own session: a Ctrl-C typed at the terminal is the UI's to handle, and
        # the whole group can be terminated at the end of an escalation.
        self.proc = subprocess.Popen(self.argv, stdin=subprocess.DEVNULL, stdout=out,
                                     stderr=err, start_new_session=True)

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc is not None else None

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    @property
    def aborting(self) -> bool:
        return self.abort_started is not None and self.running

    def _signal(self, sig: signal.Signals, group: bool) -> None:
        if not self.running:
            return
        try:
            if group:
                os.killpg(self.proc.pid, sig)
            else:
                self.proc.send_signal(sig)
        except ProcessLookupError:
            return
        self.signals_sent.append(sig.name)
        self.last_signal = self.clock.now()

    _STEPS = ((signal.SIGINT, False), (signal.SIGTERM, True), (signal.SIGKILL, True))

    def _next_step(self) -> None:
        k = len(self.signals_sent)  # 1 after the first SIGINT
        if 1 <= k <= len(self._STEPS):
            sig, group = self._STEPS[k - 1]
            self._signal(sig, group)

    def note_progress(self) -> None:
        """The flight wrote something: it is alive (its abort is under way)."""
        self.last_progress = self.clock.now()

    def note_finishing(self) -> None:
        """The flight reported its end: quiet is expected while it writes outputs."""
        self.finishing = True

    def abort(self) -> None:
        """Ask the flight to abort (SIGINT). Called again while aborting: force the
        next escalation step, if ``force_interval_s`` has passed since the last."""
        if not self.running:
            return
        if self.abort_started is None:
            self.abort_started = self.clock.now()
            self._signal(signal.SIGINT, group=False)
        elif self.clock.now() - self.last_signal >= self.policy.force_interval_s:
            self._next_step()

    def poll(self) -> int | None:
        """Exit code once exited, else None; advances an abort's escalation."""
        if self.proc is None:
            return None
        code = self.proc.poll()
        if code is not None:
            self._close_logs()
            return code
        if self.abort_started is not None:
            p = self.policy
            now = self.clock.now()
            quiet = now - max(self.abort_started, self.last_progress or self.abort_started,
                              self.last_signal)
            thresholds = (p.repeat_after_s, p.term_after_s - p.repeat_after_s,
                          p.kill_after_s - p.term_after_s)
            k = len(self.signals_sent)
            if k == 1 and self.finishing:
                thresholds = (max(p.finishing_quiet_s, p.repeat_after_s), *thresholds[1:])
            overdue = now - self.abort_started >= p.give_up_s
            if k <= len(thresholds) and (quiet >= thresholds[k - 1] or overdue
                                         and now - self.last_signal >= thresholds[k - 1]):
                self._next_step()
        return None

    def stderr_tail(self, lines: int = 5) -> list[str]:
        try:
            text = self.stderr_path.read_text(encoding="utf-8", errors="replace")
        except FileNotFoundError:
            return []
        return [ln for ln in text.splitlines() if ln.strip()][-lines:]

    def _close_logs(self) -> None:
        for f in self._logs:
            f.close()
        self._logs = []

    def kill(self) -> None:
        """Last resort when the UI itself goes away."""
        self._signal(signal.SIGKILL, group=True)
        if self.proc is not None:
            self.proc.wait()
        self._close_logs()
