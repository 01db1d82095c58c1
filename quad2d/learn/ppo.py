"""Proximal policy optimisation (Schulman et al. 2017), small enough to read in one sitting.

Each iteration has three visible phases:

1. **Rollout**: ``steps`` actions in each of ``envs`` sub-environments of the
   native vector env with the Gaussian policy (:mod:`quad2d.learn.gaussian`);
   an episode cut by the time limit gets the value of its last state as a
   bootstrap (``r += gamma V(final_obs)``), a crash gets none.
2. **Advantages** by GAE(lambda): ``delta_t = r_t + gamma V(s_{t+1}) - V(s_t)``,
   ``A_t = delta_t + gamma lambda A_{t+1}`` (reset at episode ends); value
   targets ``A_t + V(s_t)``; advantages normalised per batch.
3. **Update**: ``epochs`` passes over shuffled minibatches, Adam on the
   clipped surrogate (actor, and its log standard deviations) and on the
   squared value error (critic), each gradient norm clipped to ``max_grad``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_fraction
from ._threads import one_blas_thread
from ._validate import check_fields, check_training_memory, learner_args
from .adam import Adam
from .evaluate import TRAIN_SEED_BASE, _attr as env_attr, env_identity, make_vec, vector_env
from .gaussian import log_prob, surrogate
from .mlp import MLP
from .policy import Policy
from .progress import Progress, TrainingClock

__all__ = ["PPOConfig", "train_ppo", "gae", "value_loss"]


@dataclass
class PPOConfig:
    """Hyperparameters of :func:`train_ppo`.

    Every field is checked when the config is made (and again by
    :func:`train_ppo`): counts are whole numbers >= 1, ``gamma`` and
    ``lam`` in [0, 1], step sizes, ``clip`` and ``max_grad`` finite and
    positive, ``entropy_coef`` finite and >= 0, ``init_log_std`` finite.

    Attributes
    ----------
    iterations : int
        Rollout-and-update rounds.
    envs : int
        Sub-environments.
    steps : int
        Actions per sub-environment per rollout.
    epochs : int
        Passes over each batch.
    minibatch : int
        Samples per gradient step.
    gamma, lam : float
        Discount and GAE parameter.
    clip : float
        Surrogate clipping epsilon.
    lr, lr_value : float
        Adam step sizes of actor and critic.
    hidden : tuple of int
        Hidden widths of both networks.
    init_log_std : float
        Initial log standard deviation of the actions.
    entropy_coef : float
        Entropy bonus weight.
    max_grad : float
        Gradient norm clip.
    anneal : bool
        Decrease both step sizes linearly to zero over the iterations (the
        last updates then refine the policy instead of moving it about).
    """

    iterations: int = 60
    envs: int = 128
    steps: int = 32
    epochs: int = 4
    minibatch: int = 1024
    gamma: float = 0.99
    lam: float = 0.95
    clip: float = 0.2
    lr: float = 1e-3
    lr_value: float = 3e-3
    hidden: tuple = (64, 64)
    init_log_std: float = -1.0
    entropy_coef: float = 0.0
    max_grad: float = 1.0
    anneal: bool = False

    def __post_init__(self):
        check_fields(self, {"iterations": "count", "envs": "count", "steps": "count", "epochs": "count",
                            "minibatch": "count", "gamma": "fraction", "lam": "fraction", "clip": "positive",
                            "lr": "positive", "lr_value": "positive", "hidden": "hidden", "init_log_std": "real",
                            "entropy_coef": "nonneg", "max_grad": "positive", "anneal": "bool"})


def gae(rewards, values, next_values, dones, gamma: float, lam: float) -> np.ndarray:
    """Generalised advantage estimates (T, N) from a rollout.

    Parameters
    ----------
    rewards : ndarray, shape (T, N)
        With any time-limit bootstrap already added.
    values : ndarray, shape (T, N)
        ``V(s_t)``.
    next_values : ndarray, shape (T, N)
        ``V(s_{t+1})`` of the same episode (ignored where it ended).
    dones : ndarray of bool, shape (T, N)
        Whether the episode ended at step t.
    gamma, lam : float

    Returns
    -------
    ndarray, shape (T, N)
    """
    gamma, lam = check_fraction(gamma, "gamma"), check_fraction(lam, "lam")
    adv = np.zeros_like(rewards)
    last = np.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        keep = 1.0 - dones[t]
        delta = rewards[t] + gamma * next_values[t] * keep - values[t]
        last = delta + gamma * lam * keep * last
        adv[t] = last
    return adv


def value_loss(net, theta_v, obs, targets) -> tuple:
    """``0.5 mean((V(obs) - targets)^2)`` and its gradient in the critic's parameters theta_v.

    Parameters
    ----------
    net : MLP
        The critic (one output).
    theta_v : ndarray, shape (net.n_params,)
        The critic's parameters (``phi`` is the body angle, book-wide).
    obs : ndarray, shape (M, n_in)
    targets : ndarray, shape (M,)

    Returns
    -------
    loss : float
    grad : ndarray
    """
    v, cache = net.forward(theta_v, obs, cache=True)
    err = v[:, 0] - targets
    return float(0.5 * np.mean(err**2)), net.backward(theta_v, cache, (err / err.size)[:, None])


def _clip_norm(g, limit):
    n = np.linalg.norm(g)
    return g * (limit / n) if n > limit else g


@one_blas_thread
def train_ppo(env_id="quad2d/Hover-v0", seed: int = 0, config: PPOConfig | None = None, env_kwargs=None,
              progress=None, callback=None) -> tuple:
    """Train a Gaussian policy with PPO on the native vector env.

    Parameters
    ----------
    env_id : str or gymnasium.vector.VectorEnv
        Environment id, or a vector env to train on as it is (native or in
        vector wrappers, with as many sub-environments as the config asks,
        autoreset ``SAME_STEP``; see :func:`quad2d.learn.evaluate.vector_env`);
        the policy records its spec's id and options.
    seed : int
        Seeds the networks, the action noise, the minibatch order and the starts.
    config : PPOConfig, optional
    env_kwargs : dict, optional
    progress : file-like, optional
        Where to draw a progress bar.
    callback : callable, optional
        ``callback(policy, record) -> bool`` after each iteration (its time is not counted in
        ``seconds``); True stops.

    Returns
    -------
    policy : Policy
        Acts with the mean (clipped to [-1, 1]); carries ``log_std``.
    history : list of dict
        ``iteration``, ``env_steps`` (cumulative, ``envs * steps`` per
        iteration: with autoreset every step is a transition of some
        episode), ``seconds``, ``mean_return`` (of the
        episodes that ended in the iteration; NaN if none did), ``clip_fraction``,
        ``approx_kl`` (both averaged over the iteration's minibatch steps) and
        ``max_ratio_dev``, the largest ``|pi_new / pi_old - 1|`` over the batch
        after the update (clipping does not bound it).
    """
    cfg, seed, env_kwargs = learner_args(env_id, seed, config, PPOConfig, env_kwargs)
    check_training_memory(f"PPO with {cfg.envs} sub-environments x {cfg.steps} steps", cfg.envs, 32 * cfg.steps,
                          cfg.hidden, 2 * cfg.envs * cfg.steps)
    rng = np.random.default_rng(seed)
    envs = (make_vec(env_id, cfg.envs, env_kwargs) if isinstance(env_id, str)
            else vector_env(env_id, cfg.envs, env_kwargs, "PPO"))
    env_id, env_kwargs = env_identity(env_id, env_kwargs)
    n_obs = envs.single_observation_space.shape[0]
    actor = MLP((n_obs, *cfg.hidden, 2), squash=False)
    critic = MLP((n_obs, *cfg.hidden, 1), squash=False)
    theta = actor.init(rng, output_scale=0.01, output=env_attr(envs, "hover_action"))  # mean starts at hover
    theta_v = critic.init(rng, output_scale=1.0)
    log_std = np.full(2, cfg.init_log_std)
    opt_pi, opt_v = Adam(theta.size + 2, lr=cfg.lr), Adam(theta_v.size, lr=cfg.lr_value)
    obs, _ = envs.reset(seed=(TRAIN_SEED_BASE + rng.integers(0, 2**31, cfg.envs)).tolist())
    ep_return = np.zeros(cfg.envs)
    history, steps, clock = [], 0, TrainingClock()
    bar = Progress(cfg.iterations, "PPO", progress)
    T, N = cfg.steps, cfg.envs
    for it in range(cfg.iterations):
        if cfg.anneal:
            opt_pi.lr, opt_v.lr = (cfg.lr * (1.0 - it / cfg.iterations), cfg.lr_value * (1.0 - it / cfg.iterations))
        # 1. rollout
        O: np.ndarray = np.zeros((T, N, n_obs)); A: np.ndarray = np.zeros((T, N, 2)); LP: np.ndarray = np.zeros((T, N))
        R = np.zeros((T, N)); D = np.zeros((T, N), dtype=bool); V = np.zeros((T, N)); V1 = np.zeros((T, N))
        finished = []
        for t in range(T):
            mu = actor.forward(theta, obs)
            a = mu + np.exp(log_std) * rng.standard_normal(mu.shape)
            O[t], A[t], LP[t], V[t] = obs, a, log_prob(a, mu, log_std), critic.forward(theta_v, obs)[:, 0]
            obs, r, term, trunc, infos = envs.step(np.clip(a, -1.0, 1.0))
            ep_return += r
            done = term | trunc
            nxt = obs
            if done.any():
                nxt = np.where(done[:, None], infos["final_obs"], obs)
                finished.extend(ep_return[done].tolist())
                ep_return[done] = 0.0
            v1 = critic.forward(theta_v, nxt)[:, 0]
            R[t] = r + cfg.gamma * np.where(trunc, v1, 0.0)  # bootstrap a time-limit cut
            V1[t], D[t] = v1, done
        steps += T * N
        # 2. advantages
        adv = gae(R, V, V1, D, cfg.gamma, cfg.lam)
        ret = (adv + V).reshape(-1)
        adv = adv.reshape(-1)
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        O, A, LP = O.reshape(T * N, -1), A.reshape(T * N, -1), LP.reshape(-1)
        # 3. update
        fractions, kls = [], []
        for _ in range(cfg.epochs):
            order = rng.permutation(T * N)
            for start in range(0, T * N, cfg.minibatch):
                j = order[start : start + cfg.minibatch]
                _, g_theta, g_std, info = surrogate(actor, theta, log_std, O[j], A[j], LP[j], adv[j], cfg.clip,
                                                    cfg.entropy_coef)
                fractions.append(info["clip_fraction"])
                kls.append(info["approx_kl"])
                step = opt_pi.step(np.concatenate([theta, log_std]),
                                   _clip_norm(np.concatenate([g_theta, g_std]), cfg.max_grad))
                theta, log_std = step[:-2], step[-2:]
                _, g_v = value_loss(critic, theta_v, O[j], ret[j])
                theta_v = opt_v.step(theta_v, _clip_norm(g_v, cfg.max_grad))
        ratio = np.exp(log_prob(A, actor.forward(theta, O), log_std) - LP)  # updated over sampling policy
        mean_return = float(np.mean(finished)) if finished else float("nan")
        record = {"iteration": it + 1, "env_steps": steps, "seconds": clock.seconds,
                  "mean_return": mean_return, "clip_fraction": float(np.mean(fractions)),
                  "approx_kl": float(np.mean(kls)), "max_ratio_dev": float(np.max(np.abs(ratio - 1.0)))}
        history.append(record)
        bar.update(it + 1, f"return {mean_return:7.1f}")
        policy = Policy(actor, theta, log_std, env_id, env_kwargs, "ppo")
        if clock.report(callback, policy, record):
            break
    bar.close()
    return Policy(actor, theta, log_std, env_id, env_kwargs, "ppo"), history
