"""One entry point for every learner: :func:`train` (what the command line calls)."""

from __future__ import annotations

import os
import time

from .._checks import check_seed, whole_number
from .learners import ALGOS, get
from .policy import check_output_path
from .presets import config
from .presets import env_kwargs as presets_env_kwargs

__all__ = ["train", "learner", "ALGOS", "TRAIN_SEED_PURPOSE"]

#: What a training seed is for, in messages.
TRAIN_SEED_PURPOSE = "it seeds the training: initial parameters, noise and start states"


def learner(algo: str):
    """The training function of a learner, ``(env_id, seed, config, env_kwargs, progress, callback) -> (policy, history)``.

    Parameters
    ----------
    algo : str
        One of :data:`ALGOS` (:data:`quad2d.learn.learners.LEARNERS`).

    Returns
    -------
    callable
        :func:`~quad2d.learn.es.train_es`, :func:`~quad2d.learn.ppo.train_ppo`,
        :func:`~quad2d.learn.bptt.train_bptt` or :func:`~quad2d.learn.reinforce.train_reinforce`.
    """
    return get(algo).train


def train(env_id: str, algo: str, seed: int, out, iterations=None, env_kwargs=None, progress=None) -> dict:
    """Train with ``algo`` and save the policy to ``out``; return a JSON-ready summary.

    Every argument is checked before training, ``out`` included (a file is
    created and removed beside it), so that a run is never lost to a place
    it cannot be written; a run whose parameters turn non-finite stops with
    a ValueError at that iteration and writes nothing.

    Parameters
    ----------
    env_id : str
        Environment id (one of ``quad2d.envs.ENV_IDS``).
    algo : str
        One of :data:`ALGOS`.
    seed : int
        Seeds everything random in training (a whole number >= 0).
    out : str or os.PathLike
        Policy file to write (.npz, atomically).
    iterations : int, optional
        Training iterations (default: the tuned settings, :func:`quad2d.learn.presets.config`).
    env_kwargs : dict, optional
        Environment options (default: the tuned ones, :func:`quad2d.learn.presets.env_kwargs`).
    progress : file-like, optional
        Where to draw the progress bar.

    Returns
    -------
    dict
        ``algo``, ``env``, ``seed``, ``out``, ``iterations``, ``env_steps``,
        ``seconds`` and ``final_mean_return``.

    Raises
    ------
    ValueError
        On an unknown algorithm or environment, a bad seed or iteration
        count, an output that cannot be written (checked before training),
        or a training that diverged.
    """
    from ..envs import ENV_IDS

    fn = learner(algo)
    if env_id not in ENV_IDS:
        raise ValueError(f"unknown environment id {env_id!r}; the quad2d environments are {list(ENV_IDS)}")
    seed = check_seed(seed, purpose=TRAIN_SEED_PURPOSE)
    if iterations is not None:
        iterations = whole_number(iterations, "iterations")
    out = check_output_path(out, "out")
    if env_kwargs is None:
        env_kwargs = presets_env_kwargs(env_id, algo)
    elif not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a dict of environment options, got {type(env_kwargs).__name__}")
    t0 = time.perf_counter()
    policy, history = fn(env_id, seed, config(env_id, algo, iterations), env_kwargs, progress)
    seconds = time.perf_counter() - t0
    policy.save(out)
    last = history[-1]
    return {"algo": algo, "env": env_id, "seed": seed, "out": os.fspath(out), "iterations": len(history),
            "env_steps": int(last["env_steps"]), "seconds": round(seconds, 3),
            "final_mean_return": float(last["mean_return"])}
