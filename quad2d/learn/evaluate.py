"""Evaluating a policy on many episodes at once: hover success, race laps.

:func:`evaluate` runs one episode in each of N sub-environments of the
native vector env (seeds ``seed, seed + 1, ...``: evaluation seeds below
:data:`TRAIN_SEED_BASE`, so never the starts the learners trained on) and
reports the success rate, the mean return and percentiles of the final
distance to the target.  On ``quad2d/Race-v0`` it hands over to
:func:`evaluate_race`: one lap per episode, nominal or perturbed (mass, gust),
with the gate pass, crash and finish rates and the lap-time distribution.  A
classical controller (e.g. LQR) is evaluated on the same starts through
:class:`ControllerPolicy`.
"""

from __future__ import annotations

import numpy as np

from .._checks import check_choice, check_memory, check_seed, whole_number
from ._threads import one_blas_thread
from .limits import MAX_MEMORY, env_bytes, network_bytes

__all__ = ["evaluate", "evaluate_race", "rollout", "ControllerPolicy", "TRAIN_SEED_BASE", "PERTURBATIONS",
           "MASS_ERROR", "make_vec", "vector_env", "env_identity", "check_evaluation", "EVAL_SEED_PURPOSE",
           "OBSERVE"]

#: Training draws its start seeds at or above this; evaluation seeds lie below it.
TRAIN_SEED_BASE = 10**6
#: The perturbations :func:`evaluate_race` knows.
PERTURBATIONS = ("none", "mass", "gust", "both")
#: Largest relative mass error of the ``"mass"`` perturbation (0.1: the masses spread over 0.9 m to 1.1 m).
MASS_ERROR = 0.1
#: Options of the environment that set training conditions; a race evaluation sets its own.
_TRAINING_ONLY = ("domain_randomisation", "gusts")


def make_vec(env_id: str, num_envs: int, env_kwargs=None):
    """The native vector env of a quad2d id, unwrapped (imports gymnasium and :mod:`quad2d.envs`).

    Parameters
    ----------
    env_id : str
    num_envs : int
    env_kwargs : dict, optional

    Returns
    -------
    quad2d.envs.QuadVectorEnv

    Raises
    ------
    ValueError
        On a bad count, options other than a dict, options the env refuses,
        or more sub-environments than :data:`quad2d.learn.limits.MAX_MEMORY`
        holds (checked before any is built).
    """
    from .. import envs

    num_envs = whole_number(num_envs, "num_envs")
    check_memory(env_bytes(num_envs), f"{num_envs} sub-environments", MAX_MEMORY)
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a dict of environment options, got {type(env_kwargs).__name__}")
    try:
        return envs.make_vec(env_id, num_envs, **dict(env_kwargs or {}))
    except TypeError as err:  # an option the env's constructor does not take
        raise ValueError(f"{env_id} does not take these options {sorted(env_kwargs or {})}: {err}") from None


#: Keys of a vector env's ``spec.kwargs`` that are Gymnasium's own, not environment options.
_GYM_KWARGS = ("max_episode_steps", "num_envs", "vectorization_mode", "vector_kwargs", "render_mode")


def vector_env(env, num_envs=None, env_kwargs=None, what: str = "this learner"):
    """The vector env to run: the native one of an id, or a given ``gymnasium.vector.VectorEnv`` as it is.

    Parameters
    ----------
    env : str or gymnasium.vector.VectorEnv
        A quad2d id (then :func:`make_vec` builds the native env), or a
        vector env: native, in Gymnasium's vector wrappers or a user's own,
        or ``gymnasium.make_vec(..., vectorization_mode="sync")`` of single
        quad2d envs; its autoreset mode must be ``SAME_STEP``.
    num_envs : int, optional
        Sub-environments needed (a given env must have exactly these).
    env_kwargs : dict, optional
        Options for an id (none may be given with an env object: it has its own).
    what : str
        Who asks, for the messages.

    Returns
    -------
    gymnasium.vector.VectorEnv

    Raises
    ------
    ValueError
        On an object that is neither, a count that differs, options given
        with an env object, or an autoreset mode other than ``SAME_STEP``.
    """
    if isinstance(env, str):
        return make_vec(env, num_envs, env_kwargs)
    from gymnasium.vector import AutoresetMode

    from ._validate import check_env_object

    check_env_object(env, env_kwargs, what)
    if num_envs is not None and env.num_envs != num_envs:
        raise ValueError(f"{what} needs {num_envs} sub-environments, but the given env has {env.num_envs}")
    mode = (env.metadata or {}).get("autoreset_mode")
    if mode not in (AutoresetMode.SAME_STEP, AutoresetMode.SAME_STEP.value):
        raise ValueError(f"{what} reads the last observation of an episode in the step that ends it "
                         f"(infos['final_obs']): the env's autoreset mode must be SAME_STEP, got {mode!r}; e.g. "
                         "gymnasium.make_vec(id, n, vectorization_mode='sync', "
                         "vector_kwargs={'autoreset_mode': gymnasium.vector.AutoresetMode.SAME_STEP})")
    return env


