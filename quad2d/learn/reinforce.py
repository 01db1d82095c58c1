"""REINFORCE (Williams 1992): the likelihood-ratio policy gradient, with a baseline.

The gradient of the expected return ``J = E[sum_t r_t]`` of a stochastic
policy needs no derivative of the environment:

    grad J = E[ sum_t grad log pi(a_t | s_t) (G_t - b_t) ],

with the reward-to-go ``G_t = sum_{k >= t} gamma^(k - t) r_k`` (what follows
an action is all it can influence) and a baseline ``b_t`` that does not
depend on the action (here the batch mean of ``G_t`` at each time step),
which leaves the expectation unchanged and shrinks its variance.  Each
iteration flies one whole episode in every sub-environment and takes one
Adam step on the likelihood-ratio surrogate of :mod:`quad2d.learn.gaussian`
(without clipping, at ratio 1 its gradient is exactly the one above).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_fraction
from ._threads import one_blas_thread
from ._validate import check_fields, check_training_memory, episode_steps, learner_args
from .adam import Adam
from .evaluate import TRAIN_SEED_BASE, _attr as env_attr, env_identity, make_vec, vector_env
from .gaussian import log_prob, surrogate
from .mlp import MLP
from .policy import Policy
from .progress import Progress, TrainingClock

__all__ = ["ReinforceConfig", "train_reinforce", "rewards_to_go"]


@dataclass
class ReinforceConfig:
    """Hyperparameters of :func:`train_reinforce`.

    Every field is checked when the config is made (and again by
    :func:`train_reinforce`): counts are whole numbers >= 1, ``gamma`` in
    [0, 1], ``lr`` finite and positive, ``init_log_std`` finite.

    Attributes
    ----------
    iterations : int
        Batches of episodes (one gradient step each).
    envs : int
        Episodes per batch.
    gamma : float
        Discount.
    lr : float
        Adam step size.
    hidden : tuple of int
        Hidden widths.
    init_log_std : float
        Initial log standard deviation of the actions.
    """

    iterations: int = 60
    envs: int = 64
    gamma: float = 0.99
    lr: float = 3e-3
    hidden: tuple = (32,)
    init_log_std: float = -1.0

    def __post_init__(self):
        check_fields(self, {"iterations": "count", "envs": "count", "gamma": "fraction", "lr": "positive",
                            "hidden": "hidden", "init_log_std": "real"})


def rewards_to_go(rewards, alive, gamma: float) -> np.ndarray:
    """``G_t = r_t + gamma G_{t+1}`` within each episode, shape (T, N).

    Parameters
    ----------
    rewards : ndarray, shape (T, N)
    alive : ndarray of bool, shape (T, N)
        Whether step t still belongs to the episode (False after its end).
    gamma : float

    Returns
    -------
    ndarray, shape (T, N)
    """
    gamma = check_fraction(gamma, "gamma")
    G = np.zeros_like(rewards)
    nxt = np.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        nxt = np.where(alive[t], rewards[t] + gamma * nxt, 0.0)
        G[t] = nxt
    return G


@one_blas_thread
def train_reinforce(env_id="quad2d/Hover-v0", seed: int = 0, config: ReinforceConfig | None = None,
                    env_kwargs=None, progress=None, callback=None) -> tuple:
    """Train a Gaussian policy with REINFORCE and a time-dependent mean baseline.

    Parameters
    ----------
    env_id : str or gymnasium.vector.VectorEnv
        Environment id, or a vector env to train on as it is (native or in
        vector wrappers, with as many sub-environments as the config asks,
        autoreset ``SAME_STEP``; see :func:`quad2d.learn.evaluate.vector_env`);
        the policy records its spec's id and options.
    seed : int
    config : ReinforceConfig, optional
    env_kwargs : dict, optional
    progress : file-like, optional
    callback : callable, optional
        ``callback(policy, record) -> bool`` after each iteration (its time is not counted in
        ``seconds``); True stops.

    Returns
    -------
    policy : Policy
    history : list of dict
        ``iteration``, ``env_steps`` (cumulative: the steps the episodes took,
        each up to its end; the steps the batch keeps flying after a crash
        are not counted), ``seconds``, ``mean_return``.
    """
    cfg, seed, env_kwargs = learner_args(env_id, seed, config, ReinforceConfig, env_kwargs)
    T_max = episode_steps(env_kwargs)
    check_training_memory(f"REINFORCE with {cfg.envs} episodes of up to {T_max} steps", cfg.envs, 24 * T_max,
                          cfg.hidden, cfg.envs * T_max)
    rng = np.random.default_rng(seed)
    envs = (make_vec(env_id, cfg.envs, env_kwargs) if isinstance(env_id, str)
            else vector_env(env_id, cfg.envs, env_kwargs, "REINFORCE"))
    env_id, env_kwargs = env_identity(env_id, env_kwargs)
    n_obs = envs.single_observation_space.shape[0]
    net = MLP((n_obs, *cfg.hidden, 2), squash=False)
    theta = net.init(rng, output_scale=0.01, output=env_attr(envs, "hover_action"))
    log_std = np.full(2, cfg.init_log_std)
    opt = Adam(theta.size + 2, lr=cfg.lr)
    history, steps, clock = [], 0, TrainingClock()
    bar = Progress(cfg.iterations, "REINFORCE", progress)
    T, N = env_attr(envs, "max_steps"), cfg.envs
    for it in range(cfg.iterations):
        obs, _ = envs.reset(seed=(TRAIN_SEED_BASE + rng.integers(0, 2**31, N)).tolist())
        O = np.zeros((T, N, n_obs)); A = np.zeros((T, N, 2)); R = np.zeros((T, N)); alive = np.zeros((T, N), bool)
        live = np.ones(N, dtype=bool)
        for t in range(T):
            mu = net.forward(theta, obs)
            a = mu + np.exp(log_std) * rng.standard_normal(mu.shape)
            O[t], A[t], alive[t] = obs, a, live
            obs, r, term, trunc, _ = envs.step(np.clip(a, -1.0, 1.0))
            R[t] = np.where(live, r, 0.0)
            live = live & ~(term | trunc)
        steps += int(alive.sum())  # each episode up to the step that ended it, none after
        G = rewards_to_go(R, alive, cfg.gamma)
        counts = np.maximum(alive.sum(axis=1, keepdims=True), 1)
        baseline = (G * alive).sum(axis=1, keepdims=True) / counts
        adv = (G - baseline)[alive]
        adv = adv / (adv.std() + 1e-8)
        o, a = O[alive], A[alive]
        old = log_prob(a, net.forward(theta, o), log_std)
        _, g_theta, g_std, _ = surrogate(net, theta, log_std, o, a, old, adv, clip=None)
        step = opt.step(np.concatenate([theta, log_std]), np.concatenate([g_theta, g_std]))
        theta, log_std = step[:-2], step[-2:]
        ret = float(R.sum(axis=0).mean())
        record = {"iteration": it + 1, "env_steps": steps, "seconds": clock.seconds, "mean_return": ret}
        history.append(record)
        bar.update(it + 1, f"return {ret:7.1f}")
        policy = Policy(net, theta, log_std, env_id, env_kwargs, "reinforce")
        if clock.report(callback, policy, record):
            break
    bar.close()
    return Policy(net, theta, log_std, env_id, env_kwargs, "reinforce"), history
