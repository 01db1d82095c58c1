"""One learner over many seeds at an equal env-step budget: the runs, their curves and their statistics.

A learning result is a distribution over training seeds (Henderson et al.
2018; Agarwal et al. 2021), so a comparison of learners trains each of them
from several seeds, gives every run the same budget of env steps, and reports
aggregates with intervals.  This module does the bookkeeping:

* :func:`run_seeds` trains ``algo`` from each seed until its next iteration
  would take it past ``budget_env_steps`` (the env steps its episodes
  actually took, as the learners count them), records a success curve
  against those exact env steps, keeps the last policy within the budget,
  optionally trains a few iterations ``after`` it (does its success last?),
  and tests the final policy on ``final_episodes`` held-out starts; the runs
  go to separate processes and give bit for bit the same results in any
  number of them;
* :func:`steps_to_level`: the env steps each seed needed to reach a success
  level, "never within the budget" kept as infinity, with a bootstrap
  interval of the median that handles it (:func:`censored_median_ci`);
* :func:`final_success`: per-seed success rates of the final policies with
  their Wilson intervals, and the median and IQM over seeds with stratified
  bootstrap intervals (:mod:`quad2d.learn.stats`);
* :func:`success_band`: the curves of all seeds on one env-step grid with
  the median and its pointwise band (:func:`~quad2d.learn.stats.aggregate_curves`);
* :func:`collapses`: which seeds' success fell by more than ``drop`` between
  consecutive evaluations.

Budgets are env steps and iterations; seconds are only measured.
"""

from __future__ import annotations

import copy
import math
import multiprocessing
import os
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_fraction, check_seed, whole_number
from .curves import CURVE_SEED
from .evaluate import TRAIN_SEED_BASE
from .learners import get
from .stats import Interval, aggregate_curves, bootstrap_ci, wilson_interval

__all__ = ["SeedTask", "SeedRun", "Experiment", "run_seeds", "steps_to_level", "censored_median_ci",
           "CensoredInterval", "final_success", "success_band", "collapses"]


@dataclass(frozen=True)
class SeedTask:
    """One run of an experiment: a learner from one seed, its budget and what to measure on the way.

    Attributes
    ----------
    env_id : str
        Environment id (``quad2d/Hover-v0``: the curves measure hover success).
    algo : str
        Learner name (one of :data:`quad2d.learn.learners.ALGOS`).
    seed : int
        Training seed.
    config : dataclass
        The learner's settings; its ``iterations`` is the most the run may take.
    budget_env_steps : int
        Largest number of env steps the final policy may have used.
    curve_every : int
        Evaluate the success every this many iterations (and always the final policy).
    curve_episodes : int
        Held-out starts per curve evaluation (seeds from ``curve_seed``).
    curve_seed : int
        First seed of the curve's starts.
    after : int
        Iterations trained (and each evaluated) past the final policy.
    final_episodes : int
        Test starts of the final policy (seeds from 0); 0 for no test.
    env_kwargs : dict
        Environment options of training and evaluation.
    """

    env_id: str
    algo: str
    seed: int
    config: object
    budget_env_steps: int
    curve_every: int = 1
    curve_episodes: int = 200
    curve_seed: int = CURVE_SEED
    after: int = 0
    final_episodes: int = 1000
    env_kwargs: dict = field(default_factory=dict)


@dataclass
class SeedRun:
    """What one seed's run gave.

    Attributes
    ----------
    seed : int
    history : list of dict
        The learner's records, one per iteration trained (the ``after``
        iterations included); ``env_steps`` cumulative.
    curve : list of dict
        Evaluations within the budget: the learner's record of that iteration
        with ``success_rate``, ``crash_rate`` and ``final_error_p50`` (m) on
        ``curve_episodes`` held-out starts; the last is the final policy's.
    later : list of dict
        The same for the ``after`` iterations past the final policy.
    policy : Policy
        The final policy: the last one whose env steps fit in the budget.
    iterations : int
        Iterations of the final policy.
    env_steps : int
        Env steps the final policy used (at most the budget).
    test : dict or None
        :func:`~quad2d.learn.evaluate.evaluate` of the final policy on
        ``final_episodes`` test starts (seeds from 0).
    """

    seed: int
    history: list
    curve: list
    later: list
    policy: object
    iterations: int
    env_steps: int
    test: dict | None


