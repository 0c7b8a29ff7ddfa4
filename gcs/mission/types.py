"""Constrained scalar and vector types shared by the mission schema.

Every number is strict (a YAML string or boolean is not a number), finite, and
bounded: a huge value is a typo, not a parameter, so each type has a sane upper
bound and the error names it.
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, Strict

STANDARD_GRAVITY = 9.80665  # m/s^2

# Upper bounds that no real mission reaches; they exist to turn typos into errors.
_BIG = 1e6

Real = Annotated[float, Strict(), Field(ge=-_BIG, le=_BIG, allow_inf_nan=False)]
PositiveReal = Annotated[float, Strict(), Field(gt=0.0, le=_BIG, allow_inf_nan=False)]
NonNegativeReal = Annotated[float, Strict(), Field(ge=0.0, le=_BIG, allow_inf_nan=False)]
Fraction = Annotated[float, Strict(), Field(ge=0.0, le=1.0, allow_inf_nan=False)]
Mass = Annotated[float, Strict(), Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
Length = Annotated[float, Strict(), Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
Seconds = Annotated[float, Strict(), Field(gt=0.0, le=86400.0, allow_inf_nan=False)]
RateHz = Annotated[float, Strict(), Field(gt=0.0, le=100_000.0, allow_inf_nan=False)]
# Cable angle to the total-tension direction, eq. (4)-(5): strictly inside ]0, pi/2[.
def _check_beta(value: float) -> float:
    if not 0.0 < value < math.pi / 2:
        raise ValueError(f"expected an angle strictly between 0 and pi/2 rad, got {value!r}")
    return value


Beta = Annotated[float, Strict(), Field(allow_inf_nan=False), AfterValidator(_check_beta)]
Angle = Annotated[float, Strict(), Field(ge=-2 * math.pi, le=2 * math.pi, allow_inf_nan=False)]
Seed = Annotated[int, Strict(), Field(ge=0, le=2**63 - 1)]
SysId = Annotated[int, Strict(), Field(ge=1, le=255)]
Vec3 = tuple[Real, Real, Real]
PositiveVec3 = tuple[PositiveReal, PositiveReal, PositiveReal]
TiltDeg = Annotated[float, Strict(), Field(gt=0.0, lt=90.0, allow_inf_nan=False)]
Name = Annotated[str, Strict(), Field(min_length=1, max_length=200)]


class Section(BaseModel):
    """Base of every mission section: unknown keys are errors, values are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
