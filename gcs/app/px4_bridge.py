"""``cooplift bridge MISSION --px4``: real PX4 SITL firmware flying the mission's
physics (``sim_bridge.px4``), one instance per vehicle, until Ctrl-C.

Each vehicle's PX4 boots disarmed on the ground (PX4 cannot start in the air) with
the mission's airframe in its parameters; the ground station then flies it from
PX4's own offboard ports, exactly as it flies real vehicles:
``cooplift fly MISSION --connect udpin://0.0.0.0:14540 [...14541 ...]``.
A mission with a load flies from the ground with a ``ground_to_ground`` section: the
load resting beside the vehicles on slack cables (``sim_bridge.physics.hybrid``); one
that starts in the air with taut cables is refused here.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from gcs.exit_codes import ExitCode
from gcs.mission import MissionSpec

from .fly_setup import FlyViews, Ports, bridge_setup, ground_start
from .kernels import prepare, warm_plant

PX4_OFFBOARD_PORT, PX4_GCS_PORT = 14580, 14540  # PX4 binds 14580 + i, sends to 14540 + i
CONNECT_TIMEOUT_S = 60.0  # PX4 boots in about 0.3 s; a loaded machine is slower
STATUS_PERIOD_S = 5.0
TRUTH_PERIOD_US = 20_000  # 50 Hz


@dataclass(frozen=True)
class Px4Options:
    build: Path | None  # PX4 build folder; None: COOPLIFT_PX4_BUILD
    attach: bool = False  # instances already started by the user
    speed: float | None = 1.0
    workdir: Path | None = None  # instance folders (default: a temporary folder)
    duration_s: float | None = None  # stop after this much simulated time (None: Ctrl-C)
    truth: Path | None = None  # the vehicles' true states, CSV, for the estimate's error
    exit_with_parent: bool = False  # stop when the process that started this one exits
    imu: str = "clean"  # "clean" (a good IMU) or "sih" (PX4 SIH's vibration-like noise)
    sim_tlog: Path | None = None  # a folder: both directions of each simulator link, as tlogs


def describe(n: int, port_base: int) -> str:
    lines = [f"cooplift bridge (PX4 SITL in the loop): {n} vehicles"]
    for i in range(n):
        lines.append(f"  sysid {i + 1}: PX4 instance {i}, simulator tcp://127.0.0.1:"
                     f"{port_base + i}, offboard udp {PX4_OFFBOARD_PORT + i} -> "
                     f"{PX4_GCS_PORT + i} (connect with udpin://0.0.0.0:{PX4_GCS_PORT + i})")
    return "\n".join(lines)


def run_px4_bridge(spec: MissionSpec, fv: FlyViews, options: Px4Options, ports: Ports) -> int:
    """Start (or attach to) the instances, step them until Ctrl-C; the exit code."""
    from sim_bridge.px4.loop import HilConfig, Px4InTheLoop
    from sim_bridge.px4.sensors import SensorConfig
    from sim_bridge.px4.sitl import Px4Instance, airframe_params, build_folder

    from .fly_cli import fail

    if spec.load is not None and spec.ground_to_ground is None:
        return fail(f"{spec.name}: --px4 flies a load from the ground only (PX4 boots on "
                    "the ground): add a ground_to_ground section", ExitCode.INVALID)
    try:
        build = None if options.attach else build_folder(options.build)
    except ValueError as exc:
        return fail(exc, ExitCode.INVALID)
    physics = fv.physics
    # PX4 boots on the ground: below its mission start, or beside the load
    state = fv.initial_state if spec.load is not None else ground_start(spec, physics)
    mocap = bridge_setup(spec, fv, ports)[0].mocap
    # compiled before PX4 starts: a lockstep PX4 waits, a ground station would not
    prepare(f"of {spec.name}'s simulator", [lambda: warm_plant(physics, fv.rate_loops, state)])
    sensors = SensorConfig.sih() if options.imu == "sih" else SensorConfig()
    cfg = HilConfig(speed=options.speed, seed=spec.simulation.seed, sensors=sensors)
    try:
        loop = Px4InTheLoop(physics, fv.rate_loops, state, cfg, mocap)
    except OSError as exc:
        return fail(exc, ExitCode.LINK)
    if options.sim_tlog is not None:
        loop.record(options.sim_tlog)
    instances: list[Px4Instance] = []
    tmp = None
    try:
        if build is not None:
            if options.workdir is None:
                tmp = tempfile.TemporaryDirectory(prefix="cooplift-px4-")
            root = options.workdir or Path(tmp.name)
            for i, quad in enumerate(physics.quads):
                params = airframe_params(quad, physics.gravity, fv.rate_loops[i])
                params.update(spec.vehicles[i].airframe.attitude_loop.overrides())
                instances.append(Px4Instance(build, i, params, root / f"px4-{i}"))
        missing = loop.connect(CONNECT_TIMEOUT_S)
        if missing:
            why = "; ".join(f"instance {i}: {instances[i].log_tail()}" for i in missing
                            if i < len(instances))
            return fail(f"PX4 instance(s) {missing} did not connect to the simulator within "
                        f"{CONNECT_TIMEOUT_S:g} s{': ' + why if why else ''}", ExitCode.LINK)
        print(describe(physics.n, cfg.port_base), flush=True)
        return _run(loop, options)
    except KeyboardInterrupt:
        return ExitCode.OK
    finally:
        for inst in instances:
            inst.stop()
        loop.close()
        if tmp is not None:
            tmp.cleanup()


def _run(loop: object, options: Px4Options) -> int:

    next_status = time.monotonic() + STATUS_PERIOD_S
    wall0 = time.monotonic()
    truth = TruthLog(options.truth, loop.physics.n) if options.truth is not None else None
    parent = os.getppid()
    try:
        while options.duration_s is None or loop.now < options.duration_s:
            loop.step()
            if options.exit_with_parent and loop.stats.steps % 250 == 0 \
                    and os.getppid() != parent:
                break
            if truth is not None:
                truth.write(loop)
            code = _check(loop)
            if code is not None:
                return code
            if time.monotonic() >= next_status:
                next_status += STATUS_PERIOD_S
                armed = ", ".join(f"{i}: {'armed' if a else 'disarmed'}"
                                  for i, a in enumerate(loop.armed))
                print(f"  t = {loop.now:7.1f} s ({loop.now / (time.monotonic() - wall0):.2f}x "
                      f"real time), {armed}", file=sys.stderr, flush=True)
    finally:
        if truth is not None:
            truth.close()
    return ExitCode.OK


class TruthLog:
    """The vehicles' true states every ``TRUTH_PERIOD_US`` of simulated time, flushed row
    by row: positions (NED, m) of every vehicle, then their attitudes (w, x, y, z, body
    FRD -> NED) and velocities (m/s). PX4's own time is the simulator's, so its estimates
    (``time_boot_ms``) line up with these rows exactly."""

    def __init__(self, path: Path, n: int) -> None:
        self.f = path.open("w", encoding="utf-8")
        cols = [f"{a}_{i}" for i in range(n) for a in ("x", "y", "z")]
        cols += [f"q{a}_{i}" for i in range(n) for a in "wxyz"]
        cols += [f"v{a}_{i}" for i in range(n) for a in "xyz"]
        self.f.write("t," + ",".join(cols) + "\n")
        self.f.flush()
        self._next_us = 0

    def write(self, loop: object) -> None:
        if loop.t_us < self._next_us:
            return
        self._next_us = loop.t_us + TRUTH_PERIOD_US
        samples = loop.sampler.samples(loop.k)
        values = [v for s in samples for v in s.position]
        values += [v for s in samples for v in s.quat]
        values += [v for s in samples for v in s.velocity]
        self.f.write(f"{loop.now:.4f}," + ",".join(f"{v:.6f}" for v in values) + "\n")
        self.f.flush()

    def close(self) -> None:
        self.f.close()


def _check(loop: object) -> int | None:

    if loop.fault is not None:
        print(f"cooplift bridge: simulation stopped: {loop.fault}", file=sys.stderr)
        return ExitCode.FAILED
    if all(loop.dead):
        print("cooplift bridge: every PX4 instance is gone", file=sys.stderr)
        return ExitCode.FAILED
    return None
