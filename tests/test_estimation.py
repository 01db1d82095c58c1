"""Sensors and the Kalman filter: noise statistics, exact discretisation, consistency in closed loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from quad2d import Params, simulate
from quad2d.control import LQR, linearize
from quad2d.kalman import (ComplementaryFilter, EstimateFeedback, KalmanFilter, StepForces, chi2_band, discretize,
                           nees, nis_band, steady_covariance)
from quad2d.sensors import Sensors

P = Params.realistic()
DT = 0.004  # s
X_HOVER = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
FORCES = [0.05, 0.05, 5e-4]  # N, N, N m


def test_measurements_are_the_state_plus_bias_plus_noise_of_covariance_Sigma_v():
    s = Sensors(sigma_position=0.03, sigma_angle=0.01, sigma_rate=0.02, gyro_bias=-0.05)
    x = np.array([1.0, 2.0, 0.3, 4.0, 5.0, 0.7])
    z = s.measure(np.broadcast_to(x, (20000, 6)), np.random.default_rng(0))
    np.testing.assert_array_equal(s.exact(x), [1.0, 2.0, 0.3, 0.7 - 0.05])
    n = len(z)
    np.testing.assert_allclose(z.mean(axis=0), s.exact(x), atol=5 * s.sigma.max() / math.sqrt(n))
    cov = np.cov(z.T)
    np.testing.assert_allclose(np.diag(cov) / np.diag(s.Sigma_v), 1.0, atol=5 * math.sqrt(2 / n))
    assert np.max(np.abs(cov - np.diag(np.diag(cov)))) < 5 * s.sigma.max() ** 2 / math.sqrt(n)  # independent


def test_discretize_is_exact_for_the_double_integrator_and_the_hover_model():
    Phi, Gamma = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], 0.3)
    np.testing.assert_allclose(Phi, [[1.0, 0.3], [0.0, 1.0]], rtol=1e-14)
    np.testing.assert_allclose(Gamma.ravel(), [0.045, 0.3], rtol=1e-14)
    # for the hover model a held input gives, after one period, what the linear ODE gives:
    # the solution is a polynomial of degree 4 in t (phi quadratic, y_ddot = -g phi), which RK4 follows to rounding
    A, B = linearize(P)
    Phi, Gamma = discretize(A, B, 0.1)
    x0 = np.array([0.1, -0.2, 0.05, 0.3, -0.1, 0.2])
    du = np.array([0.5, 0.01])
    x, h = x0.copy(), 0.1 / 50
    for _ in range(50):
        f = lambda v: A @ v + B @ du  # noqa: E731
        k1 = f(x); k2 = f(x + h / 2 * k1); k3 = f(x + h / 2 * k2); k4 = f(x + h * k3)  # noqa: E702
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(Phi @ x0 + Gamma @ du, x, rtol=1e-12, atol=1e-14)


SIGMA0 = np.array([0.1, 0.1, 0.05, 0.1, 0.1, 0.1, 0.05])  # the filter's default prior (m, m, rad, m/s, m/s, rad/s, rad/s)


def prior_sensors():
    """Sensors whose gyro bias is drawn, per vehicle and run, from the filter's prior N(0, SIGMA0[6]^2)."""
    return Sensors(gyro_bias=0.0, bias_sigma=SIGMA0[6])


def closed_loop_monte_carlo(n_runs, estimator="kalman", steps=500, filter_params=P, scale=1.0):
    """Fly n_runs vehicles on an estimator; the truth is drawn from the filter's model.

    ``scale`` multiplies every covariance the filter assumes (prior, process and measurement
    noise): its gain, hence its estimates, do not change, but its claimed covariance does.
    ``filter_params`` is the vehicle the filter's model is built on.
    """
    sensors = prior_sensors()
    r = math.sqrt(scale)
    model_sensors = Sensors(*(r * sensors.sigma[[0, 2, 3]]), bias_walk=r * sensors.bias_walk)
    kf = KalmanFilter(filter_params, model_sensors, DT, r * np.array(FORCES), x0=X_HOVER, sigma0=r * SIGMA0)
    chosen = {"kalman": kf, "complementary": ComplementaryFilter(P, DT), "raw": None}[estimator]
    # initial states drawn from the filter's own prior
    x0 = X_HOVER + np.random.default_rng(7).standard_normal((n_runs, 6)) * SIGMA0[:6]
    policy = EstimateFeedback(LQR(P, target=(0.0, 1.0)), sensors, chosen, seed=1)
    t = np.arange(steps + 1) * DT
    run = simulate(x0, policy, t, P, method="rk4", disturbance=StepForces(FORCES, seed=2))
    return run, policy, kf, sensors


def final_errors(run, policy):
    """The estimation errors at the last sample, about zero (no mean removed), shape (M, 7)."""
    return np.concatenate([run.x[-1] - policy.history["estimate"][-1],
                           (policy.history["bias"][-1] - policy.history["bias_estimate"][-1])[:, None]], axis=1)


