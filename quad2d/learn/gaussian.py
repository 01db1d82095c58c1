"""The Gaussian policy of the policy-gradient learners and its surrogate loss, with gradients.

The policy samples ``a ~ N(mu_theta(obs), diag(exp(log_std))^2)`` (the env
gets ``clip(a, -1, 1)``), so

    log pi(a | obs) = sum_j [ -(a_j - mu_j)^2 / (2 sigma_j^2) - log sigma_j - log(2 pi) / 2 ],
    d log pi / d mu_j = (a_j - mu_j) / sigma_j^2,
    d log pi / d log_std_j = (a_j - mu_j)^2 / sigma_j^2 - 1.

:func:`surrogate` is PPO's clipped objective; without clipping at ratio 1 its
gradient is REINFORCE's ``mean(grad log pi * A)`` (the likelihood-ratio gradient).
"""

from __future__ import annotations

import numpy as np

from .._checks import positive_number, real_number

__all__ = ["log_prob", "surrogate"]


def log_prob(a, mu, log_std) -> np.ndarray:
    """``log pi(a | obs)`` for actions a (M, d), means mu (M, d), log_std (d,).

    Parameters
    ----------
    a, mu : ndarray, shape (M, d)
    log_std : ndarray, shape (d,)

    Returns
    -------
    ndarray, shape (M,)
    """
    z = (a - mu) / np.exp(log_std)
    return np.sum(-0.5 * z**2 - log_std - 0.5 * np.log(2.0 * np.pi), axis=-1)


def surrogate(net, theta, log_std, obs, act, old_logp, adv, clip=0.2, entropy_coef=0.0) -> tuple:
    """PPO's clipped surrogate loss and its gradients in theta and log_std.

    ``L = -mean(min(rho A, clip(rho, 1 - eps, 1 + eps) A)) - c_H sum(log_std)``
    with ``rho = exp(log pi - log pi_old)``; ``clip=None`` drops the clipping
    (the plain likelihood-ratio surrogate).

    Parameters
    ----------
    net : MLP
        The mean network (unsquashed).
    theta : ndarray, shape (n_params,)
    log_std : ndarray, shape (d,)
    obs : ndarray, shape (M, n_in)
    act : ndarray, shape (M, d)
        The sampled actions (before clipping to [-1, 1]).
    old_logp : ndarray, shape (M,)
        Their log-probabilities under the policy that sampled them.
    adv : ndarray, shape (M,)
        Advantage estimates.
    clip : float or None
        PPO's epsilon.
    entropy_coef : float
        Weight of the entropy bonus (the Gaussian's entropy is ``sum(log_std)`` + const).

    Returns
    -------
    loss : float
    grad_theta : ndarray, shape (n_params,)
    grad_log_std : ndarray, shape (d,)
    info : dict
        ``clip_fraction`` and ``approx_kl``.
    """
    if clip is not None:
        clip = positive_number(clip, "clip", "")
    entropy_coef = real_number(entropy_coef, "entropy_coef", low=0.0)
    mu, cache = net.forward(theta, obs, cache=True)
    logp = log_prob(act, mu, log_std)
    ratio = np.exp(logp - old_logp)
    M = obs.shape[0]
    if clip is None:
        surr, use = ratio * adv, np.ones(M, dtype=bool)
    else:
        clipped = np.clip(ratio, 1.0 - clip, 1.0 + clip) * adv
        surr = np.minimum(ratio * adv, clipped)
        use = ratio * adv <= clipped  # the unclipped branch is the one chosen
    loss = -surr.mean() - entropy_coef * log_std.sum()
    g_logp = -np.where(use, ratio * adv, 0.0) / M  # dL/dlog pi
    var = np.exp(2.0 * log_std)
    g_mu = g_logp[:, None] * (act - mu) / var
    grad_theta = net.backward(theta, cache, g_mu)
    grad_log_std = (g_logp[:, None] * ((act - mu) ** 2 / var - 1.0)).sum(axis=0) - entropy_coef
    info = {"clip_fraction": float(np.mean(~use)), "approx_kl": float(np.mean(old_logp - logp))}
    return float(loss), grad_theta, grad_log_std, info
