"""Gymnasium environments on the batched physics: a single env and a native vector env.

Both are thin layers over :class:`quad2d.envs.core.QuadBatch` (the single
env is its N = 1 case) and a *task*: the part that differs between
environments (start states, observation, reward, termination): an object of
the interface :class:`quad2d.envs.task.Task` (``sample_starts``, ``restart``,
``advance``, ``observe``, ``reward``, ``terminated``, ``info``; only
``advance`` and ``restart`` change the task's memory), with, optionally,
``draw(batch, k)`` (the task's own marks on a frame) and ``step_one(batch)``
(observe, reward, terminated and info of one vehicle on floats, the same
numbers: the single env's fast path).

Episodes are truncated after ``max_steps`` actions (the environment's own
count; the registration's ``max_episode_steps`` is the same number, so
``gymnasium.make`` adds a ``TimeLimit`` that agrees with it, and ``env.spec``
says it: a longer episode needs both ``max_steps=`` and
``max_episode_steps=``; ``gymnasium.make_vec`` passes ``max_episode_steps`` to
the vector env, where an explicit ``max_steps`` wins).  Domain randomisation
draws each episode's mass, inertia, rotor limit and drag from
:data:`DOMAIN_RANDOMISATION` ranges (one more ``rng.random(4)`` call after the
start state).  Gusts (``gusts=True`` or a dict of ranges) give each episode
one gust drawn from :data:`GUSTS` (one more ``rng.random(4)`` call, after the
start and the vehicle): a constant force, no torque, for a while
(:func:`gust_ranges`); ``reset(options={"gust": g})`` imposes one.  Without
gusts nothing more is drawn, so the episodes are those of an env without them.

Seeding follows Gymnasium: ``reset(seed=s)`` of a single env, and
``reset(seed=s)`` of a vector env gives sub-environment i the seed ``s + i``
(or ``seed[i]`` for a list), after which each draws from its own generator.
So the vector env's sub-environment i gives exactly (bit for bit) the
episodes of a single env seeded ``s + i`` fed the same actions.

The real world's imperfections (:mod:`quad2d.envs.imperfections`): ``lag=``
(rotor time constant), ``delay=`` (transport delay), ``sensor_noise=`` (noisy
measurements; the observation is computed from an observed state),
``observation="estimate"`` (a Kalman filter's estimate instead) and
``reality=`` (a :class:`quad2d.reality.Vehicle` to fly), all off by default:
then the physics and the episodes are exactly those above.  Their draws come
after every other draw of an episode, from the same generator, so the vector
env's sub-environment i still equals the single env seeded ``s + i``.  With
``lag=``, ``delay=``, a vehicle with effects, or ``observation="estimate"``,
the physics is :class:`quad2d.envs.realphysics.RealBatch` (an array path).
With ``reality=`` the batch's parameters (``batch.nominal``, the
domain-randomisation centre, the action's ``F_max`` and :attr:`hover_action`)
are the vehicle's ``params``; ``params=`` stays the nominal model the Kalman
filter knows.  ``domain_randomisation=`` with ``reality=`` randomises around
the vehicle's params (factors on its m, I, F_max; drag drawn as usual).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..params import Params
from .core import QuadBatch, check_action, check_dt, check_whole
from .imperfections import Imperfections, Sensing, delay_steps
from .realphysics import RealBatch
from .render import draw_frame
from .task import Task

__all__ = ["QuadEnv", "QuadVectorEnv", "DOMAIN_RANDOMISATION", "randomisation_ranges", "GUSTS", "gust_ranges",
           "gust_force", "MAX_STEPS", "MAX_ENVS", "RESET_OPTIONS", "env_attr", "SHARED_ATTRS", "PER_ENV_ATTRS"]

#: Largest episode length (actions) the environments accept.
MAX_STEPS = 10**12
#: Largest number of sub-environments of a vector env.
MAX_ENVS = 10_000_000
#: The keys ``reset(options=...)`` accepts.
RESET_OPTIONS = ("state", "gust")

#: Default domain-randomisation ranges: factors on the nominal m, I and F_max,
#: and drag in N s/m, each drawn uniformly per episode.
DOMAIN_RANDOMISATION = {"m": (0.8, 1.2), "I": (0.8, 1.2), "F_max": (0.8, 1.2), "drag": (0.0, 0.1)}


def randomisation_ranges(domain_randomisation) -> np.ndarray | None:
    """The (4, 2) table of ranges for m, I, F_max (factors) and drag (N s/m), or None.

    Parameters
    ----------
    domain_randomisation : bool, dict or None
        ``False``/``None``: none; ``True``: :data:`DOMAIN_RANDOMISATION`; a
        dict: those ranges, with the defaults for the fields it leaves out.

    Returns
    -------
    ndarray, shape (4, 2), or None
    """
    if domain_randomisation is None or domain_randomisation is False:
        return None
    ranges = dict(DOMAIN_RANDOMISATION)
    if domain_randomisation is not True:
        if not isinstance(domain_randomisation, dict) or not set(domain_randomisation) <= set(ranges):
            raise ValueError(
                f"domain_randomisation must be True, False or a dict with keys among {sorted(ranges)}, "
                f"got {domain_randomisation!r}"
            )
        ranges.update(domain_randomisation)
    try:
        table = np.array([ranges[k] for k in ("m", "I", "F_max", "drag")], dtype=float)
    except (TypeError, ValueError):
        table = np.zeros(0)
    if table.shape != (4, 2):
        raise ValueError(f"domain_randomisation ranges must each be a (low, high) pair of numbers, got {ranges}")
    low, high = table[:, 0], table[:, 1]
    if not (np.all(np.isfinite(table)) and np.all(low <= high) and np.all(low[:3] > 0) and low[3] >= 0):
        raise ValueError(f"domain_randomisation ranges must be finite (low, high) pairs, positive factors, got {ranges}")
    return table


#: Default gusts, one per episode, each drawn uniformly: the size of the force as a
#: fraction of the nominal weight m g (its direction in the y-z plane uniform over
#: all angles), its start time after the episode's start (s) and its length (s).
#: The starts fall within a lap of the loop track (2.4 s time-optimal) and leave a
#: hover episode (5 s) time to recover.
GUSTS = {"size": (0.0, 0.3), "start": (0.0, 2.0), "duration": (0.2, 1.0)}


def gust_ranges(gusts) -> np.ndarray | None:
    """The (3, 2) table of ranges of a gust's size (fraction of m g), start (s) and duration (s), or None.

    Parameters
    ----------
    gusts : bool, dict or None
        ``False``/``None``: no gusts; ``True``: :data:`GUSTS`; a dict: those
        ranges (keys among ``"size"``, ``"start"``, ``"duration"``, each a
        ``(low, high)`` pair), with the defaults for the keys it leaves out.

    Returns
    -------
    ndarray, shape (3, 2), or None
    """
    if gusts is None or gusts is False:
        return None
    ranges = dict(GUSTS)
    if gusts is not True:
        if not isinstance(gusts, dict) or not set(gusts) <= set(ranges):
            raise ValueError(f"gusts must be True, False, None or a dict with keys among {sorted(ranges)}, "
                             f"got {gusts!r}")
        ranges.update(gusts)
    try:
        table = np.array([ranges[k] for k in ("size", "start", "duration")], dtype=float)
    except (TypeError, ValueError):
        table = np.zeros(0)
    if table.shape != (3, 2) or not (np.all(np.isfinite(table)) and np.all(table[:, 0] <= table[:, 1])
                                     and np.all(table[:, 0] >= 0.0)):
        raise ValueError(f"gusts ranges must be finite (low, high) pairs with 0 <= low <= high, got {ranges}")
    return table


def _draw_gusts(rngs, ranges, nominal: Params) -> np.ndarray:
    """Each episode's gust ``[d_y, d_z, t_start, duration]`` (N, N, s, s), shape (k, 4): one ``random(4)`` per generator."""
    r = np.array([rng.random(4) for rng in rngs]).reshape(len(rngs), 4)
    angle = 2.0 * np.pi * r[:, 0]
    size = (ranges[0, 0] + (ranges[0, 1] - ranges[0, 0]) * r[:, 1]) * nominal.m * nominal.g
    gusts = np.empty((len(rngs), 4))
    np.multiply(size, np.cos(angle), out=gusts[:, 0])
    np.multiply(size, np.sin(angle), out=gusts[:, 1])
    gusts[:, 2:] = ranges[1:, 0] + (ranges[1:, 1] - ranges[1:, 0]) * r[:, 2:]
    return gusts


