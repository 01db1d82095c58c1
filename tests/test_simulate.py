"""simulate(): exactness, convergence, the post's scenarios, batches, policies and input checks."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from quad2d import GROUND_EPS, METHODS, NonFiniteStateError, Params, Trajectory, simulate
from quad2d.analytic import angle_solution, zero_torque_solution

P = Params()
METHOD_NAMES = ["euler", "rk4"]
MIRROR_X = np.array([-1.0, 1.0, -1.0, -1.0, 1.0, -1.0])
MIRROR_U = np.array([1.0, -1.0])
POST_T = np.linspace(0.0, 15.0, 1000)  # the post's grid

small = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
states = arrays(np.float64, (6,), elements=small)


def max_error(traj, exact):
    return float(np.max(np.abs(traj.x - exact)))


# --- exact cases -------------------------------------------------------------


def test_both_methods_are_registered():
    assert set(METHOD_NAMES) <= set(METHODS)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_hover_stays_put_exactly(method):
    x0 = np.array([3.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    traj = simulate(x0, [P.weight, 0.0], POST_T, method=method)
    assert np.array_equal(traj.x, np.broadcast_to(x0, (1000, 6)))
    assert traj.event is None


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_hover_stays_put_exactly_for_a_batch(method):
    x0 = np.zeros((3, 6))
    x0[:, 0] = [-1.0, 0.0, 5.0]
    traj = simulate(x0, [P.weight, 0.0], np.linspace(0, 10, 101), method=method)
    assert traj.x.shape == (101, 3, 6)
    assert np.array_equal(traj.x, np.broadcast_to(x0, (101, 3, 6)))


def test_euler_error_on_a_uniform_climb_is_exactly_a_dt_t_over_2():
    # For a constant acceleration a, Euler lags the exact height by (a/2) sum dt_k^2.
    a = 0.01 / P.m
    traj = simulate(np.zeros(6), [P.weight + 0.01, 0.0], POST_T)
    dt = np.diff(POST_T)
    lag = 0.5 * a * np.concatenate([[0.0], np.cumsum(dt**2)])
    np.testing.assert_allclose(0.5 * a * POST_T**2 - traj.z, lag, rtol=1e-9, atol=1e-14)


# --- agreement with the closed-form solutions --------------------------------

ZERO_TORQUE_CASES = {
    "scenario A": (np.zeros(6), P.weight + 0.01),
    "tilted": (np.array([1.0, 2.0, 0.3, -0.5, 0.2, 0.0]), 1.1 * P.weight),
    "spinning": (np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.5]), 1.1 * P.weight),
}


@pytest.mark.parametrize("case", ZERO_TORQUE_CASES)
def test_rk4_matches_the_zero_torque_solution(case):
    x0, u1 = ZERO_TORQUE_CASES[case]
    traj = simulate(x0, [u1, 0.0], POST_T, method="rk4")
    assert max_error(traj, zero_torque_solution(POST_T, x0, u1)) < 1e-9


@pytest.mark.parametrize("case", ZERO_TORQUE_CASES)
def test_euler_is_close_on_the_posts_grid_and_first_order(case):
    x0, u1 = ZERO_TORQUE_CASES[case]
    exact = zero_torque_solution(POST_T, x0, u1)
    coarse = max_error(simulate(x0, [u1, 0.0], POST_T), exact)
    fine_t = np.linspace(0.0, 15.0, 2 * 999 + 1)  # every step halved
    fine = max_error(simulate(x0, [u1, 0.0], fine_t), zero_torque_solution(fine_t, x0, u1))
    assert coarse < 0.02 * np.max(np.abs(exact))
    assert 1.8 < coarse / fine < 2.2


def observed_orders(method, steps):
    """log2 of the error ratio at t = T for successive halvings of the step."""
    x0, u1, T = np.array([0.0, 1.0, 0.2, 0.5, 0.0, 1.5]), 1.2 * P.weight, 2.0
    exact = zero_torque_solution(T, x0, u1)
    errors = [np.max(np.abs(simulate(x0, [u1, 0.0], np.linspace(0, T, n + 1), method=method).x[-1]
                            - exact)) for n in steps]
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:]))


def test_euler_is_first_order():
    orders = observed_orders("euler", [100, 200, 400])
    assert np.all(np.abs(orders - 1.0) < 0.1), orders


def test_rk4_is_fourth_order():
    orders = observed_orders("rk4", [10, 20, 40])
    assert np.all(np.abs(orders - 4.0) < 0.4), orders


@pytest.mark.parametrize("method, expected, steps", [("euler", 1, [100, 200, 400, 800]),
                                                     ("rk4", 4, [10, 20, 40, 80])])
def test_order_with_torque_from_self_convergence(method, expected, steps):
    # With u2 != 0 the thrust direction changes nonlinearly along the run and
    # there is no closed form: compare each grid with the next finer one.
    x0, u, T = np.array([0.0, 1.0, 0.2, 0.5, 0.0, 1.0]), [1.2 * P.weight, 2e-3], 2.0
    ends = [simulate(x0, u, np.linspace(0, T, n + 1), method=method).x[-1] for n in steps]
    gaps = np.array([np.max(np.abs(a - b)) for a, b in zip(ends[:-1], ends[1:])])
    orders = np.log2(gaps[:-1] / gaps[1:])
    assert np.all(np.abs(orders - expected) < 0.1 * expected), orders


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_angle_with_torque_matches_the_closed_form(method):
    # Scenario B's angle: phi_ddot is constant.  Both rules get phi_dot exactly
    # (it is linear in t); RK4 is exact for the quadratic phi, Euler lags it by
    # (alpha/2) sum dt^2.
    u2 = 5e-5
    traj = simulate(np.zeros(6), [P.weight + 0.5, u2], POST_T, method=method)
    phi, phi_dot = angle_solution(POST_T, np.zeros(6), u2)
    np.testing.assert_allclose(traj.phi_dot, phi_dot, rtol=0, atol=1e-13)
    if method == "rk4":
        np.testing.assert_allclose(traj.phi, phi, rtol=0, atol=1e-12)
    else:
        alpha = P.l * u2 / P.I
        lag = 0.5 * alpha * np.concatenate([[0.0], np.cumsum(np.diff(POST_T) ** 2)])
        np.testing.assert_allclose(phi - traj.phi, lag, rtol=1e-9, atol=1e-14)


@given(x0=states, u2=st.floats(-1e-2, 1e-2), u1=st.floats(0.0, 20.0))
def test_rk4_angle_is_exact_for_any_state_and_torque(x0, u2, u1):
    t = np.linspace(0.0, 3.0, 31)
    traj = simulate(x0, [u1, u2], t, method="rk4")
    phi, phi_dot = angle_solution(t, x0, u2)
    np.testing.assert_allclose(traj.phi, phi, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(traj.phi_dot, phi_dot, rtol=1e-12, atol=1e-12)


def test_non_uniform_time_grid():
    rng = np.random.default_rng(7)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.005, 0.02, size=800))])
    x0, u1 = ZERO_TORQUE_CASES["spinning"]
    exact = zero_torque_solution(t, x0, u1)
    assert max_error(simulate(x0, [u1, 0.0], t, method="rk4"), exact) < 1e-9
    # Euler on a climb: the lag is (a/2) sum dt_k^2 whatever the steps are.
    a = 0.01 / P.m
    climb = simulate(np.zeros(6), [P.weight + 0.01, 0.0], t)
    lag = 0.5 * a * np.concatenate([[0.0], np.cumsum(np.diff(t) ** 2)])
    np.testing.assert_allclose(0.5 * a * t**2 - climb.z, lag, rtol=1e-9, atol=1e-14)


def test_time_grid_need_not_start_at_zero():
    t = np.linspace(5.0, 8.0, 301)
    x0, u1 = ZERO_TORQUE_CASES["spinning"]
    traj = simulate(x0, [u1, 0.0], t, method="rk4")
    assert np.array_equal(traj.t, t)
    assert max_error(traj, zero_torque_solution(t - 5.0, x0, u1)) < 1e-10


# --- symmetry ----------------------------------------------------------------


@pytest.mark.parametrize("method", METHOD_NAMES)
@given(x0=states, u=arrays(np.float64, (2,), elements=st.floats(-10.0, 10.0)))
def test_mirror_image_of_a_trajectory(method, x0, u):
    t = np.linspace(0.0, 2.0, 41)
    traj = simulate(x0, u, t, method=method)
    mirrored = simulate(MIRROR_X * x0, MIRROR_U * u, t, method=method)
    np.testing.assert_allclose(mirrored.x, MIRROR_X * traj.x, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(mirrored.u, MIRROR_U * traj.u, rtol=0, atol=0)


# --- the post's two scenarios, reproduced ------------------------------------


def post_rhs(x, u):
    """The post's right-hand side, with its order of operations."""
    m, g, l, I = P.m, P.g, P.l, P.I
    return np.array([x[3], x[4], x[5],
                     -u[0] / m * np.sin(x[2]), u[0] / m * np.cos(x[2]) - g, u[1] / I * l])