class _BudgetCallback:
    """Evaluate every ``every`` iterations, keep the last policy within the budget, stop ``after`` past it."""

    def __init__(self, task: SeedTask):
        self.task = task
        self.curve: list[dict] = []
        self.later: list[dict] = []
        self.final: tuple | None = None  # (policy, record) of the last iteration within the budget
        self._over = 0

    def measure(self, policy) -> dict:
        from .evaluate import evaluate

        t = self.task
        res = evaluate(policy, t.env_id, t.curve_episodes, t.curve_seed, t.env_kwargs)
        return {k: res[k] for k in ("success_rate", "crash_rate", "final_error_p50")}

    def __call__(self, policy, record) -> bool:
        if record["env_steps"] <= self.task.budget_env_steps and not self._over:
            self.final = (policy, dict(record))
            if record["iteration"] % self.task.curve_every == 0:
                self.curve.append({**record, **self.measure(policy)})
            return False
        if not self._over:
            self._finish_curve()
        self._over += 1
        if self._over > self.task.after:
            return True
        self.later.append({**record, **self.measure(policy)})
        return self._over >= self.task.after

    def _finish_curve(self) -> None:
        """The final policy's evaluation, if its iteration was not on the curve's grid."""
        if self.final is not None and (not self.curve or self.curve[-1]["iteration"] != self.final[1]["iteration"]):
            self.curve.append({**self.final[1], **self.measure(self.final[0])})


def _train_seed(task: SeedTask) -> SeedRun:
    """Train and measure one :class:`SeedTask` (runs in a worker process or here)."""
    from .evaluate import evaluate

    callback = _BudgetCallback(task)
    _, history = get(task.algo).train(task.env_id, task.seed, task.config, task.env_kwargs, None, callback)
    if not callback._over:  # the iterations ran out within the budget
        callback._finish_curve()
    if callback.final is None:
        raise ValueError(f"{task.algo} seed {task.seed}: its first iteration took {history[0]['env_steps']} env "
                         f"steps, more than the budget of {task.budget_env_steps}")
    policy, record = callback.final
    test = (evaluate(policy, task.env_id, task.final_episodes, 0, task.env_kwargs)
            if task.final_episodes else None)
    return SeedRun(task.seed, history, callback.curve, callback.later, policy, record["iteration"],
                   record["env_steps"], test)


@dataclass
class Experiment:
    """One learner over several seeds at one budget: the tasks and their runs, in seed order.

    Attributes
    ----------
    algo : str
    budget_env_steps : int
    tasks : list of SeedTask
    runs : list of SeedRun
    """

    algo: str
    budget_env_steps: int
    tasks: list
    runs: list

    @property
    def seeds(self) -> list:
        """The training seeds, in order."""
        return [r.seed for r in self.runs]


def _processes(processes, n: int) -> int:
    if processes is None:
        processes = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return min(whole_number(processes, "processes"), n)