def _check_gusts(gust, shape: tuple) -> np.ndarray:
    try:
        arr = np.array(gust, dtype=float)  # a copy
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != shape or not np.all(np.isfinite(arr)) or np.any(arr[..., 3] < 0.0):
        raise ValueError(f"options['gust'] must be finite gusts [d_y, d_z, t_start, duration] (N, N, s, s; "
                         f"duration >= 0) of shape {shape}")
    return arr


def gust_force(gust, t) -> np.ndarray:
    """The external force and torque of gusts at times t: on for ``t_start <= t < t_start + duration``.

    Parameters
    ----------
    gust : ndarray, shape (N, 4)
        ``[d_y, d_z, t_start, duration]`` per vehicle, N, N, s, s.
    t : float or ndarray, shape (N,)
        Time since each episode's start, s.

    Returns
    -------
    ndarray, shape (N, 3)
        ``[d_y, d_z, d_phi]`` (N, N, N m); a gust has no torque.
    """
    on = (t >= gust[:, 2]) & (t < gust[:, 2] + gust[:, 3])
    d = np.zeros((gust.shape[0], 3))
    d[:, :2] = np.where(on[:, None], gust[:, :2], 0.0)
    return d


def _draw_vehicles(rngs, ranges, nominal: Params) -> np.ndarray:
    """Each episode's ``m, I, F_max, drag`` from the ranges, shape (k, 4): one ``random(4)`` per generator."""
    r = ranges[:, 0] + (ranges[:, 1] - ranges[:, 0]) * np.array([rng.random(4) for rng in rngs]).reshape(len(rngs), 4)
    r[:, 0] *= nominal.m
    r[:, 1] *= nominal.I
    r[:, 2] *= nominal.F_max
    return r