def post_euler(u1, u2, crash, per_step_dt=False):
    """The post's Euler loop and crash rule, written out (returns t, x, u, crashed)."""
    t = POST_T.copy()
    n = t.size
    dt = t[1] - t[0]
    x = np.zeros((n, 6))
    u = np.zeros((n, 2))
    u[:, 0], u[:, 1] = u1, u2
    for i in range(n - 1):
        if crash and x[i, 1] < -1e-8:
            return t[:i], x[:i], u[:i], True
        h = t[i + 1] - t[i] if per_step_dt else dt
        x[i + 1] = x[i] + post_rhs(x[i], u[i]) * h
    return t, x, u, False


SCENARIOS = {"A": (P.weight + 0.01, 0.0, False), "B": (P.weight + 0.5, 5e-5, True)}


@pytest.mark.parametrize("name", SCENARIOS)
def test_posts_scenarios_reproduced(name):
    u1, u2, crash = SCENARIOS[name]
    t, x, u, crashed = post_euler(u1, u2, crash)
    traj = simulate(np.zeros(6), [u1, u2], POST_T, stop_below_ground=crash)
    assert traj.event == ("ground" if crashed else None)
    assert np.array_equal(traj.t, t)
    assert np.array_equal(traj.u, u)
    # simulate steps by t[i+1] - t[i]; np.linspace makes those differ from the
    # post's t[1] - t[0] in the last bit, hence the 1e-12.
    assert traj.x.shape == x.shape
    np.testing.assert_allclose(traj.x, x, rtol=0, atol=1e-12)
    # With the same per-step dt the two agree to the last bit.
    _, x_same, _, _ = post_euler(u1, u2, crash, per_step_dt=True)
    assert np.array_equal(traj.x, x_same)


