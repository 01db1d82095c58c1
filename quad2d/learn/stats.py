"""Statistics of learning experiments: aggregates over training seeds with honest intervals.

A learning result is a distribution over training seeds, not one number
(Agarwal et al. 2021, "Deep reinforcement learning at the edge of the
statistical precipice", and their library rliable).  This module reports it
as an aggregate with a confidence interval, in NumPy alone:

* :func:`wilson_interval`: the Wilson score interval of a rate (success,
  crash or gate-pass counts out of so many episodes);
* :func:`iqm`: the interquartile mean, the mean of the middle half of the
  scores;
* :func:`bootstrap_ci`: median, IQM or mean over runs with a stratified
  percentile-bootstrap interval, returned as an :class:`Interval`;
* :func:`aggregate_curves`: learning curves of several seeds on one
  env-step grid, with the aggregate and a pointwise bootstrap band;
* :func:`probability_of_improvement`: P(X > Y), the chance that a run of
  one algorithm scores above a run of another, with its interval.

Randomness: every bootstrap is seeded (``seed``, an int) and reproducible.
The resampling draws come from :class:`numpy.random.SeedSequence` children of
the seed, one child per task column, so a column's draws do not depend on how
many other columns there are, and they are drawn in blocks of resamples
without changing them (each block continues its column's stream).
"""

from __future__ import annotations

import dataclasses
import math
import statistics as _pystats
from collections.abc import Callable, Sequence
from typing import NamedTuple, Union

import numpy as np

__all__ = ["wilson_interval", "iqm", "Interval", "bootstrap_ci", "AggregateCurve", "aggregate_curves",
           "probability_of_improvement", "STATISTICS"]

#: The statistics the bootstraps compute vectorised (a callable is also accepted by :func:`bootstrap_ci`).
STATISTICS = ("median", "iqm", "mean")

#: Largest number of resampled values held in memory at once (the draws are made in blocks of resamples).
_BLOCK_ELEMENTS = 1 << 22

Statistic = Union[str, Callable[[np.ndarray], float]]


# ----------------------------------------------------------------------------------------------------------------
# Argument checks
# ----------------------------------------------------------------------------------------------------------------

def _check_confidence(confidence) -> float:
    try:
        c = float(confidence)
    except (TypeError, ValueError):
        raise ValueError(f"confidence must be a number in (0, 1), got {confidence!r}") from None
    if not 0.0 < c < 1.0:
        raise ValueError(f"confidence must lie strictly between 0 and 1 (e.g. 0.95), got {confidence!r}")
    return c


def _z(confidence: float) -> float:
    """Two-sided standard-normal quantile: P(|Z| <= z) = confidence."""
    return _pystats.NormalDist().inv_cdf(0.5 + 0.5 * confidence)


def _check_int(value, name: str, minimum: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _finite_array(values, name: str) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers") from None
    if a.size == 0:
        raise ValueError(f"{name} is empty; at least one value is needed")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} holds NaN or infinite values; remove or replace them first")
    return a


def _scores_matrix(scores, name: str = "scores", min_runs: int = 2) -> tuple[np.ndarray, int]:
    """Scores as (n_runs, n_tasks) with the original ndim; at least ``min_runs`` runs."""
    a = _finite_array(scores, name)
    if a.ndim not in (1, 2):
        raise ValueError(f"{name} must have shape (n_runs,) or (n_runs, n_tasks), got shape {a.shape}")
    ndim = a.ndim
    if ndim == 1:
        a = a[:, None]
    if a.shape[0] < min_runs:
        raise ValueError(f"{name} has {a.shape[0]} run(s); a bootstrap interval needs at least {min_runs} runs")
    if a.shape[1] == 0:
        raise ValueError(f"{name} has no task columns (shape {a.shape})")
    return a, ndim


def _check_statistic(statistic, allow_callable: bool = True) -> tuple[str, Callable | None]:
    if isinstance(statistic, str):
        if statistic not in STATISTICS:
            raise ValueError(f"statistic must be one of {STATISTICS}" + (" or a callable" if allow_callable else "")
                             + f", got {statistic!r}")
        return statistic, None
    if allow_callable and callable(statistic):
        return getattr(statistic, "__name__", "statistic"), statistic
    raise ValueError(f"statistic must be one of {STATISTICS}" + (" or a callable" if allow_callable else "")
                     + f", got {statistic!r}")


