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

from .base import QuadEnv, QuadVectorEnv, _episode_steps
from .core import _fclip, _fcos, _fexp, _fsin

__all__ = ["HoverTask", "HoverEnv", "HoverVectorEnv", "TARGET", "EPISODE_STEPS", "OBS_SCALES", "REWARD_WEIGHTS", "BOX",
           "SUCCESS_RADIUS", "SUCCESS_SPEED", "success"]

#: Target position (y_t, z_t), m.
TARGET = (0.0, 2.0)
#: Actions per episode (5 s at 50 Hz): the default ``max_steps`` and the registration's ``max_episode_steps``.
EPISODE_STEPS = 250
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


def _sin_cos(batch) -> tuple:
    """``sin(phi), cos(phi)`` of a batch's states (computed once per state by a QuadBatch)."""
    if hasattr(batch, "sin_cos"):
        return batch.sin_cos()
    return np.sin(batch.x[2]), np.cos(batch.x[2])


class _States:
    """A batch-like view of given states (N, 6): what :meth:`HoverTask.observe` reads of a batch."""

    def __init__(self, x):
        X = np.array(x, dtype=float).T
        self.x = tuple(X)
        self._phi = X[2]

    def sin_cos(self) -> tuple:
        return np.sin(self._phi), np.cos(self._phi)


