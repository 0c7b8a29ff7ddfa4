"""The mission list: files found under the given paths, each with its summary
and its preflight result (``gcs.mission.preflight``), or the one-line error that
makes it unusable. Nothing can start before its preflight has passed.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from gcs.mission import MissionError, MissionSpec, load_mission, with_overrides
from gcs.mission.loader import DEFAULT_PROFILES_DIR

# The project's own missions, used when no path is given and ./mission_configs is absent.
DEFAULT_MISSIONS_DIR = DEFAULT_PROFILES_DIR.parent
MISSION_SUFFIXES = (".yaml", ".yml")


@dataclass
class MissionEntry:
    """One mission file. ``spec`` None means ``error`` says why it cannot be used;
    ``feasible`` None means its preflight has not finished."""

    path: Path
    spec: MissionSpec | None = None
    error: str | None = None
    feasible: bool | None = None
    preflight: str = ""
    summary: list[tuple[str, str]] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.spec.name if self.spec is not None else self.path.stem

    @property
    def startable(self) -> bool:
        return self.spec is not None and self.error is None and self.feasible is True

    @property
    def status(self) -> str:
        """'error', 'pending', 'feasible' or 'infeasible'."""
        if self.error is not None:
            return "error"
        if self.feasible is None:
            return "pending"
        return "feasible" if self.feasible else "infeasible"

    def why_not_startable(self) -> str:
        if self.error is not None:
            return self.error
        if self.feasible is None:
            return f"{self.name}: preflight still running"
        if not self.feasible:
            return f"{self.name}: infeasible: {self.preflight}"
        return ""


def mission_files(paths: Sequence[Path]) -> list[Path]:
    """Mission files named or found (one level deep) under ``paths``, deduplicated in
    order. A path that does not exist is kept so its error shows in the list."""
    found: list[Path] = []
    for p in paths:
        p = Path(p)
        if p.is_dir():
            found += sorted(f for f in p.iterdir()
                            if f.suffix in MISSION_SUFFIXES and f.is_file())
        else:
            found.append(p)
    seen: set[Path] = set()
    out = []
    for f in found:
        key = f.resolve()
        if key not in seen:
            seen.add(key)
            out.append(f)
    return out


def default_paths(cwd: Path) -> list[Path]:
    local = cwd / "mission_configs"
    return [local if local.is_dir() else DEFAULT_MISSIONS_DIR]


def _trajectory_text(spec: MissionSpec) -> str:
    tr = spec.trajectory
    c = ", ".join(f"{v:g}" for v in tr.center) if hasattr(tr, "center") else ""
    if tr.kind == "hover":
        return "hover at [" + ", ".join(f"{v:g}" for v in tr.position) + "] m"
    text = f"{tr.kind}: radius {tr.radius:g} m, omega {tr.omega:.3g} rad/s, center [{c}] m"
    if tr.kind == "helix":
        text += f", altitude +-{tr.altitude_amplitude:g} m"
    return text


def summarize(spec: MissionSpec) -> list[tuple[str, str]]:
    """(label, text) lines: vehicles, load, controller, trajectory, duration."""
    names = ", ".join(v.name or f"vehicle {i}" for i, v in enumerate(spec.vehicles))
    masses = sorted({f"{v.airframe.mass:g}" for v in spec.vehicles})
    cables = sorted({f"{v.cable_length:g}" for v in spec.vehicles})
    vehicles = f"{spec.n}: {names} ({'/'.join(masses)} kg"
    vehicles += f", cable {'/'.join(cables)} m)" if spec.load is not None else ")"
    load = "none (free flight)" if spec.load is None else f"point mass {spec.load.mass:g} kg"
    return [
        ("vehicles", vehicles),
        ("load", load),
        ("controller", spec.controller.kind),
        ("trajectory", _trajectory_text(spec)),
        ("duration", f"{spec.duration_s:g} s"),
    ]


def load_entry(path: Path, duration_s: float | None = None) -> MissionEntry:
    """Parse and validate one file; errors are kept in the entry, never raised."""
    entry = MissionEntry(path=path)
    try:
        spec = load_mission(path)
        if duration_s is not None:
            spec = with_overrides(spec, duration_s=duration_s)
    except (MissionError, ValueError, OSError) as exc:
        entry.error = " ".join(str(exc).split()) or f"{path}: cannot be read"
        return entry
    entry.spec = spec
    entry.summary = summarize(spec)
    return entry


def run_preflight(entry: MissionEntry) -> None:
    """Fill ``feasible`` and ``preflight`` of a loaded entry (errors into ``error``)."""
    from gcs.mission.preflight import preflight

    if entry.spec is None:
        return
    try:
        report = preflight(entry.spec)
    except (ValueError, ArithmeticError) as exc:
        entry.error = f"{entry.path}: preflight failed: {' '.join(str(exc).split())}"
        return
    entry.feasible = report.feasible
    entry.preflight = report.summary if report.feasible else str(report.first_violation)


def load_catalog(paths: Iterable[Path], duration_s: float | None = None) -> list[MissionEntry]:
    return [load_entry(p, duration_s) for p in mission_files(list(paths))]
