"""quad2d.analytic: the closed-form solutions satisfy the model and are accurate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from quad2d import Params, dynamics
from quad2d.analytic import angle_solution, zero_torque_solution

MIRROR_X = np.array([-1.0, 1.0, -1.0, -1.0, 1.0, -1.0])

small = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
states = arrays(np.float64, (6,), elements=small)
thrusts = st.floats(0.0, 20.0, allow_nan=False, allow_infinity=False)
times = st.floats(0.0, 3.0, allow_nan=False, allow_infinity=False)


def central_difference(fun, t, h=1e-4):
    """d/dt of fun at the times t, to O(h^4)."""
    return (-fun(t + 2 * h) + 8 * fun(t + h) - 8 * fun(t - h) + fun(t - 2 * h)) / (12 * h)


# --- angle_solution ----------------------------------------------------------


def test_angle_by_hand(p):
    # u2 = 2e-4 N: phi_ddot = (0.5 / 1e-3) 2e-4 = 0.1 rad/s^2
    phi, phi_dot = angle_solution([0.0, 1.0, 4.0], [9, 9, 0.2, 9, 9, -0.3], 2e-4, p)
    np.testing.assert_allclose(phi, [0.2, 0.2 - 0.3 + 0.05, 0.2 - 1.2 + 0.8], rtol=1e-14)
    np.testing.assert_allclose(phi_dot, [-0.3, -0.2, 0.1], rtol=1e-14)


def test_angle_depends_on_the_parameters_through_l_over_I():
    params = Params(l=0.2, I=0.1)  # phi_ddot = 2 u2
    phi, phi_dot = angle_solution(3.0, np.zeros(6), 1.5, params)
    assert phi.shape == () and phi_dot.shape == ()
    np.testing.assert_allclose([phi, phi_dot], [0.5 * 3.0 * 9.0, 9.0], rtol=1e-14)


@given(x0=states, u2=st.floats(-1e-2, 1e-2), t=times)
def test_angle_rate_is_the_derivative_and_acceleration_is_constant(x0, u2, t, p):
    phi = lambda s: angle_solution(s, x0, u2, p)[0]  # noqa: E731
    phi_dot = lambda s: angle_solution(s, x0, u2, p)[1]  # noqa: E731
    np.testing.assert_allclose(central_difference(phi, t), phi_dot(t), atol=1e-8)
    alpha = dynamics(np.zeros(6), [0.0, u2], p)[5]
    np.testing.assert_allclose(central_difference(phi_dot, t), alpha, atol=1e-8)


@given(x0=states, u1=thrusts, t=times)
def test_angle_solution_agrees_with_the_zero_torque_angle(x0, u1, t):
    phi, phi_dot = angle_solution([t], x0, 0.0)
    x = zero_torque_solution([t], x0, u1)
    np.testing.assert_allclose(phi, x[:, 2], rtol=1e-14, atol=1e-14)
    assert np.array_equal(phi_dot, x[:, 5])


# --- zero_torque_solution: hand-checkable cases -------------------------------


def test_posts_first_scenario_is_a_uniform_climb(p):
    t = np.linspace(0.0, 15.0, 7)
    x = zero_torque_solution(t, np.zeros(6), p.weight + 0.01, p)
    a = 0.01 / p.m
    assert x.shape == (7, 6)
    np.testing.assert_allclose(x[:, 1], 0.5 * a * t**2, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(x[:, 4], a * t, rtol=1e-12, atol=1e-15)
    assert np.array_equal(x[:, [0, 2, 3, 5]], np.zeros((7, 4)))


def test_hover_stays_put(p):
    x = zero_torque_solution(np.linspace(0, 100, 11), [3.0, 2.0, 0, 0, 0, 0], p.weight, p)
    np.testing.assert_allclose(x, np.tile([3.0, 2.0, 0, 0, 0, 0], (11, 1)), atol=1e-12)


@given(x0=states.map(lambda x: np.where(np.arange(6) == 5, 0.0, x)), u1=thrusts, t=times)
def test_constant_tilt_is_uniform_acceleration(x0, u1, t, p):
    y0, z0, phi0, y_dot0, z_dot0, _ = x0
    a = u1 / p.m
    ay, az = -a * math.sin(phi0), a * math.cos(phi0) - p.g
    expected = [y0 + y_dot0 * t + 0.5 * ay * t * t, z0 + z_dot0 * t + 0.5 * az * t * t, phi0,
                y_dot0 + ay * t, z_dot0 + az * t, 0.0]
    np.testing.assert_allclose(zero_torque_solution(t, x0, u1, p), expected, rtol=1e-12, atol=1e-12)


def test_free_fall_without_thrust(p):
    t = np.array([0.0, 0.5, 2.0])
    x0 = [1.0, 10.0, 0.7, 2.0, 3.0, 4.0]  # spinning makes no difference without thrust
    x = zero_torque_solution(t, x0, 0.0, p)
    np.testing.assert_allclose(x[:, 0], 1.0 + 2.0 * t, rtol=1e-14)
    np.testing.assert_allclose(x[:, 1], 10.0 + 3.0 * t - 0.5 * p.g * t**2, rtol=1e-14)
    np.testing.assert_allclose(x[:, 2], 0.7 + 4.0 * t, rtol=1e-14)
    np.testing.assert_allclose(x[:, 4], 3.0 - p.g * t, rtol=1e-14)


def test_one_full_turn_by_hand(p):
    # Spinning once in T seconds from level and at rest, the thrust averages out
    # over the turn: y_dot(T) = 0, z_dot(T) = -g T, z(T) = -g T^2 / 2, and
    # y(T) = -a T / w = -a T^2 / (2 pi) (the thrust pointed to -y on average
    # during the first half turn, when it had more time to act).
    T, u1 = 2.0, 3.0
    w, a = 2 * math.pi / T, u1 / p.m
    x = zero_torque_solution(T, [0, 0, 0, 0, 0, w], u1, p)
    np.testing.assert_allclose(x, [-a * T / w, -0.5 * p.g * T**2, 2 * math.pi, 0.0, -p.g * T, w],
                               atol=1e-12)


def test_quarter_turn_by_hand(p):
    # phi goes 0 -> pi/2 in T: int_0^T sin(w s) ds = (1 - cos(w T)) / w = 1 / w
    # and int_0^T cos(w s) ds = sin(w T) / w = 1 / w.
    T, u1 = 1.0, 1.6
    w, a = math.pi / (2 * T), u1 / p.m
    x = zero_torque_solution(T, [0, 0, 0, 0, 0, w], u1, p)
    np.testing.assert_allclose(x[3], -a / w, rtol=1e-13)
    np.testing.assert_allclose(x[4], a / w - p.g * T, rtol=1e-13)
    # y(T) = -a (T / w - sin(w T) / w^2), z(T) = a (1 - cos(w T)) / w^2 - g T^2 / 2
    np.testing.assert_allclose(x[0], -a * (T / w - 1 / w**2), rtol=1e-13)
    np.testing.assert_allclose(x[1], a / w**2 - 0.5 * p.g * T**2, rtol=1e-13)


# --- zero_torque_solution: it solves the model --------------------------------


@given(x0=states, u1=thrusts, t=times)
def test_zero_torque_solution_satisfies_the_equations_of_motion(x0, u1, t, p):
    sol = lambda s: zero_torque_solution(s, x0, u1, p)  # noqa: E731
    xdot = central_difference(sol, t)
    np.testing.assert_allclose(xdot, dynamics(sol(t), [u1, 0.0], p), rtol=1e-7, atol=1e-7)


@given(x0=states)
def test_starts_at_the_initial_state(x0):
    assert np.array_equal(zero_torque_solution(0.0, x0, 5.0), x0)


@given(x0=states, u1=thrusts, t1=times, t2=times)
def test_flow_property(x0, u1, t1, t2, p):
    """Running t1 then t2 from where it got to is the same as running t1 + t2."""
    direct = zero_torque_solution(t1 + t2, x0, u1, p)
    in_two = zero_torque_solution(t2, zero_torque_solution(t1, x0, u1, p), u1, p)
    scale = 1.0 + np.abs(direct)
    np.testing.assert_allclose(direct / scale, in_two / scale, rtol=0, atol=1e-12)


@given(x0=states, u1=thrusts, t=times)
def test_runs_backwards_in_time(x0, u1, t, p):
    back = zero_torque_solution(-t, zero_torque_solution(t, x0, u1, p), u1, p)
    np.testing.assert_allclose(back / (1.0 + np.abs(x0)), x0 / (1.0 + np.abs(x0)), atol=1e-12)


@given(x0=states, u1=thrusts, t=times)
def test_mirror_symmetry(x0, u1, t):
    np.testing.assert_allclose(zero_torque_solution(t, MIRROR_X * x0, u1),
                               MIRROR_X * zero_torque_solution(t, x0, u1), rtol=1e-14, atol=1e-14)


# --- accuracy for a slow spin (no cancellation) -----------------------------


@pytest.mark.parametrize("theta", [1e-12, 1e-8, 1e-5, 1e-3, 0.1, 0.5, 0.999, 1.0, 1.001, 2.0, 10.0])
@pytest.mark.parametrize("phi0", [0.0, 0.4, -2.0])
def test_accurate_to_rounding_for_any_spin_rate(theta, phi0, p):
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    T, u1 = 3.0, 2.0
    w = theta / T
    x = zero_torque_solution(T, [0, 0, phi0, 0, 0, w], u1, p)
    # The exact solution in high precision, from the textbook formulas with a
    # division by w and w^2 (fine in 40 digits, hopeless in 16).
    W, P, A, G = mp.mpf(w), mp.mpf(phi0), mp.mpf(u1) / mp.mpf(p.m), mp.mpf(p.g)
    tt = mp.mpf(T)
    y = -A * (tt * mp.cos(P) / W - (mp.sin(P + W * tt) - mp.sin(P)) / W**2)
    z = A * ((mp.cos(P) - mp.cos(P + W * tt)) / W**2 - tt * mp.sin(P) / W) - G * tt**2 / 2
    y_dot = -A * (mp.cos(P) - mp.cos(P + W * tt)) / W
    z_dot = A * (mp.sin(P + W * tt) - mp.sin(P)) / W - G * tt
    exact = np.array([float(v) for v in (y, z, y_dot, z_dot)])
    np.testing.assert_allclose(x[[0, 1, 3, 4]], exact, rtol=1e-14, atol=0)


@pytest.mark.parametrize("w", [1e-15, 1e-10, 1e-6])
def test_slow_spin_is_continuous_with_no_spin(w, p):
    T, u1 = 5.0, 10.0
    spin = zero_torque_solution(T, [0, 0, 0.3, 0, 0, w], u1, p)
    tilt = zero_torque_solution(T, [0, 0, 0.3, 0, 0, 0.0], u1, p)
    # the spin changes the angle by w T, so the positions by about a T^2 w T
    bound = 2 * (u1 / p.m) * T**2 * w * T + 1e-12
    assert np.all(np.abs(spin[:5] - tilt[:5]) <= bound)


# --- shapes and bad input ----------------------------------------------------


def test_shapes():
    assert zero_torque_solution(1.0, np.zeros(6), 1.0).shape == (6,)
    assert zero_torque_solution([1.0], np.zeros(6), 1.0).shape == (1, 6)
    assert zero_torque_solution(np.linspace(0, 1, 5), np.zeros(6), 1.0).shape == (5, 6)
    assert zero_torque_solution(np.array([]), np.zeros(6), 1.0).shape == (0, 6)
    phi, phi_dot = angle_solution(np.linspace(0, 1, 5), np.zeros(6), 1e-4)
    assert phi.shape == phi_dot.shape == (5,)


BAD = [
    (dict(t=np.zeros((2, 2))), r"t must be a time \(s\) or a 1-D array of times, got shape \(2, 2\)"),
    (dict(t=[0.0, math.nan]), r"t must be finite"),
    (dict(t="soon"), r"t must be an array of real numbers"),
    (dict(x0=np.zeros(5)), r"x0 must have shape \(6,\) holding \[y, z, phi, y_dot, z_dot, phi_dot\]"),
    (dict(x0=np.zeros((2, 6))), r"x0 must have shape \(6,\).*got shape \(2, 6\)"),
    (dict(x0=[0, 0, 0, 0, 0, math.inf]), r"x0 must be finite, got inf at index \(5,\)"),
    (dict(params="default"), r"params must be a quad2d\.Params"),
]


@pytest.mark.parametrize("change, match", BAD)
def test_zero_torque_bad_input(change, match):
    kwargs = dict(t=[0.0, 1.0], x0=np.zeros(6), u1=1.0, params=Params()) | change
    with pytest.raises(ValueError, match=match):
        zero_torque_solution(**kwargs)


@pytest.mark.parametrize("change, match", BAD)
def test_angle_bad_input(change, match):
    kwargs = dict(t=[0.0, 1.0], x0=np.zeros(6), u2=1e-4, params=Params()) | change
    with pytest.raises(ValueError, match=match):
        angle_solution(**kwargs)


@pytest.mark.parametrize("value, match", [
    ([1.0, 2.0], r"must be a single number \(N\), got shape \(2,\)"),
    (math.nan, r"must be finite"),
    ("strong", r"must be an array of real numbers"),
])
def test_inputs_must_be_single_finite_numbers(value, match):
    with pytest.raises(ValueError, match="u1 " + match):
        zero_torque_solution(1.0, np.zeros(6), value)
    with pytest.raises(ValueError, match="u2 " + match):
        angle_solution(1.0, np.zeros(6), value)