def test_the_bias_is_drawn_per_vehicle_from_its_prior_and_walks():
    s = Sensors(gyro_bias=0.01, bias_sigma=0.05, bias_walk=2e-3)
    rng = np.random.default_rng(0)
    b0 = s.initial_bias((20000,), rng)
    assert abs(b0.mean() - 0.01) < 5 * 0.05 / math.sqrt(b0.size)
    assert abs(b0.std() / 0.05 - 1) < 5 * math.sqrt(0.5 / b0.size)
    steps = s.walk(b0, 0.25, rng) - b0  # increments of sd q sqrt(dt) = 1e-3
    assert abs(steps.std() / (2e-3 * 0.5) - 1) < 5 * math.sqrt(0.5 / steps.size)
    assert np.array_equal(Sensors(bias_walk=0.0).walk(b0, 0.25, rng), b0)
    assert np.array_equal(Sensors().initial_bias((3,), rng), [0.02, 0.02, 0.02])


def test_the_filter_is_consistent_by_its_nees_and_fails_when_scaled_or_biased():
    """NEES about zero at the last sample, averaged over M runs, against its chi-square band.

    The band holds a consistent filter's average with probability 0.999 (Bar-Shalom et al. 2001):
    a filter that claims twice its covariance falls below it, one built on a vehicle 0.5 % too heavy
    (a biased model) above it.
    """
    M = 400
    low, high = chi2_band(7, M, 0.999)
    averages = {}
    for case, kwargs in {"right": {}, "scaled": dict(scale=2.0),
                         "biased": dict(filter_params=dataclasses.replace(P, m=1.005 * P.m))}.items():
        run, policy, kf, _ = closed_loop_monte_carlo(M, **kwargs)
        averages[case] = float(nees(final_errors(run, policy), policy.history["Sigma"][-1]).mean())
        if case == "scaled":  # same gain, so the same estimates, but twice the claimed covariance
            right_run, right_policy = run_right
            np.testing.assert_allclose(policy.history["estimate"][-1], right_policy.history["estimate"][-1],
                                       rtol=1e-9, atol=1e-12)
        run_right = (run, policy)
    assert low < averages["right"] < high, (averages, low, high)
    assert averages["scaled"] < low, averages
    assert averages["biased"] > high, averages


def test_each_error_component_has_the_variance_the_filter_claims():
    # mean squares about zero: each is chi-square(M) / M times the claimed variance;
    # a Bonferroni band over the seven components holds with probability 0.999
    M = 1000
    run, policy, _, _ = closed_loop_monte_carlo(M)
    error = final_errors(run, policy)
    claimed = np.diag(policy.history["Sigma"][-1])
    low, high = chi2_band(1, M, 1 - 0.001 / 7)
    ratio = np.mean(error**2, axis=0) / claimed
    assert np.all((low < ratio) & (ratio < high)), (ratio, low, high)


def test_the_innovations_lie_in_the_chi_square_band():
    M = 300
    _, policy, kf, _ = closed_loop_monte_carlo(M, steps=300)
    nis = np.array(policy.history["nis"])  # (steps + 1, M)
    low, high = chi2_band(4, M, 0.999)
    averages = nis[50:].mean(axis=1)  # after the prior has been forgotten
    inside = (averages > low) & (averages < high)
    assert inside.mean() > 0.99


def test_the_covariance_settles_at_the_riccati_solution_with_a_bias_walk_and_not_without():
    kf = KalmanFilter(P, Sensors(), DT, FORCES, x0=X_HOVER)
    minus, plus = kf.steady_state()
    # the DARE itself: Sigma- = Phi Sigma+ Phi^T + Sigma_w
    np.testing.assert_allclose(kf.Phi @ plus @ kf.Phi.T + kf.Sigma_w, minus, rtol=1e-8, atol=1e-14)
    for _ in range(3000):  # 12 s of the recursion
        kf.predict(kf.u_hover)
        kf.update(kf.H @ np.append(X_HOVER, 0.0))
    np.testing.assert_allclose(np.sqrt(np.diag(kf.Sigma)), np.sqrt(np.diag(plus)), rtol=1e-4)
    assert kf.Sigma_w[6, 6] == pytest.approx(Sensors().bias_walk**2 * DT, rel=1e-15)
    # without the walk the bias variance keeps shrinking, and there is no steady value
    still = KalmanFilter(P, Sensors(), DT, FORCES, x0=X_HOVER, bias_walk=0.0)
    sd = []
    for k in range(3000):
        still.predict(still.u_hover)
        still.update(still.H @ np.append(X_HOVER, 0.0))
        if k in (999, 2999):
            sd.append(math.sqrt(still.Sigma[6, 6]))
    assert sd[1] < 0.7 * sd[0]
    with pytest.raises(ValueError, match="no steady covariance"):
        still.steady_state()