def env_identity(env, env_kwargs=None) -> tuple:
    """The id and options a policy records for ``env`` (an id with its options, or a vector env's spec).

    Parameters
    ----------
    env : str or gymnasium.vector.VectorEnv
    env_kwargs : dict, optional
        The options given with an id.

    Returns
    -------
    env_id : str
    env_kwargs : dict
        For an env object, its spec's options without Gymnasium's own keys.

    Raises
    ------
    ValueError
        For an env object without a quad2d spec.
    """
    if isinstance(env, str):
        return env, dict(env_kwargs or {})
    from ..envs import ENV_IDS

    spec = env.spec
    if spec is None or spec.id not in ENV_IDS:
        raise ValueError(f"the given {type(env).__name__} has no quad2d spec (env.spec.id in {list(ENV_IDS)}): "
                         "build it with gymnasium.make_vec or quad2d.envs.make_vec")
    return spec.id, {k: v for k, v in dict(spec.kwargs or {}).items() if k not in _GYM_KWARGS}


def _attr(envs, name: str):
    from ..envs import env_attr

    return env_attr(envs, name)


#: What :class:`ControllerPolicy` can give its controller: the true state, or what the observation reports of it.
OBSERVE = ("true", "sensed")


class ControllerPolicy:
    """A quad2d controller (``u = ctrl(t, x)``) acting through a vector env's rotor actions.

    It reads the true states from the env (or, with ``observe="sensed"``,
    the states the env's observations were computed from: the sensors'
    observed state or the Kalman filter's estimate when the env has
    ``sensor_noise=``; the true state when its sensors are exact) and converts the thrusts it asks
    for into rotor commands in [-1, 1] (``action_mode="rotors"`` only) with the
    nominal vehicle's rotor limit: on a perturbed vehicle (domain
    randomisation) it knows no more than a learned policy does, so a rotor
    whose own limit is lower gives less thrust than the controller asked for.  The
    time ``t`` it passes is that of the episodes started by the last reset
    (s; the episodes of an evaluation run in step).

    Parameters
    ----------
    controller : callable
        ``u = controller(t, x)`` for x of shape (N, 6), u of shape (N, 2) in N.
    observe : {"true", "sensed"}
        Which state the controller is given (see above); default ``"true"``.

    Notes
    -----
    The env (set by :func:`rollout`, or by hand as ``policy.env``) is read
    through :func:`quad2d.envs.env_attr` only, so it may be wrapped.
    """

    def __init__(self, controller, observe: str = "true"):
        if not callable(controller):
            raise ValueError(f"controller must be callable as u = controller(t, x), got {type(controller).__name__}")
        self.controller = controller
        self.observe = check_choice(observe, "observe", OBSERVE)
        self.env = None

    def act(self, obs) -> np.ndarray:
        """Rotor commands for the env's current states.

        Parameters
        ----------
        obs : ndarray
            Ignored (the controller reads the states).
        """
        envs = self.env
        if envs is None:
            raise ValueError("ControllerPolicy has no env: rollout and evaluate set policy.env, or set it by hand")
        if _attr(envs, "action_mode") != "rotors":
            raise ValueError("ControllerPolicy needs action_mode='rotors'")
        x = _attr(envs, "state")
        if self.observe == "sensed":
            sensed = _attr(envs, "observed_state")
            x = x if sensed is None else sensed
        x = np.reshape(x, (-1, 6))  # a single env's (6,) as one row
        u = self.controller(float(np.max(_attr(envs, "episode_time"))), x)
        F = np.stack([0.5 * (u[:, 0] + u[:, 1]), 0.5 * (u[:, 0] - u[:, 1])], axis=-1)
        # Like a learned policy, the controller knows only the nominal vehicle: it asks each rotor for a
        # fraction of the nominal limit, whatever the vehicle's own limit is.
        F_max = _attr(envs, "nominal_params").F_max
        return np.clip(2.0 * F / F_max - 1.0, -1.0, 1.0)


