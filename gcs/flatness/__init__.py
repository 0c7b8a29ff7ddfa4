"""Differential flatness of the n-quadrotor + load system (section 3.2).

``forward(flat_jet, model) -> FlatState``, ``inverse(x_l, q, tensions, R) ->
FlatOutputs`` (singular set reported), ``check_feasibility(...)`` for preflight.
"""

from .feasibility import FeasibilityReport, Violation, check_feasibility
from .forward import FlatModel, FlatState, forward, total_tension_singularity
from .frame import SingularScheduleError, tension_ratios
from .inverse import FlatOutputs, inverse

__all__ = ["FeasibilityReport", "FlatModel", "FlatOutputs", "FlatState",
           "SingularScheduleError", "Violation", "check_feasibility", "forward", "inverse",
           "tension_ratios", "total_tension_singularity"]
