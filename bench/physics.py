"""Cost of the coupled-dynamics simulator per simulated second at 1 kHz.

    python bench/physics.py [--seconds S]

Prints, for n = 1, 2, 4, 8, 16, the wall time per simulated second and the
real-time factor of (a) the compiled scalar kernel the simulator uses and (b) a
vectorised NumPy formulation of the same RK4 step, so the choice is measured.
The n = 2 target is at least 200x real time with cost growing at most linearly.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import gcs  # noqa: F401  (first: the kernels' versioned cache, gcs.kernel_cache)
from sim_bridge.physics import CoupledSimulator, PhysicsParams, QuadrotorParams, hover_state
from sim_bridge.physics.rotations import quat_to_matrix

G = 9.80665


def make_system(n: int) -> tuple[PhysicsParams, object]:
    quad = QuadrotorParams(mass=1.5, inertia=[0.02, 0.02, 0.04], arm_length=0.25,
                           cable_length=1.0)
    params = PhysicsParams(quads=(quad,) * n, load_mass=0.5 * n)
    if n == 1:
        q = np.array([[0.0, 0.0, 1.0]])
    else:
        az = 2 * np.pi * np.arange(n) / n
        b = np.pi / 4
        q = np.column_stack([np.sin(b) * np.cos(az), np.sin(b) * np.sin(az),
                             np.full(n, np.cos(b))])
    return params, hover_state(params, np.array([0.0, 0.0, -10.0]), q)  # in the air, taut


def numpy_rk4_seconds(params: PhysicsParams, state, steps: int) -> float:
    """The same translational + rotational model as vectorised NumPy, for comparison."""
    n = params.n
    m_q, L, m_l = params.quad_masses, params.cable_lengths, params.load_mass
    J = np.array([qd.inertia for qd in params.quads])
    Jinv = np.linalg.inv(J)
    B = np.array([qd.allocation for qd in params.quads])
    f = state.motor_thrust

    def deriv(x):
        v_l, q, dq, R, w = x
        wrench = np.einsum("nij,nj->ni", B, f)
        r = R[:, :, 2]
        F = -wrench[:, :1] * r + np.outer(m_q, [0, 0, G])
        w2 = np.sum(dq * dq, axis=1)
        M = m_l * np.eye(3) + np.einsum("n,ni,nj->ij", m_q, q, q)
        rhs = np.array([0, 0, m_l * G]) + ((np.sum(q * F, 1) - m_q * L * w2)[:, None] * q).sum(0)
        a_l = np.linalg.solve(M, rhs)
        T = m_q * (q @ a_l + L * w2) - np.sum(q * F, 1)
        a_q = (F + T[:, None] * q) / m_q[:, None]
        ddq = (a_l[None] - a_q) / L[:, None]
        S = np.zeros((n, 3, 3))
        S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
        S -= S.transpose(0, 2, 1)
        dR = R @ S
        Jw = np.einsum("nij,nj->ni", J, w)
        dw = np.einsum("nij,nj->ni", Jinv, wrench[:, 1:] - np.cross(w, Jw))
        return a_l, dq, ddq, dR, dw

    x = [state.v_l.copy(), state.q.copy(), state.dq.copy(),
         np.array([quat_to_matrix(qt) for qt in state.quat]), state.omega.copy()]
    dt = params.dt
    t0 = time.perf_counter()
    for _ in range(steps):
        k1 = deriv(x)
        k2 = deriv([a + 0.5 * dt * b for a, b in zip(x, k1, strict=True)])
        k3 = deriv([a + 0.5 * dt * b for a, b in zip(x, k2, strict=True)])
        k4 = deriv([a + dt * b for a, b in zip(x, k3, strict=True)])
        x = [a + dt / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4,
                                                                           strict=True)]
        x[1] /= np.linalg.norm(x[1], axis=1, keepdims=True)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per n")
    args = parser.parse_args()
    steps = int(round(args.seconds * 1000))
    print(f"{'n':>3} {'kernel s/sim-s':>15} {'kernel RTF':>11} {'numpy s/sim-s':>14} "
          f"{'numpy RTF':>10} {'kernel/numpy':>13} {'cost/n vs n=1':>14}")
    base = None
    for n in (1, 2, 4, 8, 16):
        params, state = make_system(n)
        sim = CoupledSimulator(params, state)
        sim.step(state.motor_thrust, 10)  # compile outside the timing
        t0 = time.perf_counter()
        sim.step(state.motor_thrust, steps)
        kernel = (time.perf_counter() - t0) / args.seconds
        numpy_steps = max(200, steps // 50)
        numpy_cost = numpy_rk4_seconds(params, state, numpy_steps) / (numpy_steps / 1000)
        base = base or kernel
        print(f"{n:>3} {kernel:>15.5f} {1 / kernel:>10.0f}x {numpy_cost:>14.4f} "
              f"{1 / numpy_cost:>9.1f}x {numpy_cost / kernel:>12.0f}x "
              f"{kernel / (n * base):>14.2f}", flush=True)


if __name__ == "__main__":
    main()
