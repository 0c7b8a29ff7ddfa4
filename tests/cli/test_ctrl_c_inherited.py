"""Ctrl-C stops a command even when it was started the way a script starts a
background job (``cmd &``, ``nohup``): with SIGINT ignored, which the child inherits
and Python honours by installing no handler. Two CI runs launched that way failed
every Ctrl-C test and left the processes running."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _ignoring_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-u", *args], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=_ignoring_sigint)


def _interrupt(proc: subprocess.Popen, ready: str) -> tuple[int, str, str]:
    """Wait until ``ready`` appears on stdout, send SIGINT, collect the outcome; the
    process never outlives the test (a blocked read or a timeout kills it)."""
    try:
        seen = ""
        while ready not in seen:
            line = proc.stdout.readline()  # the command prints it within seconds
            if not line:
                break
            seen += line
        time.sleep(0.3)  # into its loop: the Ctrl-C asked of the running command
        proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            pytest.fail("SIGINT did not stop the process within 20 s")
        return proc.returncode, seen + out, err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


@pytest.mark.timeout(120)
def test_the_fault_proxy_stops_on_sigint_inherited_ignored() -> None:
    code, out, _ = _interrupt(_start(["-m", "sim_bridge.faults", "--listen", "127.0.0.1:0",
                                      "--forward", "127.0.0.1:9", "--stats-interval", "0"]),
                              "listening")
    assert code == 0, out


@pytest.mark.timeout(120)
def test_the_bridge_stops_on_sigint_inherited_ignored() -> None:
    from support.ports import free_port_bases

    base = free_port_bases(1, span=41)[0]
    code, out, err = _interrupt(_start([
        "-m", "gcs", "bridge", str(ROOT / "mission_configs" / "free-flying-quad.yaml"),
        "--realtime", "--port-base", str(base), "--gcs-port-base", str(base + 20),
        "--mocap-port", str(base + 40)]), "binds udp://")
    assert code == 0, (out, err)
