"""The learners by name: one registry that the command line, the presets and :func:`~quad2d.learn.train.train` read.

Each entry maps a name (``"es"``, ``"ppo"``, ...) to a :class:`Learner`: its
training function, ``(env_id, seed, config, env_kwargs, progress, callback)
-> (policy, history)``, and its configuration class, whose defaults are tuned
on ``quad2d/Hover-v0`` (:mod:`quad2d.learn.presets` holds the others).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .._checks import show
from .bptt import BPTTConfig, train_bptt
from .es import ESConfig, train_es
from .ppo import PPOConfig, train_ppo
from .reinforce import ReinforceConfig, train_reinforce

__all__ = ["Learner", "LEARNERS", "ALGOS", "get"]


@dataclass(frozen=True)
class Learner:
    """A learner: its name, training function and configuration class.

    Attributes
    ----------
    name : str
        What the command line's ``--algo`` takes.
    train : callable
        ``train(env_id, seed, config, env_kwargs, progress, callback) -> (policy, history)``.
    config : type
        The configuration dataclass (its defaults: the settings tuned on ``quad2d/Hover-v0``).
    """

    name: str
    train: Callable
    config: type


#: Every learner, by name.
LEARNERS = {
    learner.name: learner
    for learner in (
        Learner("bptt", train_bptt, BPTTConfig),
        Learner("es", train_es, ESConfig),
        Learner("ppo", train_ppo, PPOConfig),
        Learner("reinforce", train_reinforce, ReinforceConfig),
    )
}

#: The learners' names, sorted.
ALGOS = tuple(sorted(LEARNERS))


def get(algo) -> Learner:
    """The learner called ``algo``, or a ValueError naming the known ones.

    Parameters
    ----------
    algo : str
        One of :data:`ALGOS`.

    Returns
    -------
    Learner
    """
    if not isinstance(algo, str) or algo not in LEARNERS:
        raise ValueError(f"unknown algorithm {show(algo)}; choose one of {list(ALGOS)}")
    return LEARNERS[algo]
