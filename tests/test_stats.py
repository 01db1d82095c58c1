"""quad2d.learn.stats: Wilson intervals, the IQM, the stratified bootstrap, curves over seeds, P(X > Y).

Each statistic is checked against a second implementation (the closed form, SciPy, or a plain loop with the
same random draws), against its symmetries, and for the coverage it promises.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpydoc.validate import validate
from scipy import stats as sps

from quad2d.learn import stats
from quad2d.learn.stats import (AggregateCurve, Interval, aggregate_curves, bootstrap_ci, iqm,
                                probability_of_improvement, wilson_interval)

ROOT = Path(__file__).resolve().parents[1]
RNG = np.random.default_rng(20261217)


# ----------------------------------------------------------------------------------------------------------------
# Wilson
# ----------------------------------------------------------------------------------------------------------------

def _wilson_closed_form(k: int, n: int, confidence: float) -> tuple[float, float]:
    """The textbook form in p_hat = k / n (Wilson 1927; Brown, Cai and DasGupta 2001, eq. 4)."""
    z = sps.norm.ppf(0.5 + confidence / 2)
    p = k / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z / (1 + z**2 / n) * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
    return centre - half, centre + half


GRID = [(k, n) for n in (1, 2, 3, 5, 10, 37, 100, 1000) for k in sorted({0, 1, n // 3, n // 2, n - 1, n})]


@pytest.mark.parametrize("confidence", [0.8, 0.95, 0.99])
def test_wilson_matches_the_closed_form_and_scipy(confidence):
    k = np.array([k for k, _ in GRID])
    n = np.array([n for _, n in GRID])
    low, high = wilson_interval(k, n, confidence)
    for i, (ki, ni) in enumerate(GRID):
        closed = _wilson_closed_form(ki, ni, confidence)
        assert low[i] == pytest.approx(closed[0], abs=1e-12) and high[i] == pytest.approx(closed[1], abs=1e-12)
        ci = sps.binomtest(ki, ni).proportion_ci(confidence_level=confidence, method="wilson")
        assert low[i] == pytest.approx(ci.low, abs=1e-12) and high[i] == pytest.approx(ci.high, abs=1e-12)


@pytest.mark.parametrize("n", [1, 4, 20, 500])
def test_wilson_at_zero_and_all_successes(n):
    z = sps.norm.ppf(0.975)
    low, high = wilson_interval(0, n)
    assert low == 0.0 and high == pytest.approx(z**2 / (n + z**2), rel=1e-13)
    low, high = wilson_interval(n, n)
    assert high == 1.0 and low == pytest.approx(n / (n + z**2), rel=1e-13)


def test_wilson_is_symmetric_in_successes_and_failures():
    n = np.arange(1, 60)[:, None]
    k = np.arange(60)[None, :]
    k, n = np.broadcast_arrays(k, n)
    ok = k <= n
    k, n = k[ok], n[ok]
    low, high = wilson_interval(k, n)
    low_f, high_f = wilson_interval(n - k, n)
    np.testing.assert_allclose(low, 1 - high_f, atol=1e-14)
    np.testing.assert_allclose(high, 1 - low_f, atol=1e-14)
    assert np.all((0 <= low) & (low <= k / n) & (k / n <= high) & (high <= 1))


def test_wilson_broadcasts_and_narrows_with_more_trials():
    low, high = wilson_interval(np.array([[1], [5]]), np.array([10, 20, 40]))
    assert low.shape == high.shape == (2, 3)
    width = wilson_interval(np.array([5, 50, 500]), np.array([10, 100, 1000]))
    assert np.all(np.diff(width[1] - width[0]) < 0)  # the same rate, ten times the trials: narrower
    assert isinstance(wilson_interval(3, 7)[0], float)
    assert wilson_interval(3, 7, 0.99)[1] > wilson_interval(3, 7, 0.9)[1]


@pytest.mark.parametrize("successes, trials, confidence, match", [
    (11, 10, 0.95, "0 .. trials"),
    (-1, 10, 0.95, "0 .. trials"),
    (0, 0, 0.95, ">= 1"),
    (2.5, 10, 0.95, "whole counts"),
    (float("nan"), 10, 0.95, "NaN"),
    (1, float("inf"), 0.95, "NaN or infinite"),
    ([], 10, 0.95, "empty"),
    ([1, 2], [3, 4, 5], 0.95, "broadcast"),
    (1, 10, 1.0, "between 0 and 1"),
    (1, 10, 0.0, "between 0 and 1"),
    (1, 10, 95, "between 0 and 1"),
    (1, 10, "high", "number"),
])
def test_wilson_refuses_bad_input(successes, trials, confidence, match):
    with pytest.raises(ValueError, match=match):
        wilson_interval(successes, trials, confidence)


# ----------------------------------------------------------------------------------------------------------------
# IQM
# ----------------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("size", [1, 2, 3, 4, 5, 7, 8, 10, 13, 16, 101])
def test_iqm_is_scipy_trim_mean_of_a_quarter(size):
    x = RNG.standard_cauchy(size)
    assert iqm(x) == pytest.approx(sps.trim_mean(x, 0.25), rel=1e-12, abs=1e-14)
    m = RNG.normal(size=(size, 3))
    assert iqm(m) == pytest.approx(sps.trim_mean(m, 0.25, axis=None), rel=1e-12, abs=1e-14)


def test_iqm_ignores_the_outer_quarters():
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0])
    wild = x.copy()
    wild[[0, 7]] = [-1e6, 1e6]
    assert iqm(x) == iqm(wild) == 4.5
    with pytest.raises(ValueError, match="empty"):
        iqm([])
    with pytest.raises(ValueError, match="NaN"):
        iqm([1.0, np.nan])


# ----------------------------------------------------------------------------------------------------------------
# Bootstrap: a second implementation, SciPy, coverage, stratification, seeds
# ----------------------------------------------------------------------------------------------------------------

def _loop_bootstrap(scores, statistic, confidence, resamples, seed):
    """Plain loop over resamples with the documented draws: per task column j, child j of SeedSequence(seed)
    draws (resamples, n_runs) indices; the statistic is applied to each resampled matrix in turn."""
    a = np.asarray(scores, float)
    m = a if a.ndim == 2 else a[:, None]
    n_runs, n_tasks = m.shape
    draws = [np.random.default_rng(child).integers(0, n_runs, size=(resamples, n_runs))
             for child in np.random.SeedSequence(seed).spawn(n_tasks)]
    values = []
    for b in range(resamples):
        resample = np.column_stack([m[draws[j][b], j] for j in range(n_tasks)])
        values.append(statistic(resample if a.ndim == 2 else resample[:, 0]))
    alpha = 1 - confidence
    return np.quantile(values, alpha / 2), np.quantile(values, 1 - alpha / 2)


STAT_FUNCTIONS = {"median": np.median, "mean": np.mean, "iqm": lambda m: sps.trim_mean(m, 0.25, axis=None)}


@pytest.mark.parametrize("name", ["median", "iqm", "mean"])
@pytest.mark.parametrize("shape", [(10,), (7, 3)])
def test_bootstrap_equals_a_plain_loop_over_the_same_draws(name, shape):
    scores = RNG.gamma(2.0, size=shape)
    interval = bootstrap_ci(scores, name, confidence=0.9, resamples=500, seed=4)
    low, high = _loop_bootstrap(scores, STAT_FUNCTIONS[name], 0.9, 500, 4)
    assert interval.low == pytest.approx(low, rel=1e-12) and interval.high == pytest.approx(high, rel=1e-12)
    assert interval.estimate == pytest.approx(STAT_FUNCTIONS[name](scores), rel=1e-12)
    assert (interval.n_runs, interval.statistic, interval.confidence) == (shape[0], name, 0.9)


def test_a_callable_statistic_loops_to_the_same_interval_as_the_built_in():
    scores = RNG.normal(size=(9, 2))
    assert bootstrap_ci(scores, lambda m: np.median(m), resamples=300, seed=1).as_dict() | {"statistic": "median"} \
        == bootstrap_ci(scores, "median", resamples=300, seed=1).as_dict()
    seen_shapes = set()

    def shape_recorder(x):
        seen_shapes.add(x.shape)
        return float(np.mean(x))

    bootstrap_ci(scores[:, 0], shape_recorder, resamples=20)
    assert seen_shapes == {(9,)}  # the callable sees the shape of the scores
    assert bootstrap_ci(scores, shape_recorder, resamples=5).statistic == "shape_recorder"


def test_drawing_in_blocks_changes_nothing(monkeypatch):
    scores = RNG.normal(size=(6, 2))
    whole = bootstrap_ci(scores, "iqm", resamples=1000, seed=3)
    curves_whole = aggregate_curves([[0, 1, 2]] * 5, RNG.normal(size=(5, 3)), resamples=300, seed=3)
    p_whole = probability_of_improvement(scores[:, 0], scores[:, 1], resamples=1000, seed=3)
    monkeypatch.setattr(stats, "_BLOCK_ELEMENTS", 37)  # blocks of a few resamples, not a divisor of 1000
    assert bootstrap_ci(scores, "iqm", resamples=1000, seed=3) == whole
    curves_blocks = aggregate_curves([[0, 1, 2]] * 5, curves_whole.runs, resamples=300, seed=3)
    np.testing.assert_array_equal(curves_blocks.low, curves_whole.low)
    np.testing.assert_array_equal(curves_blocks.high, curves_whole.high)
    assert probability_of_improvement(scores[:, 0], scores[:, 1], resamples=1000, seed=3) == p_whole


@pytest.mark.parametrize("name", ["mean", "iqm"])
def test_bootstrap_agrees_with_scipy_within_monte_carlo_error(name):
    x = RNG.normal(size=20)
    resamples = 20_000
    ref = sps.bootstrap((x,), lambda a, axis: STAT_FUNCTIONS["mean"](a, axis=axis) if name == "mean"
                        else sps.trim_mean(a, 0.25, axis=axis), n_resamples=resamples, method="percentile",
                        random_state=12)
    ours = bootstrap_ci(x, name, resamples=resamples, seed=12)
    # Monte-Carlo standard error of a 2.5 % quantile of B draws from a near-normal bootstrap distribution of
    # spread s: sqrt(p (1 - p) / B) / phi(z_p) * s; the two independent estimates differ by sqrt(2) times that.
    s = ref.standard_error
    se = math.sqrt(2 * 0.025 * 0.975 / resamples) / sps.norm.pdf(sps.norm.ppf(0.025)) * s
    assert abs(ours.low - ref.confidence_interval.low) < 5 * se
    assert abs(ours.high - ref.confidence_interval.high) < 5 * se


def test_coverage_of_the_mean_of_ten_normal_runs():
    # The percentile interval of the mean of n normal runs is close to mean +- z * s_biased / sqrt(n), whose
    # coverage is P(|T_{n-1}| < z sqrt((n-1)/n)): 0.904 at n = 10, below the nominal 0.95 (the bootstrap sees
    # the sample's spread, which underestimates the population's, and uses z where Student's t belongs). The
    # band is centred there: 4 binomial standard deviations of the experiment count, plus 0.01 for the normal
    # approximation of the bootstrap distribution. It fails a 90 % interval (coverage about 0.85) and a 99 %
    # one (about 0.96), and the nominal 0.95 itself lies just above it: the under-coverage is real at n = 10.
    n, experiments, mu = 10, 1500, 1.0
    theory = 2 * sps.t.cdf(sps.norm.ppf(0.975) * math.sqrt((n - 1) / n), n - 1) - 1
    covered = 0
    for s in range(experiments):
        x = np.random.default_rng(1000 + s).normal(mu, 2.0, size=n)
        interval = bootstrap_ci(x, "mean", resamples=1000, seed=s)
        covered += interval.low <= mu <= interval.high
    rate = covered / experiments
    sd = math.sqrt(theory * (1 - theory) / experiments)
    assert abs(rate - theory) < 4 * sd + 0.01, (rate, theory)


def test_a_constant_task_column_leaves_the_other_columns_bootstrap():
    # The mean of [a, c] over runs is (mean(a) + c) / 2 in every resample, and column 0 draws the same runs
    # as a bootstrap of a alone with the same seed: the interval maps exactly.
    a = RNG.exponential(size=12)
    c = 3.0
    both = bootstrap_ci(np.column_stack([a, np.full(12, c)]), "mean", resamples=2000, seed=9)
    alone = bootstrap_ci(a, "mean", resamples=2000, seed=9)
    for field in ("estimate", "low", "high"):
        assert getattr(both, field) == pytest.approx((getattr(alone, field) + c) / 2, rel=1e-13)


def test_stratification_resamples_within_columns():
    # Column 0 is all 0, column 1 all 1: a stratified resample always holds n zeros and n ones (mean 1/2);
    # pooled resampling would spread the mean.
    interval = bootstrap_ci(np.column_stack([np.zeros(5), np.ones(5)]), "mean", resamples=500)
    assert interval.low == interval.high == interval.estimate == 0.5


def test_bootstrap_is_reproducible_under_a_seed_and_differs_under_another():
    x = RNG.normal(size=15)
    assert bootstrap_ci(x, "median", seed=5) == bootstrap_ci(x, "median", seed=5)
    assert bootstrap_ci(x, "median", seed=5) != bootstrap_ci(x, "median", seed=6)
    assert bootstrap_ci(x, "iqm", seed=5).estimate == bootstrap_ci(x, "iqm", seed=6).estimate == iqm(x)


@pytest.mark.parametrize("kwargs, match", [
    (dict(scores=[]), "empty"),
    (dict(scores=[1.0, np.nan, 2.0]), "NaN"),
    (dict(scores=[1.0, np.inf, 2.0]), "infinite"),
    (dict(scores=np.ones((3, 2, 2))), "shape"),
    (dict(scores=[1.0]), "at least 2 runs"),
    (dict(scores=np.ones((1, 4))), "at least 2 runs"),
    (dict(scores=np.ones((4, 0))), "empty"),
    (dict(scores=[1.0, 2.0], statistic="mode"), "statistic must be one of"),
    (dict(scores=[1.0, 2.0], statistic=3), "statistic must be one of"),
    (dict(scores=[1.0, 2.0], confidence=1.5), "between 0 and 1"),
    (dict(scores=[1.0, 2.0], resamples=0), "resamples"),
    (dict(scores=[1.0, 2.0], resamples=10.5), "resamples"),
    (dict(scores=[1.0, 2.0], seed=-1), "seed"),
    (dict(scores=[1.0, 2.0], seed=1.5), "seed"),
    (dict(scores=[1.0, 2.0], statistic=lambda x: np.nan), "non-finite"),
    (dict(scores=[1.0, 2.0], statistic=lambda x: x), "one real number"),
])
def test_bootstrap_refuses_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        bootstrap_ci(**kwargs)


def test_interval_prints_exports_and_checks_itself():
    interval = Interval(0.93, 0.8812, 0.97, 0.95, 10, "median")
    assert str(interval) == "0.93 [0.88, 0.97]"
    assert f"{interval:.1%}" == "93.0% [88.1%, 97.0%]"
    exported = bootstrap_ci(np.arange(10.0), "mean", resamples=100).as_dict()
    assert json.loads(json.dumps(exported)) == exported
    assert [type(exported[k]) for k in ("estimate", "low", "high", "confidence", "n_runs", "statistic")] \
        == [float, float, float, float, int, str]
    with pytest.raises(dataclasses.FrozenInstanceError):
        interval.low = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="must not exceed"):
        Interval(0.5, 0.9, 0.1, 0.95, 10, "mean")
    with pytest.raises(ValueError, match="finite"):
        Interval(np.nan, 0.1, 0.9, 0.95, 10, "mean")


# ----------------------------------------------------------------------------------------------------------------
# Learning curves over seeds
# ----------------------------------------------------------------------------------------------------------------

STEPS = [[0, 10, 20], [0, 5, 20], [0, 15, 25]]
VALUES = [[0.0, 1.0, 2.0], [0.0, 3.0, 4.0], [1.0, 1.0, 1.0]]
# Held on the union grid 0, 5, 10, 15, 20 (25 lies past the first two runs' last evaluation):
HELD = np.array([[0, 0, 1, 1, 2], [0, 3, 3, 3, 4], [1, 1, 1, 1, 1]], float)


@pytest.mark.parametrize("name, expected", [
    ("median", [0, 1, 1, 1, 2]),
    ("mean", [1 / 3, 4 / 3, 5 / 3, 5 / 3, 7 / 3]),
    ("iqm", [1 / 3, 4 / 3, 5 / 3, 5 / 3, 7 / 3]),  # fewer than four runs: nothing is trimmed
])
def test_curves_on_a_hand_made_grid(name, expected):
    curve = aggregate_curves(STEPS, VALUES, statistic=name, resamples=400)
    assert isinstance(curve, AggregateCurve) and curve.statistic == name
    np.testing.assert_array_equal(curve.grid, [0, 5, 10, 15, 20])
    np.testing.assert_array_equal(curve.runs, HELD)
    np.testing.assert_allclose(curve.estimate, expected, rtol=1e-14)
    assert np.all((curve.low <= curve.estimate) & (curve.estimate <= curve.high))
    grid, estimate, low, high, runs, confidence, statistic = curve  # unpacks as a tuple
    assert confidence == 0.95


def test_curves_with_a_given_grid_and_held_final_values():
    curve = aggregate_curves(STEPS, VALUES, grid=[2.0, 12.0, 19.9], statistic="mean", resamples=10)
    np.testing.assert_array_equal(curve.runs, [[0, 1, 1], [0, 3, 3], [1, 1, 1]])
    held = aggregate_curves(STEPS, VALUES, statistic="median", resamples=10, hold_final=True)
    np.testing.assert_array_equal(held.grid, [0, 5, 10, 15, 20, 25])
    np.testing.assert_array_equal(held.runs[:, -1], [2, 4, 1])  # runs 0 and 1 keep their last values


def test_the_band_at_each_point_is_the_bootstrap_of_that_point():
    steps = [np.sort(RNG.choice(np.arange(1, 200), size=8, replace=False)) * 100 for _ in range(9)]
    steps = [np.concatenate([[0], s]) for s in steps]
    values = [np.maximum.accumulate(RNG.uniform(size=s.size)) for s in steps]
    curve = aggregate_curves(steps, values, statistic="iqm", confidence=0.9, resamples=700, seed=2)
    assert curve.grid[0] == 0 and curve.grid[-1] == min(s[-1] for s in steps)
    for g in range(0, curve.grid.size, 5):
        point = bootstrap_ci(curve.runs[:, g], "iqm", confidence=0.9, resamples=700, seed=2)
        assert (curve.estimate[g], curve.low[g], curve.high[g]) == pytest.approx(
            (point.estimate, point.low, point.high), rel=1e-12)
    assert np.all((curve.low <= curve.estimate + 1e-15) & (curve.estimate <= curve.high + 1e-15))


@pytest.mark.parametrize("steps, values, kwargs, match", [
    ([[0, 1, 2]], [[0, 1, 2]], {}, "at least 2 runs"),
    ([[0, 1], [0, 1]], [[0, 1]], {}, "values_list has 1"),
    ([[0, 1], [0, 1, 2]], [[0, 1], [0, 1]], {}, "equal length"),
    ([[0, 1], [0, 0]], [[0, 1], [0, 1]], {}, "strictly increasing"),
    ([[0, 1], []], [[0, 1], []], {}, "empty"),
    ([[0, 1], [0, 1]], [[0, np.nan], [0, 1]], {}, "NaN"),
    ([[0, 1], [5, 6]], [[0, 1], [0, 1]], {}, "share no range"),
    ([[0, 1], [0, 2]], [[0, 1], [0, 1]], dict(grid=[0, 1.5]), "not extrapolated"),
    ([[0, 1], [0, 2]], [[0, 1], [0, 1]], dict(grid=[1, 0.5]), "strictly increasing"),
    ([[0, 1], [0, 2]], [[0, 1], [0, 1]], dict(statistic=np.median), "statistic must be one of"),
    ([[0, 1], [0, 2]], [[0, 1], [0, 1]], dict(confidence=0), "between 0 and 1"),
    (np.array([0, 1]), np.array([0, 1]), {}, "sequences of runs"),
])
def test_curves_refuse_bad_input(steps, values, kwargs, match):
    with pytest.raises(ValueError, match=match):
        aggregate_curves(steps, values, **kwargs)


# ----------------------------------------------------------------------------------------------------------------
# Probability of improvement
# ----------------------------------------------------------------------------------------------------------------

def _double_loop(x, y):
    return sum(1.0 if xi > yj else 0.5 if xi == yj else 0.0 for xi in x for yj in y) / (len(x) * len(y))


def test_probability_of_improvement_against_a_double_loop():
    x = RNG.integers(0, 6, size=9).astype(float)  # integers: plenty of ties
    y = RNG.integers(0, 6, size=7).astype(float)
    p = probability_of_improvement(x, y, resamples=200)
    assert p.estimate == pytest.approx(_double_loop(x, y), rel=1e-14)
    assert probability_of_improvement(y, x, resamples=10).estimate == pytest.approx(1 - p.estimate, rel=1e-14)
    assert p.n_runs == 16 and p.statistic == "P(X > Y)" and 0 <= p.low <= p.high <= 1
    tasks_x, tasks_y = RNG.normal(size=(6, 3)), RNG.normal(size=(5, 3))
    expected = np.mean([_double_loop(tasks_x[:, j], tasks_y[:, j]) for j in range(3)])
    assert probability_of_improvement(tasks_x, tasks_y, resamples=10).estimate == pytest.approx(expected, rel=1e-14)


def test_probability_of_improvement_bootstrap_equals_a_loop_over_the_same_draws():
    x, y = RNG.normal(0.3, 1, size=(8, 2)), RNG.normal(size=(6, 2))
    resamples, seed = 300, 7
    child_x, child_y = np.random.SeedSequence(seed).spawn(2)
    draws_x = [np.random.default_rng(c).integers(0, 8, size=(resamples, 8)) for c in child_x.spawn(2)]
    draws_y = [np.random.default_rng(c).integers(0, 6, size=(resamples, 6)) for c in child_y.spawn(2)]
    values = [np.mean([_double_loop(x[draws_x[j][b], j], y[draws_y[j][b], j]) for j in range(2)])
              for b in range(resamples)]
    p = probability_of_improvement(x, y, resamples=resamples, seed=seed)
    assert p.low == pytest.approx(np.quantile(values, 0.025), rel=1e-12)
    assert p.high == pytest.approx(np.quantile(values, 0.975), rel=1e-12)


def test_probability_of_improvement_at_dominance_and_identity():
    x = RNG.normal(size=10)
    dominated = probability_of_improvement(x + 100.0, x, resamples=200)
    assert dominated.estimate == dominated.low == dominated.high == 1.0
    assert probability_of_improvement(x, x + 100.0, resamples=200).high == 0.0
    same = probability_of_improvement(x, x, resamples=2000)
    assert same.estimate == 0.5 and same.low < 0.5 < same.high


@pytest.mark.parametrize("x, y, kwargs, match", [
    ([1.0, 2.0], [1.0], {}, "at least 2 runs"),
    ([], [1.0, 2.0], {}, "empty"),
    ([1.0, np.nan], [1.0, 2.0], {}, "NaN"),
    (np.ones((3, 2)), np.ones((3, 3)), {}, "same tasks"),
    (np.ones((3, 1)), np.ones(3), {}, "same tasks"),
    ([1.0, 2.0], [1.0, 2.0], dict(confidence=-0.5), "between 0 and 1"),
    ([1.0, 2.0], [1.0, 2.0], dict(resamples=-3), "resamples"),
])
def test_probability_of_improvement_refuses_bad_input(x, y, kwargs, match):
    with pytest.raises(ValueError, match=match):
        probability_of_improvement(x, y, **kwargs)


# ----------------------------------------------------------------------------------------------------------------
# House rules: light import, documented public names
# ----------------------------------------------------------------------------------------------------------------

def test_importing_the_statistics_needs_numpy_only():
    code = "import sys, quad2d.learn.stats; print(' '.join(m for m in ('scipy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(ROOT))).stdout
    assert out.split() == []


@pytest.mark.parametrize("name", stats.__all__)
def test_public_names_pass_the_numpydoc_checks(name):
    obj = getattr(stats, name)
    if not callable(obj):
        return  # a constant (STATISTICS)
    errors = {code for code, _ in validate(f"{obj.__module__}.{obj.__qualname__}")["errors"]}
    if isinstance(obj, type):
        errors.discard("PR01")  # a dataclass's / NamedTuple's fields are documented as Attributes
    assert not errors & {"GL08", "SS01", "PR01", "PR02", "RT01"}, errors
