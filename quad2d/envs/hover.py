"""``quad2d/Hover-v0``: fly to a target point and hold it.

Task
----
Each episode starts at a random state near the target ``TARGET = (0, 2)`` m:
position offsets ``y - y_t`` in [-1.5, 1.5] m and ``z - z_t`` in [-1, 1] m,
body angle ``phi`` in [-0.5, 0.5] rad, velocities in [-0.5, 0.5] m/s and
``phi_dot`` in [-1, 1] rad/s (all uniform).  The vehicle is
:meth:`quad2d.Params.realistic` (rotor limits, thrust-to-weight 3) unless
``params=`` is given.

Observation (7 float32 numbers, each of order one)
    ``[(y - y_t) / 1 m, (z - z_t) / 1 m, y_dot / 2 m/s, z_dot / 2 m/s,
    sin(phi), cos(phi), phi_dot / 10 rad/s]`` (:data:`OBS_SCALES`), each
    clipped to [-OBS_LIMIT, OBS_LIMIT] (10; the box ends an episode long before
    a position reaches it).
Action
    Two numbers in [-1, 1]: rotor commands, or collective thrust and body
    rate (``action_mode="rate"``); see :mod:`quad2d.envs.core`.
Time
    Control period 0.02 s (50 Hz): each action is held for ``substeps = 2``
    RK4 physics steps of ``dt = 0.01`` s.  Episodes are truncated after
    ``max_steps = 250`` actions (5 s).
Reward (per action, in (0, 1])
    ``r = (exp(-(c_pos + c_vel + c_rate)) + exp(-c_hold)) / 2``: a wide *reach*
    term with the shaping terms ``c_pos = |p - p_t| / 0.5 m`` (distance to the
    target), ``c_vel = 0.2 |v| / (1 m/s)`` (speed of C) and
    ``c_rate = 0.02 |phi_dot| / (1 rad/s)`` (spin), and a narrow *hold* term,
    ``c_hold = |p - p_t| / 0.05 m``, that pays for precision within a few
    centimetres (:data:`REWARD_WEIGHTS`).  Every step alive earns something,
    so crashing (which ends the reward) never pays.
Termination (crash)
    Ground contact: a rotor tip or C below ground, ``z - l |sin(phi)| < 0``;
    or leaving the box ``|y - y_t| <= 3 m``, ``z - z_t <= 3 m`` (:data:`BOX`).
Success (for evaluation, not part of the env)
    At the end of a truncated episode, within 5 cm of the target and below
    0.1 m/s (:func:`success`).

Examples
--------
>>> import gymnasium as gym, quad2d.envs
>>> env = gym.make("quad2d/Hover-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, obs.dtype
((7,), dtype('float32'))
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from .base import QuadEnv, QuadVectorEnv

__all__ = ["HoverTask", "HoverEnv", "HoverVectorEnv", "TARGET", "OBS_SCALES", "REWARD_WEIGHTS", "BOX",
           "SUCCESS_RADIUS", "SUCCESS_SPEED", "success"]

#: Target position (y_t, z_t), m.
TARGET = (0.0, 2.0)
#: Start offsets from the target state: (low, high) of y - y_t, z - z_t (m), phi (rad),
#: y_dot, z_dot (m/s), phi_dot (rad/s).
START_LOW = np.array([-1.5, -1.0, -0.5, -0.5, -0.5, -1.0])
START_HIGH = -START_LOW
#: Scales dividing position (m), velocity (m/s) and body rate (rad/s) in the observation.
OBS_SCALES = {"position": 1.0, "velocity": 2.0, "rate": 10.0}
#: Bound of each scaled observation component.
OBS_LIMIT = 10.0
#: Reward shaping: distance scale (m), speed weight (per m/s), spin weight (per rad/s) of the
#: reach term, and distance scale of the hold term (m).
REWARD_WEIGHTS = {"position": 0.5, "velocity": 0.2, "rate": 0.02, "hold": 0.05}
#: The box the vehicle must stay in: |y - y_t| <= BOX["y"], z - z_t <= BOX["z_above"], m.
BOX = {"y": 3.0, "z_above": 3.0}
#: Success at the end of an episode: distance below this (m) ...
SUCCESS_RADIUS = 0.05
#: ... and speed below this (m/s), without a crash.
SUCCESS_SPEED = 0.1


def success(position_error, speed, crashed) -> np.ndarray:
    """Whether episodes ended in success: close, slow and not crashed.

    Parameters
    ----------
    position_error : array_like
        Final distance to the target, m.
    speed : array_like
        Final speed of C, m/s.
    crashed : array_like of bool
        Whether the episode was terminated (ground or box).

    Returns
    -------
    ndarray of bool
    """
    return (np.asarray(position_error) < SUCCESS_RADIUS) & (np.asarray(speed) < SUCCESS_SPEED) & ~np.asarray(crashed)


class HoverTask:
    """Start states, observation, reward and termination of Hover (see the module docstring).

    Parameters
    ----------
    target : (float, float)
        Target position, m.
    """

    def __init__(self, target=TARGET):
        self.target = np.asarray(target, dtype=float)
        high = np.array([OBS_LIMIT] * 4 + [1.0, 1.0, OBS_LIMIT], dtype=np.float32)
        self.observation_space = gym.spaces.Box(-high, high, (7,), np.float32)
        self._start_centre = np.array([self.target[0], self.target[1], 0, 0, 0, 0], dtype=float)

    def sample_start(self, rng) -> np.ndarray:
        """A start state (6,), uniform between the ranges, drawn with one ``rng.random(6)`` call."""
        return self._start_centre + START_LOW + (START_HIGH - START_LOW) * rng.random(6)

    def _errors(self, batch):
        y, z, phi, y_dot, z_dot, phi_dot = batch.x
        return y - self.target[0], z - self.target[1], phi, y_dot, z_dot, phi_dot

    def observe(self, batch, dtype=np.float32) -> np.ndarray:
        """Observations, shape (N, 7), float32 (or ``dtype``: BPTT differentiates them in float64)."""
        ey, ez, phi, y_dot, z_dot, phi_dot = self._errors(batch)
        sp, sv, sr = OBS_SCALES["position"], OBS_SCALES["velocity"], OBS_SCALES["rate"]
        obs = np.stack([ey / sp, ez / sp, y_dot / sv, z_dot / sv, np.sin(phi), np.cos(phi), phi_dot / sr], axis=-1)
        return np.clip(obs, -OBS_LIMIT, OBS_LIMIT).astype(dtype)

    def reward(self, batch, action) -> np.ndarray:
        """Rewards, shape (N,): ``(exp(-(c_pos + c_vel + c_rate)) + exp(-c_hold)) / 2``."""
        ey, ez, _, y_dot, z_dot, phi_dot = self._errors(batch)
        w = REWARD_WEIGHTS
        distance = np.hypot(ey, ez)
        cost = distance / w["position"] + w["velocity"] * np.hypot(y_dot, z_dot) + w["rate"] * np.abs(phi_dot)
        return 0.5 * (np.exp(-cost) + np.exp(-distance / w["hold"]))

    def terminated(self, batch) -> np.ndarray:
        """Crashes, shape (N,) bool: ground contact of a rotor tip or C, or out of the box."""
        y, z, phi = batch.x[0], batch.x[1], batch.x[2]
        lowest = z - batch.nominal.l * np.abs(np.sin(phi))
        return (lowest < 0.0) | (np.abs(y - self.target[0]) > BOX["y"]) | (z - self.target[1] > BOX["z_above"])

    def info(self, batch) -> dict:
        """``position_error`` (m) and ``speed`` (m/s), each of shape (N,)."""
        ey, ez, _, y_dot, z_dot, _ = self._errors(batch)
        return {"position_error": np.hypot(ey, ez), "speed": np.hypot(y_dot, z_dot)}

    def draw(self, batch, k):
        """Marks for the frame: the target point, m."""
        return {"target": tuple(self.target)}


class HoverEnv(QuadEnv):
    """``quad2d/Hover-v0``, one vehicle (see :mod:`quad2d.envs.hover` for the task).

    Parameters
    ----------
    params : Params, optional
        The vehicle (default :meth:`quad2d.Params.realistic`; needs ``F_max``).
    action_mode : {"rotors", "rate"}
        Rotor commands, or collective thrust and body rate.
    dt : float
        Physics step, s (default 0.01).
    substeps : int
        RK4 physics steps per action (default 2: 50 Hz control).
    max_steps : int
        Actions per episode (default 250: 5 s).
    domain_randomisation : bool or dict, optional
        Per-episode m, I, F_max, drag (see :data:`quad2d.envs.DOMAIN_RANDOMISATION`).
    render_mode : {None, "rgb_array"}
    target : (float, float)
        Target position, m.
    gusts : bool or dict, optional
        A gust per episode (see :data:`quad2d.envs.GUSTS`).
    """

    def __init__(self, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=250,
                 domain_randomisation=None, render_mode=None, target=TARGET, gusts=None):
        super().__init__(HoverTask(target), params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts)


class HoverVectorEnv(QuadVectorEnv):
    """``quad2d/Hover-v0`` for N vehicles at once (autoreset ``SAME_STEP``).

    Parameters
    ----------
    num_envs : int
        Number of sub-environments N.
    params, action_mode, dt, substeps, max_steps, domain_randomisation, render_mode, target, gusts : see HoverEnv
        As for :class:`HoverEnv` (``render_mode`` must be None).
    """

    def __init__(self, num_envs=1, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=250,
                 domain_randomisation=None, render_mode=None, target=TARGET, gusts=None):
        super().__init__(HoverTask(target), num_envs, params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts)