#: What an evaluation seed is for, in messages.
EVAL_SEED_PURPOSE = (f"the first start of the evaluation; seed + episodes <= {TRAIN_SEED_BASE} keeps "
                     "the training starts out")


def check_evaluation(episodes, seed, what: str, per_episode_bytes: int) -> tuple:
    """Check an evaluation's episode count and first seed; return them as ints.

    Both evaluations take the same seeds: ``0 <= seed`` and ``seed +
    episodes <= TRAIN_SEED_BASE`` (the training starts lie above); the
    memory of ``episodes`` episodes of ``per_episode_bytes`` each is
    checked against :data:`quad2d.learn.limits.MAX_MEMORY` first.

    Parameters
    ----------
    episodes : int
        Episodes (whole number >= 1).
    seed : int
        First seed.
    what : str
        The evaluation, for the message (e.g. ``"evaluating 1000 hover episodes"``).
    per_episode_bytes : int
        Estimated memory of one episode, bytes.

    Returns
    -------
    episodes, seed : int
    """
    episodes = whole_number(episodes, "episodes")
    check_memory(episodes * per_episode_bytes, what.format(episodes=episodes), MAX_MEMORY)
    seed = check_seed(seed, purpose=EVAL_SEED_PURPOSE, high=TRAIN_SEED_BASE - episodes)
    return episodes, seed


def _check_fits(policy, envs) -> None:
    """A clear error for a network whose input is not the env's observation."""
    sizes = getattr(getattr(policy, "net", None), "sizes", None)
    n_obs = envs.single_observation_space.shape[0]
    if sizes is not None and sizes[0] != n_obs:
        raise ValueError(f"the policy takes {sizes[0]} observations, but {envs.spec.id if envs.spec else 'the env'} "
                         f"gives {n_obs}: it was trained for {getattr(policy, 'env_id', 'another env')}")
    n_act = envs.single_action_space.shape[0]
    if sizes is not None and sizes[-1] != n_act:
        raise ValueError(f"the policy gives {sizes[-1]} actions, but the env takes {n_act}")


def _episode_bytes(policy, steps: int, record: bool) -> int:
    """Estimated memory of one episode of an evaluation (bytes): the env, the network, a recording."""
    sizes = getattr(getattr(policy, "net", None), "sizes", (13, 64, 64, 2))
    recorded = 3 * 8 * 8 * (steps + 1) if record else 0  # states and inputs, and the copies made of them
    return env_bytes(1) + network_bytes(sizes, 1) + recorded


def _max_steps(env_id: str, env_kwargs) -> int:
    steps = dict(env_kwargs or {}).get("max_steps", 500 if env_id == "quad2d/Race-v0" else 250)
    return steps if isinstance(steps, int) and steps > 0 else 500


