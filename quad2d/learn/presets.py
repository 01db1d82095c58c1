"""Hyperparameters tuned per environment: what ``train`` uses when none are given.

The learners' own defaults (:class:`~quad2d.learn.es.ESConfig`,
:class:`~quad2d.learn.ppo.PPOConfig`, ...) are tuned on ``quad2d/Hover-v0``;
racing needs others.  :func:`config` returns the settings for a pair of
environment and learner, :func:`env_kwargs` the environment options the tuned
training uses.

Racing (``quad2d/Race-v0``, PPO): 300 iterations of 256 sub-environments x
64 steps (4.9 M steps, about two minutes on one core), step sizes annealed to
zero, on randomised vehicles (:data:`quad2d.envs.DOMAIN_RANDOMISATION`) with a
gust in every episode (:data:`quad2d.envs.GUSTS`).  With the hover settings
(128 x 32 steps) the racer settles, after a first lap or two, on passing one
gate and hovering; a larger batch gives every update laps from many starts
and vehicles.
"""

from __future__ import annotations

import copy
from dataclasses import replace

__all__ = ["config", "env_kwargs"]


def _race_ppo():
    from .ppo import PPOConfig

    return PPOConfig(iterations=300, envs=256, steps=64, anneal=True)


_PRESETS = {("quad2d/Race-v0", "ppo"): _race_ppo}

#: Environment options of the tuned training, per environment id and learner.
_ENV_KWARGS: dict = {("quad2d/Race-v0", "ppo"): {"domain_randomisation": True, "gusts": True}}


def env_kwargs(env_id: str, algo: str = "ppo") -> dict:
    """The environment options the tuned training of ``algo`` on ``env_id`` uses (a new dict).

    Parameters
    ----------
    env_id : str
        Environment id.
    algo : str
        Learner name (one of :data:`quad2d.learn.learners.ALGOS`).

    Returns
    -------
    dict
        Empty where nothing is tuned: the env's own defaults.

    Raises
    ------
    ValueError
        On a name that is not a registered learner (the message lists them).
    """
    from .learners import get

    get(algo)
    return copy.deepcopy(_ENV_KWARGS.get((env_id, algo), {}))


def config(env_id: str, algo: str, iterations: int | None = None):
    """The tuned configuration of ``algo`` on ``env_id`` (the learner's default if none is tuned).

    Parameters
    ----------
    env_id : str
        Environment id.
    algo : str
        Learner name, one of :data:`quad2d.learn.learners.ALGOS` (the registry
        :data:`~quad2d.learn.learners.LEARNERS` gives its config class).
    iterations : int, optional
        Overrides the number of training iterations.

    Returns
    -------
    dataclass
        The learner's config (an ``ESConfig``, ``PPOConfig``, ...).

    Raises
    ------
    ValueError
        On a name that is not a registered learner (the message lists them).
    """
    from .learners import get

    default = get(algo).config
    cfg = _PRESETS.get((env_id, algo), default)()
    return cfg if iterations is None else replace(cfg, iterations=iterations)