def test_scenario_A_climbs_and_B_crashes_where_the_book_says():
    a = simulate(np.zeros(6), [P.weight + 0.01, 0.0], POST_T)
    assert a.event is None and len(a) == 1000
    assert 1.40 < a.z[-1] < 1.41 and np.all(a.y == 0) and np.all(a.phi == 0)
    b = simulate(np.zeros(6), [P.weight + 0.5, 5e-5], POST_T, stop_below_ground=True)
    assert b.event == "ground"
    assert len(b) == 701 and 10.4 < b.t[-1] < 10.6
    assert 1.37 < b.phi[-1] < 1.39 and -124 < b.y[-1] < -122
    assert b.z[-1] >= -GROUND_EPS  # every kept sample is above ground
    # the dropped sample is the first one below ground
    full = simulate(np.zeros(6), [P.weight + 0.5, 5e-5], POST_T)
    assert full.z[701] < -GROUND_EPS and np.all(full.z[:701] >= -GROUND_EPS)
    assert np.array_equal(full.x[:701], b.x)


def test_ground_rule_edges():
    t = np.linspace(0.0, 1.0, 11)
    level = [0.0, 0.0]
    # at -GROUND_EPS exactly the vehicle is not yet "below": nothing is dropped
    at_eps = simulate([0, -GROUND_EPS, 0, 0, 0, 0], [P.weight, 0.0], t, stop_below_ground=True)
    assert at_eps.event is None and len(at_eps) == 11
    # starting below ground leaves an empty run
    below = simulate([0, -1e-3, 0, 0, 0, 0], level, t, stop_below_ground=True)
    assert below.event == "ground" and len(below) == 0 and below.x.shape == (0, 6)
    # the last sample is checked too
    z0 = 0.5 * P.g * 0.95**2  # free fall from here reaches z = 0 at t ~ 0.95 s
    last = simulate([0, z0, 0, 0, 0, 0], level, t, method="rk4", stop_below_ground=True)
    assert last.event == "ground" and len(last) == 10
    # without the flag the run goes on underground
    assert simulate([0, z0, 0, 0, 0, 0], level, t).event is None


# --- batches -----------------------------------------------------------------

