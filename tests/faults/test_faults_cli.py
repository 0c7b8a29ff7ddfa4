"""``python -m sim_bridge.faults`` as a user runs it: a real process, real sockets."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from faults_support import drain, tagged, udp_socket

from sim_bridge.faults import LinkFaults, ProxyConfig
from sim_bridge.faults.cli import build_parser, config_from_args

ROOT = Path(__file__).resolve().parents[2]
CMD = [sys.executable, "-m", "sim_bridge.faults"]


def free_port() -> int:
    sock = udp_socket()
    port = sock.getsockname()[1]
    sock.close()
    return port


def start(args: list[str]) -> subprocess.Popen:
    proc = subprocess.Popen([*CMD, *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    assert first.startswith("listening on"), first + proc.stderr.read()
    return proc


@pytest.mark.parametrize("argv", [
    ["--forward", "127.0.0.1:14580"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--loss", "1.5"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--delay-ms", "-3"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--blackout", "5"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--blackout", "5:4"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1", "--loss", "0.1"],
    ["--listen", "0.0.0.0:14540", "--forward", "127.0.0.1:14580"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--jitter-ms", "x"],
    ["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:14580", "--no-such-flag"],
])
def test_bad_flags_one_line_exit_2(argv):
    proc = subprocess.run([*CMD, *argv], cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "error" in proc.stderr


def test_flags_build_the_config():
    args = build_parser().parse_args([
        "--listen", "127.0.0.1:14540", "--forward", "localhost:14580", "--loss", "0.1",
        "--delay-ms", "20", "--jitter-ms", "5", "--duplicate", "0.01", "--reorder", "0.02",
        "--corrupt", "0.001", "--blackout", "3:4", "--blackout", "1:2", "--seed", "7",
        "--direction", "up",
    ])
    cfg = config_from_args(args)
    assert isinstance(cfg, ProxyConfig)
    assert cfg.listen == ("127.0.0.1", 14540) and cfg.forward == ("127.0.0.1", 14580)
    assert cfg.uplink == LinkFaults(loss=0.1, delay_s=0.02, jitter_s=0.005, duplicate=0.01,
                                    reorder=0.02, corrupt=0.001, blackouts=[(1, 2), (3, 4)],
                                    seed=7)
    assert cfg.downlink.is_clean


@pytest.mark.timeout(30)
def test_runs_prints_progress_and_final_counters():
    vehicle, ground = udp_socket(), udp_socket()
    port = free_port()
    try:
        proc = start(["--listen", f"127.0.0.1:{port}", "--forward",
                      "{}:{}".format(*vehicle.getsockname()), "--loss", "0.5", "--seed", "1",
                      "--stats-interval", "0.4", "--duration", "1.5"])
        for k in range(200):
            ground.sendto(tagged(k), ("127.0.0.1", port))
            if k % 20 == 0:
                drain(vehicle, wait_s=0.01)  # keep our receive buffer from overflowing
        got = len(drain(vehicle, wait_s=0.2))
        out, err = proc.communicate(timeout=20)
    finally:
        vehicle.close()
        ground.close()
    assert proc.returncode == 0, err
    assert len(re.findall(r"^\[\s*[\d.]+s\] uplink", out, re.M)) >= 2  # periodic progress
    final = re.search(r"^\[final\] uplink .*rx=(\d+) tx=(\d+) .*drop=(\d+)", out, re.M)
    assert final, out
    rx, tx, drop = map(int, final.groups())
    assert rx == 200 and tx + drop == 200 and 60 < drop < 140
    assert got > 0


@pytest.mark.timeout(30)
def test_ctrl_c_prints_counters_and_exits_0():
    proc = start(["--listen", "127.0.0.1:0", "--forward", "127.0.0.1:9", "--stats-interval", "0"])
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert re.search(r"^\[final\] uplink +rx=0", out, re.M)
    assert re.search(r"^\[final\] downlink +rx=0", out, re.M)