def _draw_episodes(rngs, task, ranges, gust_ranges, nominal: Params) -> tuple:
    """Starts (k, 6), vehicles (k, 4) or None, gusts (k, 4) for k episodes, one generator each.

    Each generator draws in the same order, start, vehicle, gust, whether it is
    a single env's or one of a vector env's: so they give the same episodes.
    """
    starts = task.sample_starts(rngs)
    vehicles = None if ranges is None else _draw_vehicles(rngs, ranges, nominal)
    gusts = np.zeros((len(rngs), 4)) if gust_ranges is None else _draw_gusts(rngs, gust_ranges, nominal)
    return starts, vehicles, gusts


def _check_states(x0, shape: tuple, l: float) -> np.ndarray:
    try:
        arr = np.array(x0, dtype=float)  # a copy
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"options['state'] must be finite states [y, z, phi, y_dot, z_dot, phi_dot] of shape {shape}")
    lowest = arr[..., 1] - l * np.abs(np.sin(arr[..., 2]))
    if np.any(lowest < 0.0):
        raise ValueError("options['state'] must start every vehicle above the ground: z - l |sin(phi)| >= 0 "
                         f"(l = {l} m), got a lowest point at {float(np.min(lowest))!r} m")
    return arr


def _check_task(task) -> None:
    if not isinstance(task, Task):
        raise ValueError(f"task must implement quad2d.envs.task.Task (sample_starts, restart, advance, observe, "
                         f"reward, terminated, info, observation_space), got {type(task).__name__}")


def _check_options(options) -> dict:
    """``reset``'s options as a dict (None: empty), or raise ValueError."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"reset(options=...) must be None or a dict with keys among {list(RESET_OPTIONS)}, "
                         f"got {options!r}")
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(f"reset(options=...): unknown keys {sorted(map(str, unknown))}; "
                         f"the keys are {list(RESET_OPTIONS)}")
    return options


def _check_seed(seed):
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise ValueError(f"seed must be None or a whole number >= 0, got {seed!r}")
    return None if seed is None else int(seed)


def _episode_steps(max_steps, max_episode_steps, default: int):
    """The episode length of a vector env: ``max_steps`` if given, else Gymnasium's ``max_episode_steps``, else default."""
    if max_steps is not None:
        return max_steps
    return default if max_episode_steps is None else max_episode_steps


def _check_whole(value, name: str, least: int = 1, most: int | None = None) -> int:
    return check_whole(value, name, least, most)


def _make_batch(n: int, params, action_mode, dt, substeps, gap: Imperfections) -> QuadBatch:
    """The physics of an env: the fast :class:`QuadBatch`, or a :class:`RealBatch` when imperfections need it."""
    nominal = Params.realistic() if params is None else params
    flown = gap.vehicle.params if gap.vehicle is not None else nominal
    substeps = _check_whole(substeps, "substeps")
    if not (gap.physics or gap.observation == "estimate"):
        return QuadBatch(n, flown, action_mode, dt, substeps)
    longest = 0 if gap.delay is None else delay_steps(gap.delay.high, check_dt(dt))
    return RealBatch(n, flown, action_mode, dt, substeps, longest, gap.vehicle)


def _imperfections(task, params, lag, delay, sensor_noise, observation, reality) -> Imperfections:
    """The parsed options, with a check that the task can observe a state other than the true one."""
    nominal = Params.realistic() if params is None else params
    gap = Imperfections(lag, delay, sensor_noise, observation, reality, nominal)
    if gap.noise is not None and not callable(getattr(task, "observe_state", None)):
        raise ValueError(f"sensor noise needs a task with observe_state(batch, x) (the observation of given "
                         f"states); {type(task).__name__} has none")
    return gap


class _Imperfect:
    """What the single and the vector env share of the imperfections: per-episode draws, sensing, views."""

    batch: QuadBatch
    task: Task
    gap: Imperfections
    _sensing: Sensing | None

    @property
    def nominal_params(self) -> Params:
        """The nominal vehicle (one vehicle's :class:`~quad2d.params.Params`): the centre of domain randomisation,
        the ``F_max`` (N) that maps actions to thrusts, and the vehicle of :attr:`hover_action`."""
        return self.batch.nominal

    @property
    def flown_params(self) -> Params:
        """The parameters flown in the present episode(s) (per vehicle in a vector env; the nominal ones for all
        unless randomised or set)."""
        return self.batch.params

    @property
    def action_mode(self) -> str:
        """The meaning of the actions, ``"rotors"`` or ``"rate"`` (see :data:`quad2d.envs.ACTION_MODES`)."""
        return self.batch.action_mode

    def _setup_imperfections(self, n: int, params) -> None:
        self._lag, self._delay, self._scale = np.zeros(n), np.zeros(n), np.zeros(n)
        self._delay_steps = np.zeros(n, dtype=np.int64)
        self._sensing = None
        if self.gap.noise is not None:
            assert self.gap.sensors is not None
            self._sensing = Sensing(n, self.gap.sensors, self.gap.observation, self.batch.control_period,
                                    Params.realistic() if params is None else params)

    def _restart_imperfections(self, index, rngs) -> None:
        """Draw the episodes' lag, delay, noise scale and gyro bias (after every other draw)."""
        lag, delay, scale, bias = self.gap.draw(rngs)
        steps = np.array([delay_steps(d, self.batch.dt) for d in delay.tolist()], dtype=np.int64)
        self._lag[index], self._delay[index], self._scale[index] = lag, delay, scale
        self._delay_steps[index] = steps
        if isinstance(self.batch, RealBatch):
            self.batch.restart(index, lag, steps)
        if self._sensing is not None:
            self._sensing.restart(index, scale, bias)

    def _observe(self, index, rngs) -> np.ndarray:
        """Observations of all N (those of ``index`` measured now, when the sensors are noisy)."""
        if self._sensing is None:
            return self.task.observe(self.batch)
        command = self.batch.command if isinstance(self.batch, RealBatch) else None
        self._sensing.sense(self.batch._X, rngs, index, command)
        return self.task.observe_state(self.batch, self._sensing.observed)  # type: ignore[attr-defined]