def _seed_sequence(seed) -> np.random.SeedSequence:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed))


# ----------------------------------------------------------------------------------------------------------------
# Rates: the Wilson score interval
# ----------------------------------------------------------------------------------------------------------------

def wilson_interval(successes, trials, confidence: float = 0.95):
    r"""Wilson score interval of a binomial proportion (Wilson 1927).

    With :math:`\hat p = k/n` and :math:`z` the two-sided normal quantile of
    ``confidence``, the interval is

    .. math::

        \frac{k + z^2/2}{n + z^2} \pm \frac{z}{n + z^2}\sqrt{\frac{k(n-k)}{n} + \frac{z^2}{4}},

    the set of proportions :math:`p` that a score test at that level does not
    reject.  Unlike :math:`\hat p \pm z\sqrt{\hat p(1-\hat p)/n}` it stays in
    [0, 1] and does not collapse to a point at 0 or n successes: at ``k = 0``
    it is :math:`[0,\ z^2/(n+z^2)]`, at ``k = n`` it is
    :math:`[n/(n+z^2),\ 1]`.  It is what ``scipy.stats.binomtest(k,
    n).proportion_ci(method="wilson")`` gives, without SciPy.

    Parameters
    ----------
    successes : int or array_like of int
        Counts of successes ``k`` (e.g. episodes that hovered, gates passed,
        crashes), each in ``0 .. n``.  Broadcast against ``trials``.
    trials : int or array_like of int
        Numbers of trials ``n`` (episodes), each >= 1.
    confidence : float, optional
        Coverage of the interval, in (0, 1); 0.95 by default.

    Returns
    -------
    low, high : float or numpy.ndarray
        Bounds of the interval (proportions in [0, 1]); floats for scalar
        input, otherwise arrays of the broadcast shape of ``successes`` and
        ``trials``.

    Raises
    ------
    ValueError
        For counts that are not whole numbers, ``trials < 1``, successes
        outside ``0 .. trials``, NaN or inf, shapes that do not broadcast,
        or ``confidence`` outside (0, 1).

    See Also
    --------
    bootstrap_ci : intervals of aggregates over runs.

    Examples
    --------
    >>> low, high = wilson_interval(0, 10)
    >>> float(low), round(float(high), 4)
    (0.0, 0.2775)
    >>> low, high = wilson_interval([5, 9], 10)
    >>> low.round(3), high.round(3)
    (array([0.237, 0.596]), array([0.763, 0.982]))
    """
    c = _check_confidence(confidence)
    k = _finite_array(successes, "successes")
    n = _finite_array(trials, "trials")
    if np.any(k != np.round(k)) or np.any(n != np.round(n)):
        raise ValueError("successes and trials must be whole counts (integers)")
    try:
        k, n = np.broadcast_arrays(k, n)
    except ValueError:
        raise ValueError(f"successes (shape {np.shape(successes)}) and trials (shape {np.shape(trials)}) "
                         "do not broadcast together") from None
    if np.any(n < 1):
        raise ValueError(f"trials must be >= 1, got {n[n < 1].ravel()[0]:g}")
    if np.any((k < 0) | (k > n)):
        bad = np.flatnonzero(((k < 0) | (k > n)).ravel())[0]
        raise ValueError(f"successes must lie in 0 .. trials, got {k.ravel()[bad]:g} of {n.ravel()[bad]:g}")
    z = _z(c)
    z2 = z * z
    centre = (k + 0.5 * z2) / (n + z2)
    half = z / (n + z2) * np.sqrt(k * (n - k) / n + 0.25 * z2)
    # At k = 0 (k = n) the lower (upper) bound is exactly 0 (1); set it so rounding cannot leave -1e-17.
    low = np.where(k == 0, 0.0, np.clip(centre - half, 0.0, 1.0))
    high = np.where(k == n, 1.0, np.clip(centre + half, 0.0, 1.0))
    if low.ndim == 0:
        return float(low), float(high)
    return low, high


# ----------------------------------------------------------------------------------------------------------------
# Aggregates and their vectorised forms (each row of a 2-D array is one sample)
# ----------------------------------------------------------------------------------------------------------------

