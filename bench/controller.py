"""Controller compute time per step (n = 2, the paper's circle): median and p99.

Run: .venv/bin/python bench/controller.py [calls]. Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gcs.control import (
    ControllerConfig,
    ControllerState,
    CooperativeGains,
    FlatOutputSchedule,
    FreeFlyingGains,
    LoadModel,
    VehicleModel,
    make_controller,
)
from gcs.flatness import FlatModel, forward
from gcs.trajectory import Circle

M_L, M_Q, L, G = 0.5, 1.5, 1.0, 9.80665


def _config(kind: str, n: int = 2, observer_hz: float = 0.0, **kw: object) -> ControllerConfig:
    ff = kind.startswith("free-flying")
    gains = FreeFlyingGains(k_x=4, k_v=4, k_Q=20, k_yaw=2, disturbance_observer_hz=observer_hz) \
        if ff else CooperativeGains(k_x=4, k_v=4, k_q=25, k_w=10, k_Q=20, k_yaw=2,
                                    inner_weight=10, disturbance_observer_hz=observer_hz)
    beta = (0.0,) if n == 1 else (np.pi / 4,) * n
    return ControllerConfig(kind=kind, vehicles=tuple(VehicleModel(M_Q, L, 32.0) for _ in
                                                      range(n)),
                            load=LoadModel(M_L), gains=gains,
                            schedule=FlatOutputSchedule(beta=beta), control_rate_hz=100, **kw)


def _time(ctl, states: list[ControllerState]) -> np.ndarray:
    out = np.empty(len(states))
    for k, st in enumerate(states):
        t0 = time.perf_counter_ns()
        ctl.compute(st)
        out[k] = (time.perf_counter_ns() - t0) * 1e-3
    return out


def main(calls: int = 5000) -> None:
    traj = Circle(2.0, np.pi / 2)
    cfg0 = _config("cooperative")
    sch = cfg0.schedule
    fm = FlatModel(M_L, (M_Q, M_Q), (L, L), sch.beta, sch.cable_azimuths(), G)
    rng = np.random.default_rng(0)
    states = []
    for k in range(calls):
        t = 0.01 * k
        fs = forward(traj.jet(t), fm)
        q = fs.q[:, 0] + 0.01 * rng.normal(size=(2, 3))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        dq = fs.q[:, 1] - np.einsum("ij,ij->i", fs.q[:, 1], q)[:, None] * q
        R = np.stack([np.eye(3)] * 2)
        states.append(ControllerState.from_cables(t, traj.jet(t)[0] + 0.01, traj.jet(t)[1], q,
                                                  dq, R, np.zeros((2, 3)), np.array([L, L])))
    variants = [
        ("cooperative (analytic r*')", _config("cooperative")),
        ("cooperative, backstepping", _config("cooperative", inner_loop_law="backstepping")),
        ("cooperative, filtered r*'", _config("cooperative", r_star_derivative="filtered")),
        ("cooperative-ideal-thrust", _config("cooperative-ideal-thrust")),
        ("cooperative + prediction 10 ms", _config("cooperative", prediction_horizon_s=0.01)),
        ("cooperative + drag observer 1 Hz", _config("cooperative", observer_hz=1.0)),
        ("free-flying baseline", _config("free-flying")),
        ("free-flying + drag observer 1 Hz", _config("free-flying", observer_hz=1.0)),
    ]
    print(f"controller compute time, n = 2, {calls} calls (us); p99 includes preemption "
          "when the machine is busy")
    print(f"{'variant':34s} {'median':>8s} {'p90':>8s} {'p99':>8s}")
    for name, cfg in variants:
        ctl = make_controller(cfg, traj)
        ctl.compute(states[0])  # compile / warm up
        us = _time(ctl, states)
        print(f"{name:34s} {np.median(us):8.1f} {np.percentile(us, 90):8.1f} "
              f"{np.percentile(us, 99):8.1f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("calls", type=int, nargs="?", default=5000, help="calls per variant")
    main(parser.parse_args().calls)
