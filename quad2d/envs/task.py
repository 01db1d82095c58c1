"""The task interface: what an environment asks of the part that differs between environments.

An environment (:class:`quad2d.envs.base.QuadEnv`, :class:`~quad2d.envs.base.QuadVectorEnv`)
is the batched physics (:class:`quad2d.envs.core.QuadBatch`) plus a *task*.  Per step the
environment calls, in this order::

    batch.advance(action)          # the physics
    task.advance(batch, action)    # the task takes in the step (the only call that may change its memory)
    task.observe(batch)            # then only reads
    task.reward(batch, action)
    task.terminated(batch)
    task.info(batch)               # when an episode ends, and at reset
    task.restart(batch, index)     # for the sub-environments whose episode starts again

and at ``reset``, ``task.sample_starts(rngs)`` with the generators of the sub-environments that
start again (each draws the same numbers in a single env and in a vector env), then ``restart``.
:class:`quad2d.envs.hover.HoverTask` and :class:`quad2d.envs.race.RaceTask` implement it.

With noisy sensors (``sensor_noise=``, ``reality=`` with sensors: :mod:`quad2d.envs.imperfections`)
the environment calls, instead of ``observe(batch)``, the optional method
``task.observe_state(batch, x)``: the observation of the observed (or estimated) states ``x``
(N, 6), the task's memory (e.g. the next gate) following the true batch; reward and termination
still read the true batch.  A task without it cannot be given noisy sensors (a ValueError says so).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Task"]


@runtime_checkable
class Task(Protocol):
    """Start states, observation, reward and termination of an environment, for N vehicles at once.

    A task may remember things between steps (Race: the gate due next, the
    gates passed, the last action), its *memory*.  Only :meth:`restart` and
    :meth:`advance` change it; :meth:`observe`, :meth:`reward`,
    :meth:`terminated` and :meth:`info` only read it and the batch, so that
    calling them twice, or in another order, gives the same answers.  The
    states are ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s,
    rad/s; ``z`` up, ``phi`` counter-clockwise) of the batch's N vehicles.

    Attributes
    ----------
    observation_space : gymnasium.spaces.Box
        The Box of one observation.
    """

    observation_space: object

    def sample_starts(self, rngs: list) -> np.ndarray:
        """Start states ``[y, z, phi, y_dot, z_dot, phi_dot]``, one drawn from each generator, shape (k, 6).

        Each generator gets the same calls whatever the others are, so a
        vector env's sub-environment draws what a single env seeded alike does.

        Parameters
        ----------
        rngs : list of numpy.random.Generator
            One per episode to start (k of them).

        Returns
        -------
        ndarray, shape (k, 6)
            States, m, m, rad, m/s, m/s, rad/s.
        """
        ...

    def restart(self, batch, index: np.ndarray) -> None:
        """Forget the past of the vehicles ``index``, whose episodes start from their present states.

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles, the states of ``index`` already set to their starts.
        index : ndarray of int
            The vehicles whose episode starts again, each in ``[0, N)``.
        """
        ...

    def advance(self, batch, action: np.ndarray) -> None:
        """Take in the step the batch has just made with ``action`` (N, 2): the only update of the task's memory.

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles, advanced by one control period.
        action : ndarray, shape (N, 2)
            The step's actions, each in [-1, 1].
        """
        ...

    def observe(self, batch, dtype=np.float32) -> np.ndarray:
        """Observations of the present states (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.
        dtype : numpy dtype
            Of the result (float32: the observation space's).

        Returns
        -------
        ndarray, shape (N, obs_dim)
            Scaled, dimensionless numbers inside :attr:`observation_space`.
        """
        ...

    def reward(self, batch, action: np.ndarray) -> np.ndarray:
        """Rewards of the last step, shape (N,) (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles after the step.
        action : ndarray, shape (N, 2)
            The step's actions.

        Returns
        -------
        ndarray, shape (N,)
            One reward per vehicle (dimensionless, per action).
        """
        ...

    def terminated(self, batch) -> np.ndarray:
        """Whether each episode has ended by the task's rules, shape (N,) of bool (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.

        Returns
        -------
        ndarray of bool, shape (N,)
        """
        ...

    def info(self, batch) -> dict:
        """Per-vehicle diagnostics, a dict of (N,) arrays (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.

        Returns
        -------
        dict
            Names to arrays of shape (N,).
        """
        ...