BATCH_X0 = np.random.default_rng(3).normal(scale=0.5, size=(4, 6))
BATCH_T = np.linspace(0.0, 3.0, 61)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_batch_with_a_constant_input_is_its_members(method):
    u = [1.2 * P.weight, 2e-4]
    batch = simulate(BATCH_X0, u, BATCH_T, method=method)
    assert batch.x.shape == (61, 4, 6) and batch.u.shape == (61, 4, 2)
    for k, x0 in enumerate(BATCH_X0):
        one = simulate(x0, u, BATCH_T, method=method)
        np.testing.assert_allclose(batch.x[:, k], one.x, rtol=1e-14, atol=1e-14)
        assert np.array_equal(batch.u[:, k], one.u)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_batch_with_a_per_step_table_per_vehicle_is_its_members(method):
    rng = np.random.default_rng(4)
    table = np.array([P.weight, 0.0]) + rng.normal(scale=[0.5, 1e-3], size=(61, 4, 2))
    batch = simulate(BATCH_X0, table, BATCH_T, method=method)
    for k, x0 in enumerate(BATCH_X0):
        one = simulate(x0, table[:, k], BATCH_T, method=method)
        np.testing.assert_allclose(batch.x[:, k], one.x, rtol=1e-14, atol=1e-14)
    assert np.array_equal(batch.u, table)


def test_batch_with_a_shared_per_step_table():
    table = np.column_stack([np.linspace(7, 9, 61), np.linspace(-1e-3, 1e-3, 61)])
    batch = simulate(BATCH_X0, table, BATCH_T, method="rk4")
    for k, x0 in enumerate(BATCH_X0):
        np.testing.assert_allclose(batch.x[:, k], simulate(x0, table, BATCH_T, method="rk4").x,
                                   rtol=1e-14, atol=1e-14)


