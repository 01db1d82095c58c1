"""One entry point for every learner: :func:`train` (what the command line calls)."""

from __future__ import annotations

import os
import time

from .presets import config

__all__ = ["train", "ALGOS"]


def _es(env_id, seed, iterations, env_kwargs, progress):
    from .es import train_es

    return train_es(env_id, seed, config(env_id, "es", iterations), env_kwargs, progress)


def _ppo(env_id, seed, iterations, env_kwargs, progress):
    from .ppo import train_ppo

    return train_ppo(env_id, seed, config(env_id, "ppo", iterations), env_kwargs, progress)


def _bptt(env_id, seed, iterations, env_kwargs, progress):
    from .bptt import train_bptt

    return train_bptt(env_id, seed, config(env_id, "bptt", iterations), env_kwargs, progress)


def _reinforce(env_id, seed, iterations, env_kwargs, progress):
    from .reinforce import train_reinforce

    return train_reinforce(env_id, seed, config(env_id, "reinforce", iterations), env_kwargs, progress)


#: The learners by name.
ALGOS = {"es": _es, "ppo": _ppo, "bptt": _bptt, "reinforce": _reinforce}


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
        Training iterations (default: the algorithm's).
    env_kwargs : dict, optional
        Environment options.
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
    t0 = time.perf_counter()
    policy, history = ALGOS[algo](env_id, int(seed), iterations, env_kwargs, progress)
    seconds = time.perf_counter() - t0
    policy.save(out)
    last = history[-1]
    return {"algo": algo, "env": env_id, "seed": int(seed), "out": os.fspath(out), "iterations": len(history),
            "env_steps": int(last["env_steps"]), "seconds": round(seconds, 3),
            "final_mean_return": float(last["mean_return"])}
