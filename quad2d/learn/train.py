"""One entry point for every learner: :func:`train` (what the command line calls)."""

from __future__ import annotations

import os
import time

from .presets import config
from .presets import env_kwargs as presets_env_kwargs

__all__ = ["train", "learner", "ALGOS"]


def learner(algo: str):
    """The training function of a learner, ``(env_id, seed, config, env_kwargs, progress, callback) -> (policy, history)``.

    Parameters
    ----------
    algo : str
        One of :data:`ALGOS`.

    Returns
    -------
    callable
        :func:`~quad2d.learn.es.train_es`, :func:`~quad2d.learn.ppo.train_ppo`,
        :func:`~quad2d.learn.bptt.train_bptt` or :func:`~quad2d.learn.reinforce.train_reinforce`.
    """
    if algo == "es":
        from .es import train_es as fn
    elif algo == "ppo":
        from .ppo import train_ppo as fn
    elif algo == "bptt":
        from .bptt import train_bptt as fn
    elif algo == "reinforce":
        from .reinforce import train_reinforce as fn
    else:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {sorted(ALGOS)}")
    return fn


#: The learners' names.
ALGOS = ("bptt", "es", "ppo", "reinforce")


def train(env_id: str, algo: str, seed: int, out, iterations=None, env_kwargs=None, progress=None) -> dict:
    """Train with ``algo`` and save the policy to ``out``; return a JSON-ready summary.

    Parameters
    ----------
    env_id : str
        Environment id (one of ``quad2d.envs.ENV_IDS``).
    algo : str
        One of :data:`ALGOS`.
    seed : int
        Seeds everything random in training.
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
        On an unknown algorithm or environment, a bad iteration count, or an
        output folder that does not exist (checked before training).
    """
    from ..envs import ENV_IDS

    if algo not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {sorted(ALGOS)}")
    if env_id not in ENV_IDS:
        raise ValueError(f"unknown environment id {env_id!r}; the quad2d environments are {list(ENV_IDS)}")
    if iterations is not None and (isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1):
        raise ValueError(f"iterations must be a whole number >= 1, got {iterations!r}")
    folder = os.path.dirname(os.path.abspath(os.fspath(out)))
    if not os.path.isdir(folder):
        raise ValueError(f"the folder of --out ({folder!r}) does not exist")
    if env_kwargs is None:
        env_kwargs = presets_env_kwargs(env_id, algo)
    t0 = time.perf_counter()
    policy, history = learner(algo)(env_id, int(seed), config(env_id, algo, iterations), env_kwargs, progress)
    seconds = time.perf_counter() - t0
    policy.save(out)
    last = history[-1]
    return {"algo": algo, "env": env_id, "seed": int(seed), "out": os.fspath(out), "iterations": len(history),
            "env_steps": int(last["env_steps"]), "seconds": round(seconds, 3),
            "final_mean_return": float(last["mean_return"])}
