"""Tests for quad2d.convergence: errors and orders, work, energy, closed loops and stability."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quad2d.convergence
from quad2d import Params, simulate
from quad2d.analytic import angle_solution, zero_torque_solution
from quad2d.convergence import (
    EVALUATIONS_PER_STEP,
    energy,
    fit_order,
    global_error,
    run_closed_loop,
    stability_function,
    stability_limit,
    step_for_error,
    time_grid,
    tolerance_error,
)
from quad2d.integrators import METHODS, ORDERS, rk4_step

P = Params()
T = 2.0
# A spinning climb with no torque: the closed form is exact and nothing is a polynomial in t.
X0_SPIN = np.array([0.0, 1.0, 0.2, 0.5, 0.0, 1.5])
U_SPIN = np.array([1.2 * P.weight, 0.0])
X_SPIN = zero_torque_solution(T, X0_SPIN, U_SPIN[0])


def pd(kp, kd, params=P):
    """Hover thrust and a PD law on the angle, for any batch shape."""
    def feedback(x):
        x = np.asarray(x)
        return np.stack([np.full(x.shape[:-1], params.weight), -(kp * x[..., 2] + kd * x[..., 5])], axis=-1)
    return feedback


def phi_exact(kp, kd, x0, t, params=P):
    """The closed-loop angle and rate of ``pd``: a linear 2 x 2 system, solved by eigenvectors."""
    b = params.l / params.I
    A = np.array([[0.0, 1.0], [-b * kp, -b * kd]])
    w, V = np.linalg.eig(A)
    return (V @ (np.exp(np.outer(w, t)) * np.linalg.solve(V, np.asarray(x0)[[2, 5]])[:, None])).real


# --- time_grid -------------------------------------------------------------------------

def test_time_grid_has_whole_equal_steps_from_zero_to_T():
    t = time_grid(10.0, 15 / 999)  # 10 s is 666 of the post's steps
    assert len(t) == 667 and t[0] == 0.0 and t[-1] == 10.0
    np.testing.assert_allclose(np.diff(t), 15 / 999, rtol=1e-12)


@pytest.mark.parametrize("T_, dt, match", [
    (1.0, 0.3, "whole number of steps"),
    (1.0, 2.0, "whole number of steps"),
    (0.0, 0.1, "T must be"),
    (1.0, -0.1, "dt must be"),
    (1.0, float("nan"), "dt must be"),
    (1.0, "0.1", "dt must be"),
])
def test_time_grid_rejects_bad_steps(T_, dt, match):
    with pytest.raises(ValueError, match=match):
        time_grid(T_, dt)


# --- global_error and tolerance_error --------------------------------------------------

def test_euler_error_of_a_uniform_climb_is_a_dt_T_over_2():
    a = 0.5  # m/s^2
    u = [P.weight + P.m * a, 0.0]
    x_ref = zero_torque_solution(T, np.zeros(6), u[0])
    dts = np.array([0.1, 0.05, 0.01])
    np.testing.assert_allclose(global_error("euler", dts, np.zeros(6), u, T, x_ref), a * dts * T / 2, rtol=1e-9)


@pytest.mark.parametrize("method", list(METHODS))
def test_measured_order_matches_the_theory(method):
    n = np.array([20, 40, 80, 160])
    errors = global_error(method, T / n, X0_SPIN, U_SPIN, T, X_SPIN)
    order, C = fit_order(T / n, errors)
    assert abs(order - ORDERS[method]) < 0.1 * ORDERS[method], order
    assert C > 0


def test_both_euler_methods_miss_a_constant_torque_angle_by_the_same_amount():
    u = np.array([P.weight, 2e-4])
    x0 = np.zeros(6)
    phi_T, _ = angle_solution(T, x0, u[1])
    x_ref = np.array([0, 0, float(phi_T), 0, 0, 0])
    dts = np.array([0.1, 0.02])
    expected = 0.5 * (P.l * u[1] / P.I) * dts * T
    for method in ("euler", "semi_implicit_euler"):
        np.testing.assert_allclose(global_error(method, dts, x0, u, T, x_ref, components=(2,)), expected, rtol=1e-9)
    assert np.all(global_error("rk4", dts, x0, u, T, x_ref, components=(2,)) < 1e-13)  # quadratics are exact


def test_global_error_accepts_a_policy():
    kp, kd = 0.02, 0.004
    x0 = np.array([0, 0, 0.1, 0, 0, 0])
    x_ref = np.zeros(6)
    x_ref[[2, 5]] = phi_exact(kp, kd, x0, [T])[:, 0]
    policy = lambda t, x: pd(kp, kd)(x)  # noqa: E731
    errors = global_error("euler", [0.02, 0.01], x0, policy, T, x_ref, components=(2, 5))
    assert 1.8 < errors[0] / errors[1] < 2.2  # first order


def test_adaptive_error_follows_the_tolerance():
    errors = tolerance_error("dop853", [1e-4, 1e-7, 1e-10], X0_SPIN, U_SPIN, T, X_SPIN)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-8


@pytest.mark.parametrize("call, match", [
    (lambda: global_error("rk45", [0.1], X0_SPIN, U_SPIN, T, X_SPIN), "fixed-step"),
    (lambda: global_error("euler", [0.3], X0_SPIN, U_SPIN, T, X_SPIN), "whole number"),
    (lambda: global_error("euler", [], X0_SPIN, U_SPIN, T, X_SPIN), "1-D array"),
    (lambda: global_error("euler", [0.1], X0_SPIN, np.zeros((21, 2)), T, X_SPIN), "shape \\(2,\\)"),
    (lambda: global_error("euler", [0.1], X0_SPIN, U_SPIN, T, X_SPIN[:3]), "x_ref"),
    (lambda: global_error("euler", [0.1], X0_SPIN, U_SPIN, T, X_SPIN, components=(6,)), "components"),
    (lambda: global_error("euler", [0.1], X0_SPIN, U_SPIN, T, X_SPIN, components=(0, 0)), "components"),
    (lambda: tolerance_error("rk4", [1e-6], X0_SPIN, U_SPIN, T, X_SPIN), "adaptive"),
    (lambda: tolerance_error("rk45", [0.0], X0_SPIN, U_SPIN, T, X_SPIN), "positive"),
])
def test_error_functions_reject_bad_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- fit_order and step_for_error ------------------------------------------------------

@given(order=st.floats(0.5, 8.0), C=st.floats(1e-3, 1e3), dt0=st.floats(1e-3, 1.0))
def test_fit_recovers_an_exact_power_law_and_step_for_error_inverts_it(order, C, dt0):
    dts = dt0 * 0.5 ** np.arange(5)
    fitted_order, fitted_C = fit_order(dts, C * dts**order)
    assert math.isclose(fitted_order, order, rel_tol=1e-9)
    assert math.isclose(fitted_C, C, rel_tol=1e-7)
    target = C * dts[2] ** order
    assert math.isclose(step_for_error(target, fitted_order, fitted_C), dts[2], rel_tol=1e-7)


def test_fit_ignores_points_at_the_floor():
    dts = np.array([0.1, 0.05, 0.025, 0.0125])
    errors = np.array([1e-4, 6.25e-6, 1e-12, 1e-12])  # a fourth-order line, then rounding
    order, _ = fit_order(dts, errors, floor=1e-10)
    assert math.isclose(order, 4.0, rel_tol=1e-9)


@pytest.mark.parametrize("dts, errors, floor, match", [
    ([0.1, 0.05], [1e-3], 0.0, "shape"),
    ([0.1, 0.05], [1e-3, -1e-4], 0.0, "non-negative"),
    ([0.1, 0.05], [1e-3, 1e-4], 1e-3, "at least two"),
    ([0.1, 0.1], [1e-3, 1e-4], 0.0, "at least two"),
    ([0.1, -0.05], [1e-3, 1e-4], 0.0, "positive"),
    ([0.1, 0.05], [1e-3, 1e-4], -1.0, "floor"),
])
def test_fit_order_rejects_bad_input(dts, errors, floor, match):
    with pytest.raises(ValueError, match=match):
        fit_order(dts, errors, floor=floor)


def test_step_for_error_rejects_non_positive_values():
    with pytest.raises(ValueError, match="target"):
        step_for_error(0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="order"):
        step_for_error(1e-3, 0.0, 1.0)


def test_evaluations_per_step_cover_every_fixed_step_rule():
    assert set(EVALUATIONS_PER_STEP) == set(METHODS)
    assert EVALUATIONS_PER_STEP == {"euler": 1, "semi_implicit_euler": 1, "rk4": 4}


# --- energy ----------------------------------------------------------------------------

@given(st.lists(st.floats(-50, 50), min_size=6, max_size=6))
def test_energy_is_potential_plus_translational_plus_rotational(x):
    y, z, phi, y_dot, z_dot, phi_dot = x
    expected = P.m * P.g * z + 0.5 * P.m * (y_dot**2 + z_dot**2) + 0.5 * P.I * phi_dot**2
    assert math.isclose(float(energy(x)), expected, rel_tol=1e-12, abs_tol=1e-9)


def test_energy_of_free_flight_is_conserved_by_the_exact_methods_only():
    x0 = np.array([0.0, 5.0, 0.3, 4.0, 8.0, 2 * np.pi])
    t = time_grid(20.0, 0.02)
    for method in ("rk4", "dop853"):  # both exact for a constant acceleration
        E = energy(simulate(x0, [0.0, 0.0], t, method=method))
        np.testing.assert_allclose(E, E[0], rtol=1e-12, atol=1e-9)
    drift = 0.5 * P.m * P.g**2 * 0.02 * t  # J, each Euler step misses g dt^2 / 2 of height
    E0 = energy(x0)
    np.testing.assert_allclose(energy(simulate(x0, [0.0, 0.0], t, method="euler")) - E0, drift, atol=1e-9)
    np.testing.assert_allclose(
        energy(simulate(x0, [0.0, 0.0], t, method="semi_implicit_euler")) - E0, -drift, atol=1e-9)


def test_energy_uses_the_trajectorys_parameters():
    heavy = Params(m=2.0)
    traj = simulate([0, 1.0, 0, 0, 0, 0], [0.0, 0.0], [0.0, 0.1], heavy, method="rk4")
    assert math.isclose(float(energy(traj)[0]), 2.0 * heavy.g * 1.0)
    assert math.isclose(float(energy(traj, P)[0]), P.m * P.g * 1.0)


def test_energy_rejects_bad_states():
    with pytest.raises(ValueError, match=r"\(\.\.\., 6\)"):
        energy(np.zeros(5))
    with pytest.raises(ValueError, match="params"):
        energy(np.zeros(6), params="default")


# --- run_closed_loop -------------------------------------------------------------------

KP, KD = 0.2, 0.02  # N/rad, N s/rad: omega_n = 10 rad/s, zeta = 0.5
X0_TILT = np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("method", ["euler", "semi_implicit_euler"])
def test_one_evaluation_rules_agree_with_simulate_and_its_held_input(method):
    t = time_grid(1.0, 0.01)
    via_simulate = simulate(X0_TILT, lambda t, x: pd(KP, KD)(x), t, method=method).x
    np.testing.assert_allclose(run_closed_loop(pd(KP, KD), X0_TILT, 0.01, 100, method=method), via_simulate,
                               rtol=1e-10, atol=1e-13)


def test_rk4_on_the_closed_loop_is_fourth_order_but_a_held_input_is_first_order():
    T_ = 1.0
    phi_T = phi_exact(KP, KD, X0_TILT, [T_])[0, 0]  # rad
    policy = lambda t, x: pd(KP, KD)(x)  # noqa: E731
    closed, held = [], []
    for n in (50, 100, 200):
        closed.append(abs(run_closed_loop(pd(KP, KD), X0_TILT, T_ / n, n)[-1, 2] - phi_T))
        held.append(abs(simulate(X0_TILT, policy, time_grid(T_, T_ / n), method="rk4").x[-1, 2] - phi_T))
    orders_closed = np.log2(np.array(closed[:-1]) / closed[1:])
    orders_held = np.log2(np.array(held[:-1]) / held[1:])
    assert np.all(np.abs(orders_closed - 4) < 0.1), orders_closed
    assert np.all(np.abs(orders_held - 1) < 0.15), orders_held


def test_a_batch_with_one_step_per_vehicle_is_its_members():
    dts = np.array([0.005, 0.01, 0.02])
    batch = run_closed_loop(pd(KP, KD), np.tile(X0_TILT, (3, 1)), dts, 50)
    assert batch.shape == (51, 3, 6)
    for j, dt in enumerate(dts):
        np.testing.assert_allclose(batch[:, j], run_closed_loop(pd(KP, KD), X0_TILT, dt, 50), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    (dict(method="dop853"), "fixed-step"),
    (dict(dt=0.0), "positive"),
    (dict(dt=[0.01, 0.02]), "one step per vehicle"),
    (dict(n=0), "whole number"),
    (dict(n=2.5), "whole number"),
    (dict(x0=np.zeros(5)), "shape"),
])
def test_run_closed_loop_rejects_bad_arguments(kwargs, match):
    args = dict(feedback=pd(KP, KD), x0=X0_TILT, dt=0.01, n=10)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        run_closed_loop(**args)


# --- stability -------------------------------------------------------------------------

@pytest.mark.parametrize("lam", [-3.0, 2.0j, -1.0 + 4.0j])
def test_stability_function_is_one_step_on_the_test_equation(lam):
    dt = 0.3
    f = lambda x: (lam * x[0], 0.0, 0.0, 0.0, 0.0, 0.0)  # noqa: E731
    x1 = rk4_step(f, (1.0 + 0j, 0.0, 0.0, 0.0, 0.0, 0.0), dt)[0]
    assert abs(x1 - stability_function("rk4", dt * lam)) < 1e-14
    x1 = METHODS["euler"](f, (1.0 + 0j, 0.0, 0.0, 0.0, 0.0, 0.0), dt)[0]
    assert abs(x1 - stability_function("euler", dt * lam)) < 1e-14


def test_stability_limits_on_the_axes():
    assert math.isclose(stability_limit("euler", -4.0), 0.5)
    assert stability_limit("euler", 3.0j) == 0.0  # an undamped oscillation grows under Euler at any step
    assert math.isclose(stability_limit("rk4", -1.0), 2.785293563405282, rel_tol=1e-9)
    assert math.isclose(stability_limit("rk4", 1.0j), 2 * math.sqrt(2), rel_tol=1e-9)
    assert stability_limit("rk4", 0.0) == math.inf


@pytest.mark.parametrize("lam", [-50 + 86.6j, -10 + 1j, -1 + 20j])
def test_rk4_limit_is_the_edge_of_the_region(lam):
    h = stability_limit("rk4", lam)
    assert abs(abs(stability_function("rk4", h * lam)) - 1) < 1e-9
    assert all(abs(stability_function("rk4", s * lam)) <= 1 + 1e-12 for s in np.linspace(0, h, 200)[1:])
    assert abs(stability_function("rk4", 1.001 * h * lam)) > 1


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_simulation_blows_up_just_beyond_the_limit_and_not_just_before(method):
    b = P.l / P.I
    kp, kd = 20.0, 0.2  # omega_n = 100 rad/s, zeta = 0.5
    lam = np.roots([1.0, b * kd, b * kp])
    h = stability_limit(method, lam[np.argmax(lam.imag)])
    x = run_closed_loop(pd(kp, kd), np.tile(X0_TILT, (2, 1)), np.array([0.98, 1.02]) * h, 1500, method=method)
    size = np.hypot(x[-1, :, 2], x[-1, :, 5] / 100.0)
    assert size[0] < 0.1 < 1.0 < size[1]


def test_stability_functions_reject_other_methods():
    with pytest.raises(ValueError, match="scalar stability function"):
        stability_function("semi_implicit_euler", 0.1)
    with pytest.raises(ValueError, match="scalar stability function"):
        stability_limit("rk45", -1.0)
    with pytest.raises(ValueError, match="finite"):
        stability_limit("euler", complex("nan"))


# --- the module as a whole -------------------------------------------------------------

def test_importing_the_module_needs_numpy_only():
    code = (
        "import sys, quad2d.convergence\n"
        "assert not {'scipy', 'matplotlib', 'ipywidgets'} & set(sys.modules), 'imported more than numpy'\n"
    )
    root = Path(quad2d.__file__).resolve().parents[1]
    subprocess.run([sys.executable, "-c", code], check=True, env=dict(os.environ, PYTHONPATH=str(root)))