def height_hold(t, x):
    """A PD height hold to z = 1 m, working on one state (6,) or a batch (N, 6)."""
    z, z_dot = x[..., 1], x[..., 4]
    u1 = P.weight + 2.0 * (1.0 - z) - 1.5 * z_dot
    return np.stack([u1, -1e-4 * np.ones_like(u1)], axis=-1)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_batch_with_a_policy_is_its_members(method):
    batch = simulate(BATCH_X0, height_hold, BATCH_T, method=method)
    for k, x0 in enumerate(BATCH_X0):
        one = simulate(x0, height_hold, BATCH_T, method=method)
        np.testing.assert_allclose(batch.x[:, k], one.x, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(batch.u[:, k], one.u, rtol=1e-13, atol=1e-13)


def test_batch_policy_may_return_one_input_for_all():
    batch = simulate(BATCH_X0, lambda t, x: np.array([P.weight, 0.0]), BATCH_T)
    const = simulate(BATCH_X0, [P.weight, 0.0], BATCH_T)
    assert np.array_equal(batch.x, const.x) and np.array_equal(batch.u, const.u)


# --- policies and tables -----------------------------------------------------


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_policy_sees_every_sample_and_its_inputs_are_recorded(method):
    calls = []

    def policy(t, x):
        calls.append((t, x.copy()))
        return np.array([P.weight + 0.1 * math.sin(t), 1e-4 * x[1]])

    t = np.linspace(0.0, 2.0, 21)
    traj = simulate([0, 0.5, 0, 0, 0, 0], policy, t, method=method)
    assert [c[0] for c in calls] == list(t)
    assert np.array_equal(np.array([c[1] for c in calls]), traj.x)
    expected_u = np.column_stack([P.weight + 0.1 * np.sin(t), 1e-4 * traj.z])
    np.testing.assert_allclose(traj.u, expected_u, rtol=1e-15, atol=0)
    # replaying the recorded inputs as a table gives the same run
    assert np.array_equal(simulate([0, 0.5, 0, 0, 0, 0], traj.u, t, method=method).x, traj.x)


def test_a_policy_cannot_rewrite_the_trajectory_through_its_argument():
    def careless(t, x):
        x[1] = 100.0  # scribbles on the state it was given
        return [P.weight, 0.0]

    traj = simulate(np.zeros(6), careless, np.linspace(0.0, 1.0, 3))
    assert np.array_equal(traj.x, np.zeros((3, 6)))


def test_policy_feedback_is_applied():
    # the PD hold brings the vehicle from z = 0 to z = 1 m
    t = np.linspace(0.0, 20.0, 2001)
    traj = simulate(np.zeros(6), lambda t, x: height_hold(t, x) * [1, 0], t, method="rk4")
    assert abs(traj.z[-1] - 1.0) < 1e-3 and abs(traj.z_dot[-1]) < 1e-3


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_per_step_table_of_a_constant_equals_the_constant(method):
    u = [P.weight + 0.5, 5e-5]
    const = simulate(np.zeros(6), u, POST_T, method=method)
    table = simulate(np.zeros(6), np.tile(u, (1000, 1)), POST_T, method=method)
    policy = simulate(np.zeros(6), lambda t, x: u, POST_T, method=method)
    assert np.array_equal(const.x, table.x) and np.array_equal(const.u, table.u)
    assert np.array_equal(const.x, policy.x) and np.array_equal(const.u, policy.u)


def test_table_row_i_is_held_from_t_i_to_the_next_sample():
    # thrust switched on only in the 3rd step: the vehicle falls for 2 steps,
    # then Euler gets exactly one extra velocity kick of (u1/m) dt.
    t = np.arange(6.0) * 0.1
    table = np.zeros((6, 2))
    table[2, 0] = 8.0
    traj = simulate(np.zeros(6), table, t)
    np.testing.assert_allclose(np.diff(traj.z_dot), 0.1 * (table[:-1, 0] / P.m - P.g), atol=1e-14)


def test_trajectory_fields_and_views():
    params = Params(m=1.0)
    traj = simulate(np.zeros(6), [12.0, 0.01], np.linspace(0, 1, 11), params=params, method="rk4")
    assert isinstance(traj, Trajectory)
    assert traj.params is params and traj.method == "rk4" and len(traj) == 11
    names = ["y", "z", "phi", "y_dot", "z_dot", "phi_dot"]
    for k, name in enumerate(names):
        assert np.array_equal(getattr(traj, name), traj.x[:, k])
    assert np.array_equal(traj.u1, traj.u[:, 0]) and np.array_equal(traj.u2, traj.u[:, 1])
    F1, F2 = traj.thrusts
    np.testing.assert_allclose([F1[0], F2[0]], [6.005, 5.995])
    # the parameters are used: phi_ddot = (l / I) u2 = 5 rad/s^2, and with
    # m = 1 kg and no torque the climb is (12 - 9.81) m/s^2
    np.testing.assert_allclose(traj.phi_dot[-1], 5.0, rtol=1e-12)
    climb = simulate(np.zeros(6), [12.0, 0.0], np.linspace(0, 1, 11), params=params)
    np.testing.assert_allclose(climb.z_dot[-1], 12.0 - 9.81, rtol=1e-12)


def test_inputs_are_not_modified():
    x0 = np.zeros(6)
    table = np.full((11, 2), 1.0)
    t = np.linspace(0, 1, 11)
    simulate(x0, table, t)
    assert np.array_equal(x0, np.zeros(6)) and np.array_equal(table, np.full((11, 2), 1.0))
    assert np.array_equal(t, np.linspace(0, 1, 11))


# --- blow-up -----------------------------------------------------------------


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_blow_up_names_the_step_and_time_without_numpy_warnings(method):
    t = np.linspace(0.0, 1.0, 101)
    table = np.tile([P.weight, 0.0], (101, 1))
    table[37, 1] = 1e307  # phi_ddot = (l/I) u2 overflows
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NonFiniteStateError, match=r"step 37 \(t = 0\.37 s\)") as info:
            simulate(np.zeros(6), table, t, method=method)
    assert isinstance(info.value, ValueError)
    assert info.value.step == 37 and info.value.time == t[37]


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_huge_thrust_blows_up_cleanly(method):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NonFiniteStateError, match=rf"step \d+ \(t = .* s\) of method '{method}'"):
            simulate([0, 0, 0.3, 0, 0, 1.0], [1e308, 0.0], POST_T, method=method)


def test_policy_driven_blow_up():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NonFiniteStateError) as info:
            simulate(np.zeros(6), lambda t, x: [P.weight, 0.0 if t < 1.0 else 1e307], POST_T)
    assert info.value.time == POST_T[np.argmax(POST_T >= 1.0)]


# --- bad input ---------------------------------------------------------------

