"""Linear MPC about hover: discrete LQR when unconstrained, the limits held, a second solver agrees, falls back."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad2d import Params, saturate, simulate, thrusts_from_inputs
from quad2d.control import LQR, MPC, allocate, default_weights, linearize
from quad2d.control.mpc import MAX_VEHICLES, discretize

ROOT = Path(__file__).resolve().parents[1]
TARGET = (0.0, 2.0)
X_TARGET = np.array([0.0, 2.0, 0.0, 0.0, 0.0, 0.0])
P_LIMITED = Params(F_max=Params().weight)  # each rotor at most m g: thrust-to-weight 2
PHI_MAX, Z_MIN = 0.6, 0.5  # rad, m
#: Starts 2 m to the side, 1 m above or below, tilted 0.4 rad: LQR asks the rotors for more than they give.
STARTS = [np.array([y, 2.0 + dz, phi, 0.0, 0.0, 0.0])
          for y, dz, phi in itertools.product((-2.0, 2.0), (-1.0, 1.0), (-0.4, 0.4))]
#: Tolerances on the limits at the sample instants: rotors (N; OSQP's eps is 1e-5, relative), states (rad, m;
#: the nonlinear vehicle departs from the linear prediction by the small-angle terms).
F_TOL, STATE_TOL = 1e-4, 1e-3


def thrusts(u) -> np.ndarray:
    return np.stack(thrusts_from_inputs(np.asarray(u)), axis=-1)


def run(ctrl: MPC, x0, T: float = 6.0, step: float = 0.01):
    """A closed loop with RK4; also the MPC's own commands (before any clipping) at every sample."""
    raw = []

    def policy(t, x):
        u = ctrl.command(t, x)
        raw.append(u)
        return saturate(allocate(u, ctrl.params), ctrl.params)

    traj = simulate(x0, policy, np.linspace(0.0, T, int(round(T / step)) + 1), ctrl.params, method="rk4")
    return traj, np.array(raw)


def cost(traj, lqr: LQR) -> float:
    """LQR's cost ``integral of (dx^T Q dx + du^T R du) dt`` of a run, by the rectangle rule."""
    dx = traj.x - lqr.x_target
    du = traj.u - lqr.u_hover
    c = np.einsum("ij,jk,ik->i", dx, lqr.Q, dx) + np.einsum("ij,jk,ik->i", du, lqr.R, du)
    return float(np.sum(c[:-1] * np.diff(traj.t)))


# -- the model and the unconstrained case ------------------------------------------------


def test_discretisation_is_exact_for_the_hover_model():
    A, B = linearize(Params())
    dt = 0.02
    A_d, B_d = discretize(A, B, dt)
    # A is nilpotent at hover without drag (phi_dot -> phi -> y_dot -> y: A^4 = 0), so the series ends
    A2, A3 = A @ A, A @ A @ A
    assert np.any(A3 != 0.0) and np.all(A3 @ A == 0.0)
    np.testing.assert_allclose(A_d, np.eye(6) + A * dt + A2 * dt**2 / 2 + A3 * dt**3 / 6, rtol=0, atol=1e-14)
    np.testing.assert_allclose(B_d, (np.eye(6) * dt + A * dt**2 / 2 + A2 * dt**3 / 6 + A3 * dt**4 / 24) @ B,
                               rtol=0, atol=1e-14)
    # and the linear model flown with a held input lands where A_d, B_d say (drag on: A not nilpotent)
    p = Params(drag=0.3)
    A, B = linearize(p)
    A_d, B_d = discretize(A, B, dt)
    x0, du = np.array([0.1, -0.2, 0.05, 0.3, -0.1, 0.2]), np.array([0.2, -0.01])
    steps = 2000
    x = x0.copy()
    for _ in range(steps):  # RK4 on the linear model, input held
        f = lambda x: A @ x + B @ du  # noqa: E731
        k1 = f(x); k2 = f(x + dt / steps / 2 * k1); k3 = f(x + dt / steps / 2 * k2); k4 = f(x + dt / steps * k3)
        x = x + dt / steps / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(x, A_d @ x0 + B_d @ du, rtol=0, atol=1e-12)


