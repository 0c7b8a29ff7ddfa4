"""PNG plots of a run, after the paper's Figs. 3-6 (matplotlib, Agg backend).

``load_error.png`` (load position error, Figs. 3a/4a/5a), ``lyapunov.png`` (the
Lyapunov value on a log scale, Figs. 3b/4b), ``vehicle_errors.png`` (each
vehicle's position error, Fig. 5b) and ``trajectory_3d.png`` (load and vehicles
in 3-D with a few cable snapshots, Fig. 6). NED data are plotted with z up.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gcs.runner.recorder import Recorder  # noqa: E402

PLOT_FILES = ("load_error.png", "lyapunov.png", "vehicle_errors.png", "trajectory_3d.png")
_SNAPSHOTS = 8


def _cols(rec: Recorder, names: list[str]) -> np.ndarray:
    data = rec.array()
    return data[:, [rec.header.index(c) for c in names]]


def write_plots(rec: Recorder, out_dir: Path, title: str) -> list[Path]:
    """Write the four figures into ``out_dir``; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if not rec.rows:
        return []
    t = _cols(rec, ["t"])[:, 0]
    paths = []

    fig, ax = plt.subplots(figsize=(7, 4))
    e = _cols(rec, ["e_l_x", "e_l_y", "e_l_z", "e_l_norm"])
    for k, lab in enumerate(["x (N)", "y (E)", "z (D)", "|e|"]):
        ax.plot(t, e[:, k], label=lab, lw=1.6 if k == 3 else 1.0)
    ax.set(xlabel="t [s]", ylabel="load position error x_l - x_ld [m]", title=title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    paths.append(_save(fig, out_dir / PLOT_FILES[0]))

    fig, ax = plt.subplots(figsize=(7, 4))
    V = _cols(rec, ["V_load", "V_cable", "V_inner", "V_total"])
    floor = 1e-16  # log axis: zero parts drawn at the floor
    for k, lab in enumerate(["load", "cables", "inner loop", "total"]):
        if np.any(V[:, k] > 0):
            ax.semilogy(t, np.maximum(V[:, k], floor), label=lab, lw=1.6 if k == 3 else 1.0)
    ax.set(xlabel="t [s]", ylabel="Lyapunov value", title=title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    paths.append(_save(fig, out_dir / PLOT_FILES[1]))

    n = rec.n
    fig, axes = plt.subplots(n, 1, figsize=(7, 2.6 * n), sharex=True, squeeze=False)
    for i in range(n):
        xq = _cols(rec, [f"x_Q_{i}_{a}" for a in "xyz"])
        xd = _cols(rec, [f"x_Qd_{i}_{a}" for a in "xyz"])
        ax = axes[i, 0]
        for k, a in enumerate("xyz"):
            ax.plot(t, xq[:, k] - xd[:, k], label=a)
        ax.set(ylabel=f"vehicle {i} error [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    axes[-1, 0].set(xlabel="t [s]")
    axes[0, 0].set_title(title)
    paths.append(_save(fig, out_dir / PLOT_FILES[2]))

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    xl = _cols(rec, ["x_l_x", "x_l_y", "x_l_z"])
    xr = _cols(rec, ["x_ld_x", "x_ld_y", "x_ld_z"])
    ax.plot(xl[:, 0], xl[:, 1], -xl[:, 2], "k", lw=1.5, label="load")
    ax.plot(xr[:, 0], xr[:, 1], -xr[:, 2], "k:", lw=1.0, label="load reference")
    quads = [_cols(rec, [f"x_Q_{i}_{a}" for a in "xyz"]) for i in range(n)]
    for i, xq in enumerate(quads):
        ax.plot(xq[:, 0], xq[:, 1], -xq[:, 2], lw=1.0, label=f"vehicle {i}")
    for j in np.linspace(0, len(t) - 1, _SNAPSHOTS).astype(int):
        for xq in quads:
            ax.plot([xq[j, 0], xl[j, 0]], [xq[j, 1], xl[j, 1]], [-xq[j, 2], -xl[j, 2]],
                    color="0.5", lw=0.8)
    ax.set(xlabel="north [m]", ylabel="east [m]", zlabel="up [m]", title=title)
    ax.legend(loc="upper left")
    paths.append(_save(fig, out_dir / PLOT_FILES[3]))
    return paths


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
