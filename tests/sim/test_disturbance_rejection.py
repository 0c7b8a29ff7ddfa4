"""A load heavier or lighter than the mission says: the online mass estimate (the
system's momentum, gcs.control.load_mass) and the load loop's integral action, on the
paper circle in closed loop against the simulator, and each piece on its own."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import mission, run

from gcs.control.cooperative import LoadIntegral
from gcs.control.load_mass import LoadMassEstimator
from gcs.control.params import CooperativeGains

G = 9.81


def _gains(**changes: float) -> dict:
    gains = mission("paper-circle").controller.gains.model_dump()
    return {**gains, **changes}


def _late_error(out, t_from: float) -> float:
    t = out.recorder.column("t")
    return float(np.max(out.recorder.column("e_l_norm")[t >= t_from]))


@pytest.mark.parametrize("scale", [1 / 1.3, 1 / 0.7])
def test_an_unknown_load_mass_is_learned_and_tracked_within_a_centimetre(scale) -> None:
    """The load 30 % above and below the mission's belief (estimate 0.5 kg / 1.3 and
    / 0.7 for the true 0.5 kg): with the estimate on, the error stays under 1 cm from
    10 s (docs/reliability.md's row); with it off the same flight is centimetres off."""
    believed = 0.5 * scale
    spec = mission("paper-circle", duration_s=20.0, controller={
        "load_mass_estimate": believed, "gains": _gains(load_mass_time_constant_s=1.0)})
    out = run(spec)
    assert out.result.completed, out.result.abort_reason
    assert _late_error(out, 10.0) < 0.01
    off = run(mission("paper-circle", duration_s=20.0,
                      controller={"load_mass_estimate": believed}))
    assert _late_error(off, 10.0) > 0.03


def test_the_estimator_reads_the_mass_from_the_momentum_balance() -> None:
    """Two 1.5 kg vehicles and a 0.8 kg load bobbing vertically at 0.5 Hz (so the
    accelerations are not zero): the thrust that holds and accelerates them, fed to
    the estimator, gives the load's mass back, after the filters settle."""
    mQ = np.array([1.5, 1.5])
    m_l = 0.8
    est = LoadMassEstimator(0.5, mQ, np.array([40.0, 40.0]), 1.0, G)
    R = np.tile(np.eye(3), (2, 1, 1))
    amp, w = 0.3, np.pi
    assert est.update(0.0, R, np.full(2, 11.0), np.zeros((2, 3)), np.zeros(3)) == 0.5
    for k in range(1, 1001):
        t = k * 0.01
        v = amp * np.cos(w * t)  # NED z velocity of everything
        a = -amp * w * np.sin(w * t)
        total = float((m_l + mQ.sum()) * (G - a))  # sum of f_z
        v_Q = np.zeros((2, 3))
        v_Q[:, 2] = v
        mass = est.update(t, R, np.full(2, total / 2), v_Q, np.array([0.0, 0.0, v]))
    assert mass == pytest.approx(m_l, rel=0.02)


def test_the_estimate_waits_for_its_filters_and_stays_within_its_bounds() -> None:
    mQ = np.array([1.5])
    est = LoadMassEstimator(0.5, mQ, np.array([100.0]), 1.0, G)
    R = np.eye(3)[None]
    for k in range(300):  # rotors carrying 20 kg on a 1.5 kg vehicle
        mass = est.update(k * 0.01, R, np.array([21.5 * G]), np.zeros((1, 3)), np.zeros(3))
        if k * 0.01 < 2.0:
            assert mass == 0.5
    assert mass == pytest.approx(1.0)  # twice the mission's, the upper bound


def test_the_integral_integrates_only_near_the_reference_and_is_bounded() -> None:
    I = LoadIntegral(k_i=1.0, limit_mps2=0.2, zone_m=0.5)
    I.update(0.0, np.zeros(3), np.zeros(3))
    I.update(0.1, np.zeros(3), np.array([0.0, 0.0, 1.0]))  # 1 m off: the PD's business
    assert not I.term.any()
    for k in range(2, 200):
        I.update(0.1 * k, np.zeros(3), np.array([0.0, 0.0, 0.3]))
    assert np.linalg.norm(I.term) == pytest.approx(0.2)
    assert I.term[2] < 0  # x_ld - x_l
    I.reset()
    assert not I.term.any()


def test_the_integral_gain_must_keep_the_load_loop_stable() -> None:
    with pytest.raises(ValueError, match="k_i: must be below k_x k_v"):
        CooperativeGains(k_x=1.5, k_v=2.0, k_q=12, k_w=7, k_Q=25, k_yaw=2, k_i=3.0)


def test_the_integral_removes_the_sag_of_a_heavier_load() -> None:
    """Believed 30 % lighter: the PD alone lets the load hang about 10 cm low; k_i
    takes the mean vertical error over the last 10 s under 2 mm."""
    believed = 0.5 / 1.3

    def sag(**gains: float) -> float:
        out = run(mission("paper-circle", duration_s=25.0, controller={
            "load_mass_estimate": believed, "gains": _gains(**gains)}))
        t = out.recorder.column("t")
        return float(np.mean(out.recorder.column("e_l_z")[t >= 15.0]))

    assert sag() > 0.05
    assert abs(sag(k_i=0.5)) < 0.002