@pytest.mark.parametrize("horizon", [1, 5, 30])
def test_first_input_equals_discrete_lqr_when_no_constraint_is_active(horizon):
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=horizon, phi_max=PHI_MAX, z_min=Z_MIN)
    rng = np.random.default_rng(horizon)
    for _ in range(5):
        dx = 0.02 * rng.standard_normal(6)
        ctrl.reset()
        u = ctrl.command(0.0, X_TARGET + dx)
        assert np.all(np.abs(thrusts(u) - P_LIMITED.weight / 2) < 0.5)  # far from the limits
        np.testing.assert_allclose(u - ctrl.u_hover, -ctrl.K_d @ dx, rtol=0, atol=1e-6 * np.abs(ctrl.K_d @ dx).max())
        # the whole plan is discrete LQR's closed loop
        x = dx.copy()
        for k in range(horizon):
            np.testing.assert_allclose(ctrl.plan[k] - ctrl.u_hover, -ctrl.K_d @ x, atol=1e-6)
            x = (ctrl.A_d - ctrl.B_d @ ctrl.K_d) @ x
    assert ctrl.fallbacks == 0


def test_discrete_riccati_tends_to_the_continuous_one_as_the_period_shrinks():
    lqr = LQR(Params())
    gaps = []
    for dt in (0.01, 0.001):
        ctrl = MPC(Params(), horizon=1, dt=dt)
        Q_d, R_d = ctrl.Q * dt, ctrl.R * dt
        BtP = ctrl.B_d.T @ ctrl.P_d
        BtPA = BtP @ ctrl.A_d
        residual = (ctrl.A_d.T @ ctrl.P_d @ ctrl.A_d - ctrl.P_d + Q_d
                    - BtPA.T @ np.linalg.solve(R_d + BtP @ ctrl.B_d, BtPA))
        assert np.abs(residual).max() < 1e-9 * np.abs(ctrl.P_d).max()  # P_d solves the DARE
        gaps.append(np.abs(ctrl.K_d - lqr.K).max() / np.abs(lqr.K).max())
    assert gaps[1] < 0.2 * gaps[0] and gaps[1] < 0.01  # K_d -> K, first order in dt


# -- constraints in closed loop ------------------------------------------------------------


@pytest.fixture(scope="module")
def lqr_limited():
    return LQR(P_LIMITED, target=TARGET)


def test_the_test_starts_saturate_lqr(lqr_limited):
    for x0 in STARTS:
        F = thrusts(lqr_limited.command(0.0, x0))
        assert F.min() < 0.0 or F.max() > P_LIMITED.F_max


@pytest.mark.parametrize("horizon", [10, 40])
def test_limits_hold_and_the_qp_stays_feasible_along_closed_loops(horizon):
    for x0 in STARTS:
        ctrl = MPC(P_LIMITED, target=TARGET, horizon=horizon, phi_max=PHI_MAX, z_min=Z_MIN)
        traj, raw = run(ctrl, x0)
        F = thrusts(raw)
        assert F.min() >= -F_TOL and F.max() <= P_LIMITED.F_max + F_TOL
        at_samples = traj.x[::2]  # the controller's samples: every 0.02 s on a 0.01 s grid
        assert np.abs(at_samples[:, 2]).max() <= PHI_MAX + STATE_TOL
        assert at_samples[:, 1].min() >= Z_MIN - STATE_TOL
        # recursively feasible on these starts: every QP solved, none fell back
        assert ctrl.stats["solves"] == len(at_samples) and ctrl.stats["solved"] == ctrl.stats["solves"]
        assert ctrl.fallbacks == 0
        assert np.abs(traj.x[-1] - X_TARGET).max() < 1e-3


