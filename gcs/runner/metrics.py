"""Run metrics (``metrics.json``); the key names are a contract other tools read.

Keys: mean_load_error_m, rms_load_error_m (over the last half of the run),
max_load_error_m, final_load_error_m (mean over the last ``final_window_s``),
convergence_time_s (first time after which the error stays below
``convergence_threshold_m``; null if it never does), min_tension_n, max_thrust_n,
max_tilt_deg, lyapunov_final, sim_seconds, wall_seconds, controller, mission.
Over a link (``fly``) also link_timing: per vehicle the mean and maximum age of
its position samples and the mean uplink delay, s (``gcs.link.timesync``); null in
``sim``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .recorder import Recorder

METRIC_KEYS = (
    "mean_load_error_m", "rms_load_error_m", "max_load_error_m", "final_load_error_m",
    "convergence_time_s", "min_tension_n", "max_thrust_n", "max_tilt_deg", "lyapunov_final",
    "sim_seconds", "wall_seconds", "controller", "mission",
)


@dataclass(frozen=True)
class MetricSettings:
    final_window_s: float = 5.0
    convergence_threshold_m: float = 0.05


def convergence_time(t: np.ndarray, err: np.ndarray, threshold: float) -> float | None:
    """First time after which ``err`` stays below ``threshold`` (None: never settles)."""
    above = np.nonzero(err >= threshold)[0]
    if above.size == 0:
        return float(t[0]) if t.size else None
    last = int(above[-1])
    return float(t[last + 1]) if last + 1 < t.size else None


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def compute_metrics(recorder: Recorder, *, controller: str, mission: str, sim_seconds: float,
                    wall_seconds: float, settings: MetricSettings | None = None
                    ) -> dict[str, Any]:
    """Metrics of a (possibly aborted) run from its recorded cycles."""
    s = settings or MetricSettings()
    data = recorder.array()
    col = recorder.header.index
    n = recorder.n
    out: dict[str, Any] = dict.fromkeys(METRIC_KEYS)
    out.update(controller=controller, mission=mission, sim_seconds=float(sim_seconds),
               wall_seconds=float(wall_seconds))
    if data.shape[0] == 0:
        return out
    t = data[:, col("t")]
    err = data[:, col("e_l_norm")]
    half = t >= t[0] + 0.5 * (t[-1] - t[0])
    final = t >= t[-1] - s.final_window_s
    out["mean_load_error_m"] = float(np.mean(err[half]))
    out["rms_load_error_m"] = float(np.sqrt(np.mean(err[half] ** 2)))
    out["max_load_error_m"] = float(np.max(err))
    out["final_load_error_m"] = float(np.mean(err[final]))
    out["convergence_time_s"] = convergence_time(t, err, s.convergence_threshold_m)
    tensions = data[:, [col(f"T_{i}") for i in range(n)]]
    out["min_tension_n"] = (_finite_or_none(float(np.nanmin(tensions)))
                            if np.any(np.isfinite(tensions)) else None)
    out["max_thrust_n"] = float(np.max(data[:, [col(f"thrust_{i}") for i in range(n)]]))
    out["max_tilt_deg"] = float(np.max(data[:, [col(f"tilt_{i}_deg") for i in range(n)]]))
    out["lyapunov_final"] = float(data[-1, col("V_total")])
    out["link_timing"] = link_timing(data, col, n)
    return out


def link_timing(data: np.ndarray, col: Any, n: int) -> dict[str, list[float | None]] | None:
    """Per vehicle: mean and max position-sample age, mean uplink delay (s); None
    where no cycle measured them (``sim``)."""
    ages = data[:, [col(f"age_{i}") for i in range(n)]]
    ups = data[:, [col(f"uplink_{i}") for i in range(n)]]
    if not np.any(np.isfinite(ages)):
        return None

    def per_vehicle(a: np.ndarray, f: Any) -> list[float | None]:
        out: list[float | None] = []
        for j in range(n):
            x = a[:, j][np.isfinite(a[:, j])]
            out.append(float(f(x)) if x.size else None)
        return out

    return {"sample_age_mean_s": per_vehicle(ages, np.mean),
            "sample_age_max_s": per_vehicle(ages, np.max),
            "uplink_mean_s": per_vehicle(ups, np.mean)}


def write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(metrics, indent=2, sort_keys=False) + "\n", encoding="utf-8")


def pickup_metrics(plan: Any, recorder: Recorder, phase_log: list[tuple[float, str]]
                   ) -> dict[str, Any]:
    """A ground-to-ground run's own figures (``gcs.control.pickup``): where the load was
    set down against the target, its speed at touch-down, the peak tension of the
    pick-up and lift against each cable's hover share, the closest two vehicles came,
    and the phases in the order they were entered."""
    from gcs.control.pickup import touchdown_speed

    data = recorder.array()
    col = recorder.header.index
    n = recorder.n
    out: dict[str, Any] = {"phases": [{"t": round(t, 6), "phase": p} for t, p in phase_log],
                           "set_down_error_m": None, "touchdown_speed_mps": None,
                           "peak_pickup_tension_ratio": None, "min_separation_m": None}
    if data.shape[0] == 0:
        return out
    t = data[:, col("t")]
    x_l = data[:, [col(f"x_l_{a}") for a in "xyz"]]
    if t[-1] >= plan.starts["landed"]:
        out["set_down_error_m"] = float(np.linalg.norm(x_l[-1] - plan.load_target))
    out["touchdown_speed_mps"] = touchdown_speed(t, x_l[:, 2], plan.starts["setdown"])
    lifting = (t >= plan.starts["pickup"]) & (t < plan.starts["carry"])
    tensions = data[:, [col(f"T_{i}") for i in range(n)]][lifting]
    if tensions.size and np.any(np.isfinite(tensions)):
        out["peak_pickup_tension_ratio"] = float(np.nanmax(tensions / plan.hover_tensions))
    if n > 1:
        x_q = np.stack([data[:, [col(f"x_Q_{i}_{a}") for a in "xyz"]] for i in range(n)], 1)
        gaps = [np.linalg.norm(x_q[:, i] - x_q[:, j], axis=1).min()
                for i in range(n) for j in range(i + 1, n)]
        out["min_separation_m"] = float(min(gaps))
    return out