class QuadEnv(_Imperfect, gym.Env):
    """One vehicle and a task, as a Gymnasium environment (see the module docstring).

    Parameters
    ----------
    task : object
        The task (observation, reward, termination).
    params : Params, optional
        The vehicle (default: :meth:`Params.realistic`).
    action_mode : {"rotors", "rate"}
        See :mod:`quad2d.envs.core`.
    dt : float
        Physics step, s.
    substeps : int
        Physics steps per action.
    max_steps : int
        Actions per episode before truncation.
    domain_randomisation : bool or dict, optional
        See :func:`randomisation_ranges`.
    render_mode : {None, "rgb_array"}
    gusts : bool or dict, optional
        A gust per episode (see :func:`gust_ranges`).
    lag : float or (float, float), optional
        Rotor time constant, s, in [0, 0.2], or a range drawn per episode
        (:mod:`quad2d.envs.imperfections`); None: instant rotors.
    delay : float or (float, float), optional
        Transport delay from action to rotors, s, in [0, 0.06] (rounded up to
        whole physics steps), or a range; None: none.
    sensor_noise : Sensors, float or (float, float), optional
        Noisy sensors: a :class:`quad2d.sensors.Sensors`, or a scale in [0, 10] on
        ``Sensors()``'s standard deviations (its mean gyro bias kept); the
        observation is then computed from the observed state.  None: exact.
    observation : {"state", "estimate"}
        With noisy sensors: the observed state by finite differences, or a
        Kalman filter's estimate.
    reality : quad2d.reality.Vehicle, optional
        The vehicle flown, with its effects, lag, delay and sensors (not
        together with ``lag``, ``delay``, ``sensor_noise``).

    Attributes
    ----------
    gust : ndarray, shape (4,)
        The episode's gust ``[d_y, d_z, t_start, duration]`` (N, N, s, s); zeros: none.
    gap : Imperfections
        The parsed imperfection options.
    episode_lag, episode_delay, episode_delay_steps, noise_scale, observed_state, measurement
        The episode's drawn imperfections and what the sensors made of the state (properties).
    state, hover_action, control_period, episode_time, vehicle_params, applied_input
        What a controller or a learner may read besides ``reset``/``step`` (properties; through
        wrappers with :func:`env_attr` or ``env.get_wrapper_attr``).
    nominal_params, flown_params, action_mode
        The nominal vehicle, the vehicle flown and the action mode (properties).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=250,
                 domain_randomisation=None, render_mode=None, gusts=None, lag=None, delay=None, sensor_noise=None,
                 observation="state", reality=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        _check_task(task)
        self.task = task
        self.gap = _imperfections(task, params, lag, delay, sensor_noise, observation, reality)
        self.batch = _make_batch(1, params, action_mode, dt, substeps, self.gap)
        self._setup_imperfections(1, params)
        self.max_steps = _check_whole(max_steps, "max_steps", 1, MAX_STEPS)
        self.ranges = randomisation_ranges(domain_randomisation)
        self.gust_ranges = gust_ranges(gusts)
        self.gust = np.zeros(4)
        self._needs_reset = True
        self._step_one = None if self.gap.active else getattr(task, "step_one", None)
        self._gusty = self.gust_ranges is not None  # whether the steps apply gusts (also once one is imposed)
        self.render_mode = render_mode
        self.observation_space = task.observation_space
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self.batch.control_period))
        self._elapsed = 0

    @property
    def state(self) -> np.ndarray:
        """The vehicle's state ``[y, z, phi, y_dot, z_dot, phi_dot]``, shape (6,) (a copy)."""
        return self.batch.state[0]

    @property
    def hover_action(self) -> np.ndarray:
        """The action that holds the nominal vehicle still and level, shape (2,) (see :class:`QuadBatch`)."""
        return self.batch.hover_action

    @property
    def control_period(self) -> float:
        """Time between actions, s."""
        return self.batch.control_period

    @property
    def episode_time(self) -> float:
        """Time since the episode's start, s (actions taken times the control period)."""
        return self._elapsed * self.batch.control_period

    @property
    def vehicle_params(self) -> np.ndarray:
        """The episode's ``m, I, F_max, drag`` (kg, kg m^2, N, N s/m), shape (4,) (a copy)."""
        return self.batch.vehicle_params[0]

    @property
    def applied_input(self) -> np.ndarray:
        """The input ``[u1, u2]`` (N: total thrust, and thrust difference ``F1 - F2``) applied in the last physics
        step, shape (2,) (a copy; zeros after ``reset``)."""
        return self.batch.u[0]

    @property
    def episode_lag(self) -> float:
        """The episode's rotor time constant, s (0: instant rotors)."""
        return float(self._lag[0])

    @property
    def episode_delay(self) -> float:
        """The episode's transport delay, s, as drawn (flown rounded up: :attr:`episode_delay_steps`)."""
        return float(self._delay[0])

    @property
    def episode_delay_steps(self) -> int:
        """The episode's transport delay in physics steps (``ceil(delay / dt)``)."""
        return int(self._delay_steps[0])

    @property
    def noise_scale(self) -> float:
        """The episode's sensor-noise scale (1 for a given Sensors; 0: exact sensors)."""
        return float(self._scale[0])

    @property
    def observed_state(self) -> np.ndarray | None:
        """The state the last observation was computed from, shape (6,) (a copy); None with exact sensors."""
        return None if self._sensing is None else self._sensing.observed[0].copy()

    @property
    def measurement(self) -> np.ndarray | None:
        """The last measurement ``[y, z, phi, gyro]`` (m, m, rad, rad/s), shape (4,) (a copy); None if exact."""
        return None if self._sensing is None else self._sensing.measurement[0].copy()

    def _info(self) -> dict:
        return {k: float(v[0]) for k, v in self.task.info(self.batch).items()}

    def reset(self, *, seed=None, options=None):
        """Start an episode (Gymnasium's ``reset``).

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator.
        options : dict, optional
            ``{"state": x0}`` starts from the state x0 (6,) instead of a
            random one (the generator draws the start all the same);
            ``{"gust": g}`` imposes the gust ``g = [d_y, d_z, t_start,
            duration]`` (N, N, s, s) on this episode (drawn all the same
            when gusts are on).

        Returns
        -------
        observation : ndarray, float32
        info : dict
        """
        options = _check_options(options)
        state = _check_states(options["state"], (6,), self.batch.nominal.l) if "state" in options else None
        gust = _check_gusts(options["gust"], (4,)) if "gust" in options else None
        super().reset(seed=_check_seed(seed))
        # The start is drawn all the same, so the draws after it do not move.
        starts, vehicles, gusts = _draw_episodes([self.np_random], self.task, self.ranges, self.gust_ranges,
                                                 self.batch.nominal)
        x0 = starts[0] if state is None else state
        if vehicles is not None:
            self.batch.set_params([0], vehicles)
        self.gust = gusts[0]
        if gust is not None:
            self.gust, self._gusty = gust, True
        self.batch.set_state(np.array([0]), x0[None])
        self.batch.u = np.zeros((1, 2))
        self._elapsed = 0
        self._needs_reset = False
        self._restart_task()
        if self.gap.active:
            self._restart_imperfections(np.array([0]), [self.np_random])
            return self._observe(np.array([0]), [self.np_random])[0], self._info()
        return self.task.observe(self.batch)[0], self._info()

    def _restart_task(self) -> None:
        """Let the task forget the last episode."""
        self.task.restart(self.batch, np.array([0]))

    def step(self, action):
        """Apply an action for one control period (Gymnasium's ``step``).

        Parameters
        ----------
        action : array_like, shape (2,)
            Floating-point numbers in [-1, 1] (see :data:`quad2d.envs.ACTION_MODES`).

        Returns
        -------
        observation, reward, terminated, truncated, info

        Raises
        ------
        gymnasium.error.ResetNeeded
            Before the first ``reset``.
        ValueError
            On a bad action.
        """
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step(): the environment has no episode yet")
        a = check_action(action, (2,))[None]
        if self._gusty:
            self.batch.d = gust_force(self.gust[None], self._elapsed * self.batch.control_period)
        self.batch.advance(a)
        self.task.advance(self.batch, a)
        self._elapsed += 1
        if self._step_one is not None:  # the task's float path: the same numbers, less overhead
            obs, reward, terminated, info = self._step_one(self.batch)
        else:
            obs = self._observe(np.array([0]), [self.np_random])[0]
            reward = float(self.task.reward(self.batch, a)[0])
            terminated = bool(self.task.terminated(self.batch)[0])
            info = self._info()
        truncated = (not terminated) and self._elapsed >= self.max_steps
        return obs, reward, terminated, truncated, info

    def render(self):
        """An RGB frame of the vehicle, shape (H, W, 3), uint8 (``render_mode="rgb_array"``)."""
        if self.render_mode != "rgb_array":
            return None
        return draw_frame(self.batch, 0, self.task)