def test_steady_covariance_of_a_random_walk_is_the_closed_form():
    minus, plus = steady_covariance([[1.0]], [[1.0]], [[0.5]], [[2.0]])
    # s = s - s^2 / (s + r) + q  =>  s^2 - q s - q r = 0
    s = (0.5 + math.sqrt(0.25 + 4 * 0.5 * 2.0)) / 2
    assert minus[0, 0] == pytest.approx(s, rel=1e-12)
    assert plus[0, 0] == pytest.approx(s * 2.0 / (s + 2.0), rel=1e-12)


def test_the_complementary_filter_blends_exactly_and_leaves_tau_beta_of_a_bias():
    dt, tau = 0.01, 0.3
    cf = ComplementaryFilter(P, dt, tau=tau, tau_position=0.2)
    t = np.arange(400) * dt
    phi = 0.1 * np.sin(3.0 * t)
    gyro = np.concatenate([[0.0], np.diff(phi) / dt])  # what the rectangle rule integrates back exactly
    cf.reset()
    for k in range(t.size):
        cf.predict(cf.u_hover)
        cf.update([0.0, 1.0, phi[k], gyro[k]])
        # low-pass of the angle plus high-pass of the rate: with consistent sensors, the truth
        assert cf.state[2] == pytest.approx(phi[k], abs=1e-12)
    # a constant bias beta: the fixed point of the blend is phi + tau beta
    beta = 0.02
    for _ in range(3000):
        cf.predict(cf.u_hover)
        cf.update([0.0, 1.0, 0.0, beta])
    assert cf.state[2] == pytest.approx(tau * beta, rel=1e-9)


def test_the_complementary_filter_finds_a_velocity_no_sensor_measures():
    # level flight at a constant 0.5 m/s: the position-velocity filter's error obeys
    # e_ddot + (2/tau) e_dot + e/tau^2 = 0 (critically damped), so after 20 tau it is gone
    dt, tau_p = 0.004, 0.1
    cf = ComplementaryFilter(P, dt, tau_position=tau_p)
    cf.reset((3,))
    for k in range(int(20 * tau_p / dt)):
        cf.predict(np.broadcast_to(cf.u_hover, (3, 2)))
        cf.update(np.broadcast_to([0.5 * k * dt, 1.0, 0.0, 0.0], (3, 4)))
    np.testing.assert_allclose(cf.state[:, 3], 0.5, rtol=1e-5)
    with pytest.raises(ValueError, match="tau_position must be at least two sample periods"):
        ComplementaryFilter(P, 0.01, tau_position=0.01)


def test_the_filters_beat_raw_measurements_and_the_kalman_filter_the_complementary_one():
    rms = {}
    for estimator in ("kalman", "complementary", "raw"):
        run, policy, kf, sensors = closed_loop_monte_carlo(200, estimator=estimator, steps=500)
        rms[estimator] = np.sqrt(np.mean(np.sum((run.x[-100:, :, :2] - X_HOVER[:2]) ** 2, axis=-1)))
        if estimator == "kalman":
            Sigma = policy.history["Sigma"]
            trace = np.array([np.trace(S_) for S_ in Sigma])
            assert trace[-1] < 0.01 * trace[0]
            # each position estimate is better than the fix it came from
            assert np.all(np.sqrt(np.diag(Sigma[-1])[:2]) < 0.5 * sensors.sigma[:2])
    assert rms["kalman"] < rms["complementary"] < 0.1 * rms["raw"], rms


def test_a_policy_with_a_filter_restarts_each_run_and_checks_the_step():
    sensors = Sensors()
    kf = KalmanFilter(P, sensors, DT, FORCES, x0=X_HOVER)
    policy = EstimateFeedback(LQR(P, target=(0.0, 1.0)), sensors, kf, seed=4)
    t = np.arange(101) * DT
    first = simulate(X_HOVER, policy, t, P, method="rk4")
    second = simulate(X_HOVER, policy, t, P, method="rk4")
    assert np.array_equal(first.x, second.x) and len(policy.history["t"]) == 101
    with pytest.raises(ValueError, match="the filter runs at dt = 0.004 s"):
        simulate(X_HOVER, policy, np.arange(11) * 0.01, P, method="rk4")


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="sigma_angle must be a finite positive number"):
        Sensors(sigma_angle=0.0)
    with pytest.raises(ValueError, match="force_sigma must have shape"):
        KalmanFilter(P, Sensors(), DT, [0.1, 0.1])
    with pytest.raises(ValueError, match="sensors must be a quad2d.sensors.Sensors"):
        KalmanFilter(P, None, DT, FORCES)
    with pytest.raises(ValueError, match="probability must lie in"):
        nis_band(4, 10, 1.0)
    with pytest.raises(ValueError, match="bias_walk must be"):
        Sensors(bias_walk=-1e-3)
    with pytest.raises(ValueError, match="estimator must be"):
        EstimateFeedback(LQR(P), Sensors(), "kalman")
    with pytest.raises(ValueError, match="Sigma must have shape"):
        nees(np.zeros(3), np.eye(2))
