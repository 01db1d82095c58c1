"""One flight of a policy, recorded as a :class:`quad2d.Trajectory` (for figures and the player)."""

from __future__ import annotations

import numpy as np

from .._checks import STATE_LABELS, as_vector, check_seed
from ..simulate import Trajectory
from .evaluate import ControllerPolicy, _attr, make_vec

__all__ = ["fly"]


def fly(policy, env_id: str = "quad2d/Race-v0", seed: int = 0, state=None, env_kwargs=None) -> Trajectory:
    """Fly one episode of ``env_id`` with ``policy`` and return it as a trajectory.

    Parameters
    ----------
    policy : object
        Has ``act(obs) -> actions`` (a learned :class:`~quad2d.learn.policy.Policy`
        or a :class:`~quad2d.learn.evaluate.ControllerPolicy`).
    env_id : str
        Environment id.
    seed : int
        Seed of the episode's start (and of its vehicle and gust, if randomised).
    state : array_like, shape (6,), optional
        Start from this state instead of a random one, e.g. at rest at a
        track's start: ``[*track.start, 0, 0, 0, 0]``.
    env_kwargs : dict, optional
        Environment options (default: the policy's own, if it has any).

    Returns
    -------
    Trajectory
        ``t`` at the control steps (s, from 0), ``x`` (n, 6) up to the step
        at which the episode ended, ``u`` (n, 2) the input applied from each
        sample to the next (the last row repeats the one before), ``params``
        the vehicle flown, ``method="rk4"``; ``event`` is ``"crash"`` if the
        episode ended by termination without completing its task's goal
        (a race's laps), else None.
    """
    seed = check_seed(seed, purpose="the episode's start, vehicle and gust")
    if env_kwargs is None:
        env_kwargs = getattr(policy, "env_kwargs", None)
    envs = make_vec(env_id, 1, env_kwargs)
    if isinstance(policy, ControllerPolicy):
        policy.env = envs
    options = None if state is None else {"state": as_vector(state, 6, "state", STATE_LABELS)[None]}
    obs, _ = envs.reset(seed=seed, options=options)
    params = _attr(envs, "flown_params")
    xs, us = [_attr(envs, "state")[0]], []
    crashed = False
    while True:
        obs, _, term, trunc, infos = envs.step(policy.act(obs))
        us.append(_attr(envs, "applied_input")[0])
        if term[0] or trunc[0]:
            xs.append(_attr(envs, "final_states")[0])
            # A task that reports no "crashed" (Hover) ends an episode early only by a crash.
            crashed = bool(term[0]) and bool(infos["final_info"].get("crashed", np.ones(1))[0])
            break
        xs.append(_attr(envs, "state")[0])
    us.append(us[-1])
    t = _attr(envs, "control_period") * np.arange(len(xs))
    return Trajectory(t, np.array(xs), np.array(us), "crash" if crashed else None, params, "rk4")
