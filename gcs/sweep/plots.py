"""The sweep's plots (matplotlib, Agg): robustness maps and histograms.

- ``success_map.png``: over the two plot parameters (``plots: {x, y}``, default
  the first two), the success rate of each grid cell (parameters with at most
  ``MAX_CELLS`` distinct values), else each run as a dot, green succeeded, red not;
- ``final_error_map.png``: the same with the median final load error (log colour);
- ``histograms.png``: final, max and mean load error, convergence time, min tension.
With one parameter the maps are the success rate and the final error against it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

MAX_CELLS = 25
HIST_METRICS = ("final_load_error_m", "max_load_error_m", "mean_load_error_m",
                "convergence_time_s", "min_tension_n")
Row = dict[str, Any]


def _num(v: Any) -> float:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, int | float) and math.isfinite(v):
        return float(v)
    return math.nan


def _axis(rows: list[Row], key: str) -> tuple[np.ndarray, list[Any] | None]:
    """Numeric positions of the key's values, and the categories when there are few
    distinct ones (or when they are not numbers)."""
    values = [r.get(key) for r in rows]
    distinct = sorted({v for v in values if v is not None}, key=lambda v: (str(type(v)), v))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in distinct)
    if not numeric or len(distinct) <= MAX_CELLS:
        index = {v: i for i, v in enumerate(distinct)}
        return np.array([index.get(v, -1) for v in values], dtype=float), distinct
    return np.array([_num(v) for v in values]), None


def _label(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def _cell_map(ax: Any, fig: Any, xs: np.ndarray, ys: np.ndarray, xcat: list[Any],
              ycat: list[Any], z: np.ndarray, reduce: Any, title: str, cmap: str,
              norm: Any = None, unit_range: bool = False) -> None:
    grid = np.full((len(ycat), len(xcat)), np.nan)
    for j in range(len(ycat)):
        for i in range(len(xcat)):
            sel = (xs == i) & (ys == j) & np.isfinite(z)
            if sel.any():
                grid[j, i] = reduce(z[sel])
    from matplotlib.patheffects import withStroke

    limits = {"vmin": 0.0, "vmax": 1.0} if unit_range else {}
    mesh = ax.pcolormesh(np.arange(len(xcat) + 1) - 0.5, np.arange(len(ycat) + 1) - 0.5,
                         grid, cmap=cmap, norm=norm, shading="flat", **limits)
    fig.colorbar(mesh, ax=ax, label=title)
    ax.set_xticks(range(len(xcat)), [_label(v) for v in xcat], rotation=45)
    ax.set_yticks(range(len(ycat)), [_label(v) for v in ycat])
    if len(xcat) * len(ycat) <= 150:
        for j in range(len(ycat)):
            for i in range(len(xcat)):
                if np.isfinite(grid[j, i]):
                    ax.text(i, j, f"{grid[j, i]:.2g}", ha="center", va="center", fontsize=7,
                            path_effects=[withStroke(linewidth=2, foreground="white")])


def _map(rows: list[Row], x: str, y: str | None, metric: str, path: Path, title: str) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    success = metric == "success"
    z = np.array([_num(r.get("success")) if success else _num(r.get(metric)) for r in rows])
    xs, xcat = _axis(rows, x)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    if y is None:
        order = np.argsort(xs)
        if success and xcat is not None:
            rate = [np.nanmean(z[xs == i]) if (xs == i).any() else np.nan
                    for i in range(len(xcat))]
            ax.plot(range(len(xcat)), rate, "o-")
            ax.set_xticks(range(len(xcat)), [_label(v) for v in xcat], rotation=45)
            ax.set_ylim(-0.05, 1.05)
        else:
            ax.plot(xs[order], z[order], ".")
            if not success and np.any(z > 0):
                ax.set_yscale("log")
        ax.set_xlabel(x)
        ax.set_ylabel("success rate" if success else metric)
    else:
        ys, ycat = _axis(rows, y)
        positive = z[np.isfinite(z) & (z > 0)]
        norm = None
        if not success and positive.size and positive.max() > positive.min():
            norm = LogNorm(vmin=positive.min(), vmax=positive.max())
        if xcat is not None and ycat is not None:
            _cell_map(ax, fig, xs, ys, xcat, ycat, z, np.mean if success else np.median,
                      "success rate" if success else f"median {metric}",
                      "RdYlGn" if success else "viridis", None if success else norm,
                      unit_range=success)
        else:
            if success:
                ok = z > 0.5
                ax.scatter(xs[ok], ys[ok], s=10, c="tab:green", label="succeeded")
                ax.scatter(xs[~ok], ys[~ok], s=14, c="tab:red", marker="x", label="not")
                ax.legend(loc="best", fontsize=8)
            else:
                sc = ax.scatter(xs, ys, s=12, c=z, cmap="viridis", norm=norm)
                fig.colorbar(sc, ax=ax, label=metric)
            if xcat is not None:
                ax.set_xticks(range(len(xcat)), [_label(v) for v in xcat], rotation=45)
            if ycat is not None:
                ax.set_yticks(range(len(ycat)), [_label(v) for v in ycat])
        ax.set_xlabel(x)
        ax.set_ylabel(y)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _histograms(rows: list[Row], path: Path, title: str) -> None:
    import matplotlib.pyplot as plt

    metrics = [m for m in HIST_METRICS if any(np.isfinite(_num(r.get(m))) for r in rows)]
    if not metrics:
        return
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.2 * len(metrics), 3.2), squeeze=False)
    for ax, m in zip(axes[0], metrics, strict=True):
        v = np.array([_num(r.get(m)) for r in rows])
        v = v[np.isfinite(v)]
        span = float(v.max() - v.min()) if v.size else 0.0
        # values all (nearly) equal: one bin (numpy refuses bins finer than the floats)
        bins = min(40, max(5, int(math.sqrt(v.size)) + 1))
        if span <= 1e-9 * max(1.0, float(np.abs(v).max(initial=0.0))):
            bins = 1
        ax.hist(v, bins=bins, color="tab:blue")
        ax.set_xlabel(m, fontsize=8)
        ax.set_ylabel("runs", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_plots(rows: list[Row], axes: tuple[str | None, str | None], out: Path,
                title: str) -> list[Path]:
    """Write the maps and the histograms into ``out``; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    x, y = axes
    written: list[Path] = []
    if rows and x is not None:
        rate = np.mean([_num(r.get("success")) for r in rows])
        _map(rows, x, y, "success", out / "success_map.png",
             f"{title}: success rate {rate:.1%} of {len(rows)} runs")
        _map(rows, x, y, "final_load_error_m", out / "final_error_map.png",
             f"{title}: final load error (m)")
        written += [out / "success_map.png", out / "final_error_map.png"]
    if rows:
        _histograms(rows, out / "histograms.png", title)
        if (out / "histograms.png").exists():
            written.append(out / "histograms.png")
    return written
