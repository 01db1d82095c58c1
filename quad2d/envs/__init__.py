"""Gymnasium environments of the planar quadcopter (imports ``gymnasium``; ``import quad2d`` does not).

Importing this module registers:

* ``quad2d/Hover-v0``: reach a target point and hold it (:mod:`quad2d.envs.hover`);
* ``quad2d/Race-v0``: race through the gates of a track (:mod:`quad2d.envs.race`).

Each id has a single env (``gymnasium.make``) and a native vector env
(``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``)
that steps all N vehicles at once on the batched physics
(:class:`quad2d.envs.core.QuadBatch`); the task-specific part (observation,
reward, termination) is a small task object (:class:`quad2d.envs.task.Task`).

Both ids (and their classes and vector envs) take, beside ``params``,
``action_mode``, ``domain_randomisation`` and ``gusts``, the real world's
imperfections, all off by default (:mod:`quad2d.envs.imperfections`):
``lag=`` (rotor time constant, s), ``delay=`` (transport delay, s), each a
number or a ``(low, high)`` range drawn per episode; ``sensor_noise=`` (a
:class:`quad2d.sensors.Sensors` or a scale on ``Sensors()``: the observation
is then that of a measured state); ``observation="estimate"`` (a Kalman
filter's estimate instead); and ``reality=`` (a
:class:`quad2d.reality.Vehicle` to fly), e.g.
``gymnasium.make("quad2d/Hover-v0", lag=(0.01, 0.05), sensor_noise=1.0)``.

Examples
--------
>>> import gymnasium as gym
>>> import quad2d.envs
>>> envs = gym.make_vec("quad2d/Hover-v0", num_envs=8, vectorization_mode="vector_entry_point")
>>> obs, infos = envs.reset(seed=0)
>>> obs.shape
(8, 7)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import gymnasium as gym

from .base import DOMAIN_RANDOMISATION, GUSTS, QuadEnv, QuadVectorEnv, env_attr
from .core import ACTION_MODES, RATE_MAX, QuadBatch
from .hover import HoverEnv, HoverTask, HoverVectorEnv
from .race import RaceEnv, RaceTask, RaceVectorEnv
from .task import Task
from . import hover as _hover, race as _race

__all__ = ["HoverEnv", "HoverVectorEnv", "HoverTask", "RaceEnv", "RaceVectorEnv", "RaceTask", "QuadEnv", "QuadVectorEnv", "QuadBatch",
           "Task",
           "ACTION_MODES", "RATE_MAX", "DOMAIN_RANDOMISATION", "GUSTS", "ENV_IDS", "make", "make_vec", "env_attr"]

if TYPE_CHECKING:  # mypy checks that the built-in tasks implement the task interface
    _TASKS: tuple[Task, ...] = (HoverTask(), RaceTask())

#: The registered environment ids.
ENV_IDS = ("quad2d/Hover-v0", "quad2d/Race-v0")

if "quad2d/Hover-v0" not in gym.registry:
    gym.register(
        id="quad2d/Hover-v0",
        entry_point="quad2d.envs.hover:HoverEnv",
        vector_entry_point="quad2d.envs.hover:HoverVectorEnv",
        max_episode_steps=_hover.EPISODE_STEPS,
    )

if "quad2d/Race-v0" not in gym.registry:
    gym.register(
        id="quad2d/Race-v0",
        entry_point="quad2d.envs.race:RaceEnv",
        vector_entry_point="quad2d.envs.race:RaceVectorEnv",
        max_episode_steps=_race.EPISODE_STEPS,
    )


def _check_id(env_id: str) -> None:
    if env_id not in ENV_IDS:
        raise ValueError(f"unknown environment id {env_id!r}; the quad2d environments are {list(ENV_IDS)}")


def make(env_id: str, **kwargs):
    """``gymnasium.make`` for a quad2d id, with a clear error for an unknown one.

    Parameters
    ----------
    env_id : str
        One of :data:`ENV_IDS`.
    **kwargs
        Environment options (e.g. ``action_mode="rate"``).

    Returns
    -------
    gymnasium.Env
    """
    _check_id(env_id)
    return gym.make(env_id, **kwargs)


def make_vec(env_id: str, num_envs: int, **kwargs):
    """The native vector env of a quad2d id (``vectorization_mode="vector_entry_point"``).

    Parameters
    ----------
    env_id : str
        One of :data:`ENV_IDS`.
    num_envs : int
        Number of sub-environments.
    **kwargs
        Environment options.

    Returns
    -------
    gymnasium.vector.VectorEnv
    """
    _check_id(env_id)
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
