"""The per-cycle fast paths give the same numbers (bit for bit) and the same errors
as the reference code they stand in for (numpy expressions, validated constructors,
``csv.writer``, ``forward``)."""

from __future__ import annotations

import csv
import dataclasses
import io

import numpy as np
import pytest

from gcs.control import ControllerState, quat_to_rotation
from gcs.flatness import FlatModel, forward
from gcs.runner.cycle import NominalReference, rotations, tilt_deg
from gcs.runner.recorder import CycleRecord, Recorder
from gcs.trajectory import Circle
from sim_bridge.autopilot.rate_loop import RateLoopParams
from sim_bridge.physics import PhysicsParams, QuadrotorParams, hover_state
from sim_bridge.physics.rotations import quat_from_matrix, quat_to_matrix, rotation_with_z_axis
from sim_bridge.plant import Plant

RNG = np.random.default_rng(7)


def _measured(n: int = 3):
    quat = RNG.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    x_l = RNG.normal(size=3)
    x_Q = x_l - RNG.uniform(0.8, 1.2, size=(n, 1)) * np.array([0.3, 0.2, 0.9])
    return quat, x_l, RNG.normal(size=3), x_Q, RNG.normal(size=(n, 3)), RNG.normal(size=(n, 3))


def _slow_from_positions(t, x_l, v_l, x_Q, v_Q, R, omega) -> ControllerState:
    """The validated construction with numpy expressions (the code the fast path replaced)."""
    rel = x_l[None, :] - x_Q
    dist = np.linalg.norm(rel, axis=1)
    q = rel / dist[:, None]
    drel = (v_l[None, :] - v_Q) / dist[:, None]
    dq = drel - np.sum(drel * q, axis=1)[:, None] * q
    return ControllerState(t=t, R=R, omega=omega, x_l=x_l, v_l=v_l, q=q, dq=dq, x_Q=x_Q,
                           v_Q=v_Q)


def test_rotations_match_the_scalar_formula_and_quat_to_rotation() -> None:
    quat = _measured(4)[0] * 1.3  # not unit: normalized by 2 / |quat|^2
    R = rotations(quat)
    for i, (w, x, y, z) in enumerate(quat.tolist()):
        k = 2.0 / (w * w + x * x + y * y + z * z)
        assert R[i, 0, 1] == k * (x * y - w * z)
        assert R[i, 2, 2] == 1 - k * (x * x + y * y)
    np.testing.assert_allclose(R, quat_to_rotation(quat), atol=1e-14)


def test_tilt_matches_the_numpy_expression() -> None:
    R = rotations(_measured(50)[0])
    R[3, 2, 2], R[4, 2, 2], R[5, 2, 2] = np.nan, 1.0 + 1e-12, -1.0 - 1e-12
    expected = np.degrees(np.arccos(np.clip(R[:, 2, 2], -1.0, 1.0)))
    np.testing.assert_allclose(tilt_deg(R), expected, rtol=1e-15, atol=0)  # NaN == NaN here
    assert tilt_deg(R)[4] == 0.0 and tilt_deg(R)[5] == 180.0


def test_from_positions_fast_path_is_bit_identical() -> None:
    for _ in range(20):
        quat, x_l, v_l, x_Q, v_Q, omega = _measured()
        R = rotations(quat)
        fast = ControllerState.from_positions(0.25, x_l, v_l, x_Q, v_Q, R, omega)
        slow = _slow_from_positions(0.25, x_l, v_l, x_Q, v_Q, R, omega)
        for name in ("R", "omega", "x_l", "v_l", "q", "dq", "x_Q", "v_Q"):
            assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
        assert fast.t == slow.t
        # the state owns its arrays
        assert not np.shares_memory(fast.x_Q, x_Q) and not np.shares_memory(fast.R, R)


@pytest.mark.parametrize(("field", "message"), [("x_l", "x_l: must be finite"),
                                                ("v_l", "v_l: must be finite"),
                                                ("omega", "omega: must be finite"),
                                                ("R", "R: must be finite"),
                                                ("x_Q", "q: must be finite"),
                                                ("v_Q", "dq: must be finite")])
