"""PX4's state estimate against the simulator's truth, after a flight on real PX4
firmware in the loop (``cooplift fly --px4``).

PX4's clock is the simulator's (lockstep: the sensors' ``time_usec``), so each
LOCAL_POSITION_NED of the flight's tlog (``time_boot_ms``) lines up exactly with
the bridge's truth rows (``TruthLog``). EKF2 puts its local origin at the vehicle's
first GPS fix, where it stands at boot: the truth is taken relative to its first row.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pymavlink import mavutil


def estimate_errors(tlog: Path, truth_csv: Path, sysids: list[int]) -> dict[str, Any]:
    """Per vehicle (by index), over every LOCAL_POSITION_NED within the truth's span:
    mean, 95th percentile and max of |x_est - x_true| (m), the mean of x_est - x_true
    (bias, NED) and its standard deviation (noise, NED), and the sample count."""
    truth = np.loadtxt(truth_csv, delimiter=",", skiprows=1, ndmin=2)
    t = truth[:, 0]
    estimates: dict[int, list[tuple[float, float, float, float]]] = {s: [] for s in sysids}
    log = mavutil.mavlink_connection(str(tlog), dialect="common")
    while True:
        m = log.recv_match(type="LOCAL_POSITION_NED")
        if m is None:
            break
        src = m.get_srcSystem()
        if src in estimates:
            estimates[src].append((m.time_boot_ms / 1000.0, m.x, m.y, m.z))
    out: dict[str, Any] = {}
    for i, sysid in enumerate(sysids):
        est = np.array(estimates[sysid]).reshape(-1, 4)
        est = est[(est[:, 0] >= t[0]) & (est[:, 0] <= t[-1])]
        if est.shape[0] == 0:
            out[str(i)] = {"samples": 0}
            continue
        cols = truth[:, 1 + 3 * i: 4 + 3 * i] - truth[0, 1 + 3 * i: 4 + 3 * i]
        true = np.column_stack([np.interp(est[:, 0], t, cols[:, a]) for a in range(3)])
        diff = est[:, 1:] - true
        err = np.linalg.norm(diff, axis=1)
        out[str(i)] = {"samples": int(err.size), "position_error_mean_m": float(err.mean()),
                       "position_error_p95_m": float(np.percentile(err, 95)),
                       "position_error_max_m": float(err.max()),
                       "position_bias_ned_m": [float(v) for v in diff.mean(axis=0)],
                       "position_noise_ned_m": [float(v) for v in diff.std(axis=0)]}
    return out
