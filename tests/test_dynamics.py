"""dynamics(x, u): values, broadcasting, symmetry, the u <-> (F1, F2) maps and input checks."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from quad2d import Params, dynamics, inputs_from_thrusts, thrusts_from_inputs

# Mirror image in the vertical (z) axis: y -> -y turns phi -> -phi and swaps the
# roles of the two rotors, i.e. u2 -> -u2.
MIRROR_X = np.array([-1.0, 1.0, -1.0, -1.0, 1.0, -1.0])
MIRROR_U = np.array([1.0, -1.0])

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, allow_subnormal=False)
states = arrays(np.float64, (6,), elements=finite)
inputs = arrays(np.float64, (2,), elements=finite)
positive = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)
params_st = st.builds(Params, m=positive, g=positive, l=positive, I=positive)


# --- physics -----------------------------------------------------------------


def test_hover_is_an_exact_equilibrium(p):
    xdot = dynamics(np.zeros(6), [p.weight, 0.0], p)
    assert np.array_equal(xdot, np.zeros(6))


@given(y=finite, z=finite, params=params_st)
def test_hover_is_an_equilibrium_anywhere_for_any_parameters(y, z, params):
    xdot = dynamics([y, z, 0.0, 0.0, 0.0, 0.0], [params.m * params.g, 0.0], params)
    np.testing.assert_allclose(xdot, 0.0, atol=1e-12 * params.g)


@pytest.mark.parametrize(
    "x, u, expected",
    [
        # level, u1 = 2 m: accelerates up at 2 g - g = g.
        ([0, 0, 0, 0, 0, 0], [2 * 0.8 * 9.81, 0], [0, 0, 0, 0, 9.81, 0]),
        # tilted 90 deg CCW with a = u1/m = 2 m/s^2: thrust points along -y.
        ([1, 2, math.pi / 2, 3, 4, 5], [1.6, 0.002], [3, 4, 5, -2, -9.81, 1]),
        # tilted 30 deg: y_ddot = -a/2, z_ddot = a sqrt(3)/2 - g.
        ([0, 0, math.pi / 6, 0, 0, 0], [1.6, 0], [0, 0, 0, -1, math.sqrt(3) - 9.81, 0]),
        # upside down: thrust adds to gravity.
        ([0, 0, math.pi, 0, 0, 0], [1.6, 0], [0, 0, 0, 0, -2 - 9.81, 0]),
        # no thrust: free fall, velocities copied into the position rates.
        ([7, -3, 0.4, -1, 2, -0.5], [0, 0], [-1, 2, -0.5, 0, -9.81, 0]),
        # pure torque: u2 = -1e-3 N gives phi_ddot = (l/I) u2 = -0.5 rad/s^2.
        ([0, 0, 0, 0, 0, 0], [0, -1e-3], [0, 0, 0, 0, -9.81, -0.5]),
    ],
)
def test_hand_computed_values(x, u, expected):
    np.testing.assert_allclose(dynamics(x, u), expected, rtol=1e-14, atol=1e-14)


def test_hand_computed_value_with_other_parameters():
    params = Params(m=2.0, g=10.0, l=0.25, I=0.5)
    xdot = dynamics([0, 0, -math.pi / 2, 0, 0, 0], [4.0, -2.0], params)
    np.testing.assert_allclose(xdot, [0, 0, 0, 2.0, -10.0, -1.0], atol=1e-14)


@given(x=states, u=inputs, params=params_st)
def test_thrust_acceleration_has_magnitude_u1_over_m_along_the_body_axis(x, u, params):
    xdot = dynamics(x, u, params)
    ay, az = xdot[3], xdot[4] + params.g  # acceleration from the thrust alone
    a = u[0] / params.m
    # the thrust points along the body's "up" axis (-sin phi, cos phi)
    np.testing.assert_allclose([ay, az], [-a * np.sin(x[2]), a * np.cos(x[2])],
                               rtol=1e-12, atol=1e-12 * (abs(a) + params.g))
    np.testing.assert_allclose(np.hypot(ay, az), abs(a), rtol=1e-9, atol=1e-9 * params.g)
    np.testing.assert_allclose(xdot[5], params.l * u[1] / params.I, rtol=1e-14, atol=1e-300)
    assert np.array_equal(xdot[:3], x[3:])


@given(x=states, u=inputs)
def test_thrust_acceleration_does_not_depend_on_position_or_rates(x, u):
    moved = x.copy()
    moved[[0, 1, 3, 4, 5]] += 17.0
    assert np.array_equal(dynamics(x, u)[3:], dynamics(moved, u)[3:])


@given(x=states, u=inputs, params=params_st)
def test_mirror_symmetry(x, u, params):
    lhs = dynamics(MIRROR_X * x, MIRROR_U * u, params)
    rhs = MIRROR_X * dynamics(x, u, params)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-14, atol=0)


def test_result_is_a_new_array_and_inputs_are_untouched():
    x = np.arange(6.0)
    u = np.array([1.0, 0.5])
    x_before, u_before = x.copy(), u.copy()
    xdot = dynamics(x, u)
    assert not np.shares_memory(xdot, x)
    assert np.array_equal(x, x_before) and np.array_equal(u, u_before)


# --- broadcasting ------------------------------------------------------------


@given(xs=arrays(np.float64, (5, 6), elements=finite), us=arrays(np.float64, (5, 2), elements=finite))
def test_batch_equals_row_by_row(xs, us):
    rows_const = np.array([dynamics(x, us[0]) for x in xs])
    rows_each = np.array([dynamics(x, u) for x, u in zip(xs, us)])
    np.testing.assert_allclose(dynamics(xs, us[0]), rows_const, rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(dynamics(xs, us), rows_each, rtol=1e-14, atol=1e-13)


def test_one_state_many_inputs():
    x = np.array([0, 0, 0.3, 0, 0, 0])
    us = np.array([[1.0, 0.0], [2.0, 1e-3], [0.0, -1e-3]])
    out = dynamics(x, us)
    assert out.shape == (3, 6)
    for row, u in zip(out, us):
        np.testing.assert_allclose(row, dynamics(x, u), rtol=1e-14, atol=1e-13)


def test_two_batch_axes():
    rng = np.random.default_rng(1)
    xs = rng.normal(size=(4, 3, 6))
    us = rng.normal(size=(4, 3, 2))
    out = dynamics(xs, us)
    assert out.shape == (4, 3, 6)
    for i in range(4):
        for j in range(3):
            np.testing.assert_allclose(out[i, j], dynamics(xs[i, j], us[i, j]), rtol=1e-14, atol=1e-13)
    # inputs broadcast along the first axis: one input per column
    out = dynamics(xs, us[0])
    for i in range(4):
        for j in range(3):
            np.testing.assert_allclose(out[i, j], dynamics(xs[i, j], us[0, j]), rtol=1e-14, atol=1e-13)


def test_lists_and_ints_are_accepted():
    np.testing.assert_allclose(dynamics([0, 0, 0, 1, 2, 3], [0, 0]), [1, 2, 3, 0, -9.81, 0])


# --- u <-> (F1, F2) ----------------------------------------------------------


def test_thrust_maps_by_hand():
    assert np.array_equal(inputs_from_thrusts(3.0, 1.0), [4.0, 2.0])
    F1, F2 = thrusts_from_inputs([4.0, 2.0])
    assert (float(F1), float(F2)) == (3.0, 1.0)


def test_positive_u2_means_more_thrust_on_the_plus_y_rotor_and_ccw_spin():
    u = inputs_from_thrusts(2.0, 1.0)
    assert u[1] > 0
    assert dynamics(np.zeros(6), u)[5] > 0


@given(F1=arrays(np.float64, (7,), elements=finite), F2=arrays(np.float64, (7,), elements=finite))
def test_thrusts_and_inputs_invert_each_other(F1, F2):
    u = inputs_from_thrusts(F1, F2)
    assert u.shape == (7, 2)
    G1, G2 = thrusts_from_inputs(u)
    np.testing.assert_allclose(G1, F1, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(G2, F2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(inputs_from_thrusts(G1, G2), u, rtol=1e-12, atol=1e-12)


@given(u=arrays(np.float64, (3, 2), elements=finite))
def test_inputs_to_thrusts_and_back(u):
    np.testing.assert_allclose(inputs_from_thrusts(*thrusts_from_inputs(u)), u, rtol=1e-12, atol=1e-12)


def test_thrust_maps_broadcast():
    u = inputs_from_thrusts([1.0, 2.0, 3.0], 1.0)
    assert np.array_equal(u, [[2, 0], [3, 1], [4, 2]])


def test_thrusts_from_inputs_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"u must have shape \(\.\.\., 2\)"):
        thrusts_from_inputs([1.0, 2.0, 3.0])


def test_thrust_maps_reject_strings():
    with pytest.raises(ValueError, match="F1 must be an array of real numbers"):
        inputs_from_thrusts("a", 1.0)
    with pytest.raises(ValueError, match="u must be an array of real numbers"):
        thrusts_from_inputs(["a", "b"])


# --- bad input ---------------------------------------------------------------


@pytest.mark.parametrize(
    "x, u, match",
    [
        (np.zeros(5), [1, 0], r"x must have shape \(\.\.\., 6\)"),
        (np.zeros((3, 7)), [1, 0], r"x must have shape \(\.\.\., 6\).*got shape \(3, 7\)"),
        (1.0, [1, 0], r"x must have shape \(\.\.\., 6\).*got shape \(\)"),
        (np.zeros(6), [1, 0, 0], r"u must have shape \(\.\.\., 2\) holding \[u1, u2\]"),
        (np.zeros(6), 1.0, r"u must have shape \(\.\.\., 2\)"),
        (np.zeros((3, 6)), np.zeros((4, 2)), r"batch shapes of x \(3, 6\) and u \(4, 2\) do not broadcast"),
        (np.zeros((2, 3, 6)), np.zeros((2, 2)), r"do not broadcast"),
        ([0, 0, math.nan, 0, 0, 0], [1, 0], r"x must be finite, got nan at index \(2,\)"),
        (np.zeros(6), [math.inf, 0], r"u must be finite, got inf at index \(0,\)"),
        (np.zeros(6), [0, -math.inf], r"u must be finite"),
        ("abcdef", [1, 0], r"x must be an array of real numbers"),
        (np.zeros(6), ["1", "zero"], r"u must be an array of real numbers"),
        ([[0, 0], [0]], [1, 0], r"x must be an array of real numbers"),
    ],
)
def test_bad_inputs_raise_value_error_saying_what_was_expected(x, u, match):
    with pytest.raises(ValueError, match=match):
        dynamics(x, u)


@pytest.mark.parametrize("params", [None, {"m": 0.8}, (0.8, 9.81, 0.5, 1e-3), 0.8])
def test_params_of_the_wrong_type(params):
    with pytest.raises(ValueError, match=r"params must be a quad2d\.Params"):
        dynamics(np.zeros(6), [1.0, 0.0], params)


@pytest.mark.parametrize("x", [np.full(6, 1j), [0, 0, 1j, 0, 0, 0], np.zeros(6) + 0j])
def test_complex_states_are_rejected_not_truncated(x):
    with pytest.raises(ValueError, match="x must be an array of real numbers"):
        dynamics(x, [1.0, 0.0])


def test_overflowing_derivative_raises_instead_of_returning_inf():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="overflow"):
            dynamics(np.zeros(6), [0.0, 1e306])


def test_thrusts_that_do_not_broadcast_are_named():
    with pytest.raises(ValueError, match="F1 of shape .* F2 of shape"):
        inputs_from_thrusts(np.ones(3), np.ones(2))
