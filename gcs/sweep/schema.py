"""The sweep file schema (pydantic v2) and its loader.

A sweep names a base mission and, per parameter (a mission key path such as
``load.mass``, ``initial.offset[0]`` or ``vehicles[1].cable_length``), a grid or a
distribution::

    name: load-mass-x-wind
    mission: ../paper-circle.yaml        # relative to the sweep file
    mode: sim                            # sim (in-process) | fly (lockstep, embedded bridge)
    seed: 1                              # of the sampling (numpy Generator)
    samples: 1                           # draws of the random parameters per grid point
    overrides: {duration_s: 20.0}        # fixed key-path overrides of every run
    parameters:
      load.mass: {grid: [0.25, 0.5, 0.75]}
      simulation.wind_velocity[0]: {grid: {start: 0.0, stop: 4.0, num: 5}}
      initial.offset[2]: {uniform: [-1.0, 1.0]}
      controller.gains.k_x: {normal: {mean: 1.5, std: 0.1}}
      vehicles[1].cable_length: {choice: [0.9, 1.0, 1.1]}
    success: {max_final_load_error_m: 0.1, require_convergence: false}
    plots: {x: load.mass, y: simulation.wind_velocity[0]}
    worst: 5

Every failure is a ``SweepError`` whose message is one line naming the file and the
key path, as for missions (``gcs.mission.errors``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    model_validator,
)

from gcs.mission.errors import format_validation_error
from gcs.mission.yaml_io import MissionError, read_mapping

# A grid or choice value: a scalar the mission schema can take.
Scalar = StrictBool | StrictInt | StrictFloat | StrictStr
Finite = Annotated[float, Field(allow_inf_nan=False)]
Values = list[Scalar]  # 1 to MAX_VALUES of them (checked by ParameterSpec: one-line errors)
MAX_VALUES = 10_000
MAX_RUNS = 1_000_000  # a typo guard, not a limit of the engine


class SweepError(ValueError):
    """An invalid sweep file; ``str()`` is one line naming the file and the key path."""

    def __init__(self, message: object) -> None:
        super().__init__(str(MissionError(message)))  # the same one-line sanitising


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Linspace(_Strict):
    """``num`` evenly spaced values from ``start`` to ``stop`` (both included)."""

    start: Finite
    stop: Finite
    num: Annotated[int, Field(strict=True, ge=1, le=10_000)]

    def values(self) -> list[float]:
        if self.num == 1:
            return [float(self.start)]
        step = (self.stop - self.start) / (self.num - 1)
        return [float(self.start + k * step) for k in range(self.num)]


class Normal(_Strict):
    mean: Finite
    std: Annotated[float, Field(ge=0.0, allow_inf_nan=False)]


class ParameterSpec(_Strict):
    """Exactly one of: ``grid`` (a list, or ``{start, stop, num}``), ``uniform: [low,
    high]``, ``normal: {mean, std}``, ``choice: [values]`` (drawn uniformly)."""

    grid: Values | Linspace | None = None
    uniform: tuple[Finite, Finite] | None = None
    normal: Normal | None = None
    choice: Values | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> ParameterSpec:
        given = [k for k in ("grid", "uniform", "normal", "choice") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("expected exactly one of grid, uniform, normal, choice"
                             + (f" (got {', '.join(given)})" if given else ""))
        for key in ("grid", "choice"):
            values = getattr(self, key)
            if isinstance(values, list) and not 1 <= len(values) <= MAX_VALUES:
                raise ValueError(f"{key}: expected 1 to {MAX_VALUES} values, got {len(values)}")
        if self.uniform is not None and not self.uniform[0] < self.uniform[1]:
            raise ValueError("uniform: expected [low, high] with low < high")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in ("grid", "uniform", "normal", "choice")
                    if getattr(self, k) is not None)

    @property
    def is_grid(self) -> bool:
        return self.grid is not None

    def grid_values(self) -> list[Any]:
        g = self.grid
        return g.values() if isinstance(g, Linspace) else list(g or [])

    def representatives(self) -> list[Any]:
        """Values checked against the mission schema when the sweep is loaded."""
        if self.grid is not None:
            return self.grid_values()
        if self.uniform is not None:
            return [float(self.uniform[0]), float(self.uniform[1])]
        if self.normal is not None:
            return [float(self.normal.mean)]
        return list(self.choice or [])


class SuccessSpec(_Strict):
    """A run succeeds when it completes (no abort) and meets these (None: not checked)."""

    max_final_load_error_m: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
    require_convergence: bool = False


class PlotsSpec(_Strict):
    """The two parameters of the success and final-error maps (default: the first two)."""

    x: str | None = None
    y: str | None = None


class SweepSpec(_Strict):
    name: Annotated[str, Field(min_length=1, max_length=200, pattern=r"^[A-Za-z0-9][\w.-]*$")]
    description: str = ""
    mission: str
    mode: Literal["sim", "fly"] = "sim"
    seed: Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)] = 0
    samples: Annotated[int, Field(strict=True, ge=1, le=MAX_RUNS)] = 1
    overrides: dict[str, Any] = Field(default_factory=dict)
    parameters: dict[str, ParameterSpec] = Field(min_length=1, max_length=64)
    success: SuccessSpec = Field(default_factory=SuccessSpec)
    plots: PlotsSpec = Field(default_factory=PlotsSpec)
    worst: Annotated[int, Field(strict=True, ge=0, le=1000)] = 5

    @model_validator(mode="after")
    def _consistent(self) -> SweepSpec:
        for axis in ("x", "y"):
            key = getattr(self.plots, axis)
            if key is not None and key not in self.parameters:
                raise ValueError(f"plots.{axis}: {key!r} is not one of the parameters "
                                 f"({', '.join(self.parameters)})")
        clash = sorted(set(self.overrides) & set(self.parameters))
        if clash:
            raise ValueError(f"overrides: {clash[0]!r} is also a parameter")
        if self.run_count() > MAX_RUNS:
            raise ValueError(f"parameters: {self.run_count()} runs, more than {MAX_RUNS}")
        return self

    def grid_keys(self) -> list[str]:
        return [k for k, p in self.parameters.items() if p.is_grid]

    def random_keys(self) -> list[str]:
        return [k for k, p in self.parameters.items() if not p.is_grid]

    def run_count(self) -> int:
        sizes = [len(self.parameters[k].grid_values()) for k in self.grid_keys()]
        return math.prod(sizes) * self.samples

    def plot_axes(self) -> tuple[str | None, str | None]:
        keys = list(self.parameters)
        x = self.plots.x or (keys[0] if keys else None)
        y = self.plots.y or next((k for k in keys if k != x), None)
        return x, y


def load_sweep_spec(path: Path) -> SweepSpec:
    """Parse and validate the sweep file's own schema (not yet against the mission)."""
    try:
        data = read_mapping(path)
    except MissionError as exc:
        raise SweepError(exc) from None
    try:
        return SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise SweepError(format_validation_error(exc, path, SweepSpec, data)) from None


def mission_path(sweep_path: Path, spec: SweepSpec) -> Path:
    """The base mission, relative to the sweep file."""
    p = Path(spec.mission)
    return p if p.is_absolute() else sweep_path.parent / p