def rollout(policy, envs, seed, record: bool = False):
    """One episode in every sub-environment of ``envs``; returns per-episode results.

    Parameters
    ----------
    policy : object
        Has ``act(obs) -> actions`` for observations (N, obs_dim).
    envs : gymnasium.vector.VectorEnv
        The vector env, native or wrapped (autoreset ``SAME_STEP``: it starts
        new episodes, which are ignored); read through
        :func:`quad2d.envs.env_attr` (``record`` needs ``state``,
        ``final_states`` and ``applied_input``).
    seed : int or list of int
        Reset seed(s).
    record : bool
        Also return the states (T + 1, N, 6) and inputs (T, N, 2) of the first episodes.

    Returns
    -------
    dict
        ``return`` (N,), the task's info at the end of each episode (Hover:
        ``position_error`` and ``speed``, m and m/s; Race: ``gates_passed``,
        ``laps``), ``terminated`` (N,) bool (the episode ended by the task,
        not by the time limit: for Hover a crash, for Race a crash or the laps
        done), ``steps`` (N,), and ``states``/``inputs`` with ``record``.
    """
    if isinstance(policy, ControllerPolicy):
        policy.env = envs
    n = envs.num_envs
    obs, _ = envs.reset(seed=seed)
    alive = np.ones(n, dtype=bool)
    ret = np.zeros(n)
    final: dict = {}  # the task's info at each episode's end
    terminated = np.zeros(n, dtype=bool)
    steps = np.zeros(n, dtype=np.int64)
    states: list = [_attr(envs, "state")] if record else []
    inputs: list = []
    while alive.any():
        obs, r, term, trunc, infos = envs.step(policy.act(obs))
        ret += np.where(alive, r, 0.0)
        steps += alive
        done = alive & (term | trunc)
        if done.any():
            for k, v in infos["final_info"].items():
                if not k.startswith("_"):
                    final[k] = np.where(done, v, final.get(k, np.zeros(n)))
        terminated |= done & term
        if record:  # the state where an episode ended, not the next start
            x_now = np.where(done[:, None], _attr(envs, "final_states"), _attr(envs, "state"))
            states.append(np.where(alive[:, None], x_now, states[-1]))
            inputs.append(np.where(alive[:, None], _attr(envs, "applied_input"), 0.0))
        alive &= ~done
    out = {**final, "return": ret, "terminated": terminated, "steps": steps}
    if record:
        out["states"], out["inputs"] = np.stack(states), np.stack(inputs)
    return out


@one_blas_thread
def evaluate(policy, env_id="quad2d/Hover-v0", episodes: int | None = None, seed: int = 0, env_kwargs=None) -> dict:
    """Success rate, mean return and final-error percentiles over ``episodes`` unseen starts.

    Success (Hover): at the end of the episode within 5 cm of the target and
    below 0.1 m/s, with no crash (:func:`quad2d.envs.hover.success`).
    ``quad2d/Race-v0`` is evaluated by :func:`evaluate_race` (nominal).

    Parameters
    ----------
    policy : object
        Has ``act(obs) -> actions`` (a :class:`~quad2d.learn.policy.Policy`
        or a :class:`ControllerPolicy`).
    env_id : str or gymnasium.vector.VectorEnv
        Environment id, or a vector env to evaluate on as it is (native,
        wrapped, or ``gymnasium.make_vec(..., vectorization_mode="sync")``
        with autoreset ``SAME_STEP``; see :func:`vector_env`); its spec says
        whether it is Hover or Race (Race: :func:`evaluate_race` on it).
    episodes : int, optional
        Number of episodes (one per sub-environment), seeds ``seed ... seed + episodes - 1``;
        default 1000 for an id, the env's ``num_envs`` for an env (which it must equal if given).
    seed : int
        First seed; ``0 <= seed`` and ``seed + episodes <= TRAIN_SEED_BASE`` (the starts are unseen in
        training), as for :func:`evaluate_race`.
    env_kwargs : dict, optional
        Environment options.

    Returns
    -------
    dict
        ``success_rate``, ``crash_rate``, ``mean_return``, ``episodes``, ``seed``
        and ``final_error_p50``/``p90``/``p99`` (m), JSON-ready floats (Race:
        those of :func:`evaluate_race`).
    """
    from ..envs.hover import success

    given = not isinstance(env_id, str)
    if given:
        envs = vector_env(env_id, None if episodes is None else episodes, env_kwargs, "evaluate")
        env_id, env_kwargs = env_identity(envs)
        episodes = envs.num_envs
    if env_id == "quad2d/Race-v0":
        if given:
            return evaluate_race(policy, episodes, seed, env=envs)
        return evaluate_race(policy, 1000 if episodes is None else episodes, seed, env_kwargs)
    if env_id != "quad2d/Hover-v0":
        raise ValueError(f"evaluate measures hover success or race laps: it takes quad2d/Hover-v0 or quad2d/Race-v0, "
                         f"got {env_id!r}")
    episodes, seed = check_evaluation(1000 if episodes is None else episodes, seed,
                                      "evaluating {episodes} hover episodes",
                                      _episode_bytes(policy, _max_steps(env_id, env_kwargs), record=False))
    if not given:
        envs = make_vec(env_id, episodes, env_kwargs)
    _check_fits(policy, envs)
    res = rollout(policy, envs, seed)
    crashed = res["terminated"]  # a hover episode ends early only by a crash
    ok = success(res["position_error"], res["speed"], crashed)
    p50, p90, p99 = np.percentile(res["position_error"], [50, 90, 99])
    return {
        "env": env_id, "episodes": int(episodes), "seed": int(seed),
        "success_rate": float(ok.mean()), "crash_rate": float(crashed.mean()),
        "mean_return": float(res["return"].mean()),
        "final_error_p50": float(p50), "final_error_p90": float(p90), "final_error_p99": float(p99),
    }


