"""Key paths into a mission, and the runs of a sweep: every value drawn up front.

A key path is the mission's keys joined by dots with list indices in brackets:
``load.mass``, ``initial.offset[0]``, ``vehicles[1].airframe.mass``,
``faults.vehicles.loss`` (an absent optional section is created). Setting one is a
change of the mission's data, validated again by the mission schema.

``plan_runs`` draws every run's values in this process, with one
``numpy.random.Generator`` seeded from the sweep's ``seed``: the grid points in
file order (the last parameter varying fastest), each repeated ``samples`` times,
and for each random parameter, in file order, one draw per run. Run ids number
that order from 0, so the same sweep file gives the same runs whatever executes them.
"""

from __future__ import annotations

import copy
import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gcs.mission import MissionError, MissionSpec, load_mission
from gcs.mission.loader import validate_mission

from .schema import ParameterSpec, SweepError, SweepSpec, load_sweep_spec, mission_path

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")


def parse_key_path(path: str) -> list[str | int]:
    """``"vehicles[1].cable_length"`` -> ``["vehicles", 1, "cable_length"]`` (ValueError)."""
    parts: list[str | int] = []
    for segment in path.split("."):
        m = _SEGMENT.fullmatch(segment)
        if m is None:
            raise ValueError(f"not a key path (expected keys joined by '.', list indices "
                             f"as [i], e.g. vehicles[0].cable_length), got {path!r}")
        parts.append(m.group(1))
        parts.extend(int(i) for i in _INDEX.findall(m.group(2)))
    return parts


def set_key_path(data: dict[str, Any], path: str, value: Any) -> None:
    """Set ``path`` in the mission data ``data`` (in place); ValueError (one line) for a
    path that does not lead anywhere. Unknown keys are left to the schema to refuse."""
    parts = parse_key_path(path)
    node: Any = data
    for k, (part, nxt) in enumerate(itertools.pairwise([*parts, None])):
        last = nxt is None
        where = _render(parts[:k]) or "<top level>"
        if isinstance(part, int):
            if not isinstance(node, list):
                raise ValueError(f"{where}: not a list, cannot take [{part}]")
            if not 0 <= part < len(node):
                raise ValueError(f"{where}: index [{part}] out of range ({len(node)} items)")
            if last:
                node[part] = value
            else:
                node[part] = _container(node[part], nxt)
                node = node[part]
            continue
        if not isinstance(node, dict):
            raise ValueError(f"{where}: not a section, cannot take key {part!r}")
        if last:
            node[part] = value
        else:
            node[part] = _container(node.get(part), nxt)
            node = node[part]


def _container(current: Any, nxt: str | int | None) -> Any:
    """The node to descend into: the current one, a new section for an absent optional
    one (``faults.vehicles``), a tuple made a list so that an index can be set."""
    if current is None and isinstance(nxt, str):
        return {}
    if isinstance(current, tuple):
        return list(current)
    return current


def _render(parts: list[str | int]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def apply_overrides(base: dict[str, Any], values: dict[str, Any], source: str) -> MissionSpec:
    """The base mission data with ``values`` (key path -> value) set, validated by the
    mission schema (``MissionError`` or ``ValueError``, one line)."""
    data = copy.deepcopy(base)
    for key, value in values.items():
        set_key_path(data, key, value)
    return validate_mission(data, source)


@dataclass(frozen=True)
class Run:
    """One run of a sweep: its id and the value of every parameter (key path -> value)."""

    run_id: int
    params: dict[str, Any]


@dataclass(frozen=True)
class Sweep:
    """A loaded sweep: its file, spec, base mission (overrides applied) and its runs."""

    path: Path
    spec: SweepSpec
    mission_path: Path
    base: MissionSpec
    base_data: dict[str, Any]
    runs: list[Run]

    @property
    def keys(self) -> list[str]:
        return list(self.spec.parameters)


def _draw(p: ParameterSpec, rng: np.random.Generator, size: int) -> list[Any]:
    if p.uniform is not None:
        return [float(v) for v in rng.uniform(p.uniform[0], p.uniform[1], size)]
    if p.normal is not None:
        return [float(v) for v in rng.normal(p.normal.mean, p.normal.std, size)]
    choices = list(p.choice or [])
    return [choices[int(i)] for i in rng.integers(0, len(choices), size)]


def plan_runs(spec: SweepSpec) -> list[Run]:
    """Every run of the sweep with its values, drawn up front (see the module doc)."""
    grid_keys = spec.grid_keys()
    grid = list(itertools.product(*(spec.parameters[k].grid_values() for k in grid_keys)))
    total = len(grid) * spec.samples
    rng = np.random.default_rng(spec.seed)
    drawn = {k: _draw(spec.parameters[k], rng, total) for k in spec.random_keys()}
    runs = []
    for run_id in range(total):
        point = dict(zip(grid_keys, grid[run_id // spec.samples], strict=True))
        point.update({k: v[run_id] for k, v in drawn.items()})
        runs.append(Run(run_id, {k: point[k] for k in spec.parameters}))
    return runs


def _check_against_mission(path: Path, spec: SweepSpec, base_data: dict[str, Any]) -> None:
    """Each parameter's key path and its representative values through the mission schema."""
    for key, p in spec.parameters.items():
        where = f"{path}: parameters.{key}"
        try:
            parse_key_path(key)
        except ValueError as exc:
            raise SweepError(f"{where}: {exc}") from None
        for value in p.representatives():
            try:
                apply_overrides(base_data, {key: value}, "<mission>")
            except (MissionError, ValueError) as exc:
                text = str(exc).removeprefix("<mission>: ")
                raise SweepError(f"{where}: {p.kind} value {value!r} does not fit the "
                                 f"mission: {text}") from None


def load_sweep(path: str | Path) -> Sweep:
    """Parse and validate a sweep file and its base mission; ``SweepError`` (one line)."""
    path = Path(path)
    spec = load_sweep_spec(path)
    mpath = mission_path(path, spec)
    try:
        mission = load_mission(mpath)
    except MissionError as exc:
        raise SweepError(f"{path}: mission: {exc}") from None
    base_data = mission.model_dump()
    try:
        base = apply_overrides(base_data, spec.overrides, "<mission>")
    except (MissionError, ValueError) as exc:
        text = str(exc).removeprefix("<mission>: ")
        raise SweepError(f"{path}: overrides: {text}") from None
    base_data = base.model_dump()
    _check_against_mission(path, spec, base_data)
    return Sweep(path=path, spec=spec, mission_path=mpath, base=base, base_data=base_data,
                 runs=plan_runs(spec))