def test_mpc_keeps_the_limits_lqr_breaks_and_settles_at_a_like_cost(lqr_limited):
    ratios = []
    for x0 in STARTS:
        ctrl = MPC(P_LIMITED, target=TARGET, horizon=40, phi_max=PHI_MAX, z_min=Z_MIN)
        mpc_run, raw = run(ctrl, x0)
        lqr_run = simulate(x0, lqr_limited, mpc_run.t, P_LIMITED, method="rk4")
        # LQR, clipped after the fact, tilts far beyond the angle limit MPC keeps
        assert np.abs(lqr_run.phi).max() > PHI_MAX + 0.3 and np.abs(mpc_run.phi[::2]).max() < PHI_MAX + STATE_TOL
        for traj in (mpc_run, lqr_run):  # both settle within 1 mm by 6 s
            assert np.abs(traj.x[-1] - X_TARGET).max() < 1e-3
        ratios.append(cost(mpc_run, lqr_limited) / cost(lqr_run, lqr_limited))
    ratios = np.array(ratios)
    # what we find: within 5 % of LQR's cost either way (lower on most starts), though constrained more
    assert np.all(np.abs(ratios - 1.0) < 0.05) and np.sum(ratios < 1.0) > len(ratios) / 2
    # the mirrored starts (y, phi) -> (-y, -phi) cost the same
    np.testing.assert_allclose(ratios[[0, 1, 2, 3]], ratios[[5, 4, 7, 6]], rtol=1e-4)


def test_the_input_is_held_over_the_sample_period():
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=10, dt=0.02)
    traj = simulate(STARTS[0], ctrl, np.linspace(0.0, 1.0, 501), P_LIMITED, method="rk4")  # step 2 ms
    u = traj.u[:-1].reshape(50, 10, 2)
    assert np.array_equal(u, np.repeat(u[:, :1], 10, axis=1))  # constant over each 20 ms
    assert np.all(np.abs(np.diff(u[:, 0], axis=0)).max(axis=1) > 0)  # and re-solved at each one
    assert ctrl.stats["solves"] == 51


def test_a_batch_is_the_vehicles_one_by_one():
    X = np.array(STARTS[:3])
    batch = MPC(P_LIMITED, target=TARGET, horizon=10, phi_max=PHI_MAX)
    U = batch(0.0, X)
    assert U.shape == (3, 2) and batch.plan.shape == (3, 10, 2)
    for k in range(3):
        one = MPC(P_LIMITED, target=TARGET, horizon=10, phi_max=PHI_MAX)
        np.testing.assert_allclose(one(0.0, X[k]), U[k], rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="at most"):
        batch(0.0, np.tile(X_TARGET, (MAX_VEHICLES + 1, 1)))


# -- a second solver ---------------------------------------------------------------------


def clarabel_solve(qp: dict) -> np.ndarray:
    """The same QP with Clarabel: equalities in a zero cone, finite bounds in a nonnegative cone."""
    clarabel = pytest.importorskip("clarabel")
    from scipy import sparse

    A, l, u = qp["A"], qp["l"], qp["u"]
    eq = l == u
    upper = ~eq & np.isfinite(u)
    lower = ~eq & np.isfinite(l)
    M = sparse.vstack([A[eq], A[upper], -A[lower]], format="csc")
    b = np.concatenate([u[eq], u[upper], -l[lower]])
    cones = [clarabel.ZeroConeT(int(eq.sum())), clarabel.NonnegativeConeT(int(upper.sum() + lower.sum()))]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    solution = clarabel.DefaultSolver(sparse.csc_matrix(qp["P"]), qp["q"], M, b, cones, settings).solve()
    assert str(solution.status) == "Solved"
    return np.array(solution.x)


@pytest.mark.parametrize("eps, tol", [(None, 5e-3), (1e-7, 1e-6)])
def test_the_qp_solution_agrees_with_clarabel_on_random_instances(eps, tol):
    """OSQP (default settings, or tight ones) against Clarabel (an interior-point method) on the same QP.

    ``tol`` bounds the largest difference of the plan's inputs and predicted states, relative to the
    largest of each (OSQP's default tolerances are 1e-5, relative, and its polishing usually gives the
    exact active set; when it does not, the ADMM iterate is what is left).
    """
    settings = None if eps is None else {"eps_abs": eps, "eps_rel": eps}
    rng = np.random.default_rng(7)
    active = 0
    for case in range(12):
        horizon = int(rng.integers(1, 30))
        Q0, R0 = default_weights(P_LIMITED)
        Q = Q0 * np.diag(10.0 ** rng.uniform(-1.0, 1.0, 6))
        R = R0 * np.diag(10.0 ** rng.uniform(-1.0, 1.0, 2))
        ctrl = MPC(P_LIMITED, target=TARGET, Q=Q, R=R, horizon=horizon, phi_max=float(rng.uniform(0.3, 1.0)),
                   z_min=float(rng.uniform(0.5, 1.9)) if case % 2 else None, solver_settings=settings)
        x = X_TARGET + rng.uniform(-1, 1, 6) * [2.0, 1.0, 0.5, 2.0, 2.0, 5.0]
        x[2] = np.clip(x[2], -ctrl.phi_max, ctrl.phi_max)
        qp = ctrl.qp_matrices(x)
        w = clarabel_solve(qp)
        u = ctrl.command(0.0, x)
        assert ctrl.stats["solved"] == 1
        n_x = 6 * (horizon + 1)
        du, dX = w[n_x:].reshape(horizon, 2), w[:n_x].reshape(horizon + 1, 6)
        assert np.abs(ctrl.plan - ctrl.u_hover - du).max() <= tol * np.abs(du).max()
        assert np.abs(ctrl.predicted - X_TARGET - dX).max() <= tol * np.abs(dX).max()
        np.testing.assert_allclose(u, saturate(allocate(ctrl.plan[0], P_LIMITED), P_LIMITED), rtol=0, atol=1e-12)
        Aw = qp["A"] @ w
        active += int(np.any(np.minimum(Aw - qp["l"], qp["u"] - Aw)[n_x:] < 1e-6))
    assert active == 12  # every instance has an inequality constraint active