class HoverTask:
    """Start states, observation, reward and termination of Hover (see the module docstring).

    Parameters
    ----------
    target : (float, float)
        Target position, m.
    """

    def __init__(self, target=TARGET):
        try:
            self.target = np.array(target, dtype=float)
        except (TypeError, ValueError):
            self.target = np.zeros(0)
        if self.target.shape != (2,) or not np.all(np.isfinite(self.target)):
            raise ValueError(f"target must be a position (y_t, z_t) of two finite numbers, m, got {target!r}")
        high = np.array([OBS_LIMIT] * 4 + [1.0, 1.0, OBS_LIMIT], dtype=np.float32)
        self.observation_space = gym.spaces.Box(-high, high, (7,), np.float32)
        self._start_centre = np.array([self.target[0], self.target[1], 0, 0, 0, 0], dtype=float)
        self._memo: tuple | None = None
        self._start_low = self._start_centre + START_LOW
        self._target = (float(self.target[0]), float(self.target[1]))

    def restart(self, batch, index) -> None:
        """Nothing to forget: Hover's observation and reward depend on the present state only.

        Parameters
        ----------
        batch : QuadBatch
        index : ndarray of int
        """

    def advance(self, batch, action) -> None:
        """Nothing to remember of a step (see :meth:`restart`).

        Parameters
        ----------
        batch : QuadBatch
        action : ndarray, shape (N, 2)
        """

    def sample_start(self, rng) -> np.ndarray:
        """A start state (6,), uniform between the ranges, drawn with one ``rng.random(6)`` call."""
        return self.sample_starts([rng])[0]

    def sample_starts(self, rngs) -> np.ndarray:
        """One start state from each generator, shape (k, 6) (one ``random(6)`` call each)."""
        r = np.array([rng.random(6) for rng in rngs]).reshape(len(rngs), 6)
        return self._start_low + (START_HIGH - START_LOW) * r

    def _errors(self, batch):
        y, z, phi, y_dot, z_dot, phi_dot = batch.x
        return y - self.target[0], z - self.target[1], phi, y_dot, z_dot, phi_dot

    def observe(self, batch, dtype=np.float32) -> np.ndarray:
        """Observations, shape (N, 7), float32 (or ``dtype``: BPTT differentiates them in float64).

        Reads the batch only (``sin(phi), cos(phi)`` from :meth:`QuadBatch.sin_cos`).
        """
        y, z, phi, y_dot, z_dot, phi_dot = batch.x
        sin_phi, cos_phi = _sin_cos(batch)
        sp, sv, sr = OBS_SCALES["position"], OBS_SCALES["velocity"], OBS_SCALES["rate"]
        obs = np.empty((7, y.shape[0]))
        np.subtract(y, self.target[0], out=obs[0])
        np.divide(obs[0], sp, out=obs[0])
        np.subtract(z, self.target[1], out=obs[1])
        np.divide(obs[1], sp, out=obs[1])
        np.divide(y_dot, sv, out=obs[2])
        np.divide(z_dot, sv, out=obs[3])
        obs[4] = sin_phi
        obs[5] = cos_phi
        np.divide(phi_dot, sr, out=obs[6])
        np.clip(obs, -OBS_LIMIT, OBS_LIMIT, out=obs)
        return obs.T.astype(dtype, order="C")

    def observe_state(self, batch, x, dtype=np.float32) -> np.ndarray:
        """Observations of given states instead of the batch's, shape (N, 7) (reads only).

        What the env observes with noisy sensors: :meth:`observe`'s numbers
        for the observed (or estimated) states ``x``.

        Parameters
        ----------
        batch : QuadBatch
            The true batch (unused by Hover: its observation is a function of the state).
        x : ndarray, shape (N, 6)
            The states to observe, ``[y, z, phi, y_dot, z_dot, phi_dot]``.
        dtype : numpy dtype

        Returns
        -------
        ndarray, shape (N, 7)
        """
        return self.observe(_States(x), dtype)

    def _distance_speed(self, batch) -> tuple:
        """``|p - p_t|`` (m) and ``|v|`` (m/s), shape (N,) each, computed once per state (a cache, no memory)."""
        memo = self._memo
        if memo is not None and memo[0] is batch.x:
            return memo[1], memo[2]
        ey, ez, _, y_dot, z_dot, _ = self._errors(batch)
        distance, speed = np.hypot(ey, ez), np.hypot(y_dot, z_dot)
        self._memo = (batch.x, distance, speed)
        return distance, speed

    def reward(self, batch, action) -> np.ndarray:
        """Rewards, shape (N,): ``(exp(-(c_pos + c_vel + c_rate)) + exp(-c_hold)) / 2``."""
        w = REWARD_WEIGHTS
        distance, speed = self._distance_speed(batch)
        cost = distance / w["position"]
        cost += w["velocity"] * speed
        cost += w["rate"] * np.abs(batch.x[5])
        np.negative(cost, out=cost)
        np.exp(cost, out=cost)
        hold = distance / w["hold"]
        np.negative(hold, out=hold)
        np.exp(hold, out=hold)
        cost += hold
        cost *= 0.5
        return cost

    def terminated(self, batch) -> np.ndarray:
        """Crashes, shape (N,) bool: ground contact of a rotor tip or C, or out of the box."""
        y, z = batch.x[0], batch.x[1]
        lowest = np.abs(_sin_cos(batch)[0])
        lowest *= batch.nominal.l
        np.subtract(z, lowest, out=lowest)
        return (lowest < 0.0) | (np.abs(y - self.target[0]) > BOX["y"]) | (z - self.target[1] > BOX["z_above"])

    def info(self, batch) -> dict:
        """``position_error`` (m) and ``speed`` (m/s), each of shape (N,)."""
        distance, speed = self._distance_speed(batch)
        return {"position_error": distance.copy(), "speed": speed.copy()}

    def step_one(self, batch) -> tuple:
        """:meth:`observe`, :meth:`reward`, :meth:`terminated` and :meth:`info` of a one-vehicle batch, on floats.

        The same operations on Python floats (``sin``/``cos``/``exp`` from
        :mod:`quad2d.envs.core`, bit-identical to NumPy's; ``hypot`` NumPy's
        own), without the overhead of (1,) arrays: what the single env calls.

        Parameters
        ----------
        batch : QuadBatch
            A batch of one vehicle.

        Returns
        -------
        observation : ndarray, shape (7,), float32
        reward : float
        terminated : bool
        info : dict of float
        """
        y, z, phi, y_dot, z_dot, phi_dot = batch.x1
        sin_phi, cos_phi = _fsin(phi), _fcos(phi)
        ey, ez = y - self._target[0], z - self._target[1]
        sp, sv, sr = OBS_SCALES["position"], OBS_SCALES["velocity"], OBS_SCALES["rate"]
        lim = OBS_LIMIT
        obs = np.array([_fclip(v, -lim, lim) for v in (ey / sp, ez / sp, y_dot / sv, z_dot / sv, sin_phi, cos_phi,
                                                        phi_dot / sr)], dtype=np.float32)
        distance, speed = float(np.hypot(ey, ez)), float(np.hypot(y_dot, z_dot))
        w = REWARD_WEIGHTS
        cost = distance / w["position"] + w["velocity"] * speed + w["rate"] * abs(phi_dot)
        reward = 0.5 * (_fexp(-cost) + _fexp(-(distance / w["hold"])))
        lowest = z - batch.nominal.l * abs(sin_phi)
        terminated = lowest < 0.0 or abs(y - self._target[0]) > BOX["y"] or z - self._target[1] > BOX["z_above"]
        return obs, reward, terminated, {"position_error": distance, "speed": speed}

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
    lag, delay, sensor_noise, observation, reality : optional
        The real world's imperfections (rotor lag, transport delay, noisy
        sensors, a Kalman estimate, a real vehicle): see
        :class:`quad2d.envs.QuadEnv` and :mod:`quad2d.envs.imperfections`.
    """

    def __init__(self, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=EPISODE_STEPS,
                 domain_randomisation=None, render_mode=None, target=TARGET, gusts=None, lag=None, delay=None,
                 sensor_noise=None, observation="state", reality=None):
        super().__init__(HoverTask(target), params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts, lag, delay, sensor_noise, observation, reality)


class HoverVectorEnv(QuadVectorEnv):
    """``quad2d/Hover-v0`` for N vehicles at once (autoreset ``SAME_STEP``).

    Parameters
    ----------
    num_envs : int
        Number of sub-environments N.
    params, action_mode, dt, substeps, max_steps, domain_randomisation, render_mode, target, gusts : see HoverEnv
        As for :class:`HoverEnv` (``render_mode`` must be None).
    lag, delay, sensor_noise, observation, reality : see HoverEnv
        The imperfections, drawn per sub-environment and episode.
    max_episode_steps : int, optional
        The registration's episode length, which ``gymnasium.make_vec`` passes
        (:data:`EPISODE_STEPS`); ``max_steps``, when given, wins.
    """

    def __init__(self, num_envs=1, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=None,
                 domain_randomisation=None, render_mode=None, target=TARGET, gusts=None, max_episode_steps=None,
                 lag=None, delay=None, sensor_noise=None, observation="state", reality=None):
        max_steps = _episode_steps(max_steps, max_episode_steps, EPISODE_STEPS)
        super().__init__(HoverTask(target), num_envs, params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts, lag, delay, sensor_noise, observation, reality)