def _iqm_rows(x: np.ndarray) -> np.ndarray:
    """IQM of each row of ``x`` (shape (B, N)): mean of the sorted values ``lo .. N - lo - 1``."""
    n = x.shape[1]
    cut = int(0.25 * n)  # as scipy.stats.trim_mean: int(proportiontocut * nobs) values off each end
    return np.sort(x, axis=1)[:, cut:n - cut].mean(axis=1)


_ROW_STATISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "median": lambda x: np.median(x, axis=1),
    "iqm": _iqm_rows,
    "mean": lambda x: x.mean(axis=1),
}


def iqm(scores) -> float:
    """Interquartile mean: the mean of the middle 50 % of the scores.

    The definition of rliable (Agarwal et al. 2021): the scores are
    flattened (runs and tasks together), sorted, ``int(0.25 * N)`` values are
    cut off each end and the rest averaged; this is
    ``scipy.stats.trim_mean(scores, 0.25, axis=None)``.  It is robust to a
    few outlying runs like the median, yet uses half the runs rather than
    one or two.  With fewer than four scores nothing is cut (the mean).

    Parameters
    ----------
    scores : array_like
        Scores of any shape, e.g. (n_runs,) or (n_runs, n_tasks); finite.

    Returns
    -------
    float
        The interquartile mean, in the units of the scores.

    Raises
    ------
    ValueError
        For empty input, NaN or inf.

    Examples
    --------
    >>> iqm([1.0, 2.0, 3.0, 4.0, 100.0, -50.0, 2.5, 3.5])
    2.75
    """
    a = _finite_array(scores, "scores").ravel()
    return float(_iqm_rows(a[None, :])[0])


@dataclasses.dataclass(frozen=True)
class Interval:
    """An estimate with its confidence interval, e.g. the median success rate over seeds.

    ``str(interval)`` reads ``"0.93 [0.88, 0.97]"`` (two decimals);
    ``format(interval, ".3f")`` or an f-string with a format spec uses that
    spec for all three numbers.

    Parameters
    ----------
    estimate : float
        The statistic of the observed scores (units of the scores).
    low : float
        Lower bound of the interval.
    high : float
        Upper bound of the interval (>= ``low``).
    confidence : float
        Nominal coverage of the interval, in (0, 1).
    n_runs : int
        Number of runs behind the estimate (per task; for
        :func:`probability_of_improvement` those of both samples together).
    statistic : str
        Name of the statistic (``"median"``, ``"iqm"``, ``"mean"``,
        ``"P(X > Y)"`` or a callable's name).

    Attributes
    ----------
    estimate, low, high, confidence : float
    n_runs : int
    statistic : str

    Examples
    --------
    >>> print(Interval(0.93, 0.881, 0.97, 0.95, 10, "median"))
    0.93 [0.88, 0.97]
    >>> f"{Interval(0.93, 0.881, 0.97, 0.95, 10, 'median'):.3f}"
    '0.930 [0.881, 0.970]'
    """

    estimate: float
    low: float
    high: float
    confidence: float
    n_runs: int
    statistic: str

    def __post_init__(self):
        for name in ("estimate", "low", "high"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"Interval.{name} must be finite, got {getattr(self, name)!r}")
        if self.low > self.high:
            raise ValueError(f"Interval.low ({self.low}) must not exceed Interval.high ({self.high})")
        _check_confidence(self.confidence)

    def as_dict(self) -> dict:
        """The interval as plain Python values (floats, an int and a str), for JSON files and glue.

        Returns
        -------
        dict
            Keys ``estimate``, ``low``, ``high``, ``confidence`` (floats),
            ``n_runs`` (int) and ``statistic`` (str).
        """
        return {"estimate": float(self.estimate), "low": float(self.low), "high": float(self.high),
                "confidence": float(self.confidence), "n_runs": int(self.n_runs), "statistic": str(self.statistic)}

    def __format__(self, spec: str) -> str:
        spec = spec or ".2f"
        return f"{self.estimate:{spec}} [{self.low:{spec}}, {self.high:{spec}}]"

    def __str__(self) -> str:
        return format(self, ".2f")


# ----------------------------------------------------------------------------------------------------------------
# The stratified bootstrap
# ----------------------------------------------------------------------------------------------------------------

