"""``quad2d/Race-v0``: race through the gates of a track, lap after lap.

Task
----
Each episode starts at rest near the track's start (offsets uniform in
+-0.2 m, +-0.1 rad, +-0.2 m/s, +-0.5 rad/s: :data:`START_NOISE`), on the
built-in ``"loop"`` track unless ``track=`` is given (a name of
:data:`quad2d.race.BUILTIN` or a :class:`quad2d.race.Track`).  The gate rules
are those of :mod:`quad2d.race.gates` (segment crossing along the normal with
the swept arm clear of the posts), applied between consecutive control steps.

Observation (13 float32 numbers)
    For the next gate and the one after it, the positions of its two posts
    relative to C in the body frame, divided by 5 m (8 numbers); the velocity
    of C divided by 5 m/s (2); ``sin(phi)``, ``cos(phi)``; ``phi_dot / 10``
    rad/s; each clipped to [-10, 10].
Action
    Two numbers in [-1, 1]: rotor commands, or collective thrust and body rate
    (``action_mode="rate"``); see :mod:`quad2d.envs.core`.
Time
    Control period 0.02 s (``dt = 0.01`` s, ``substeps = 2``), episodes
    truncated after ``max_steps = 500`` actions (10 s).
Reward (per action)
    Progress: the decrease, over the step, of the distance from C to the
    centre of the gate that was next (m) (Kaufmann et al. 2023; Song et al.
    2021); plus :data:`PASS_BONUS` per gate passed; minus
    :data:`CRASH_PENALTY` on a crash; minus :data:`RATE_WEIGHT` times the
    squared change of the action.  ``reward="distance"`` replaces the
    progress by ``-DISTANCE_WEIGHT`` times the distance from C to the centre
    of the gate due next after the step (m): the plain distance-to-gate reward
    that progress improves on (the rest of the reward is the same).
Termination
    A crash (a post touched, part of the vehicle below ground, the centre out
    of the arena), or ``laps`` laps completed.
Disturbances
    ``domain_randomisation=True`` and ``gusts=True`` as in every quad2d env
    (:mod:`quad2d.envs.base`): per-episode vehicles and a gust per episode.
Info
    ``gates_passed`` (in the episode), ``laps`` (completed) and ``crashed``.

Examples
--------
>>> import gymnasium as gym, quad2d.envs
>>> env = gym.make("quad2d/Race-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape, info["gates_passed"]
((13,), 0.0)
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..race.gates import gate_crossings, swept_post_contacts
from ..race.tracks import Track, builtin_track
from .base import QuadEnv, QuadVectorEnv, _episode_steps

__all__ = ["RaceTask", "RaceEnv", "RaceVectorEnv", "EPISODE_STEPS", "PASS_BONUS", "CRASH_PENALTY", "RATE_WEIGHT", "DISTANCE_WEIGHT",
           "REWARDS", "START_NOISE"]

#: Actions per episode (10 s at 50 Hz): the default ``max_steps`` and the registration's ``max_episode_steps``.
EPISODE_STEPS = 500
#: Reward for each gate passed.
PASS_BONUS = 10.0
#: Penalty for a crash.
CRASH_PENALTY = 5.0
#: Weight of the squared change of the action between steps.
RATE_WEIGHT = 0.01
#: Weight of the distance to the next gate in the ``"distance"`` reward, 1/m per action
#: (0.02: a vehicle 3 m away loses about what it would gain by flying at 3 m/s).
DISTANCE_WEIGHT = 0.02
#: The rewards a race can be trained on: ``"progress"`` (the default) and ``"distance"``.
REWARDS = ("progress", "distance")
#: Half-ranges of the start offsets: y, z (m), phi (rad), y_dot, z_dot (m/s), phi_dot (rad/s).
START_NOISE = np.array([0.2, 0.2, 0.1, 0.2, 0.2, 0.5])
#: Scales of the observation: positions (m), velocity (m/s), body rate (rad/s); and its bound.
OBS_SCALES = {"position": 5.0, "velocity": 5.0, "rate": 10.0}
OBS_LIMIT = 10.0


def _tips(x: np.ndarray, sin_cos: tuple, l: float) -> tuple:
    """:func:`quad2d.race.rotor_tips` of states x (N, 6) whose ``sin(phi), cos(phi)`` are known."""
    arm = np.empty((x.shape[0], 2))
    arm[:, 0], arm[:, 1] = sin_cos[1], sin_cos[0]
    arm *= l
    c = x[:, 0:2]
    return c + arm, c - arm


def _race_rules(track: Track, g: dict, x0, x1, tips0, tips1, next_gate) -> tuple:
    """:func:`quad2d.race.race_step` on checked arrays, with the gate arrays and rotor tips already at hand.

    The same operations on the same numbers (a test compares the two bit for
    bit), without re-checking the track and the states and rebuilding the
    gate arrays and the tips every control step.
    """
    n = x0.shape[0]
    forward, _, s = gate_crossings(g, x0[:, :2], x1[:, :2])
    contact = swept_post_contacts(g, tips0, tips1, track.post_radius).any(axis=1)
    nxt = next_gate.astype(int).copy()
    passed = np.zeros(n, dtype=int)
    since = np.full(n, -1.0)
    rows = np.arange(n)
    for _ in range(track.n_gates):
        ok = forward[rows, nxt] & (s[rows, nxt] >= since) & ~contact
        if not ok.any():
            break
        since = np.where(ok, s[rows, nxt], since)
        passed += ok
        nxt = np.where(ok, (nxt + 1) % track.n_gates, nxt)
    y_min, y_max, z_max = track.arena
    low = np.minimum(np.minimum(tips1[0][:, 1], tips1[1][:, 1]), x1[:, 1])
    outside = (x1[:, 0] < y_min) | (x1[:, 0] > y_max) | (x1[:, 1] > z_max)
    return nxt, passed, contact | (low < 0.0) | outside


def _sin_cos(batch, x) -> tuple:
    return batch.sin_cos() if hasattr(batch, "sin_cos") else (np.sin(x[:, 2]), np.cos(x[:, 2]))


def _track(track) -> Track:
    if isinstance(track, Track):
        return track
    if isinstance(track, str):
        return builtin_track(track)
    raise ValueError(f"track must be a quad2d.race.Track or a built-in track's name, got {track!r}")


class RaceTask:
    """Start states, observation, reward and termination of Race (see the module docstring).

    The task remembers, per vehicle, the gate due next, the gates passed, the
    state and the action at the last control step.  Only :meth:`advance`
    (once per step) and :meth:`restart` (for the vehicles whose episode
    starts again) change that memory; :meth:`observe`, :meth:`observe_state`,
    :meth:`reward`, :meth:`terminated`, :meth:`info` and :meth:`draw` only
    read it, so calling them twice, or in any order, gives the same answers
    (:class:`quad2d.envs.task.Task`).  A read of states the task has not
    taken in (a batch stepped without :meth:`advance`) reads the memory
    :meth:`advance` would store, computed and not kept.

    Parameters
    ----------
    track : Track or str
        The track, or the name of a built-in one.
    laps : int
        Laps after which an episode ends (terminated).
    reward : {"progress", "distance"}
        The shaping term of the reward (see the module docstring).
    """

    def __init__(self, track="loop", laps=1, reward="progress"):
        self.track = _track(track)
        if isinstance(laps, bool) or not isinstance(laps, (int, np.integer)) or laps < 1:
            raise ValueError(f"laps must be a whole number >= 1, got {laps!r}")
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {list(REWARDS)}, got {reward!r}")
        self.laps = int(laps)
        self.reward_kind = reward
        self._gates = self.track.arrays()
        posts = self._gates["posts"]  # (G, 2 posts, 2)
        self._post_y = [posts[:, k, 0].copy() for k in (0, 1)]
        self._post_z = [posts[:, k, 1].copy() for k in (0, 1)]
        high = np.full(13, OBS_LIMIT, dtype=np.float32)
        high[10:12] = 1.0
        self.observation_space = gym.spaces.Box(-high, high, (13,), np.float32)
        self._start = np.array([*self.track.start, 0.0, 0.0, 0.0, 0.0])
        self._memory = None
        self._seen = None
        self._rated = None

    def sample_start(self, rng) -> np.ndarray:
        """A start state (6,) near the track's start, drawn with one ``rng.random(6)`` call."""
        return self.sample_starts([rng])[0]

    def sample_starts(self, rngs) -> np.ndarray:
        """One start state from each generator, shape (k, 6) (one ``random(6)`` call each)."""
        r = np.array([rng.random(6) for rng in rngs]).reshape(len(rngs), 6)
        return self._start + START_NOISE * (2.0 * r - 1.0)

    def _fresh(self, batch) -> dict:
        """A memory of N vehicles all starting from their present states (a new dict; nothing stored)."""
        n = batch.n
        state = batch.state
        return {"next": np.zeros(n, dtype=int), "passed": np.zeros(n, dtype=int),
                "crashed": np.zeros(n, dtype=bool), "prev": state,
                "progress": np.zeros(n), "distance": np.zeros(n), "new_passes": np.zeros(n, dtype=int),
                "new_crash": np.zeros(n, dtype=bool), "action": np.zeros((n, 2)),
                "rate": np.zeros(n), "tips": _tips(state, _sin_cos(batch, state), batch.nominal.l)}

    def restart(self, batch, index) -> None:
        """Forget the vehicles ``index``' past: their episode starts from their present state.

        One of the two calls that change the task's memory (with
        :meth:`advance`): the next gate becomes the first, the gates passed,
        the crash flag and the remembered action go back to zero, and the
        present state becomes the one the next step's progress is measured
        from.

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles, whose states are the episodes' starts for ``index``.
        index : ndarray of int
            The vehicles whose episode starts again, each in ``[0, N)``.
        """
        if self._memory is None or self._memory["next"].size != batch.n:
            self._memory = self._fresh(batch)
        m = self._memory
        state = batch.state
        tips = _tips(state, _sin_cos(batch, state), batch.nominal.l)
        m["tips"][0][index], m["tips"][1][index] = tips[0][index], tips[1][index]
        for key in ("next", "passed", "progress", "distance", "new_passes", "action", "rate"):
            m[key][index] = 0
        m["crashed"][index] = False
        m["new_crash"][index] = False
        m["prev"][index] = state[index]
        self._seen = batch.x

    def _stepped(self, m: dict, batch) -> dict:
        """The memory ``m`` after the race rules of the step from its states to the batch's (a new dict).

        Reads ``m`` and the batch only: :meth:`advance` stores the result,
        a read of a state not yet taken in uses it and forgets it.
        """
        x = batch.state
        centre = self._gates["center"][m["next"]]
        before = np.hypot(*(m["prev"][:, :2] - centre).T)
        after = np.hypot(*(x[:, :2] - centre).T)
        tips = _tips(x, _sin_cos(batch, x), batch.nominal.l)
        nxt, passed, crashed = _race_rules(self.track, self._gates, m["prev"], x, m["tips"], tips, m["next"])
        return dict(m, tips=tips, progress=before - after, new_passes=passed, new_crash=crashed & ~m["crashed"],
                    distance=np.hypot(*(x[:, :2] - self._gates["center"][nxt]).T), next=nxt,
                    passed=m["passed"] + passed, crashed=m["crashed"] | crashed, prev=x)

    def _view(self, batch) -> dict:
        """The memory for the batch's present states, without changing the task's (what every read reads).

        The stored memory once :meth:`restart` or :meth:`advance` took in
        these states; otherwise the memory :meth:`advance` would store (the
        same numbers), computed and not kept (that of fresh episodes for a
        task that has not yet met a batch of this size).
        """
        if self._memory is None or self._memory["next"].size != batch.n:
            return self._fresh(batch)
        if batch.x is self._seen:
            return self._memory
        return self._stepped(self._memory, batch)

    def observe(self, batch, dtype=np.float32) -> np.ndarray:
        """Observations of the batch's present states (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.
        dtype : numpy dtype
            Of the result (default float32, the observation space's).

        Returns
        -------
        ndarray, shape (N, 13)
            The two next gates' posts in the body frame / 5 m, the velocity / 5 m/s,
            ``sin(phi)``, ``cos(phi)``, ``phi_dot`` / 10 rad/s, each clipped to [-10, 10].
        """
        m = self._view(batch)
        x = m["prev"]  # the present states, (N, 6)
        s, c = batch.sin_cos() if hasattr(batch, "sin_cos") else (np.sin(x[:, 2]), np.cos(x[:, 2]))
        return self._observation(x, s, c, m, dtype)

    def observe_state(self, batch, x, dtype=np.float32) -> np.ndarray:
        """Observations of given states instead of the batch's, shape (N, 13) (reads only).

        What the env observes with noisy sensors: the race rules (the next
        gate) follow the true batch, the observation is that of the observed
        (or estimated) states ``x``.

        Parameters
        ----------
        batch : QuadBatch
            The true batch.
        x : ndarray, shape (N, 6)
            The states to observe, ``[y, z, phi, y_dot, z_dot, phi_dot]``.
        dtype : numpy dtype

        Returns
        -------
        ndarray, shape (N, 13)
        """
        m = self._view(batch)
        x = np.array(x, dtype=float)
        return self._observation(x, np.sin(x[:, 2]), np.cos(x[:, 2]), m, dtype)

    def _observation(self, x, s, c, m, dtype) -> np.ndarray:
        """The observation of states x (N, 6) with ``sin(phi), cos(phi)`` s, c, the next gates from memory m."""
        n = x.shape[0]
        y, z = np.ascontiguousarray(x[:, 0]), np.ascontiguousarray(x[:, 1])
        neg_s = -s
        obs = np.empty((13, n))  # built row by row, transposed at the end
        t = np.empty(n)
        for ahead in (0, 1):
            gate = m["next"] if ahead == 0 else (m["next"] + 1) % self.track.n_gates
            for post in (0, 1):
                ry = self._post_y[post][gate]
                ry -= y
                rz = self._post_z[post][gate]
                rz -= z
                row = 4 * ahead + 2 * post
                np.multiply(c, ry, out=obs[row])  # body-frame y: c ry + s rz
                np.multiply(s, rz, out=t)
                obs[row] += t
                np.multiply(neg_s, ry, out=obs[row + 1])  # body-frame z: -s ry + c rz
                np.multiply(c, rz, out=t)
                obs[row + 1] += t
        obs[:8] /= OBS_SCALES["position"]
        np.divide(x[:, 3], OBS_SCALES["velocity"], out=obs[8])
        np.divide(x[:, 4], OBS_SCALES["velocity"], out=obs[9])
        obs[10] = s
        obs[11] = c
        np.divide(x[:, 5], OBS_SCALES["rate"], out=obs[12])
        np.clip(obs, -OBS_LIMIT, OBS_LIMIT, out=obs)
        return obs.T.astype(dtype, order="C")

    def advance(self, batch, action) -> None:
        """Take in the step the batch has just made with ``action``: the race rules, and the action's change.

        With :meth:`restart`, the only call that changes the task's memory; call it once per step,
        before the reads.

        Parameters
        ----------
        batch : QuadBatch
            Advanced by one control period.
        action : ndarray, shape (N, 2)
            The action of that step.
        """
        m = self._view(batch)
        action = np.asarray(action, dtype=float)
        self._memory = dict(m, rate=np.sum((action - m["action"]) ** 2, axis=1), action=action.copy())
        self._seen = self._rated = batch.x

    def reward(self, batch, action) -> np.ndarray:
        """Rewards of the last step: progress (or distance) + pass bonus - crash penalty - action-rate penalty.

        Reads the memory :meth:`advance` stored for this step (reads only).
        Without a call of :meth:`advance` for the present states, the
        action's change is taken from the last remembered action.

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles after the step.
        action : ndarray, shape (N, 2)
            The step's action (read only when :meth:`advance` did not take it in).

        Returns
        -------
        ndarray, shape (N,)
            Progress toward the gate that was next (m; or ``-DISTANCE_WEIGHT`` times the distance
            to the next gate) + ``PASS_BONUS`` per gate passed - ``CRASH_PENALTY`` on a new crash
            - ``RATE_WEIGHT`` times the squared change of the action.
        """
        m = self._view(batch)
        if self._rated is batch.x:
            rate = m["rate"]
        else:
            rate = np.sum((np.asarray(action, dtype=float) - m["action"]) ** 2, axis=1)
        shaping = m["progress"] if self.reward_kind == "progress" else -DISTANCE_WEIGHT * m["distance"]
        return shaping + PASS_BONUS * m["new_passes"] - CRASH_PENALTY * m["new_crash"] - RATE_WEIGHT * rate

    def terminated(self, batch) -> np.ndarray:
        """Crashes or completed races (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.

        Returns
        -------
        ndarray of bool, shape (N,)
            A post touched, a part below ground or the centre out of the arena since
            the episode's start, or ``laps`` laps of gates passed.
        """
        m = self._view(batch)
        return m["crashed"] | (m["passed"] >= self.laps * self.track.n_gates)

    def info(self, batch) -> dict:
        """Per-vehicle diagnostics of the episodes so far (reads only).

        Parameters
        ----------
        batch : QuadBatch
            The N vehicles.

        Returns
        -------
        dict
            ``gates_passed``, ``laps`` (completed) and ``crashed`` (1.0 or 0.0), each (N,) float.
        """
        m = self._view(batch)
        return {"gates_passed": m["passed"].astype(float),
                "laps": (m["passed"] // self.track.n_gates).astype(float),
                "crashed": m["crashed"].astype(float)}

    def draw(self, batch, k):
        """Marks for the frame of vehicle ``k``: the next gate's centre (y, z), m (reads only)."""
        return {"target": tuple(self._gates["center"][self._view(batch)["next"][k]])}


class RaceEnv(QuadEnv):
    """``quad2d/Race-v0``, one vehicle (see :mod:`quad2d.envs.race` for the task).

    Parameters
    ----------
    params : Params, optional
        The vehicle (default :meth:`quad2d.Params.realistic`).
    action_mode : {"rotors", "rate"}
        Rotor commands, or collective thrust and body rate.
    dt : float
        Physics step, s.
    substeps : int
        RK4 physics steps per action.
    max_steps : int
        Actions per episode (default 500: 10 s).
    domain_randomisation : bool or dict, optional
        Per-episode m, I, F_max, drag (see :data:`quad2d.envs.DOMAIN_RANDOMISATION`).
    render_mode : {None, "rgb_array"}
    track : Track or str
        The track (default ``"loop"``).
    laps : int
        Laps per episode.
    gusts : bool or dict, optional
        A gust per episode (see :data:`quad2d.envs.GUSTS`).
    reward : {"progress", "distance"}
        The reward's shaping term (see :mod:`quad2d.envs.race`).
    lag, delay, sensor_noise, observation, reality : optional
        The real world's imperfections (rotor lag, transport delay, noisy
        sensors, a Kalman estimate, a real vehicle): see
        :class:`quad2d.envs.QuadEnv` and :mod:`quad2d.envs.imperfections`.
    """

    def __init__(self, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=EPISODE_STEPS,
                 domain_randomisation=None, render_mode=None, track="loop", laps=1, gusts=None, reward="progress",
                 lag=None, delay=None, sensor_noise=None, observation="state", reality=None):
        super().__init__(RaceTask(track, laps, reward), params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts, lag, delay, sensor_noise, observation, reality)


class RaceVectorEnv(QuadVectorEnv):
    """``quad2d/Race-v0`` for N vehicles at once (autoreset ``SAME_STEP``).

    Parameters
    ----------
    num_envs : int
        Number of sub-environments N.
    params, action_mode, dt, substeps, max_steps, domain_randomisation, render_mode, track, laps, gusts, reward : see RaceEnv
        As for :class:`RaceEnv` (``render_mode`` must be None).
    lag, delay, sensor_noise, observation, reality : see RaceEnv
        The imperfections, drawn per sub-environment and episode.
    max_episode_steps : int, optional
        The registration's episode length, which ``gymnasium.make_vec`` passes
        (:data:`EPISODE_STEPS`); ``max_steps``, when given, wins.
    """

    def __init__(self, num_envs=1, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=None,
                 domain_randomisation=None, render_mode=None, track="loop", laps=1, gusts=None, reward="progress",
                 max_episode_steps=None, lag=None, delay=None, sensor_noise=None, observation="state", reality=None):
        max_steps = _episode_steps(max_steps, max_episode_steps, EPISODE_STEPS)
        super().__init__(RaceTask(track, laps, reward), num_envs, params, action_mode, dt, substeps, max_steps,
                         domain_randomisation, render_mode, gusts, lag, delay, sensor_noise, observation, reality)