# -- bad input, bad luck -----------------------------------------------------------------


def test_bad_settings_are_refused():
    for horizon in (0, -3, 1.5, True, 10**6):
        with pytest.raises(ValueError, match="horizon"):
            MPC(P_LIMITED, horizon=horizon)
    with pytest.raises(ValueError, match="symmetric"):
        MPC(P_LIMITED, Q=np.triu(np.ones((6, 6))) + np.eye(6))
    with pytest.raises(ValueError, match="semi-definite"):
        MPC(P_LIMITED, Q=[1, 1, 1, 1, 1, -1])
    with pytest.raises(ValueError, match="positive definite"):
        MPC(P_LIMITED, R=[1.0, 0.0])
    with pytest.raises(ValueError, match="no stabilising"):
        MPC(P_LIMITED, Q=[0, 0, 1, 1, 1, 1])  # the position drifts unpenalised
    for dt in (0.0, -0.02, float("nan")):
        with pytest.raises(ValueError, match="dt"):
            MPC(P_LIMITED, dt=dt)
    for phi_max in (0.0, -0.1, 4.0):
        with pytest.raises(ValueError, match="phi_max"):
            MPC(P_LIMITED, phi_max=phi_max)
    with pytest.raises(ValueError, match="below z_min"):
        MPC(P_LIMITED, target=(0.0, 1.0), z_min=1.5)
    with pytest.raises(ValueError, match="OSQP"):
        MPC(P_LIMITED, solver_settings={"no_such_setting": 1})
    with pytest.raises(ValueError, match="per-vehicle"):
        MPC(Params.per_vehicle(P_LIMITED, m=[0.8, 0.9]))