def _percentile_interval(values: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Percentile interval along axis 0 (linear interpolation between order statistics, as np.quantile)."""
    alpha = 1.0 - confidence
    low, high = np.quantile(values, [0.5 * alpha, 1.0 - 0.5 * alpha], axis=0)
    return low, high


def _resample_indices(rng: np.random.Generator, n: int, count: int) -> np.ndarray:
    """``count`` resamples of ``n`` run indices drawn with replacement: shape (count, n)."""
    return rng.integers(0, n, size=(count, n))


def _block_size(per_resample: int) -> int:
    return max(1, _BLOCK_ELEMENTS // max(1, per_resample))


def _bootstrap_distribution(a: np.ndarray, ndim: int, name: str, function: Callable | None, resamples: int,
                            seed) -> np.ndarray:
    """Statistic of each stratified resample of ``a`` (n_runs, n_tasks): shape (resamples,)."""
    n_runs, n_tasks = a.shape
    rngs = [np.random.default_rng(child) for child in _seed_sequence(seed).spawn(n_tasks)]
    out = np.empty(resamples)
    block = _block_size(n_runs * n_tasks)
    for start in range(0, resamples, block):
        count = min(block, resamples - start)
        # Column j of every resample takes runs of column j only (stratified by task).
        resampled = np.stack([a[_resample_indices(rng, n_runs, count), j] for j, rng in enumerate(rngs)], axis=-1)
        if function is None:
            out[start:start + count] = _ROW_STATISTICS[name](resampled.reshape(count, -1))
        else:
            for b in range(count):
                out[start + b] = _call_statistic(function, resampled[b] if ndim == 2 else resampled[b, :, 0])
    return out


def _call_statistic(function: Callable, sample: np.ndarray) -> float:
    value = function(sample)
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"statistic must return one real number, got {value!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"statistic returned a non-finite value ({value}) on a resample")
    return value


def bootstrap_ci(scores, statistic: Statistic = "median", confidence: float = 0.95, resamples: int = 10_000,
                 seed: int = 0) -> Interval:
    """Aggregate of scores over runs with a stratified percentile-bootstrap confidence interval.

    The stratified bootstrap of rliable (Agarwal et al. 2021): each of
    ``resamples`` resamples draws, independently in every task column,
    ``n_runs`` runs with replacement from that column's runs; the statistic
    is computed on the whole resampled (n_runs, n_tasks) matrix.  The
    interval runs between the ``(1 - confidence)/2`` and
    ``(1 + confidence)/2`` quantiles of the resampled statistics (the
    percentile interval; linear interpolation as :func:`numpy.quantile`).

    The built-in statistics act on all scores of the matrix together:
    ``"median"`` is the median of the flattened scores, ``"iqm"`` the
    interquartile mean (:func:`iqm`), ``"mean"`` the mean.  (rliable's
    ``aggregate_median`` is instead the median over tasks of per-task
    means; with one task and several seeds, as here, the median over seeds
    is the robust one.)  They are computed for all resamples at once; a
    callable is called once per resample.

    The percentile interval covers a little less often than nominal with few
    runs (about 90 % for the mean of 10 normal runs at 95 %): the bootstrap
    sees the spread of the sample, which underestimates that of the
    population.  Report the number of runs with it.

    Parameters
    ----------
    scores : array_like, shape (n_runs,) or (n_runs, n_tasks)
        One score per run (e.g. per training seed), or per run and task;
        finite, at least 2 runs.
    statistic : {"median", "iqm", "mean"} or callable, optional
        The aggregate; a callable takes an array of the shape of ``scores``
        and returns one number.
    confidence : float, optional
        Nominal coverage, in (0, 1).
    resamples : int, optional
        Number of bootstrap resamples (>= 1).
    seed : int, optional
        Seed of the resampling (non-negative); the same seed gives the same
        interval.

    Returns
    -------
    Interval
        The statistic of ``scores``, the interval bounds, ``confidence``,
        ``n_runs`` and the statistic's name.

    Raises
    ------
    ValueError
        For empty input, NaN or inf, a shape other than (n_runs,) or
        (n_runs, n_tasks), fewer than 2 runs, an unknown statistic,
        ``confidence`` outside (0, 1), ``resamples < 1`` or a bad seed.

    See Also
    --------
    wilson_interval : the interval of a rate (successes out of trials).
    aggregate_curves : pointwise intervals of learning curves.

    Examples
    --------
    >>> interval = bootstrap_ci([0.9, 0.95, 0.7, 1.0, 0.85], "median", resamples=2000)
    >>> interval.estimate, interval.low <= interval.estimate <= interval.high
    (0.9, True)
    """
    c = _check_confidence(confidence)
    a, ndim = _scores_matrix(scores)
    name, function = _check_statistic(statistic)
    resamples = _check_int(resamples, "resamples", 1)
    _seed_sequence(seed)
    original = a if ndim == 2 else a[:, 0]
    if function is None:
        estimate = float(_ROW_STATISTICS[name](a.reshape(1, -1))[0])
    else:
        estimate = _call_statistic(function, original)
    distribution = _bootstrap_distribution(a, ndim, name, function, resamples, seed)
    low, high = _percentile_interval(distribution, c)
    return Interval(estimate=estimate, low=float(low), high=float(high), confidence=c, n_runs=a.shape[0],
                    statistic=name)


# ----------------------------------------------------------------------------------------------------------------
# Learning curves over seeds
# ----------------------------------------------------------------------------------------------------------------

class AggregateCurve(NamedTuple):
    """Learning curves of several runs on one env-step grid, their aggregate and its pointwise band.

    Attributes
    ----------
    grid : numpy.ndarray, shape (G,)
        Env steps of the common grid, increasing.
    estimate : numpy.ndarray, shape (G,)
        The aggregate (median, IQM or mean over runs) at each grid point.
    low, high : numpy.ndarray, shape (G,)
        Pointwise bootstrap interval of the aggregate.
    runs : numpy.ndarray, shape (n_runs, G)
        Each run's curve on the grid (for the faint per-seed curves).
    confidence : float
        Nominal pointwise coverage of the band.
    statistic : str
        Name of the aggregate.
    """

    grid: np.ndarray
    estimate: np.ndarray
    low: np.ndarray
    high: np.ndarray
    runs: np.ndarray
    confidence: float
    statistic: str


def _check_curve(steps, values, index: int) -> tuple[np.ndarray, np.ndarray]:
    s = _finite_array(steps, f"steps_list[{index}]")
    v = _finite_array(values, f"values_list[{index}]")
    if s.ndim != 1 or v.shape != s.shape:
        raise ValueError(f"run {index}: steps and values must be 1-D of equal length, got shapes {s.shape} "
                         f"and {v.shape}")
    if np.any(np.diff(s) <= 0):
        raise ValueError(f"run {index}: steps must be strictly increasing")
    return s, v


def _on_grid(steps: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Zero-order hold: at each grid step, the value of the run's last evaluation at or before it."""
    return values[np.searchsorted(steps, grid, side="right") - 1]


def aggregate_curves(steps_list: Sequence, values_list: Sequence, grid=None, statistic: str = "median",
                     confidence: float = 0.95, resamples: int = 2000, seed: int = 0,
                     hold_final: bool = False) -> AggregateCurve:
    """Put the learning curves of several runs on one env-step grid and aggregate them over runs.

    Each run was evaluated at its own env steps.  On the grid, a run's value
    at step ``s`` is that of its last evaluation at or before ``s`` (the
    value is held until the next evaluation: what the policy of that moment
    scored).  Nothing is extrapolated: the grid must not start before any
    run's first evaluation nor, unless ``hold_final``, end after any run's
    last.  The default grid is the union of all runs' evaluation steps in
    that common range.  With ``hold_final=True`` a run that ended earlier
    (e.g. training stopped once it succeeded) keeps its final value to the
    end, and the default grid runs to the last step of the longest run.

    At every grid point the aggregate over runs gets a percentile-bootstrap
    interval (:func:`bootstrap_ci` with one task column).  All grid points
    share the same resampled sets of runs, and the band at each point is
    exactly ``bootstrap_ci`` of that point's values with the same seed.  The
    band is pointwise: it covers each point's aggregate, not the whole curve
    at once.

    Parameters
    ----------
    steps_list : sequence of array_like, each shape (K_r,)
        Env steps of each run's evaluations, strictly increasing (any unit
        of training time works the same: iterations, env steps).
    values_list : sequence of array_like, each shape (K_r,)
        Each run's evaluated values (e.g. success rate) at those steps.
    grid : array_like, shape (G,), optional
        Env steps to aggregate at, strictly increasing, inside the range
        covered by every run (see above).  By default the union of the
        runs' steps in that range.
    statistic : {"median", "iqm", "mean"}, optional
        The aggregate over runs at each grid point.
    confidence : float, optional
        Nominal pointwise coverage of the band, in (0, 1).
    resamples : int, optional
        Bootstrap resamples (>= 1); 2000 is plenty for a figure.
    seed : int, optional
        Seed of the resampling (non-negative).
    hold_final : bool, optional
        Hold each run's last value to the end of the grid.

    Returns
    -------
    AggregateCurve
        ``grid`` (G,), ``estimate``, ``low``, ``high`` (G,), the runs on the
        grid ``runs`` (n_runs, G), ``confidence`` and ``statistic``; it
        unpacks as a tuple in that order.

    Raises
    ------
    ValueError
        For fewer than 2 runs, unequal numbers of step and value arrays, a
        run whose steps and values differ in length or whose steps do not
        increase, empty runs, NaN or inf, a grid outside the common range
        or not increasing, an unknown statistic, ``confidence`` outside
        (0, 1), ``resamples < 1`` or a bad seed.

    Examples
    --------
    >>> curve = aggregate_curves([[0, 10, 20], [0, 5, 20], [0, 15, 25]],
    ...                          [[0, 1, 2], [0, 3, 4], [1, 1, 1]], resamples=500)
    >>> curve.grid
    array([ 0.,  5., 10., 15., 20.])
    >>> curve.estimate
    array([0., 1., 1., 1., 2.])
    """
    c = _check_confidence(confidence)
    name, _ = _check_statistic(statistic, allow_callable=False)
    resamples = _check_int(resamples, "resamples", 1)
    _seed_sequence(seed)
    if isinstance(steps_list, np.ndarray) and steps_list.ndim == 1 or isinstance(values_list, np.ndarray) \
            and values_list.ndim == 1:
        raise ValueError("steps_list and values_list are sequences of runs (one array per run), not one array")
    if len(steps_list) != len(values_list):
        raise ValueError(f"steps_list has {len(steps_list)} runs but values_list has {len(values_list)}")
    if len(steps_list) < 2:
        raise ValueError(f"aggregate_curves needs at least 2 runs for a bootstrap band, got {len(steps_list)}")
    curves = [_check_curve(s, v, i) for i, (s, v) in enumerate(zip(steps_list, values_list))]
    start = max(s[0] for s, _ in curves)
    end = max(s[-1] for s, _ in curves) if hold_final else min(s[-1] for s, _ in curves)
    if start > end:
        raise ValueError(f"the runs share no range of steps (latest first evaluation {start:g} after the earliest "
                         f"last one {end:g}); pass hold_final=True to hold final values")
    if grid is None:
        g = np.unique(np.concatenate([s for s, _ in curves]))
        g = g[(g >= start) & (g <= end)]
    else:
        g = _finite_array(grid, "grid")
        if g.ndim != 1 or np.any(np.diff(g) <= 0):
            raise ValueError(f"grid must be 1-D and strictly increasing, got shape {g.shape}")
        if g[0] < start or g[-1] > end:
            raise ValueError(f"grid [{g[0]:g}, {g[-1]:g}] reaches outside the steps every run covers, "
                             f"[{start:g}, {end:g}]; values are not extrapolated")
    runs = np.stack([_on_grid(s, v, g) for s, v in curves])
    estimate = _ROW_STATISTICS[name](runs.T)
    n_runs, n_points = runs.shape
    rng = np.random.default_rng(_seed_sequence(seed).spawn(1)[0])  # the child bootstrap_ci uses for one column
    distribution = np.empty((resamples, n_points))
    block = _block_size(n_runs * n_points)
    for first in range(0, resamples, block):
        count = min(block, resamples - first)
        idx = _resample_indices(rng, n_runs, count)  # (count, n_runs), the same for every grid point
        resampled = runs[idx]  # (count, n_runs, G)
        flat = np.moveaxis(resampled, 2, 1).reshape(count * n_points, n_runs)
        distribution[first:first + count] = _ROW_STATISTICS[name](flat).reshape(count, n_points)
    low, high = _percentile_interval(distribution, c)
    return AggregateCurve(grid=g, estimate=estimate, low=low, high=high, runs=runs, confidence=c, statistic=name)


# ----------------------------------------------------------------------------------------------------------------
# Probability of improvement
# ----------------------------------------------------------------------------------------------------------------

def _pairwise_wins(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``C[i, j]`` = 1 if x_i > y_j, 1/2 if equal, 0 otherwise: shape (n_x, n_y)."""
    return (x[:, None] > y[None, :]) + 0.5 * (x[:, None] == y[None, :])


def _counts(idx: np.ndarray, n: int) -> np.ndarray:
    """How often each of ``n`` runs appears in each resample: (count, n) from indices (count, n)."""
    count = idx.shape[0]
    return np.bincount((idx + n * np.arange(count)[:, None]).ravel(), minlength=count * n).reshape(count, n)


def probability_of_improvement(x, y, confidence: float = 0.95, resamples: int = 10_000, seed: int = 0) -> Interval:
    """P(X > Y): how likely a run of algorithm X scores above a run of algorithm Y, with a bootstrap interval.

    The Mann-Whitney statistic, as rliable defines the probability of
    improvement: over all pairs of a run of X and a run of Y on the same
    task, the fraction where X's score is higher, ties counting one half;
    with several tasks, the average over tasks.  0.5 means neither is
    better; 1 means every run of X beats every run of Y.  "X beats Y" is a
    fair statement when the interval's lower bound lies above 0.5.

    The interval is a stratified percentile bootstrap: in each resample the
    runs of X and those of Y are resampled with replacement, independently
    and within each task.  A resample's statistic is computed exactly from
    how often it drew each run (the pairwise win matrix weighted by the
    draw counts), for all resamples at once.

    Parameters
    ----------
    x : array_like, shape (n_x,) or (n_x, n_tasks)
        Scores of X's runs (higher is better; negate e.g. lap times first).
    y : array_like, shape (n_y,) or (n_y, n_tasks)
        Scores of Y's runs, on the same tasks (``n_y`` may differ from
        ``n_x``).
    confidence : float, optional
        Nominal coverage, in (0, 1).
    resamples : int, optional
        Bootstrap resamples (>= 1).
    seed : int, optional
        Seed of the resampling (non-negative).

    Returns
    -------
    Interval
        The estimate of P(X > Y) in [0, 1], its interval, ``n_runs`` =
        ``n_x + n_y`` and the statistic name ``"P(X > Y)"``.

    Raises
    ------
    ValueError
        For empty input, NaN or inf, bad shapes, different task counts,
        fewer than 2 runs in either sample, ``confidence`` outside (0, 1),
        ``resamples < 1`` or a bad seed.

    Examples
    --------
    >>> p = probability_of_improvement([3.0, 4.0, 5.0], [1.0, 2.0, 3.0], resamples=1000)
    >>> round(p.estimate, 4)
    0.9444
    """
    c = _check_confidence(confidence)
    a, ndim_x = _scores_matrix(x, "x")
    b, ndim_y = _scores_matrix(y, "y")
    if ndim_x != ndim_y or a.shape[1] != b.shape[1]:
        raise ValueError(f"x and y must hold the same tasks, got shapes {np.shape(x)} and {np.shape(y)}")
    resamples = _check_int(resamples, "resamples", 1)
    (n_x, n_tasks), n_y = a.shape, b.shape[0]
    wins = [_pairwise_wins(a[:, j], b[:, j]) for j in range(n_tasks)]
    estimate = float(np.mean([w.mean() for w in wins]))
    child_x, child_y = _seed_sequence(seed).spawn(2)
    rngs_x = [np.random.default_rng(s) for s in child_x.spawn(n_tasks)]
    rngs_y = [np.random.default_rng(s) for s in child_y.spawn(n_tasks)]
    distribution = np.zeros(resamples)
    block = _block_size(max(n_x * n_y, n_x + n_y))
    for first in range(0, resamples, block):
        count = min(block, resamples - first)
        for j in range(n_tasks):
            wx = _counts(_resample_indices(rngs_x[j], n_x, count), n_x)
            wy = _counts(_resample_indices(rngs_y[j], n_y, count), n_y)
            distribution[first:first + count] += np.einsum("bi,ij,bj->b", wx, wins[j], wy) / (n_x * n_y)
    distribution /= n_tasks
    low, high = _percentile_interval(distribution, c)
    return Interval(estimate=estimate, low=float(low), high=float(high), confidence=c, n_runs=n_x + n_y,
                    statistic="P(X > Y)")
