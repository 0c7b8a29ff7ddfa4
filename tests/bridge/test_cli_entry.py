"""``bridge_command``: endpoints printed, SIGTERM stops it cleanly, a busy port exits 3."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time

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
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT.format(base=27580, remote=27540)],
                            stdout=subprocess.PIPE, text=True)
    try:
        lines = [proc.stdout.readline() for _ in range(3)]
        assert "realtime" in lines[0]
        assert "udp://127.0.0.1:27580" in lines[1] and "27540" in lines[1]
        assert "udp://127.0.0.1:27581" in lines[2]
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        rest, _ = proc.communicate(timeout=10)
        assert proc.returncode == 0 and "stopped" in rest
    finally:
        proc.kill()


def test_bridge_command_exits_3_when_a_port_is_taken(capsys):
    busy = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    busy.bind(("127.0.0.1", 27680))
    try:
        s = ground_vehicles(1, port_base=27680, remote_base=27640)
        assert bridge_command(*s.args(), realtime=True) == EXIT_PORT_IN_USE
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "27680" in err
    finally:
        busy.close()
