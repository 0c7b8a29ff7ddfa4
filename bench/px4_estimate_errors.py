"""PX4's state estimate against the simulator's truth, as the emulated autopilot models it.

    .venv/bin/python bench/px4_estimate_errors.py RUN_DIR [--vehicle 0]

RUN_DIR is a ``cooplift fly MISSION --px4`` run folder (``flight.tlog`` and the PX4
bridge's ``truth.csv``). Over the flight (the vehicle more than 1 m up, after 5 s of
it) prints, per axis, the mean and standard deviation of the error of PX4's
LOCAL_POSITION_NED position and velocity and of its ATTITUDE_QUATERNION (a rotation in
the body frame), each with its correlation time (where the autocorrelation falls to
1/e): the figures of an airframe profile's ``estimate_error`` (docs/px4.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from pymavlink import mavutil
from scipy.spatial.transform import Rotation


def correlation_time(e: np.ndarray, dt: float) -> float:
    e = e - e.mean()
    ac = np.correlate(e, e, "full")[len(e) - 1:]
    return float(np.argmax(ac / ac[0] < np.exp(-1.0)) * dt)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path)
    p.add_argument("--vehicle", type=int, default=0)
    args = p.parse_args()
    i = args.vehicle
    truth = np.loadtxt(args.run / "truth.csv", delimiter=",", skiprows=1, ndmin=2)
    n = (truth.shape[1] - 1) // 10
    t = truth[:, 0]
    x = truth[:, 1 + 3 * i: 4 + 3 * i]
    q = truth[:, 1 + 3 * n + 4 * i: 5 + 3 * n + 4 * i]
    v = truth[:, 1 + 7 * n + 3 * i: 4 + 7 * n + 3 * i]
    att, pos = [], []
    log = mavutil.mavlink_connection(str(args.run / "flight.tlog"))
    while (m := log.recv_match(type=["ATTITUDE_QUATERNION", "LOCAL_POSITION_NED"])) is not None:
        if m.get_srcSystem() != i + 1:
            continue
        if m.get_type() == "ATTITUDE_QUATERNION":
            att.append([m.time_boot_ms / 1000, m.q1, m.q2, m.q3, m.q4])
        else:
            pos.append([m.time_boot_ms / 1000, m.x, m.y, m.z, m.vx, m.vy, m.vz])
    att, pos = np.array(att), np.array(pos)
    flying = t[x[:, 2] < -1.0]
    t0, t1 = flying[0] + 5.0, flying[-1]
    a = att[(att[:, 0] > t0) & (att[:, 0] < t1)]
    qt = np.column_stack([np.interp(a[:, 0], t, q[:, k]) for k in range(4)])
    err_att = np.degrees((Rotation.from_quat(qt[:, [1, 2, 3, 0]]).inv()
                          * Rotation.from_quat(a[:, [2, 3, 4, 1]])).as_rotvec())
    b = pos[(pos[:, 0] > t0) & (pos[:, 0] < t1)]
    err_pos = b[:, 1:4] - (np.column_stack([np.interp(b[:, 0], t, x[:, k]) for k in range(3)])
                           - x[0])  # PX4's origin: where the vehicle stood at its first fix
    err_vel = b[:, 4:7] - np.column_stack([np.interp(b[:, 0], t, v[:, k]) for k in range(3)])
    dt_a, dt_b = np.median(np.diff(a[:, 0])), np.median(np.diff(b[:, 0]))
    print(f"vehicle {i}, {t1 - t0:.1f} s of flight")
    for name, e, dt, unit in (("position", err_pos, dt_b, "m"), ("velocity", err_vel, dt_b, "m/s"),
                              ("attitude", err_att, dt_a, "deg")):
        taus = [correlation_time(e[:, k], dt) for k in range(3)]
        print(f"  {name}: mean {np.round(e.mean(0), 4).tolist()} {unit}, std "
              f"{np.round(e.std(0), 4).tolist()} {unit}, correlation time "
              f"{np.round(taus, 2).tolist()} s")


if __name__ == "__main__":
    main()