T11 = np.linspace(0.0, 1.0, 11)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        # x0
        (dict(x0=np.zeros(5)), r"x0 must have shape \(6,\) .* or \(N, 6\) for a batch, got shape \(5,\)"),
        (dict(x0=np.zeros((2, 3, 6))), r"x0 must have shape .*got shape \(2, 3, 6\)"),
        (dict(x0=np.zeros((0, 6))), r"x0 must have shape .*got shape \(0, 6\)"),
        (dict(x0=0.0), r"x0 must have shape"),
        (dict(x0=[0, 0, 0, math.nan, 0, 0]), r"x0 must be finite, got nan at index \(3,\)"),
        (dict(x0=[0, math.inf, 0, 0, 0, 0]), r"x0 must be finite"),
        (dict(x0=["y", "z", "phi", 0, 0, 0]), r"x0 must be an array of real numbers"),
        # u
        (dict(u=[1.0, 0.0, 0.0]),
         r"u must be a constant input of shape \(2,\), a per-step table .*got shape \(3,\)"),
        (dict(u=np.zeros((12, 2))),
         r"per-step table of shape \(len\(t\), 2\) = \(11, 2\).*got shape \(12, 2\)"),
        (dict(u=np.zeros((11, 3))), r"u must be .*got shape \(11, 3\)"),
        (dict(u=np.zeros((11, 1, 2))), r"u must be .*got shape \(11, 1, 2\)"),
        (dict(u=np.full((11, 2), math.nan)), r"u must be finite, got nan at index \(0, 0\)"),
        (dict(u=[8.0, -math.inf]), r"u must be finite"),
        (dict(u="hover"), r"u must be an array of real numbers"),
        (dict(u=[8.0 + 1j, 0.0]), r"u must be an array of real numbers"),
        (dict(x0=np.zeros(6) + 0j), r"x0 must be an array of real numbers"),
        # policy
        (dict(u=lambda t, x: [1.0, 0.0, 0.0]),
         r"policy must return an input of shape \(2,\).*got shape \(3,\) at t = 0 s"),
        (dict(u=lambda t, x: np.zeros((3, 2))), r"policy must return an input of shape \(2,\)"),
        (dict(u=lambda t, x: [1.0, math.nan] if t > 0.5 else [1.0, 0.0]),
         r"policy returned a non-finite input \[1\.0, nan\] at t = 0\.6 s"),
        (dict(u=lambda t, x: ["up", "left"]),
         r"input returned by the policy must be an array of real numbers"),
        # t
        (dict(t=np.zeros((3, 2))),
         r"t must be a 1-D time grid of at least 2 times \(s\), got shape \(3, 2\)"),
        (dict(t=[0.0]), r"t must be a 1-D time grid of at least 2 times.*got shape \(1,\)"),
        (dict(t=[]), r"t must be a 1-D time grid"),
        (dict(t=1.0), r"t must be a 1-D time grid"),
        (dict(t=[0.0, 0.2, 0.1]), r"t must be strictly increasing, but t\[2\] = 0\.1 follows t\[1\] = 0\.2"),
        (dict(t=[0.0, 0.1, 0.1, 0.2]), r"t must be strictly increasing"),
        (dict(t=[0.0, math.nan, 1.0]), r"t must be finite"),
        (dict(t=[0.0, 1.0, math.inf]), r"t must be finite"),
        # others
        (dict(method="RK4"), r"method must be one of \['euler', 'semi_implicit_euler', 'rk4', 'rk45', 'dop853'\], got 'RK4'"),
        (dict(method="midpoint"), r"method must be one of"),
        (dict(method=None), r"method must be one of"),
        (dict(params={"m": 0.8}), r"params must be a quad2d\.Params"),
        (dict(x0=np.zeros((2, 6)), stop_below_ground=True),
         r"stop_below_ground .* needs a single initial state of shape \(6,\), got a batch of shape \(2, 6\)"),
        (dict(x0=np.zeros((2, 6)), u=np.zeros((11, 3, 2))),
         r"or \(11, 2, 2\) for this batch, .*got shape \(11, 3, 2\)"),
        (dict(x0=np.zeros((2, 6)), u=np.zeros((2, 2))),
         r"per-step table of shape \(len\(t\), 2\) = \(11, 2\) or \(11, 2, 2\)"),
        (dict(x0=np.zeros((2, 6)), u=lambda t, x: np.zeros((3, 2))),
         r"policy must return an input of shape \(2, 2\)"),
    ],
)
def test_bad_input_raises_value_error_saying_what_was_expected(kwargs, match):
    args = dict(x0=np.zeros(6), u=[P.weight, 0.0], t=T11) | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(**args)


def test_method_that_is_not_a_string():
    with pytest.raises(ValueError, match="method must be one of"):
        simulate(np.zeros(6), [P.weight, 0.0], T11, method=["rk4"])


@pytest.mark.parametrize("x0, value", [(np.zeros(6), 8.0), (np.zeros(6), [8.0]),
                                       (np.zeros((3, 6)), np.full((3, 1), 8.0))])
def test_policy_must_return_both_inputs(x0, value):
    # a lone number must not be read as u1 = u2 = 8 N
    with pytest.raises(ValueError, match="policy must return an input of shape"):
        simulate(x0, lambda t, x: value, T11)
