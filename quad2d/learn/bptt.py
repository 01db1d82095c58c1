"""Learning through the differentiable simulator: backpropagation through time (BPTT).

The whole episode is one differentiable function of the policy parameters:
``x_{t+1} = Phi(x_t, u(pi_theta(obs(x_t))))`` (the env's own RK4 substeps,
:class:`quad2d.envs.core.QuadBatch`), and the loss is the negative mean
return ``L(theta) = -(1/B) sum_b sum_t r(x_t)`` of the env's reward (with its
norms smoothed by ``SMOOTHING`` so they are differentiable at zero).  Its
exact gradient comes from one backward sweep of adjoints ``lam_t = dL/dx_t``:

    lam_t = dr_t/dx_t + lam_{t+1} (dPhi/dx + dPhi/du du/da da/dobs dobs/dx),
    dL/dtheta = sum_t lam_{t+1} dPhi/du du/da da/dtheta,

with the closed-form Jacobians of :mod:`quad2d.learn.differentiable` and the
MLP's backward pass.  These are the analytic policy gradients of
differentiable-simulation quadrotor learning (Heeg et al. 2024).  Unlike the
env, the training rollouts do not end on a crash (ground contact has no
useful gradient); the start states keep well clear of the ground.  Rotor
actions only (``action_mode="rotors"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._threads import one_blas_thread
from ..dynamics import vector_field as _field
from .._checks import whole_number
from ._validate import check_fields, check_training_memory, episode_steps, learner_args
from .adam import Adam
from .differentiable import rk4_vjp
from .evaluate import TRAIN_SEED_BASE, make_vec
from .mlp import MLP
from .policy import Policy
from .progress import Progress, TrainingClock

__all__ = ["BPTTConfig", "train_bptt", "episode_loss_and_gradient", "SMOOTHING", "DIFFERENTIABLE_ENVS"]

#: Smoothing of the norms in the reward (m, m/s, rad/s): |e| -> sqrt(e^2 + s^2).
SMOOTHING = 0.01


@dataclass
class BPTTConfig:
    """Hyperparameters of :func:`train_bptt`.

    Every field is checked when the config is made (and again by
    :func:`train_bptt`): counts are whole numbers >= 1 (``horizon`` also
    None), ``lr`` and ``clip`` finite and positive.

    Attributes
    ----------
    iterations : int
        Gradient steps.
    batch : int
        Start states per step.
    horizon : int or None
        Actions per rollout (None: the env's episode length).
    lr : float
        Adam step size.
    hidden : tuple of int
        Hidden layer widths.
    clip : float
        Largest gradient norm (longer gradients are scaled down to it).
    """

    iterations: int = 60
    batch: int = 64
    horizon: int | None = None
    lr: float = 0.01
    hidden: tuple = (32,)
    clip: float = 1.0

    def __post_init__(self):
        check_fields(self, {"iterations": "count", "batch": "count", "horizon": "count_or_none", "lr": "positive",
                            "hidden": "hidden", "clip": "positive"})


def _reward_and_gradient(task, x):
    """Smoothed env reward r (N,) at states x and dr/dx (tuple of 6 (N,) arrays)."""
    from ..envs.hover import REWARD_WEIGHTS as w

    ey, ez = x[0] - task.target[0], x[1] - task.target[1]
    s2 = SMOOTHING**2
    rp = np.sqrt(ey**2 + ez**2 + s2)
    rv = np.sqrt(x[3] ** 2 + x[4] ** 2 + s2)
    rw = np.sqrt(x[5] ** 2 + s2)
    reach = 0.5 * np.exp(-(rp / w["position"] + w["velocity"] * rv + w["rate"] * rw))
    hold = 0.5 * np.exp(-rp / w["hold"])
    r = reach + hold
    zero = 0.0 * r
    dp = (reach / w["position"] + hold / w["hold"]) / rp  # -dr/d|e| per unit of error
    grad = (-dp * ey, -dp * ez, zero,
            -reach * w["velocity"] * x[3] / rv, -reach * w["velocity"] * x[4] / rv, -reach * w["rate"] * x[5] / rw)
    return r, grad


def _observe_vjp(x, obs, g):
    """Pull a gradient on the Hover observation (N, 7) back to the state (zero where clipped)."""
    from ..envs.hover import OBS_LIMIT, OBS_SCALES as s

    g = np.where(np.abs(obs) < OBS_LIMIT, g, 0.0)
    sp, sv, sr = s["position"], s["velocity"], s["rate"]
    c, sn = np.cos(x[2]), np.sin(x[2])
    return (g[:, 0] / sp, g[:, 1] / sp, c * g[:, 4] - sn * g[:, 5], g[:, 2] / sv, g[:, 3] / sv, g[:, 6] / sr)


def episode_loss_and_gradient(net, theta, envs, x0, horizon: int) -> tuple:
    """Loss ``-(1/B) sum_b sum_t r`` of rollouts from x0 and its exact gradient in theta.

    Parameters
    ----------
    net : MLP
        Policy network (squashed outputs: rotor actions).
    theta : ndarray, shape (n_params,)
    envs : quad2d.envs.HoverVectorEnv
        The native Hover vector env, unwrapped: its ``batch`` (the physics
        differentiated) and its ``task`` (``num_envs = B``).
    x0 : ndarray, shape (B, 6)
        Start states.
    horizon : int
        Actions per rollout.

    Returns
    -------
    loss : float
    grad : ndarray, shape (n_params,)
    """
    horizon = whole_number(horizon, "horizon")
    _check_native(envs)
    batch, task = envs.batch, envs.task
    if batch.action_mode != "rotors":
        raise ValueError("BPTT learns rotor actions: use action_mode='rotors'")
    if envs.gust_ranges is not None:
        raise ValueError("BPTT differentiates the model without external forces: it takes no gusts")
    B = x0.shape[0]
    batch.set_state(np.arange(B), x0)
    F_max = np.asarray(batch.params.F_max)
    xs, caches, us, observations = [batch.x], [], [], []
    loss = 0.0
    for _ in range(horizon):
        obs = task.observe(batch, dtype=np.float64)
        a, cache = net.forward(theta, obs, cache=True)
        observations.append(obs)
        batch.advance(a)
        caches.append(cache)
        us.append(batch._rotor_input(a))
        xs.append(batch.x)
        loss -= _reward_and_gradient(task, batch.x)[0].sum() / B
    grad = np.zeros_like(theta)
    lam = tuple(np.zeros(B) for _ in range(6))
    for t in range(horizon - 1, -1, -1):
        _, dr = _reward_and_gradient(task, xs[t + 1])
        lam = tuple(l - d / B for l, d in zip(lam, dr))
        # back through the substeps of this control period (input held)
        subs = [xs[t]]
        f_u = us[t]
        for _ in range(batch.substeps - 1):
            subs.append(batch._step(_field(f_u, batch.params), subs[-1], batch.dt))
        gu1 = gu2 = 0.0
        for s in reversed(subs):
            lam, gu = rk4_vjp(s, f_u, batch.params, batch.dt, lam)
            gu1, gu2 = gu1 + gu[0], gu2 + gu[1]
        # u1 = F1 + F2, u2 = F1 - F2, F_i = (a_i + 1) F_max / 2
        ga = np.stack([gu1 + gu2, gu1 - gu2], axis=-1) * (0.5 * F_max)[..., None]
        grad += net.backward(theta, caches[t], ga)
        lam = tuple(l + o for l, o in zip(lam, _observe_vjp(xs[t], observations[t], net.input_gradient(theta, caches[t], ga))))
    return loss, grad


def _check_native(envs) -> None:
    """Refuse an env whose physics BPTT cannot differentiate: it needs the native Hover env itself."""
    from ..envs.base import QuadVectorEnv
    from ..envs.hover import HoverTask

    if not isinstance(envs, QuadVectorEnv):
        raise ValueError(f"BPTT differentiates the native quad2d vector env's physics (its batch of vehicles and "
                         f"its task), which {type(envs).__name__} does not expose (a wrapper hides them): give the "
                         f"env id, or quad2d.envs.make_vec(...) itself")
    if not isinstance(envs.task, HoverTask):
        raise ValueError(f"BPTT differentiates the reward and observation of {list(DIFFERENTIABLE_ENVS)} only, "
                         f"got an env with a {type(envs.task).__name__}: train it with es, ppo or reinforce")


#: The environment BPTT differentiates: its reward and observation are written out here.
DIFFERENTIABLE_ENVS = ("quad2d/Hover-v0",)


def _check_differentiable(env_id: str, env_kwargs: dict) -> None:
    """Refuse, before building anything, an env or options that BPTT cannot differentiate."""
    if env_id not in DIFFERENTIABLE_ENVS:
        raise ValueError(f"BPTT differentiates the reward and observation of {list(DIFFERENTIABLE_ENVS)} only, "
                         f"got {env_id!r}: train {env_id} with es, ppo or reinforce")
    if env_kwargs.get("action_mode", "rotors") != "rotors":
        raise ValueError("BPTT learns rotor actions: use action_mode='rotors'")
    if env_kwargs.get("gusts") not in (None, False):
        raise ValueError("BPTT differentiates the model without external forces: it takes no gusts")


@one_blas_thread
def train_bptt(env_id: str = "quad2d/Hover-v0", seed: int = 0, config: BPTTConfig | None = None, env_kwargs=None,
               progress=None, callback=None) -> tuple:
    """Train a rotor-action policy by gradient descent through the simulator.

    Parameters
    ----------
    env_id : str
        Environment id (its start states, physics and reward are used); not
        an env object (BPTT needs the native env's physics: a ValueError says so).
    seed : int
        Seeds the initial parameters and the start states.
    config : BPTTConfig, optional
    env_kwargs : dict, optional
        Environment options (``action_mode`` must be ``"rotors"``, no gusts).
    progress : file-like, optional
        Where to draw a progress bar.
    callback : callable, optional
        ``callback(policy, record) -> bool`` after each step (its time is not counted in
        ``seconds``); True stops.

    Returns
    -------
    policy : Policy
    history : list of dict
        Per iteration: ``iteration``, ``env_steps`` (cumulative, ``batch *
        horizon`` per iteration: the rollouts do not end early), ``seconds``,
        ``mean_return``.

    Raises
    ------
    ValueError
        On a bad seed or config, an env other than :data:`DIFFERENTIABLE_ENVS`
        (checked before anything is built), rate actions or gusts.
    """
    if not isinstance(env_id, str):
        raise ValueError(f"BPTT differentiates the native env's physics, which a {type(env_id).__name__} object "
                         "may hide behind wrappers: give the environment id (and env_kwargs)")
    cfg, seed, env_kwargs = learner_args(env_id, seed, config, BPTTConfig, env_kwargs)
    _check_differentiable(env_id, env_kwargs)
    H = cfg.horizon or episode_steps(env_kwargs)
    check_training_memory(f"BPTT on {cfg.batch} starts over {H} steps", cfg.batch,
                          H * (24 + 2 * sum(cfg.hidden)), cfg.hidden, cfg.batch)
    rng = np.random.default_rng(seed)
    envs = make_vec(env_id, cfg.batch, env_kwargs)
    horizon = cfg.horizon or envs.max_steps
    net = MLP((envs.single_observation_space.shape[0], *cfg.hidden, 2), squash=True)
    theta = net.init(rng, output=envs.hover_action)  # start from the hover command
    opt = Adam(net.n_params, lr=cfg.lr)
    history, steps, clock = [], 0, TrainingClock()
    bar = Progress(cfg.iterations, "BPTT", progress)
    for it in range(cfg.iterations):
        envs.reset(seed=(TRAIN_SEED_BASE + rng.integers(0, 2**31, cfg.batch)).tolist())
        loss, grad = episode_loss_and_gradient(net, theta, envs, envs.state, horizon)
        norm = np.linalg.norm(grad)
        if norm > cfg.clip:
            grad = grad * (cfg.clip / norm)
        theta = opt.step(theta, grad)
        steps += cfg.batch * horizon
        record = {"iteration": it + 1, "env_steps": steps, "seconds": clock.seconds,
                  "mean_return": float(-loss)}
        history.append(record)
        bar.update(it + 1, f"return {-loss:7.1f}")
        if clock.report(callback, Policy(net, theta, env_id=env_id, env_kwargs=env_kwargs, algo="bptt"), record):
            break
    bar.close()
    return Policy(net, theta, env_id=env_id, env_kwargs=env_kwargs, algo="bptt"), history
