"""Actuator dynamics: the rotors' thrust lag and the input delay, against closed forms and margins."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from quad2d import ALL_METHODS, Params, simulate
from quad2d.control import LQR, CascadedPD, linearize
from quad2d.frequency import delay_margin, feedback_gain, margins, pd_cascade_loops

P = Params()
R = Params.realistic()
IDEAL = Params(m=R.m, l=R.l, I=R.I)  # the realistic body with ideal rotors: growth is not cut off
POST_T = np.linspace(0.0, 15.0, 1000)


def post_euler(u1, u2):
    """The post's Euler loop, written out (as in test_realism)."""
    m, g, l, I = P.m, P.g, P.l, P.I
    x = np.zeros((POST_T.size, 6))
    for i in range(POST_T.size - 1):
        y, z, phi, y_dot, z_dot, phi_dot = x[i]
        xdot = np.array([y_dot, z_dot, phi_dot, -u1 / m * np.sin(phi), u1 / m * np.cos(phi) - g, u2 / I * l])
        x[i + 1] = x[i] + xdot * (POST_T[i + 1] - POST_T[i])
    return x


@pytest.mark.parametrize("u", [[P.weight + 0.01, 0.0], [P.weight + 0.5, 5e-5]], ids=["A", "B"])
def test_with_lag_and_delay_off_the_posts_runs_are_unchanged_bit_for_bit(u):
    expected = post_euler(*u)
    for kwargs in (dict(), dict(delay=0.0), dict(params=Params(lag=0.0)), dict(params=Params(lag=0), delay=0)):
        assert np.array_equal(simulate(np.zeros(6), u, POST_T, **kwargs).x, expected), kwargs


@pytest.mark.parametrize("method", ALL_METHODS)
def test_with_lag_and_delay_off_controlled_batches_are_unchanged_bit_for_bit(method):
    x0 = np.array([[0.3, 1.0, 0.2, 0, 0, 0], [-0.5, 2.0, -0.1, 0.2, 0, 1.0]])
    t = np.linspace(0.0, 2.0, 201)
    ctrl = LQR(R, target=(0.0, 1.5))
    base = simulate(x0, ctrl, t, R, method=method, ground=True)
    off = simulate(x0, ctrl, t, dataclasses.replace(R, lag=0.0), method=method, ground=True, delay=0.0)
    assert np.array_equal(base.x, off.x) and np.array_equal(base.u, off.u) and base.events == off.events


@pytest.mark.parametrize("method", ["euler", "semi_implicit_euler", "rk4"])
def test_a_lagging_thrust_step_gives_the_closed_form_climb(method):
    # hover, then the command steps up by D at t1: u1 = m g + D (1 - exp(-(t - t1) / tau))
    tau, D = 0.05, 2.0
    p = Params(lag=tau)
    t = np.linspace(0.0, 0.5, 501)
    h = t[1] - t[0]
    u = np.tile([p.weight, 0.0], (t.size, 1))
    u[1:, 0] += D
    traj = simulate([0, 1, 0, 0, 0, 0], u, t, p, method=method)
    s = np.maximum(t - t[1], 0.0)
    z_dot = D / p.m * (s - tau * (1 - np.exp(-s / tau)))
    z = 1.0 + D / p.m * (s**2 / 2 - tau * s + tau**2 * (1 - np.exp(-s / tau)))
    # the velocity gets the exact impulse of each step; the position is right to second order
    # (exactly so for RK4; Euler's and semi-implicit Euler's own first-order position rules add theirs)
    np.testing.assert_allclose(traj.z_dot, z_dot, rtol=0, atol=1e-12)
    atol_z = D / p.m * (h**2 if method == "rk4" else h * t[-1])
    np.testing.assert_allclose(traj.z, z, rtol=0, atol=atol_z)
    # and the recorded input is the thrust's average over each step
    u1_mean = p.weight + D * (1 - tau / h * (np.exp(-s[1:-1] / tau) - np.exp(-(s[1:-1] + h) / tau)))
    np.testing.assert_allclose(traj.u1[1:-1], u1_mean, rtol=1e-13)


def test_a_delayed_run_is_the_run_of_the_delayed_table():
    t = np.linspace(0.0, 2.0, 401)
    k = 7
    u = np.column_stack([P.weight + np.sin(5 * t), 1e-3 * np.cos(3 * t)])
    shifted = u[np.maximum(np.arange(t.size) - k, 0)]
    delayed = simulate([0, 1, 0, 0, 0, 0], u, t, method="rk4", delay=k * (t[1] - t[0]))
    assert np.array_equal(delayed.x, simulate([0, 1, 0, 0, 0, 0], shifted, t, method="rk4").x)
    assert np.array_equal(delayed.u, shifted)
    # a command arriving between samples waits for the next one: the delay rounds up to whole steps
    between = simulate([0, 1, 0, 0, 0, 0], u, t, method="rk4", delay=(k - 0.4) * (t[1] - t[0]))
    assert np.array_equal(between.x, delayed.x)


