"""Evolution strategies: policy search by random perturbations, no gradients of anything.

One iteration (Salimans et al. 2017, antithetic and rank-shaped):

1. draw ``pairs`` directions ``eps_i ~ N(0, I)`` in parameter space and form
   the population ``theta + sigma eps_i`` and ``theta - sigma eps_i``;
2. fly every member from the same ``starts`` start states (common random
   numbers: the pair differs only by its perturbation), all
   ``2 pairs starts`` episodes at once in one native vector env;
3. replace each member's mean return by its centred rank in [-0.5, 0.5]
   (robust to the scale and outliers of the returns);
4. step theta with Adam along ``g = sum_i (rank_i+ - rank_i-) eps_i / (2 pairs sigma)``,
   an estimate of the gradient of the Gaussian-smoothed return.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_float_array
from ._threads import one_blas_thread
from ._validate import check_fields, check_training_memory, learner_args, mlp_params
from .adam import Adam
from .evaluate import TRAIN_SEED_BASE, _attr as env_attr, env_identity, make_vec, vector_env
from .mlp import MLP
from .policy import Policy
from .progress import Progress, TrainingClock

__all__ = ["ESConfig", "train_es", "centred_ranks"]


@dataclass
class ESConfig:
    """Hyperparameters of :func:`train_es`.

    Every field is checked when the config is made (and again by
    :func:`train_es`): counts are whole numbers >= 1, ``sigma`` and ``lr``
    finite and positive, ``weight_decay`` finite and >= 0; otherwise a
    ValueError names the field.

    Attributes
    ----------
    iterations : int
        Updates of theta.
    pairs : int
        Antithetic pairs per iteration (population ``2 pairs``).
    starts : int
        Start states each member flies from.
    sigma : float
        Perturbation size (in parameter units).
    lr : float
        Adam step size.
    hidden : tuple of int
        Hidden layer widths of the policy MLP.
    weight_decay : float
        L2 pull of theta towards zero, per iteration.
    anneal : bool
        Decrease the step size linearly to zero over the iterations (the last
        steps then fine-tune instead of jumping around the optimum).
    """

    iterations: int = 60
    pairs: int = 32
    starts: int = 8
    sigma: float = 0.05
    lr: float = 0.03
    hidden: tuple = (32,)
    weight_decay: float = 0.005
    anneal: bool = True

    def __post_init__(self):
        check_fields(self, {"iterations": "count", "pairs": "count", "starts": "count", "sigma": "positive",
                            "lr": "positive", "hidden": "hidden", "weight_decay": "nonneg", "anneal": "bool"})


def centred_ranks(x) -> np.ndarray:
    """Ranks of x mapped linearly onto [-0.5, 0.5] (ties broken by order).

    Parameters
    ----------
    x : array_like, shape (P,)

    Returns
    -------
    ndarray, shape (P,)

    Examples
    --------
    >>> centred_ranks([10.0, -3.0, 7.0])
    array([ 0.5, -0.5,  0. ])
    """
    x = as_float_array(x, "x")
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"x must have shape (P,) with P >= 2 (ranks need two members), got shape {x.shape}")
    ranks = np.empty(x.size)
    ranks[np.argsort(x, kind="stable")] = np.arange(x.size)
    return ranks / (x.size - 1) - 0.5


def population_returns(net, thetas, envs, seeds, starts) -> tuple:
    """Mean return of each of the P parameter vectors over the same ``starts`` starts, and the env steps taken.

    Parameters
    ----------
    net : MLP
    thetas : ndarray, shape (P, n_params)
    envs : QuadVectorEnv
        With ``num_envs = P * starts``.
    seeds : list of int
        The ``starts`` start seeds, shared by every member.
    starts : int

    Returns
    -------
    returns : ndarray, shape (P,)
        Each member's return, averaged over its ``starts`` episodes.
    env_steps : int
        The steps the ``P * starts`` episodes took, each counted up to the
        step that ended it (a crash ends an episode early; the sub-environments
        that the vector env keeps stepping after their episode ended are not
        counted).
    """
    P = thetas.shape[0]
    obs, _ = envs.reset(seed=list(seeds) * P)
    alive = np.ones(envs.num_envs, dtype=bool)
    ret = np.zeros(envs.num_envs)
    steps = 0
    while alive.any():
        a = net.forward_population(thetas, obs.reshape(P, starts, -1)).reshape(envs.num_envs, -1)
        obs, r, term, trunc, _ = envs.step(a)
        steps += int(alive.sum())
        ret += np.where(alive, r, 0.0)
        alive &= ~(term | trunc)
    return ret.reshape(P, starts).mean(axis=1), steps


@one_blas_thread
def train_es(env_id="quad2d/Hover-v0", seed: int = 0, config: ESConfig | None = None, env_kwargs=None,
             progress=None, callback=None) -> tuple:
    """Train a policy with antithetic, rank-shaped evolution strategies.

    Parameters
    ----------
    env_id : str or gymnasium.vector.VectorEnv
        Environment id, or a vector env to train on as it is (native or in
        vector wrappers, with as many sub-environments as the config asks,
        autoreset ``SAME_STEP``; see :func:`quad2d.learn.evaluate.vector_env`);
        the policy records its spec's id and options.
    seed : int
        Seeds the initial parameters, the perturbations and the start states.
    config : ESConfig, optional
        Hyperparameters.
    env_kwargs : dict, optional
        Environment options.
    progress : file-like, optional
        Where to draw a progress bar (e.g. ``sys.stdout``); None for none.
    callback : callable, optional
        ``callback(policy, record) -> bool`` after each iteration (its time is not counted in
        ``seconds``); True stops.

    Returns
    -------
    policy : Policy
        The final (unperturbed) policy.
    history : list of dict
        Per iteration: ``iteration``, ``env_steps`` (cumulative: the steps the
        population's episodes took, each up to its end), ``seconds``
        (wall-clock, cumulative), ``mean_return`` (population average, per episode).
    """
    cfg, seed, env_kwargs = learner_args(env_id, seed, config, ESConfig, env_kwargs)
    n = 2 * cfg.pairs * cfg.starts
    check_training_memory(f"ES with {n} sub-environments ({2 * cfg.pairs} members x {cfg.starts} starts)", n, 32,
                          cfg.hidden, n, 5 * cfg.pairs * mlp_params(cfg.hidden))
    rng = np.random.default_rng(seed)
    envs = (make_vec(env_id, 2 * cfg.pairs * cfg.starts, env_kwargs) if isinstance(env_id, str)
            else vector_env(env_id, 2 * cfg.pairs * cfg.starts, env_kwargs, "ES"))
    env_id, env_kwargs = env_identity(env_id, env_kwargs)
    net = MLP((envs.single_observation_space.shape[0], *cfg.hidden, 2), squash=True)
    theta = net.init(rng, output=env_attr(envs, "hover_action"))  # start from the hover command
    opt = Adam(net.n_params, lr=cfg.lr)
    history, steps, clock = [], 0, TrainingClock()
    bar = Progress(cfg.iterations, "ES", progress)
    for it in range(cfg.iterations):
        eps = rng.standard_normal((cfg.pairs, net.n_params))
        thetas = np.concatenate([theta + cfg.sigma * eps, theta - cfg.sigma * eps])
        seeds = TRAIN_SEED_BASE + rng.integers(0, 2**31, cfg.starts)
        R, taken = population_returns(net, thetas, envs, seeds.tolist(), cfg.starts)
        steps += taken
        w = centred_ranks(R)
        grad = (w[: cfg.pairs] - w[cfg.pairs :]) @ eps / (2 * cfg.pairs * cfg.sigma)
        if cfg.anneal:
            opt.lr = cfg.lr * (1.0 - it / cfg.iterations)
        theta = opt.step(theta, -grad + cfg.weight_decay * theta)
        record = {"iteration": it + 1, "env_steps": steps, "seconds": clock.seconds,
                  "mean_return": float(R.mean())}
        history.append(record)
        bar.update(it + 1, f"return {R.mean():7.1f}")
        policy = Policy(net, theta, env_id=env_id, env_kwargs=env_kwargs, algo="es")
        if clock.report(callback, policy, record):
            break
    bar.close()
    return Policy(net, theta, env_id=env_id, env_kwargs=env_kwargs, algo="es"), history
