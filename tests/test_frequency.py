"""Frequency-domain margins: closed forms, the cascade's speed ratio, and the delay margin of state feedback."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quad2d import Params
from quad2d.control import LQR, CascadedPD, linearize
from quad2d.frequency import (channel_loop, channel_margins, delay_margin, feedback_gain, gain_interval, input_loop,
                              margins, pd_cascade_loops)

VEHICLES = [Params(), Params.realistic()]


@pytest.mark.parametrize("zeta", [0.5, 0.7, 1.0, 1.5])
def test_the_attitude_loop_margins_are_the_closed_forms_of_a_pd_on_a_double_integrator(zeta):
    # L = w^2 (2 zeta s / w + 1) / s^2: |L| = 1 at w_c^2 = w^2 (2 zeta^2 + sqrt(4 zeta^4 + 1)),
    # with phase -pi + atan(2 zeta w_c / w)
    w = 20.0
    m = margins(pd_cascade_loops(CascadedPD(Params(), omega_att=w, zeta_att=zeta))["attitude"])
    wc = w * math.sqrt(2 * zeta**2 + math.sqrt(4 * zeta**4 + 1))
    pm = math.atan(2 * zeta * wc / w)
    assert m.crossover == pytest.approx(wc, rel=1e-10)
    assert m.phase_margin == pytest.approx(pm, rel=1e-10)
    assert m.delay_margin == pytest.approx(pm / wc, rel=1e-10)
    assert m.gain_margin == math.inf  # the phase never reaches -pi


def test_the_position_loop_loses_its_margin_when_the_attitude_loop_is_only_twice_as_fast():
    # chapter 7 (zeta = 1 both loops): the linear cascade is stable only for omega_att > 2 omega_pos
    pms = {}
    for ratio in (1.5, 2.0, 3.0, 10.0):
        loops = pd_cascade_loops(CascadedPD(Params(), omega_pos=2.0, omega_att=2.0 * ratio))
        pms[ratio] = margins(loops["position"]).phase_margin
    assert pms[1.5] < 0 and abs(pms[2.0]) < 1e-9 and 0 < pms[3.0] < pms[10.0]
    # and the closed loop's characteristic polynomial agrees: roots of s^2 + L's numerator
    for ratio, pm in pms.items():
        c = CascadedPD(Params(), omega_pos=2.0, omega_att=2.0 * ratio)
        wa, za = c.omega_att, c.zeta_att
        # (s^2)(s^2 + 2 za wa s + wa^2) + wa^2 (kd s + kp) = 0
        poly = np.polymul([1, 0, 0], [1, 2 * za * wa, wa**2]) + np.array([0, 0, 0, wa**2 * c.kd_y, wa**2 * c.kp_y])
        slowest = np.roots(poly).real.max()
        assert (slowest < -1e-9) == (pm > 1e-9)


def test_margins_of_a_known_loop():
    m = margins(lambda s: 100 / (s * (s + 10)))
    wc = math.sqrt((-100 + math.sqrt(100**2 + 4e4)) / 2)
    assert m.crossover == pytest.approx(wc, rel=1e-10)
    assert m.phase_margin == pytest.approx(math.pi / 2 - math.atan(wc / 10), rel=1e-10)
    # |S| = |s (s + 10) / (s^2 + 10 s + 100)| peaks above 1
    w = np.logspace(-2, 4, 200001)
    s = 1j * w
    assert m.sensitivity_peak == pytest.approx(np.abs(s * (s + 10) / (s**2 + 10 * s + 100)).max(), rel=1e-6)
    # a loop with a phase crossover: 8 / (s + 1)^3 crosses -pi at sqrt(3) rad/s where |L| = 1
    m3 = margins(lambda s: 8 / (s + 1) ** 3)
    assert m3.phase_crossover == pytest.approx(math.sqrt(3), rel=1e-10)
    assert m3.gain_margin == pytest.approx(1.0, rel=1e-9)
    with pytest.raises(ValueError, match="never crosses"):
        margins(lambda s: 0.1 / (s + 1))


@pytest.mark.parametrize("params", VEHICLES, ids=["post", "realistic"])
def test_the_delay_margin_of_state_feedback(params):
    A, B = linearize(params)
    lqr = LQR(params)
    np.testing.assert_allclose(feedback_gain(lqr, params), lqr.K, rtol=1e-7, atol=1e-9)
    tau, w = delay_margin(A, B, lqr.K)
    # at tau the closed loop det(sI - A + B K e^{-s tau}) vanishes at s = j w
    s = 1j * w
    assert abs(np.linalg.det(s * np.eye(6) - A + B @ lqr.K * np.exp(-s * tau))) < 1e-6 * abs(
        np.linalg.det(s * np.eye(6) - A))
    # the cascade's MIMO delay margin is set by its attitude loop, within a few per cent
    pd = CascadedPD(params)
    tau_pd, _ = delay_margin(A, B, feedback_gain(pd, params))
    assert tau_pd == pytest.approx(margins(pd_cascade_loops(pd)["attitude"]).delay_margin, rel=0.05)


def test_input_loop_is_K_times_the_resolvent():
    A, B = linearize(Params.realistic())
    K = LQR(Params.realistic()).K
    s = np.array([0.5j, 3.0 + 2j])
    L = input_loop(A, B, K)(s)
    for k in range(2):
        np.testing.assert_allclose(L[k], K @ np.linalg.inv(s[k] * np.eye(6) - A) @ B, rtol=1e-12)


@pytest.mark.parametrize("params", VEHICLES, ids=["post", "realistic"])
def test_lqr_has_its_guaranteed_margins_in_each_input_channel(params):
    """Safonov and Athans (1977): full-state LQR with a diagonal R has |1 + L_i| >= 1 in each channel,
    so a phase margin of at least 60 degrees and a gain margin of [1/2, inf)."""
    A, B = linearize(params)
    lqr = LQR(params)
    assert np.count_nonzero(lqr.R - np.diag(np.diag(lqr.R))) == 0  # the guarantee needs a diagonal R
    found = channel_margins(A, B, lqr.K)
    assert [m.channel for m in found] == [0, 1]
    for m in found:
        assert m.phase_margin >= math.radians(60.0)
        assert m.gain_low <= 0.5 and m.gain_high == math.inf
        assert m.return_difference >= 1.0 - 1e-6
    # the interval against a second computation: the closed loop's eigenvalues with one channel's gain scaled
    for m in found:
        def slowest(g, i=m.channel):
            D = np.eye(2)
            D[i, i] = g
            return np.linalg.eigvals(A - B @ D @ lqr.K).real.max()
        if m.gain_low > 0:
            assert slowest(0.99 * m.gain_low) > 0 > slowest(1.01 * m.gain_low)
        else:
            assert slowest(1e-3) < 0
        assert slowest(1e3) < 0
    # and the guarantee holds for both channels at once: any gains in [1/2, 100], any phases within 60 degrees
    # (both are inside its disk, a complex factor l_i with Re l_i > 1/2 in each channel)
    rng = np.random.default_rng(0)
    for _ in range(200):
        for factors in (rng.uniform(0.5, 100.0, 2), np.exp(1j * rng.uniform(-1, 1, 2) * math.radians(60.0)),
                        rng.uniform(0.5, 20.0, 2) + 1j * rng.uniform(-20.0, 20.0, 2)):
            assert np.linalg.eigvals(A - B @ np.diag(factors) @ lqr.K).real.max() < 0
    # the phase margin is exact: a lag of exactly that much in its channel puts a closed-loop pole at j w_c
    for m in found:
        D = np.eye(2, dtype=complex)
        D[m.channel, m.channel] = np.exp(-1j * m.phase_margin)
        assert min(abs(np.linalg.eigvals(A - B @ D @ lqr.K) - 1j * m.crossover)) < 1e-6 * m.crossover


def test_channel_loop_and_gain_interval_closed_forms():
    A, B = linearize(Params.realistic())
    K = LQR(Params.realistic()).K
    s = np.array([0.7j, 2.0 + 5j])
    L1 = channel_loop(A, B, K, 1)(s)
    A_1 = A - np.outer(B[:, 0], K[0])  # channel 0 closed
    for k in range(2):
        assert L1[k] == pytest.approx(K[1] @ np.linalg.solve(s[k] * np.eye(6) - A_1, B[:, 1]), rel=1e-12)
    # L = 8 / (s + 1)^3 crosses the negative real axis at -1: stable for every gain below 1, none above
    low, high = gain_interval(lambda s: 8 / (s + 1) ** 3)
    assert low == 0.0 and high == pytest.approx(1.0, rel=1e-9)
    # an unstable open loop, L = (4/3)(s + 3) / ((s - 1)(s + 2)): the closed loop s^2 + (1 + 4g/3) s + 4g - 2
    # is stable exactly for g > 1/2 (the crossing at w = 0, L(0) = -2)
    low, high = gain_interval(lambda s: 4 / 3 * (s + 3) / ((s - 1) * (s + 2)))
    assert low == pytest.approx(0.5, rel=1e-12) and high == math.inf
    with pytest.raises(ValueError, match="channel must be an input index"):
        channel_loop(A, B, K, 2)