def test_a_start_outside_the_state_limits_is_refused():
    ctrl = MPC(P_LIMITED, target=TARGET, phi_max=PHI_MAX, z_min=Z_MIN)
    with pytest.raises(ValueError, match="angle limit"):
        ctrl(0.0, [0.0, 2.0, 0.7, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="height limit"):
        ctrl(0.0, [0.0, 0.4, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"vehicle 1"):
        ctrl(0.0, [X_TARGET, [0.0, 2.0, -0.7, 0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="angle limit"):
        simulate([0.0, 2.0, -0.7, 0.0, 0.0, 0.0], ctrl, np.linspace(0, 1, 11), P_LIMITED)


def test_a_solver_that_stops_early_falls_back_to_saturated_lqr_and_counts_it():
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=20, solver_settings={"max_iter": 1})
    traj = simulate(STARTS[0], ctrl, np.linspace(0.0, 2.0, 201), P_LIMITED, method="rk4")
    solves = 101  # every 0.02 s on a 0.01 s grid
    assert ctrl.stats["solves"] == solves and ctrl.stats["solved"] == 0
    assert ctrl.fallbacks == solves and ctrl.stats["lqr"] == solves and ctrl.stats["shifted"] == 0
    assert set(ctrl.stats["status"]) == {"maximum iterations reached"}
    assert np.all(np.isfinite(traj.x)) and np.all(np.isfinite(traj.u))
    # the input is discrete LQR's, made feasible for the rotors
    dx = STARTS[0] - X_TARGET
    lqr_u = saturate(allocate(ctrl.u_hover - ctrl.K_d @ dx, P_LIMITED), P_LIMITED)
    np.testing.assert_array_equal(traj.u[0], lqr_u)
    F = thrusts(traj.u)
    assert F.min() >= 0.0 and F.max() <= P_LIMITED.F_max


def test_an_infeasible_qp_falls_back_to_the_shifted_plan_then_to_lqr():
    horizon, dt = 5, 0.02
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=horizon, dt=dt, phi_max=PHI_MAX)
    ctrl(0.0, STARTS[0])
    plan = ctrl.plan
    # beyond the angle limit and turning away faster than the rotors can stop it within one sample: infeasible
    far = np.array([0.0, 2.0, 1.2, 0.0, 0.0, 40.0])
    got = [ctrl(k * dt, far) for k in range(1, horizon + 2)]
    assert ctrl.stats["solves"] == horizon + 2 and ctrl.stats["solved"] == 1
    assert ctrl.fallbacks == horizon + 1
    assert ctrl.stats["shifted"] == horizon - 1 and ctrl.stats["lqr"] == 2
    assert ctrl.stats["status"].get("primal infeasible", 0) == horizon + 1
    for k in range(1, horizon):  # the plan, one sample on at each
        np.testing.assert_allclose(got[k - 1], saturate(allocate(plan[k], P_LIMITED), P_LIMITED), atol=1e-12)
    lqr_u = saturate(allocate(ctrl.u_hover - ctrl.K_d @ (far - X_TARGET), P_LIMITED), P_LIMITED)
    np.testing.assert_allclose(got[-1], lqr_u, atol=1e-12)
    assert all(np.all(np.isfinite(u)) for u in got)
    ctrl(horizon * 10 * dt, STARTS[0])  # back inside: solved again
    assert ctrl.stats["solved"] == 2


def test_a_new_run_starts_afresh():
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=10)
    first = simulate(STARTS[1], ctrl, np.linspace(0.0, 1.0, 51), P_LIMITED, method="rk4")
    again = simulate(STARTS[1], ctrl, np.linspace(0.0, 1.0, 51), P_LIMITED, method="rk4")
    np.testing.assert_allclose(again.x, first.x, rtol=0, atol=1e-9)


def test_set_target_moves_the_hover_point_and_the_height_bound():
    ctrl = MPC(P_LIMITED, target=TARGET, horizon=20, z_min=Z_MIN)
    ctrl.set_target((1.0, 3.0))
    traj = simulate([1.0, 2.0, 0.0, 0, 0, 0], ctrl, np.linspace(0.0, 6.0, 301), P_LIMITED, method="rk4")
    assert np.abs(traj.x[-1] - [1.0, 3.0, 0, 0, 0, 0]).max() < 1e-3
    qp = ctrl.qp_matrices([1.0, 3.0, 0, 0, 0, 0])
    assert np.isclose(qp["l"][-1], Z_MIN - 3.0)  # dz >= z_min - z_target
    with pytest.raises(ValueError, match="below z_min"):
        ctrl.set_target((0.0, 0.0))


def test_importing_the_controllers_does_not_load_the_solver():
    code = ("import sys, quad2d, quad2d.control\n"
            "from quad2d.control import MPC\n"
            "print(' '.join(m for m in ('osqp', 'scipy', 'clarabel') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(ROOT))).stdout
    assert out.split() == []


def test_mpc_flies_the_hover_env_through_controller_policy():
    pytest.importorskip("gymnasium")
    from quad2d.envs import hover
    from quad2d.learn import ControllerPolicy, evaluate

    p = Params.realistic()  # the Hover env's nominal vehicle
    ctrl = MPC(p, target=hover.TARGET, horizon=10, dt=0.02)  # the env's control period
    report = evaluate(ControllerPolicy(ctrl), episodes=4, seed=0)
    assert report["success_rate"] == 1.0 and report["crash_rate"] == 0.0
    assert ctrl.stats["solves"] > 0 and ctrl.stats["solves"] % 4 == 0  # one solve per vehicle and step
    assert ctrl.fallbacks == 0