def test_from_positions_bad_input_same_error_as_the_validated_path(field: str,
                                                                   message: str) -> None:
    quat, x_l, v_l, x_Q, v_Q, omega = _measured()
    args = {"x_l": x_l, "v_l": v_l, "x_Q": x_Q, "v_Q": v_Q, "R": rotations(quat),
            "omega": omega}
    args[field] = args[field].copy()
    args[field].flat[1] = np.nan
    with pytest.raises(ValueError, match=message):
        _slow_from_positions(0.0, **args)
    with pytest.raises(ValueError, match=message):
        ControllerState.from_positions(0.0, **args)


def test_from_positions_vehicle_on_the_load_and_free_vehicles() -> None:
    quat, x_l, v_l, x_Q, v_Q, omega = _measured()
    x_Q[1] = x_l
    with pytest.raises(ValueError, match="x_Q: a vehicle coincides with the load"):
        ControllerState.from_positions(0.0, x_l, v_l, x_Q, v_Q, rotations(quat), omega)
    st = ControllerState.from_vehicles(1.0, x_Q, v_Q, rotations(quat), omega)
    assert np.array_equal(st.x_Q, x_Q) and st.x_l is None and not st.has_load
    v_Q[2, 0] = np.inf
    with pytest.raises(ValueError, match="v_Q: must be finite"):
        ControllerState.from_vehicles(1.0, x_Q, v_Q, rotations(quat), omega)


def test_nominal_reference_matches_forward() -> None:
    model = FlatModel(0.5, (1.5, 1.5), (1.0, 1.0), (np.pi / 4,) * 2, (0.0, np.pi), 9.80665)
    nominal = NominalReference(model)
    traj = Circle(2.0, np.pi / 2)
    for t in np.linspace(0.0, 4.0, 9):
        jet = traj.jet(t)
        assert np.array_equal(nominal.quad_positions(jet), forward(jet, model).x_Q[:, 0])
    free_fall = np.zeros((6, 3))
    free_fall[2, 2] = 9.80665  # x_ld'' = g e3: no tension, the map is singular (NaN)
    assert np.all(np.isnan(nominal.quad_positions(free_fall)))


def _plant(n: int = 2) -> Plant:
    quads = tuple(QuadrotorParams(mass=1.5, inertia=np.array([0.03, 0.03, 0.05]),
                                  arm_length=0.2, cable_length=1.0) for _ in range(n))
    physics = PhysicsParams(quads=quads, load_mass=0.5)
    q = np.array([[0.5, 0.0, 0.8], [-0.5, 0.0, 0.8]])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    state = hover_state(physics, np.zeros(3), q, np.array([0.3, -1.0]))
    return Plant(physics, [RateLoopParams() for _ in range(n)], state)


def test_thrust_vector_attitude_matches_the_numpy_construction() -> None:
    plant = _plant()
    for F in ([1.0, -2.0, -15.0], [0.0, 0.0, -14.7], [6.0, 5.0, -3.0], [0.2, 0.1, 9.0]):
        F = np.array(F)
        before = plant.attitudes()[1]
        yaw = np.arctan2(quat_to_matrix(before)[1, 0], quat_to_matrix(before)[0, 0])
        expected = quat_from_matrix(rotation_with_z_axis(-F / np.linalg.norm(F), yaw))
        plant.set_thrust_vector(1, F)
        np.testing.assert_allclose(plant.attitudes()[1], expected, rtol=0, atol=1e-15)
        assert np.all(plant.body_rates()[1] == 0.0)
        np.testing.assert_allclose(plant.state.motor_thrust[1], np.linalg.norm(F) / 4, rtol=1e-15)
    with pytest.raises(ValueError, match="vehicle 0: thrust vector must be 3 finite"):
        plant.set_thrust_vector(0, np.array([0.0, np.nan, -10.0]))


