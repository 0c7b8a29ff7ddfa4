"""``bridge_command``: endpoints printed, SIGTERM stops it cleanly, a busy port exits 3."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time

from support.ports import free_port_bases

from sim_bridge.cli_entry import EXIT_PORT_IN_USE, bridge_command
from sim_bridge.runtime.presets import ground_vehicles

SCRIPT = """
import sys
from sim_bridge.cli_entry import bridge_command
from sim_bridge.runtime.presets import ground_vehicles
s = ground_vehicles(2, port_base={base}, remote_base={remote})
sys.exit(bridge_command(*s.args(), realtime=True, out=lambda t: print(t, flush=True)))
"""


def test_bridge_command_prints_endpoints_and_stops_on_sigterm():
    base, remote = free_port_bases(2, 2)
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT.format(base=base, remote=remote)],
                            stdout=subprocess.PIPE, text=True)
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        assert "realtime" in lines[0]
        assert f"udp://127.0.0.1:{base}" in lines[1] and str(remote) in lines[1]
        assert f"udp://127.0.0.1:{base + 1}" in lines[2]
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        rest, _ = proc.communicate(timeout=10)
        assert proc.returncode == 0 and "stopped" in rest
    finally:
        proc.kill()


def test_bridge_command_exits_3_when_a_port_is_taken(capsys):
    base, remote = free_port_bases(2)
    busy = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    busy.bind(("127.0.0.1", base))
    try:
        s = ground_vehicles(1, port_base=base, remote_base=remote)
        assert bridge_command(*s.args(), realtime=True) == EXIT_PORT_IN_USE
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and str(base) in err
    finally:
        busy.close()
