"""Closed loops on the controller's own model (ideal thrust, and the kinematic inner
loop r' = u): the paper's circle from the offset [3, -2, 2] m (section 4)."""

import numpy as np
import pytest
from coop_closed_loop import OFFSET, STIFF_GAINS, config, run_coupled, run_free_quad

from gcs.control import CooperativeGains
from gcs.trajectory import Circle, Helix, Hover

CIRCLE = Circle(2.0, np.pi / 2)


def _at(run, t):
    return int(np.searchsorted(run.t, t - 1e-9))


def test_ideal_thrust_circle_converges_like_fig3():
    run = run_coupled(config("cooperative-ideal-thrust"), CIRCLE, 12.0, 0.01,
                      kinematic_inner=False)
    assert run.err[0] == pytest.approx(np.linalg.norm(OFFSET))
    assert run.err[-1] < 0.01  # below 1 cm by 12 s (here ~1e-8 m)
    assert run.v_total[0] / run.v_total[-1] > 1e6
    # Theorem 4 (re-derived law): V_q' = -k_w |e_w|^2, so V_q never grows
    assert np.max(np.diff(run.v_cable)) <= 1e-9 * run.v_cable[0]
    assert run.min_tension.min() > 0.0  # cables stay taut


def test_kinematic_inner_loop_cascade_law():
    run = run_coupled(config("cooperative"), CIRCLE, 10.0, 0.01, kinematic_inner=True)
    assert run.err[-1] < 1e-3
    assert run.v_total[0] / run.v_total[-1] > 1e6
    # inner-loop Lyapunov c sum(1 - r.r*): derivative -c k_Q |r x r*|^2 <= 0
    assert np.max(np.diff(run.v_inner)) <= 1e-9


def test_backstepping_law_makes_cable_plus_inner_lyapunov_non_increasing():
    run = run_coupled(config("cooperative", inner_loop_law="backstepping"), CIRCLE, 8.0,
                      0.01, kinematic_inner=True)
    w = run.v_cable + run.v_inner  # (20): V_cable + c sum(1 - r.r*)
    assert np.max(np.diff(w)) <= 1e-9 * w[0]
    assert run.err[-1] < 1e-3


def test_filtered_r_star_rate_with_the_inner_loop_like_fig4():
    # the filter is stateful: the RK4 stages feed it at t, t + dt/2 and t + dt
    filt = run_coupled(config("cooperative", gains=CooperativeGains(**STIFF_GAINS),
                              r_star_derivative="filtered", filter_time_constant_s=0.02),
                       CIRCLE, 8.0, 0.005, kinematic_inner=True)
    settled = filt.t >= 6.0
    # the paper's Fig. 4 reports ~3.5 mm with a filtered r*'
    assert np.mean(filt.err[settled]) < 0.01


def test_filtered_cable_derivatives_lose_to_the_analytic_ones():
    stiff = CooperativeGains(**STIFF_GAINS)
    ideal_filt = run_coupled(config("cooperative-ideal-thrust", gains=stiff,
                                    cable_direction_derivative="filtered"), CIRCLE, 8.0,
                             0.005, kinematic_inner=False)
    ideal = run_coupled(config("cooperative-ideal-thrust", gains=stiff), CIRCLE, 8.0, 0.005,
                        kinematic_inner=False)
    settled = ideal.t >= 6.0
    e_f = np.mean(ideal_filt.err[settled])
    e_a = np.mean(ideal.err[settled])
    assert 100 * e_a < e_f < 0.05


def test_single_slung_load():
    run = run_coupled(config("single-slung-load", n=1), CIRCLE, 10.0, 0.01,
                      kinematic_inner=False)
    assert run.err[-1] < 1e-3
    assert np.max(np.diff(run.v_cable)) <= 1e-9 * run.v_cable[0]


def test_three_vehicles_with_azimuths():
    cfg = config("cooperative-ideal-thrust", n=3, beta=(0.6, 0.5, 0.55),
                 azimuths=(0.0, 2.1, 4.2))
    run = run_coupled(cfg, CIRCLE, 10.0, 0.01, kinematic_inner=False,
                      offset=np.array([1.0, -1.0, 0.5]))
    assert run.err[-1] < 1e-3
    assert np.max(np.diff(run.v_cable)) <= 1e-9 * run.v_cable[0]


def test_free_flying_quadrotor_tracks_the_circle():
    run = run_free_quad(config("free-flying-quad", n=1), Circle(2.0, 1.0), 8.0, 0.01,
                        offset=np.array([1.0, -1.0, 0.5]))
    assert run.err[-1] < 1e-4
    assert np.max(np.diff(run.v_inner)) <= 1e-9


def test_free_flying_baseline_is_far_worse_than_cooperative_on_the_helix():
    helix = Helix(2.0, np.pi / 2, 0.5, np.pi / 2)
    off = np.array([0.3, -0.2, 0.2])
    ff = run_coupled(config("free-flying"), helix, 10.0, 0.01, kinematic_inner=False,
                     offset=off)
    co = run_coupled(config("cooperative-ideal-thrust"), helix, 10.0, 0.01,
                     kinematic_inner=False, offset=off)
    settled = ff.t >= 6.0
    assert np.mean(ff.err[settled]) > 100 * np.mean(co.err[settled])
    assert np.mean(ff.err[settled]) > 0.01


def test_hover_equilibrium_is_held_exactly():
    run = run_coupled(config("cooperative"), Hover([0.0, 0.0, -3.0]), 1.0, 0.01,
                      kinematic_inner=True, offset=np.zeros(3))
    assert np.max(run.err) < 1e-12
    assert np.max(run.v_total) < 1e-20
