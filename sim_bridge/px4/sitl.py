"""PX4 SITL instances from a build folder, one per vehicle, as external-simulator
airframes (``10016_none_iris``) with the mission's airframe in their parameters.

Instance i: ``bin/px4 -i i -d etc`` run in its own working directory (PX4 writes
its parameters, dataman and ULog logs there), ``MAV_SYS_ID = i + 1``, offboard
MAVLink on UDP 14580 + i sending to 14540 + i, simulator TCP client to 4560 + i.
Parameters go in as ``PX4_PARAM_<NAME>`` environment variables, which PX4's rcS
applies after its airframe defaults (``init.d-posix/rcS``). PX4 itself is built
outside this project; ``COOPLIFT_PX4_BUILD`` or ``--px4-build`` names the folder.
"""

from __future__ import annotations

import os
import signal
import subprocess
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..autopilot.rate_loop import RateLoopParams
from ..physics.params import QuadrotorParams

AIRFRAME_MODEL = "none_iris"  # PX4 SITL's external-simulator quad (airframe 10016)
BUILD_ENV = "COOPLIFT_PX4_BUILD"


def build_folder(path: str | Path | None) -> Path:
    """The PX4 build folder (``.../build/px4_sitl_default``); ValueError in one line."""
    raw = path if path is not None else os.environ.get(BUILD_ENV)
    if not raw:
        raise ValueError(f"--px4-build: no PX4 SITL build given (or {BUILD_ENV} set)")
    folder = Path(raw).expanduser()
    if not (folder / "bin" / "px4").is_file() or not (folder / "etc").is_dir():
        raise ValueError(f"--px4-build: {folder} is not a PX4 SITL build folder "
                         "(no bin/px4 and etc/)")
    return folder


def airframe_params(quad: QuadrotorParams, gravity: float,
                    rate_loop: RateLoopParams) -> dict[str, float]:
    """PX4 parameters stating the plant's airframe: the allocation geometry (rotor
    positions and torque coefficients, PX4 quad-X order and spins), the thrust curve,
    the rate controller the emulated PX4 runs (the same PX4 names), and the hover
    thrust as a starting point of PX4's hover-thrust estimator."""
    thr_mdl_fac = rate_loop.thr_mdl_fac
    d = quad.arm_length / np.sqrt(2.0)
    px = (d, -d, d, -d)
    py = (d, -d, -d, d)
    km = (1.0, 1.0, -1.0, -1.0)  # + counter-clockwise seen from above (PX4's sign)
    params: dict[str, float] = {f.name.upper(): float(getattr(rate_loop, f.name))
                                for f in fields(rate_loop)}
    params["CA_ROTOR_COUNT"] = 4
    for i in range(4):
        params[f"CA_ROTOR{i}_PX"] = px[i]
        params[f"CA_ROTOR{i}_PY"] = py[i]
        params[f"CA_ROTOR{i}_KM"] = km[i] * quad.yaw_moment_coeff
    share = quad.mass * gravity / (4.0 * quad.motor_thrust_max)  # thrust fraction at hover
    f = thr_mdl_fac  # command u with f u^2 + (1 - f) u = share
    hover = share if f <= 0.0 else (-(1 - f) + np.sqrt((1 - f) ** 2 + 4 * f * share)) / (2 * f)
    params["MPC_THR_HOVER"] = float(np.clip(hover, 0.1, 0.8))
    return params


class Px4Instance:
    """One PX4 SITL process; ``stop`` ends it (SIGTERM, then SIGKILL)."""

    def __init__(self, build: Path, index: int, params: Mapping[str, float], workdir: Path) -> None:
        self.index = index
        self.workdir = workdir
        workdir.mkdir(parents=True, exist_ok=True)
        env = dict(os.environ, PX4_SIM_MODEL=AIRFRAME_MODEL)
        for name, value in params.items():
            env[f"PX4_PARAM_{name}"] = f"{value:.6g}"
        self.log_path = workdir / "px4.log"
        self._log = self.log_path.open("wb")
        self.proc = subprocess.Popen([str(build / "bin" / "px4"), "-i", str(index), "-d",
                                      str(build / "etc")], cwd=workdir, env=env,
                                     stdin=subprocess.DEVNULL, stdout=self._log,
                                     stderr=subprocess.STDOUT, start_new_session=True)

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self) -> None:
        """End it at once (tests: a vehicle lost in flight)."""
        if self.alive:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait()

    def stop(self, timeout_s: float = 5.0) -> None:
        if self.alive:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()

    def log_tail(self, lines: int = 3) -> str:
        text = self.log_path.read_text(errors="replace").strip().splitlines()
        return " | ".join(text[-lines:])