def run_seeds(algo: str, seeds, config=None, budget_env_steps: int = 640_000, curve_every: int = 1,
              curve_episodes: int = 200, after: int = 0, final_episodes: int = 1000,
              env_id: str = "quad2d/Hover-v0", env_kwargs=None, processes: int | None = None) -> Experiment:
    """Train ``algo`` from each seed at an equal env-step budget, in processes of their own.

    Each run trains until the iteration that would take its env steps past
    ``budget_env_steps`` (or until ``config.iterations`` run out); its final
    policy is the last one within the budget.  The env steps are the
    learner's own count: the steps its episodes actually took (an episode
    that crashed stops counting at the crash).  Every run is seeded and
    independent, so the result is the same, bit for bit, whatever
    ``processes`` is.

    Parameters
    ----------
    algo : str
        Learner name (``"es"``, ``"reinforce"``, ``"ppo"``, ``"bptt"``).
    seeds : sequence of int
        Training seeds (distinct, non-negative).
    config : dataclass, optional
        The learner's settings (default: its configuration class's defaults);
        its ``iterations`` is an upper bound (an annealed step size runs over
        it).
    budget_env_steps : int
        Env steps each final policy may have used, >= 1.
    curve_every : int
        Evaluate the success every this many iterations (the final policy is
        always evaluated).
    curve_episodes : int
        Held-out starts per curve evaluation (seeds from
        :data:`~quad2d.learn.curves.CURVE_SEED`).
    after : int
        Iterations trained past the final policy, each evaluated (0: none).
    final_episodes : int
        Test starts of each final policy (seeds from 0); 0 for no test.
    env_id : str
        Environment id; the curves measure hover success, so ``quad2d/Hover-v0``.
    env_kwargs : dict, optional
        Environment options.
    processes : int, optional
        Runs at once (default: the cores this process may use, at most the
        number of seeds); 1 trains them here, one after the other.

    Returns
    -------
    Experiment
        Its ``runs`` are :class:`SeedRun` in the order of ``seeds``.

    Raises
    ------
    ValueError
        On an unknown learner, bad seeds or counts, an env other than
        ``quad2d/Hover-v0``, or a first iteration that alone exceeds the budget.
    """
    learner = get(algo)
    if env_id != "quad2d/Hover-v0":
        raise ValueError(f"run_seeds measures hover success: it takes quad2d/Hover-v0, got {env_id!r}")
    seeds = [check_seed(s, "seeds[k]", purpose="it seeds a training run") for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must be a non-empty sequence of distinct seeds, got {seeds}")
    cfg = learner.config() if config is None else config
    if not isinstance(cfg, learner.config):
        raise ValueError(f"config must be a {learner.config.__name__} for {algo}, got {type(cfg).__name__}")
    budget = whole_number(budget_env_steps, "budget_env_steps")
    curve_every = whole_number(curve_every, "curve_every")
    curve_episodes = whole_number(curve_episodes, "curve_episodes")
    if CURVE_SEED + curve_episodes > TRAIN_SEED_BASE:
        raise ValueError(f"curve_episodes must be at most {TRAIN_SEED_BASE - CURVE_SEED}, got {curve_episodes}")
    after = whole_number(after, "after", low=0)
    final_episodes = whole_number(final_episodes, "final_episodes", low=0)
    if final_episodes > CURVE_SEED:
        raise ValueError(f"final_episodes must be at most {CURVE_SEED} (the test starts lie below the curve's), "
                         f"got {final_episodes}")
    kwargs = dict(env_kwargs or {})
    tasks = [SeedTask(env_id=env_id, algo=algo, seed=s, config=copy.copy(cfg), budget_env_steps=budget,
                      curve_every=curve_every, curve_episodes=curve_episodes, curve_seed=CURVE_SEED, after=after,
                      final_episodes=final_episodes, env_kwargs=kwargs) for s in seeds]
    n = _processes(processes, len(tasks))
    if n == 1:
        runs = [_train_seed(t) for t in tasks]
    else:  # "spawn": fresh interpreters that import quad2d, safe from a notebook kernel's threads
        with multiprocessing.get_context("spawn").Pool(n) as pool:
            runs = pool.map(_train_seed, tasks, chunksize=1)
    return Experiment(algo, budget, tasks, runs)


# ----------------------------------------------------------------------------------------------------------------
# Statistics over the seeds
# ----------------------------------------------------------------------------------------------------------------

def steps_to_level(experiment: Experiment, level: float = 0.95) -> np.ndarray:
    """Env steps at which each seed's curve first reached ``level`` success; inf if never within the budget.

    Parameters
    ----------
    experiment : Experiment
    level : float
        Success rate in [0, 1].

    Returns
    -------
    ndarray, shape (n_seeds,)
        Env steps (float; ``inf`` where the run never reached ``level`` at
        an evaluation within the budget).
    """
    level = check_fraction(level, "level")
    return np.array([next((float(p["env_steps"]) for p in r.curve if p["success_rate"] >= level), math.inf)
                     for r in experiment.runs])


class CensoredInterval(dict):
    """The median of values some of which are "never" (inf), with a bootstrap interval that may reach never.

    A dict with ``estimate``, ``low``, ``high`` (floats, ``inf`` for never),
    ``reached`` (how many values are finite), ``n_runs`` and ``confidence``.
    """


def censored_median_ci(values, confidence: float = 0.95, resamples: int = 10_000, seed: int = 0) -> CensoredInterval:
    """Median over runs of values where ``inf`` means "did not happen within the budget", with its interval.

    The median is the lower median, the ``ceil(n/2)``-th smallest value (an
    order statistic, so a median of "never" is never, not an average with
    it); the interval is the percentile bootstrap of it over ``resamples``
    resamples of the runs with replacement, read off without interpolation
    (``numpy.quantile(..., method="inverted_cdf")``).  A bound of ``inf``
    says that "never within the budget" cannot be ruled out at that level.

    Parameters
    ----------
    values : array_like, shape (n_runs,)
        Finite non-negative values or ``inf``; at least 2 runs.
    confidence : float
        Nominal coverage, in (0, 1).
    resamples : int
        Bootstrap resamples (>= 1).
    seed : int
        Seed of the resampling.

    Returns
    -------
    CensoredInterval

    Examples
    --------
    >>> ci = censored_median_ci([1.0, 2.0, 3.0, float("inf")])
    >>> ci["estimate"], ci["reached"]
    (2.0, 3)
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < 2 or np.isnan(x).any() or (x < 0).any() or np.isneginf(x).any():
        raise ValueError(f"values must be a 1-D array of at least 2 non-negative numbers or inf, got {values!r}")
    c = float(confidence)
    if not 0.0 < c < 1.0:
        raise ValueError(f"confidence must lie strictly between 0 and 1, got {confidence!r}")
    resamples = whole_number(resamples, "resamples")
    n = x.size
    k = (n - 1) // 2  # the lower median's index among the sorted values
    rng = np.random.default_rng(check_seed(seed, purpose="the bootstrap"))
    sample = np.sort(x[rng.integers(0, n, size=(resamples, n))], axis=1)[:, k]
    low, high = np.quantile(sample, [(1 - c) / 2, (1 + c) / 2], method="inverted_cdf")
    return CensoredInterval(estimate=float(np.sort(x)[k]), low=float(low), high=float(high),
                            reached=int(np.isfinite(x).sum()), n_runs=int(n), confidence=c)


def final_success(experiment: Experiment, confidence: float = 0.95, resamples: int = 10_000,
                  seed: int = 0) -> dict:
    """Success of the final policies on their test starts: per seed with Wilson intervals, over seeds with bootstrap ones.

    Parameters
    ----------
    experiment : Experiment
        With ``final_episodes`` > 0.
    confidence : float
    resamples : int
    seed : int
        Seed of the bootstraps.

    Returns
    -------
    dict
        ``rates`` (n_seeds,) success rates; ``wilson`` list of (low, high)
        per seed; ``pooled`` (low, high), the Wilson interval of all test
        episodes together (it ignores the spread between seeds);
        ``median`` and ``iqm``: :class:`~quad2d.learn.stats.Interval` over
        seeds (stratified percentile bootstrap).
    """
    tests = [r.test for r in experiment.runs]
    if any(t is None for t in tests):
        raise ValueError("the experiment has no final tests: run it with final_episodes > 0")
    rates = np.array([t["success_rate"] for t in tests])
    episodes = np.array([t["episodes"] for t in tests])
    wins = np.rint(rates * episodes).astype(int)
    wilson = [tuple(float(v) for v in wilson_interval(int(k), int(m), confidence)) for k, m in zip(wins, episodes)]
    pooled = tuple(float(v) for v in wilson_interval(int(wins.sum()), int(episodes.sum()), confidence))
    med: Interval = bootstrap_ci(rates, "median", confidence, resamples, seed)
    mid: Interval = bootstrap_ci(rates, "iqm", confidence, resamples, seed)
    return {"rates": rates, "wilson": wilson, "pooled": pooled, "median": med, "iqm": mid}


def success_band(experiment: Experiment, grid=None, statistic: str = "median", confidence: float = 0.95,
                 resamples: int = 2000, seed: int = 0):
    """The seeds' success curves on one env-step grid, their aggregate and its pointwise bootstrap band.

    Each run is held at its final policy's success to the end of the grid
    (its last evaluation within the budget); the grid starts at the latest
    first evaluation of the runs.

    Parameters
    ----------
    experiment : Experiment
    grid : array_like, optional
        Env steps (default: the union of the runs' evaluation steps).
    statistic : {"median", "iqm", "mean"}
    confidence : float
    resamples : int
    seed : int

    Returns
    -------
    quad2d.learn.stats.AggregateCurve
    """
    steps = [[p["env_steps"] for p in r.curve] for r in experiment.runs]
    values = [[p["success_rate"] for p in r.curve] for r in experiment.runs]
    return aggregate_curves(steps, values, grid, statistic, confidence, resamples, seed, hold_final=True)


def collapses(experiment: Experiment, drop: float = 0.5) -> dict:
    """Falls of success between consecutive evaluations, per seed.

    Parameters
    ----------
    experiment : Experiment
    drop : float
        A collapse is a fall of more than this (a fraction of the starts, in
        [0, 1]) from one evaluation to the next within the budget.

    Returns
    -------
    dict
        ``count`` (n_seeds,) collapses per seed; ``fraction``, the fraction
        of seeds with at least one; ``largest`` (n_seeds,), each seed's
        largest fall (0 if it never fell).
    """
    drop = check_fraction(drop, "drop")
    counts, largest = [], []
    for r in experiment.runs:
        s = np.array([p["success_rate"] for p in r.curve])
        falls = s[:-1] - s[1:] if s.size > 1 else np.zeros(0)
        counts.append(int(np.sum(falls > drop)))
        largest.append(float(max(falls.max(initial=0.0), 0.0)))
    counts_a = np.array(counts)
    return {"count": counts_a, "fraction": float(np.mean(counts_a > 0)), "largest": np.array(largest)}