def growth(traj, window=1.0):
    """Largest distance from the target over the last ``window`` s, over the first one."""
    e = np.hypot(traj.y, traj.z - 1.0) + 0.25 * np.abs(traj.phi)
    return e[traj.t >= traj.t[-1] - window].max() / e[0]


@pytest.mark.parametrize("make", [lambda p: LQR(p, target=(0, 1)), lambda p: CascadedPD(p, target=(0, 1))],
                         ids=["LQR", "PD"])
def test_a_delay_beyond_the_computed_margin_destabilises_and_one_below_it_does_not(make):
    ctrl = make(IDEAL)
    A, B = linearize(IDEAL)
    tau, _ = delay_margin(A, B, feedback_gain(ctrl, IDEAL, [0, 1, 0, 0, 0, 0]))
    dt = 2.5e-4
    t = np.arange(0.0, 4.0 + dt / 2, dt)
    x0 = [0.01, 1.0, 0.01, 0.0, 0.0, 0.0]
    # the zero-order hold adds half a step of delay of its own
    below = simulate(x0, ctrl, t, IDEAL, method="rk4", delay=0.85 * tau - dt / 2)
    above = simulate(x0, ctrl, t, IDEAL, method="rk4", delay=1.15 * tau - dt / 2)
    assert growth(below) < 0.5
    assert growth(above) > 5.0


def test_a_lag_beyond_the_routh_hurwitz_limit_destabilises_the_attitude_loop():
    # with a first-order lag the attitude loop's characteristic polynomial is
    # tau s^3 + s^2 + b kd s + b kp, stable (Routh-Hurwitz) iff tau < kd / kp = 2 zeta / omega
    pd = CascadedPD(IDEAL)
    limit = pd.kd_phi / pd.kp_phi
    assert limit == pytest.approx(2 * pd.zeta_att / pd.omega_att, rel=1e-12)

    def attitude(t, x):  # hover thrust, the PD attitude law towards level
        return [IDEAL.weight, -pd.kp_phi * x[2] - pd.kd_phi * x[5]]

    t = np.linspace(0.0, 6.0, 6001)
    runs = {f: simulate([0, 1, 0.05, 0, 0, 0], attitude, t, dataclasses.replace(IDEAL, lag=f * limit),
                        method="rk4") for f in (0.8, 1.2)}
    assert np.abs(runs[0.8].phi[t > 5]).max() < 0.01 * 0.05
    assert np.abs(runs[1.2].phi[t > 5]).max() > 10 * 0.05
    # and the lag eats phase as 1 / (tau s + 1) does: the loop gain with it crosses with less margin
    plain = margins(pd_cascade_loops(pd)["attitude"])
    lag = 0.3 * limit
    lagged = margins(lambda s: pd_cascade_loops(pd)["attitude"](s) / (lag * s + 1))
    assert lagged.phase_margin < plain.phase_margin - math.atan(lag * plain.crossover) * 0.5


def test_lagging_thrusts_stay_within_the_rotor_limits():
    p = dataclasses.replace(R, lag=0.03)
    t = np.linspace(0.0, 3.0, 1501)
    traj = simulate([-2.0, 1.0, 0.0, 0, 0, 0], LQR(p, target=(0, 1)), t, p, method="rk4", delay=0.01)
    F1, F2 = traj.thrusts
    slack = 1e-12
    assert min(F1.min(), F2.min()) >= -slack and max(F1.max(), F2.max()) <= p.F_max + slack
    assert np.abs(traj.y[-100:]).max() < 0.05  # and it still gets there


@pytest.mark.parametrize("bad", [-0.01, math.nan, math.inf, True, "0.1", [0.1]])
def test_a_bad_delay_or_lag_is_refused(bad):
    with pytest.raises(ValueError, match="delay must be a finite number of seconds >= 0"):
        simulate(np.zeros(6), [0.0, 0.0], POST_T, delay=bad)
    if not isinstance(bad, (str, list)):
        with pytest.raises(ValueError, match=r"Params\.lag must be a finite number >= 0 \(s\)"):
            Params(lag=bad)


def test_a_vehicle_without_lag_in_a_batch_with_lag_flies_its_command():
    """Per-vehicle lags [0, 0.1]: the first vehicle's rotors give each command as it is issued, on time."""
    from quad2d.actuators import Actuators

    act = Actuators(0.0, np.array([0.0, 0.1]), 0.0)
    flown = [act.applied(0.01 * k, 0.01 * (k + 1), np.full((2, 2), float(k)))[0, 0] for k in range(4)]
    assert flown == [0.0, 1.0, 2.0, 3.0]