class QuadVectorEnv(_Imperfect, VectorEnv):
    """N vehicles and a task as one native Gymnasium vector environment.

    All N vehicles are stepped at once (no loop over environments); only the
    sub-environments being reset draw their new start one by one, from their
    own generators.  Autoreset mode: ``SAME_STEP``: when a sub-environment's
    episode ends, the observation returned is already that of its next
    episode, and ``infos["final_obs"]``/``infos["final_info"]`` (with the
    masks ``infos["_final_obs"]``/``infos["_final_info"]``) hold the last
    observation and info of the episode that ended (``infos`` is empty in
    steps where no episode ends: the per-step info of the single env is
    left out, for speed; ``reset`` returns it).

    Parameters
    ----------
    task : object
        The task.
    num_envs : int
        Number of sub-environments N.
    params, action_mode, dt, substeps, max_steps, domain_randomisation, render_mode, gusts : see QuadEnv
        As for :class:`QuadEnv` (``render_mode`` must be None).
    lag, delay, sensor_noise, observation, reality : see QuadEnv
        The imperfections, drawn per sub-environment and episode.

    Attributes
    ----------
    batch : QuadBatch
        The N vehicles (its ``params``, ``u``, ``set_params`` are for evaluation code).
    task : Task
        The task.
    max_steps : int
        Actions per episode before truncation.
    state : ndarray, shape (N, 6)
        The present states (a copy).
    hover_action, control_period, elapsed_steps, episode_time, vehicle_params, applied_input
        What a learner may read besides ``reset``/``step`` (properties; through wrappers with :func:`env_attr`).
    nominal_params, flown_params, action_mode
        The nominal vehicle, the vehicles flown and the action mode (properties).
    gust : ndarray, shape (N, 4)
        Each sub-environment's gust of its present episode (see :class:`QuadEnv`).
    final_states : ndarray, shape (N, 6)
        Last state of each sub-environment's latest finished episode.
    np_random, np_random_seed : tuple
        The sub-environments' generators and their seeds, N of each (as Gymnasium's ``SyncVectorEnv``).
    gap : Imperfections
        The parsed imperfection options.
    episode_lag, episode_delay, episode_delay_steps, noise_scale, observed_state, measurement
        Each sub-environment's drawn imperfections, shape (N,), observed states (N, 6) and measurements
        (N, 4) (properties).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, task, num_envs=1, params=None, action_mode="rotors", dt=0.01, substeps=2, max_steps=250,
                 domain_randomisation=None, render_mode=None, gusts=None, lag=None, delay=None, sensor_noise=None,
                 observation="state", reality=None):
        if render_mode is not None:
            raise ValueError("the vector environments do not render; use the single env with render_mode='rgb_array'")
        self.num_envs = _check_whole(num_envs, "num_envs", 1, MAX_ENVS)
        _check_task(task)
        self.task = task
        self.gap = _imperfections(task, params, lag, delay, sensor_noise, observation, reality)
        self.batch = _make_batch(self.num_envs, params, action_mode, dt, substeps, self.gap)
        self._setup_imperfections(self.num_envs, params)
        self.max_steps = _check_whole(max_steps, "max_steps", 1, MAX_STEPS)
        self.ranges = randomisation_ranges(domain_randomisation)
        self.gust_ranges = gust_ranges(gusts)
        self.gust = np.zeros((self.num_envs, 4))
        self._gusty = self.gust_ranges is not None
        self.render_mode = None
        self.single_observation_space = task.observation_space
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self.batch.control_period))
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._rngs: list | None = None
        self._seeds: list[int] = []
        self._needs_reset = True
        self.final_states = np.full((self.num_envs, 6), np.nan)

    @property
    def state(self) -> np.ndarray:
        """The states of the N vehicles, shape (N, 6) (a copy)."""
        return self.batch.state

    @property
    def hover_action(self) -> np.ndarray:
        """The action that holds the nominal vehicle still and level, shape (2,) (see :class:`QuadBatch`)."""
        return self.batch.hover_action

    @property
    def control_period(self) -> float:
        """Time between actions, s."""
        return self.batch.control_period

    @property
    def elapsed_steps(self) -> np.ndarray:
        """Actions taken in each sub-environment's present episode, shape (N,) (a copy)."""
        return self._elapsed.copy()

    @property
    def episode_time(self) -> np.ndarray:
        """Time since each sub-environment's episode started, s, shape (N,)."""
        return self._elapsed * self.batch.control_period

    @property
    def vehicle_params(self) -> np.ndarray:
        """Each sub-environment's ``m, I, F_max, drag`` (kg, kg m^2, N, N s/m), shape (N, 4) (a copy)."""
        return self.batch.vehicle_params

    @property
    def applied_input(self) -> np.ndarray:
        """The inputs ``[u1, u2]`` (N: total thrust, and thrust difference ``F1 - F2``) applied in the last physics
        step, shape (N, 2) (a copy; zeros after ``reset``)."""
        return self.batch.u

    def set_vehicle_params(self, index, values) -> None:
        """Give the sub-environments ``index`` their own vehicle until the next draw.

        Without domain randomisation the values are kept across resets (a
        reset draws no vehicle); with it, each new episode draws its own.

        Parameters
        ----------
        index : array_like of int
            Sub-environments, each in ``[0, num_envs)``.
        values : array_like, shape (len(index), 4)
            Mass (kg), inertia (kg m^2), rotor limit (N) and drag (N s/m) of each.

        Raises
        ------
        ValueError
            On an index out of range, a shape other than (len(index), 4), or a
            value that is not finite, positive (m, I, F_max) or >= 0 (drag).
        """
        idx = np.asarray(index)
        if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer) or np.any((idx < 0) | (idx >= self.num_envs)):
            raise ValueError(f"index must be a 1-D array of whole numbers in [0, {self.num_envs}), got {index!r}")
        vals = np.asarray(values, dtype=float)
        if vals.shape != (idx.size, 4):
            raise ValueError(f"values must have shape ({idx.size}, 4) (m, I, F_max, drag per sub-environment), "
                             f"got {vals.shape}")
        self.batch.set_params(idx, vals)

    @property
    def episode_lag(self) -> np.ndarray:
        """Each sub-environment's rotor time constant this episode, s, shape (N,) (a copy)."""
        return self._lag.copy()

    @property
    def episode_delay(self) -> np.ndarray:
        """Each sub-environment's transport delay this episode, s, as drawn, shape (N,) (a copy)."""
        return self._delay.copy()

    @property
    def episode_delay_steps(self) -> np.ndarray:
        """Each sub-environment's delay in physics steps, shape (N,) (a copy)."""
        return self._delay_steps.copy()

    @property
    def noise_scale(self) -> np.ndarray:
        """Each sub-environment's sensor-noise scale this episode, shape (N,) (a copy)."""
        return self._scale.copy()

    @property
    def observed_state(self) -> np.ndarray | None:
        """The states the last observations were computed from, shape (N, 6) (a copy); None with exact sensors."""
        return None if self._sensing is None else self._sensing.observed.copy()

    @property
    def measurement(self) -> np.ndarray | None:
        """The last measurements ``[y, z, phi, gyro]`` (m, m, rad, rad/s), shape (N, 4) (a copy); None if exact."""
        return None if self._sensing is None else self._sensing.measurement.copy()

    def _seed(self, seed) -> None:
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            if not isinstance(seed, (list, tuple, np.ndarray)):
                raise ValueError(f"seed must be None, a whole number or a list of {n} whole numbers, got {seed!r}")
            seeds = [_check_seed(s) for s in list(seed)]
            if len(seeds) != n:
                raise ValueError(f"reset(seed=...) needs one seed per sub-environment ({n}), got {len(seeds)}")
        pairs = [seeding.np_random(s) for s in seeds]
        self._rngs = [rng for rng, _ in pairs]
        self._seeds = [int(s) for _, s in pairs]

    @property  # type: ignore[override]
    def np_random(self) -> tuple:
        """The sub-environments' generators, a tuple of N :class:`numpy.random.Generator`.

        What Gymnasium's ``SyncVectorEnv.np_random`` gives (a tuple, one per
        sub-environment): sub-environment i draws its starts, vehicles, gusts
        and imperfections from the i-th.  Seeded by ``reset(seed=...)``;
        before the first seeded reset, from fresh entropy (drawn on first use,
        as Gymnasium does), which a ``reset()`` without seed then keeps.
        Setting it (a sequence of N generators) replaces them; their seeds are
        then unknown (-1), as Gymnasium's ``Env.np_random`` setter says.
        """
        if self._rngs is None:
            self._seed(None)
        assert self._rngs is not None
        return tuple(self._rngs)

    @np_random.setter
    def np_random(self, value) -> None:
        rngs = list(value) if isinstance(value, (list, tuple)) else []
        if len(rngs) != self.num_envs or not all(isinstance(r, np.random.Generator) for r in rngs):
            raise ValueError(f"np_random must be a sequence of {self.num_envs} numpy.random.Generator "
                             f"(one per sub-environment), got {value!r}")
        self._rngs, self._seeds = rngs, [-1] * self.num_envs

    @property
    def np_random_seed(self) -> tuple:  # type: ignore[override]
        """The seeds of the sub-environments' generators, a tuple of N ints (-1 where unknown).

        Sub-environment i's seed is ``seed + i`` after ``reset(seed=seed)``
        (as Gymnasium's ``SyncVectorEnv.np_random_seed`` reports).
        """
        if self._rngs is None:
            self._seed(None)
        return tuple(self._seeds)

    def _restart(self, index: np.ndarray) -> None:
        """New episodes for the sub-environments ``index``, each from its own generator."""
        rngs = self._rngs
        assert rngs is not None  # seeded by reset
        starts, vehicles, gusts = _draw_episodes([rngs[i] for i in index], self.task, self.ranges, self.gust_ranges,
                                                 self.batch.nominal)
        if vehicles is not None:
            self.batch.set_params(index, vehicles)
        self.gust[index] = gusts
        self.batch.set_state(index, starts)
        self._elapsed[index] = 0
        self._restart_task(index)
        if self.gap.active:
            self._restart_imperfections(index, [rngs[i] for i in index])

    def _restart_task(self, index: np.ndarray) -> None:
        """Let the task forget the episodes ``index`` ended."""
        self.task.restart(self.batch, index)

    def reset(self, *, seed=None, options=None):
        """Start an episode in every sub-environment (Gymnasium's ``reset``).

        Parameters
        ----------
        seed : int or list of int, optional
            Sub-environment i gets ``seed + i`` (or ``seed[i]``).
        options : dict, optional
            ``{"state": x0}`` starts from the states x0 (N, 6) instead of
            random ones (the generators draw the starts all the same);
            ``{"gust": g}`` imposes the gusts g (N, 4) on these episodes
            (see :meth:`QuadEnv.reset`).

        Returns
        -------
        observations : ndarray, shape (N, obs_dim), float32
        infos : dict
        """
        options = _check_options(options)
        n = self.num_envs
        state = _check_states(options["state"], (n, 6), self.batch.nominal.l) if "state" in options else None
        gust = _check_gusts(options["gust"], (n, 4)) if "gust" in options else None
        if seed is not None or self._rngs is None:
            self._seed(seed)
        self._needs_reset = False
        self._restart(np.arange(n))
        if state is not None:
            self.batch.set_state(np.arange(n), state)
            self._restart_task(np.arange(n))
        if gust is not None:
            self.gust, self._gusty = gust, True
        self.batch.u = np.zeros((n, 2))
        return self._observe(np.arange(n), self._rngs), self._infos(self.task.info(self.batch))

    def _infos(self, info: dict, mask=None) -> dict:
        mask = np.ones(self.num_envs, dtype=bool) if mask is None else mask
        out = {}
        for k, v in info.items():
            out[k] = v
            out["_" + k] = mask
        return out

    def step(self, actions):
        """Apply one action per sub-environment for one control period (Gymnasium's ``step``).

        Parameters
        ----------
        actions : array_like, shape (N, 2)
            Floating-point numbers in [-1, 1].

        Returns
        -------
        observations, rewards, terminations, truncations, infos
            As described in the class docstring (autoreset ``SAME_STEP``).

        Raises
        ------
        gymnasium.error.ResetNeeded
            Before the first ``reset``.
        ValueError
            On bad actions.
        """
        if self._needs_reset or self._rngs is None:
            raise gym.error.ResetNeeded("call reset() before step(): the vector environment has no episodes yet")
        a = check_action(actions, (self.num_envs, 2))
        if self._gusty:
            self.batch.d = gust_force(self.gust, self._elapsed * self.batch.control_period)
        self.batch.advance(a)
        self.task.advance(self.batch, a)
        self._elapsed += 1
        obs = self._observe(np.arange(self.num_envs), self._rngs)
        reward = self.task.reward(self.batch, a)
        terminated = self.task.terminated(self.batch)
        truncated = ~terminated & (self._elapsed >= self.max_steps)
        infos = {}
        done = terminated | truncated
        if done.any():
            index = np.flatnonzero(done)
            infos["final_obs"], infos["_final_obs"] = obs.copy(), done
            infos["final_info"], infos["_final_info"] = self._infos(self.task.info(self.batch), done), done
            self.final_states[index] = self.batch.state[index]
            self._restart(index)
            obs[index] = self._observe(index, self._rngs)[index]
        return obs, reward, terminated, truncated, infos