def _race_env_kwargs(env_kwargs, perturbation) -> dict:
    """The race env's options for an evaluation: one lap, the nominal vehicle, a gust if asked."""
    kw = {k: v for k, v in dict(env_kwargs or {}).items() if k not in _TRAINING_ONLY}
    kw["laps"] = 1
    if perturbation in ("gust", "both"):
        kw["gusts"] = True
    return kw


def _stats(values: np.ndarray, prefix: str) -> dict:
    """Mean, std, p10/p50/p90, min and max of values (None for each if there are none), JSON-ready."""
    names = ("mean", "std", "p10", "p50", "p90", "min", "max")
    if values.size == 0:
        return {f"{prefix}_{k}": None for k in names}
    p10, p50, p90 = np.percentile(values, [10, 50, 90])
    numbers = (values.mean(), values.std(), p10, p50, p90, values.min(), values.max())
    return {f"{prefix}_{k}": float(v) for k, v in zip(names, numbers)}


@one_blas_thread
def evaluate_race(policy, episodes: int = 100, seed: int = 0, env_kwargs=None, perturbation=None,
                  return_laps: bool = False, env=None) -> dict:
    """Fly one lap from each of ``episodes`` unseen starts of ``quad2d/Race-v0``: gates, crashes, lap times.

    Episode i starts from the env's own start noise with seed ``seed + i``
    (below :data:`TRAIN_SEED_BASE`), lasts until the lap is done, a crash or
    the time limit, and its states at every control step are put through
    :func:`quad2d.race.follow`: a lap's time runs from the start to the
    passing of the lap's last gate, interpolated within the step (as
    :attr:`quad2d.race.RaceLog.lap_time` and
    :attr:`quad2d.race.OptimalLap.lap_time`).

    The environment's options are those given (or the policy's own), with
    ``laps = 1`` and without the training conditions
    ``domain_randomisation`` and ``gusts``: the vehicle is the nominal one
    unless a perturbation says otherwise.

    Parameters
    ----------
    policy : object
        Has ``act(obs) -> actions`` (a :class:`~quad2d.learn.policy.Policy`
        or a :class:`ControllerPolicy`).
    episodes : int
        Number of episodes (laps attempted), one per sub-environment.
    seed : int
        First seed; ``0 <= seed`` and ``seed + episodes <= TRAIN_SEED_BASE``.
    env_kwargs : dict, optional
        Environment options (track, action mode, ...); default: the policy's
        ``env_kwargs`` (none for a controller).
    perturbation : {None, "none", "mass", "gust", "both"}
        ``"mass"``: episode i's vehicle has the mass ``m (1 + e_i)``, the
        errors ``e_i`` evenly spaced from ``-MASS_ERROR`` to ``+MASS_ERROR``
        (0.9 m to 1.1 m; one episode: 0.9 m), everything else nominal (the
        policy is not told); ``"gust"``: a gust in each episode drawn from
        :data:`quad2d.envs.GUSTS` by the episode's own generator; ``"both"``.
    return_laps : bool
        Also return each episode's lap time (None where no lap was finished).
    env : gymnasium.vector.VectorEnv, optional
        Evaluate on this ``quad2d/Race-v0`` vector env as it is (native or
        wrapped, ``episodes`` sub-environments, autoreset ``SAME_STEP``; its
        options are its own, so ``env_kwargs`` must be None and the laps and
        training conditions are not changed): read through
        :func:`quad2d.envs.env_attr` (``"mass"`` needs ``set_vehicle_params``).

    Returns
    -------
    dict
        JSON-ready: ``env``, ``track``, ``episodes``, ``seed``,
        ``perturbation``; ``gate_pass_rate`` (gates passed over the gates of
        the laps attempted), ``crash_rate``, ``finish_rate`` (laps completed,
        every gate in order, no crash before), ``mean_return``;
        ``lap_time_mean``, ``_std``, ``_p10``, ``_p50``, ``_p90``, ``_min``,
        ``_max`` (s, over the finished laps; None if none finished); and
        ``lap_times`` (list, s or None) with ``return_laps``.

    Raises
    ------
    ValueError
        On a bad episode count or seed, or an unknown perturbation.

    Examples
    --------
    A classical controller through :class:`ControllerPolicy`, or a learned racer::

        report = evaluate_race(load_policy("racer.npz"), episodes=100, seed=0, perturbation="mass")
    """
    from ..race import follow

    perturbation = check_choice("none" if perturbation is None else perturbation, "perturbation",
                                PERTURBATIONS)
    if env is not None:
        envs = vector_env(env, episodes, env_kwargs, "evaluate_race")
        if env_identity(envs)[0] != "quad2d/Race-v0":
            raise ValueError(f"evaluate_race flies laps of quad2d/Race-v0, got an env of {env_identity(envs)[0]}")
        env_kwargs = env_identity(envs)[1]
        if perturbation in ("gust", "both"):
            raise ValueError("a gust perturbation is an option of the env evaluate_race builds; a given env keeps "
                             "its own options: build it with gusts=True instead")
    elif env_kwargs is None:
        env_kwargs = getattr(policy, "env_kwargs", None)
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a dict of environment options, got {type(env_kwargs).__name__}")
    kw = _race_env_kwargs(env_kwargs, perturbation)
    n, seed = check_evaluation(episodes, seed, "evaluating {episodes} recorded race episodes",
                               _episode_bytes(policy, _max_steps("quad2d/Race-v0", kw), record=True))
    if env is None:
        envs = make_vec("quad2d/Race-v0", n, kw)
    _check_fits(policy, envs)
    p = _attr(envs, "nominal_params")
    if perturbation in ("mass", "both"):
        # Set before the reset, which keeps them: no domain randomisation draws vehicles here.
        factor = 1.0 + np.linspace(-MASS_ERROR, MASS_ERROR, n)
        _attr(envs, "set_vehicle_params")(np.arange(n), np.stack(
            [p.m * factor, *np.broadcast_to([[p.I], [p.F_max], [p.drag]], (3, n))], axis=-1))
    res = rollout(policy, envs, seed, record=True)
    track = _attr(envs, "task").track
    t = _attr(envs, "control_period") * np.arange(res["states"].shape[0])
    log = follow(track, t, res["states"], p.l)
    lap = log.lap_time
    finished = log.finished
    report = {
        "env": "quad2d/Race-v0", "track": track.name, "episodes": n, "seed": int(seed), "perturbation": perturbation,
        "gate_pass_rate": float(np.minimum(log.passed, track.n_gates).sum() / (n * track.n_gates)),
        "crash_rate": float(np.isfinite(log.crash_time).mean()), "finish_rate": float(finished.mean()),
        "mean_return": float(res["return"].mean()),
        **_stats(lap[finished], "lap_time"),
    }
    if return_laps:
        report["lap_times"] = [float(v) if ok else None for v, ok in zip(lap, finished)]
    return report
