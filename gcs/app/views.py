"""The ground station's run-time view of a mission: the objects a control cycle uses
beside the controller (``thrust_models``, the latency compensation's
``response_model``, the monitor's ``safety_limits``). No simulator: ``fly --connect``
builds these alone. The controller's own view is ``gcs.mission.views``; the
simulator's is ``gcs.app.sim_views``.
"""

from __future__ import annotations

from gcs.link.thrust_model import ThrustModel
from gcs.mission.schema import MissionSpec
from gcs.mission.views import max_thrust_n, prediction_horizon
from gcs.runner.latency import ResponseModel
from gcs.runner.monitor import SafetyLimits


def thrust_models(spec: MissionSpec) -> list[ThrustModel]:
    return [ThrustModel(max_thrust_n=v.airframe.max_thrust_n,
                        thr_mdl_fac=v.airframe.thrust_model.thr_mdl_fac) for v in spec.vehicles]


def response_model(spec: MissionSpec) -> ResponseModel | None:
    """The ground station's latency compensation (None unless 'response-model')."""
    c = spec.controller
    if c.latency_compensation != "response-model":
        return None
    load_mass = None if spec.load is None else (c.load_mass_estimate or spec.load.mass)
    return ResponseModel(
        horizon_s=prediction_horizon(spec),
        control_period_s=1.0 / spec.simulation.control_rate_hz,
        rate_time_constant_s=max(v.airframe.rate_response_time_constant_s
                                 for v in spec.vehicles),
        thrust_time_constant_s=max(v.airframe.motor.time_constant_s for v in spec.vehicles),
        load_mass=load_mass,
        quad_masses=tuple(v.airframe.mass for v in spec.vehicles),
        cable_lengths=None if spec.load is None else tuple(v.cable_length
                                                           for v in spec.vehicles),
        gravity=spec.simulation.gravity,
        ideal_thrust=c.kind == "cooperative-ideal-thrust",
    )


def safety_limits(spec: MissionSpec) -> SafetyLimits:
    s = spec.safety
    fence = s.geofence
    return SafetyLimits(
        max_tilt_deg=s.max_tilt_deg,
        min_tension_n=s.min_tension_n,
        max_thrust_n=tuple(max_thrust_n(spec)),
        saturation_time_s=spec.monitor.saturation_time_s,
        max_load_error_m=spec.monitor.max_load_error_m,
        geofence_min=None if fence is None else tuple(fence.min),
        geofence_max=None if fence is None else tuple(fence.max),
        footprints=(() if s.separation_margin_m is None else
                    tuple(v.airframe.footprint_radius_m for v in spec.vehicles)),
        separation_margin_m=s.separation_margin_m or 0.0,
    )