#: Attributes that :func:`env_attr` reads once from a vector env of single envs (the same in every sub-env).
SHARED_ATTRS = ("hover_action", "control_period", "nominal_params", "action_mode", "max_steps")
#: Attributes that :func:`env_attr` stacks, sub-env by sub-env, from a vector env of single envs.
PER_ENV_ATTRS = ("state", "episode_time", "vehicle_params", "applied_input", "episode_lag", "episode_delay",
                 "episode_delay_steps", "noise_scale", "observed_state", "measurement")


def env_attr(env, name: str):
    """A public attribute of a quad2d env, read through any wrappers around it.

    Gymnasium 1.x wrappers do not forward attributes (``VectorWrapper`` has
    no ``__getattr__``); this walks the wrappers from the outside in, as
    :meth:`gymnasium.Env.get_wrapper_attr` does for single envs, and returns
    the first definition found, so a wrapper that defines the attribute
    itself is heard.  A Gymnasium vector env of single quad2d envs
    (``gymnasium.make_vec(..., vectorization_mode="sync")`` or ``"async"``)
    is read through its ``get_attr``: the names of :data:`SHARED_ATTRS` from
    the first sub-env, those of :data:`PER_ENV_ATTRS` stacked along a first
    axis of length N (None if the sub-envs report None).

    Parameters
    ----------
    env : gymnasium.Env or gymnasium.vector.VectorEnv
        A quad2d env, possibly wrapped.
    name : str
        A public attribute (no leading underscore), e.g. ``"hover_action"``,
        ``"state"``, ``"episode_time"``, ``"final_states"``.

    Returns
    -------
    object
        The attribute (for vector envs of single envs, see above).

    Raises
    ------
    ValueError
        On a private name (leading underscore).
    AttributeError
        If neither the env nor a wrapper has it (the message names the env).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import quad2d.envs
    >>> from quad2d.envs.base import env_attr
    >>> envs = gym.wrappers.vector.RecordEpisodeStatistics(quad2d.envs.make_vec("quad2d/Hover-v0", 4))
    >>> env_attr(envs, "hover_action").shape
    (2,)
    """
    if not isinstance(name, str) or not name or name.startswith("_"):
        raise ValueError(f"env_attr reads public attributes only (no leading underscore), got {name!r}")
    obj = env
    while True:
        if not isinstance(obj, (gym.Wrapper, gym.vector.VectorWrapper)) or name in _defined(obj):
            break
        obj = obj.env
    if isinstance(obj, gym.Env):
        return obj.get_wrapper_attr(name)
    if hasattr(obj, name):
        return getattr(obj, name)
    if not isinstance(obj, QuadVectorEnv) and callable(getattr(obj, "get_attr", None)):
        if name in SHARED_ATTRS:
            return obj.get_attr(name)[0]
        if name in PER_ENV_ATTRS:
            values = obj.get_attr(name)
            return None if any(v is None for v in values) else np.stack([np.asarray(v) for v in values])
    raise AttributeError(f"{type(obj).__name__} (inside {type(env).__name__}) has no public attribute {name!r}")


def _defined(wrapper) -> set:
    """The names a wrapper itself defines (its class's and its instance's), not those of Gymnasium's bases."""
    names = set(vars(wrapper))
    for cls in type(wrapper).__mro__:
        if cls.__module__.startswith("gymnasium.core") or cls.__module__.startswith("gymnasium.vector.vector_env"):
            break
        names.update(vars(cls))
    return names
