"""Independent training runs side by side, one process each.

Each learner runs on one core (:mod:`quad2d.learn._threads`), so several
seeds of a learner, or one learner on several rewards, train in about the
time of one on a machine with that many cores.  A run is seeded and depends
on nothing else, so its result is the same whether it trained alone, in this
process, or beside others: :func:`train_many` with ``processes=1`` trains
the runs one after the other here and gives bit for bit the same policies.
"""

from __future__ import annotations

import multiprocessing
import os
from dataclasses import dataclass, field

from .._checks import check_seed, whole_number
from .learners import get

__all__ = ["Run", "train_run", "train_many"]


@dataclass(frozen=True)
class Run:
    """One training run: a learner, its seed and settings, and what to record on the way.

    Attributes
    ----------
    env_id : str
        Environment id.
    algo : str
        Learner name (one of :data:`quad2d.learn.train.ALGOS`).
    seed : int
        Seeds everything random in the run.
    config : dataclass, optional
        The learner's settings (default :func:`quad2d.learn.presets.config`).
    env_kwargs : dict
        Environment options of the training.
    curve : dict, optional
        Options of a :class:`~quad2d.learn.curves.LapCurve` (racing) to record
        while training, or None for no curve.
    """

    env_id: str
    algo: str
    seed: int
    config: object = None
    env_kwargs: dict = field(default_factory=dict)
    curve: dict | None = None


def train_run(run: Run) -> tuple:
    """Train one run.

    Parameters
    ----------
    run : Run

    Returns
    -------
    policy : Policy
    history : list of dict
        The learner's records, one per iteration.
    curve : list of dict
        The :class:`~quad2d.learn.curves.LapCurve` points (empty without a curve).
    """
    from .curves import LapCurve
    from .presets import config
    from .train import learner

    train = learner(run.algo)
    cfg = config(run.env_id, run.algo) if run.config is None else run.config
    callback = None if run.curve is None else LapCurve(env_kwargs=run.env_kwargs, **run.curve)
    policy, history = train(run.env_id, run.seed, cfg, run.env_kwargs, None, callback)
    return policy, history, [] if callback is None else callback.points


def train_many(runs, processes: int | None = None) -> list:
    """Train independent runs, up to ``processes`` at once (each in a process of its own).

    Parameters
    ----------
    runs : sequence of Run
    processes : int, optional
        Runs at once (default: the number of cores this process may use, at
        most the number of runs); 1 trains them here, one after the other.

    Returns
    -------
    list of tuple
        :func:`train_run`'s ``(policy, history, curve)`` for each run, in order.
    """
    runs = list(runs)
    if not runs or not all(isinstance(r, Run) for r in runs):
        raise ValueError("runs must be a non-empty sequence of quad2d.learn.parallel.Run")
    if processes is None:
        processes = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    processes = min(whole_number(processes, "processes"), len(runs))
    for r in runs:  # a bad run is refused here, before any process starts
        get(r.algo)
        check_seed(r.seed, "Run.seed", purpose="it seeds the training")
    if processes == 1:
        return [train_run(r) for r in runs]
    # "spawn": fresh interpreters that import quad2d, safe from a notebook kernel's threads.
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        return pool.map(train_run, runs, chunksize=1)