def test_rate_setpoints_equal_one_call_per_vehicle() -> None:
    a, b = _plant(), _plant()
    rates = np.array([[0.1, -0.2, 0.05], [0.0, 0.3, -0.1]])
    thrust = np.array([0.45, 1.3])  # the second is clipped to 1
    for _ in range(3):
        a.set_rate_setpoints(rates, thrust)
        for i in range(2):
            b.set_rate_setpoint(i, rates[i], float(thrust[i]))
        a.advance(10)
        b.advance(10)
        rates = rates * 0.5
    assert np.array_equal(a.sim.state_vector, b.sim.state_vector)
    with pytest.raises(ValueError, match="vehicle 1: rate setpoint needs 3 finite rates"):
        a.set_rate_setpoints(rates, np.array([0.5, np.nan]))


def test_snapshot_matches_the_state_object() -> None:
    plant = _plant()
    plant.set_rate_setpoints(np.zeros((2, 3)), np.array([0.5, 0.5]))
    plant.advance(20)
    x_q, v_q, quat, omega, x_l, v_l = plant.snapshot()
    st = plant.state
    lengths = plant.physics.cable_lengths
    assert np.array_equal(x_q, st.quad_positions(lengths))
    assert np.array_equal(v_q, st.quad_velocities(lengths))
    for got, want in ((quat, st.quat), (omega, st.omega), (x_l, st.x_l), (v_l, st.v_l)):
        assert np.array_equal(got, want)


def test_recorder_csv_is_what_csv_writer_writes(tmp_path) -> None:
    n = 2
    rec = CycleRecord(t=0.01, x_l=np.array([0.1, -2.0, 1e-12]), x_ld=np.array([0.0, 0.0, 3.0]),
                      tensions=np.array([np.nan, 4.25]), thrust_n=np.array([14.0, 1e5]),
                      thrust_normalized=np.array([0.5, 1.0]), body_rates=-np.ones((n, 3)) / 3,
                      x_quad=np.arange(6.0).reshape(n, 3), x_quad_ref=np.full((n, 3), -0.0),
                      tilt_deg=np.array([1.5, np.inf]), lyapunov=(1.0, 2.0, 3.0, 6.0))
    path = tmp_path / "ts.csv"
    with Recorder(n, path) as recorder:
        recorder.write(rec)
    expected = io.StringIO(newline="")
    writer = csv.writer(expected)
    writer.writerow(recorder.header)
    writer.writerow([f"{v:.9g}" for v in rec.row()])
    assert path.read_bytes() == expected.getvalue().encode("utf-8")
    assert len(rec.row()) == len(recorder.header)
    assert recorder.array()[0, recorder.header.index("thrust_1")] == 1e5



@pytest.mark.parametrize("name", ["paper-circle", "paper-circle-ideal-thrust",
                                  "paper-circle-free-flying", "free-flying-quad"])
def test_per_cycle_objects_have_every_field(name: str) -> None:
    """The per-cycle dataclasses are built by ``fast_frozen``: each must carry exactly its
    fields (``dataclasses.replace`` rebuilds it through ``__init__``)."""
    from sim_helpers import mission

    from gcs.app import sim_views
    from gcs.app import views as run_views
    from gcs.app.sim import apply, measure
    from gcs.control import make_controller
    from gcs.mission import views
    from gcs.mission.preflight import flat_model
    from gcs.runner.cycle import ControlCycle
    from gcs.runner.latency import LatencyCompensator

    spec = mission(name)
    physics = sim_views.physics_params(spec)
    plant = Plant(physics, list(sim_views.rate_loop_params(spec)),
                  sim_views.initial_state(spec, physics))
    response = run_views.response_model(spec)
    cycle = ControlCycle(make_controller(views.controller_config(spec), views.trajectory(spec)),
                         views.trajectory(spec), run_views.thrust_models(spec), Recorder(plant.n),
                         None, LatencyCompensator(response) if response else None,
                         None if spec.load is None else flat_model(spec, believed=True))
    for _ in range(3):
        m = measure(plant)
        result = cycle.step(m)
        apply(plant, result.setpoints, spec.controller.kind == "cooperative-ideal-thrust")
        plant.advance(10)
    out = result.output
    for obj in (m, result, result.setpoints, result.record, out, out.lyapunov, out.reference):
        assert set(vars(obj)) == {f.name for f in dataclasses.fields(obj)}, type(obj).__name__
        dataclasses.replace(obj)
        with pytest.raises(dataclasses.FrozenInstanceError):
            obj.t = 0.0  # still frozen
