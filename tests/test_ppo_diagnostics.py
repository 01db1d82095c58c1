"""PPO's per-iteration diagnostics: ``approx_kl`` and ``max_ratio_dev``.

Recording them must not change training (the parameters after two iterations
equal, bit for bit, those of a plain re-implementation of the loop that records
nothing), and the recorded values must equal a direct computation from the
batch each iteration sampled and the policy it ended with.
"""

from __future__ import annotations

import numpy as np
import pytest

import quad2d.learn.ppo as ppo
from quad2d.learn.adam import Adam
from quad2d.learn.evaluate import TRAIN_SEED_BASE, make_vec
from quad2d.learn.gaussian import log_prob, surrogate
from quad2d.learn.mlp import MLP

SMALL = dict(iterations=2, envs=8, steps=16, minibatch=64, hidden=(8,))


def _norm_capped(g, limit):
    n = np.linalg.norm(g)
    return g * (limit / n) if n > limit else g


def _reference_ppo(seed, cfg, env_id="quad2d/Hover-v0"):
    """The PPO loop of :func:`quad2d.learn.ppo.train_ppo` without any diagnostics: (theta, log_std)."""
    rng = np.random.default_rng(seed)
    envs = make_vec(env_id, cfg.envs, None)
    n_obs = envs.single_observation_space.shape[0]
    actor = MLP((n_obs, *cfg.hidden, 2), squash=False)
    critic = MLP((n_obs, *cfg.hidden, 1), squash=False)
    theta = actor.init(rng, output_scale=0.01, output=envs.batch.hover_action)
    psi = critic.init(rng, output_scale=1.0)
    log_std = np.full(2, cfg.init_log_std)
    opt_pi, opt_v = Adam(theta.size + 2, lr=cfg.lr), Adam(psi.size, lr=cfg.lr_value)
    obs, _ = envs.reset(seed=(TRAIN_SEED_BASE + rng.integers(0, 2**31, cfg.envs)).tolist())
    T, N = cfg.steps, cfg.envs
    for _ in range(cfg.iterations):
        O, A, LP = np.zeros((T, N, n_obs)), np.zeros((T, N, 2)), np.zeros((T, N))
        R, D, V, V1 = np.zeros((T, N)), np.zeros((T, N), dtype=bool), np.zeros((T, N)), np.zeros((T, N))
        for t in range(T):
            mu = actor.forward(theta, obs)
            a = mu + np.exp(log_std) * rng.standard_normal(mu.shape)
            O[t], A[t], LP[t], V[t] = obs, a, log_prob(a, mu, log_std), critic.forward(psi, obs)[:, 0]
            obs, r, term, trunc, infos = envs.step(np.clip(a, -1.0, 1.0))
            done = term | trunc
            nxt = np.where(done[:, None], infos["final_obs"], obs) if done.any() else obs
            v1 = critic.forward(psi, nxt)[:, 0]
            R[t] = r + cfg.gamma * np.where(trunc, v1, 0.0)
            V1[t], D[t] = v1, done
        adv = ppo.gae(R, V, V1, D, cfg.gamma, cfg.lam)
        ret = (adv + V).reshape(-1)
        adv = adv.reshape(-1)
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        O, A, LP = O.reshape(T * N, -1), A.reshape(T * N, -1), LP.reshape(-1)
        for _ in range(cfg.epochs):
            order = rng.permutation(T * N)
            for start in range(0, T * N, cfg.minibatch):
                j = order[start : start + cfg.minibatch]
                _, g_theta, g_std, _ = surrogate(actor, theta, log_std, O[j], A[j], LP[j], adv[j], cfg.clip,
                                                 cfg.entropy_coef)
                step = opt_pi.step(np.concatenate([theta, log_std]),
                                   _norm_capped(np.concatenate([g_theta, g_std]), cfg.max_grad))
                theta, log_std = step[:-2], step[-2:]
                _, g_psi = ppo.value_loss(critic, psi, O[j], ret[j])
                psi = opt_v.step(psi, _norm_capped(g_psi, cfg.max_grad))
    return theta, log_std


@pytest.mark.parametrize("seed", [0, 3])
def test_recording_diagnostics_leaves_training_unchanged(seed):
    cfg = ppo.PPOConfig(**SMALL)
    policy, history = ppo.train_ppo(seed=seed, config=cfg)
    theta, log_std = _reference_ppo(seed, cfg)
    assert len(history) == 2 and {"approx_kl", "max_ratio_dev"} <= set(history[-1])
    assert np.array_equal(policy.theta, theta)
    assert np.array_equal(policy.log_std, log_std)


def test_recorded_diagnostics_equal_a_direct_computation(monkeypatch):
    cfg = ppo.PPOConfig(**SMALL)
    calls, ends = [], []

    def recording_surrogate(net, theta, log_std, obs, act, old_logp, adv, clip, entropy_coef):
        calls.append((net, theta.copy(), log_std.copy(), obs.copy(), act.copy(), old_logp.copy()))
        return surrogate(net, theta, log_std, obs, act, old_logp, adv, clip, entropy_coef)

    def callback(policy, record):
        ends.append((policy.theta.copy(), policy.log_std.copy()))
        return False

    monkeypatch.setattr(ppo, "surrogate", recording_surrogate)
    _, history = ppo.train_ppo(seed=1, config=cfg, callback=callback)
    per_epoch = -(-cfg.envs * cfg.steps // cfg.minibatch)
    per_iteration = cfg.epochs * per_epoch
    assert len(calls) == cfg.iterations * per_iteration
    for i, record in enumerate(history):
        mine = calls[i * per_iteration : (i + 1) * per_iteration]
        # approx_kl: the mean over the minibatch steps of mean(log pi_old - log pi) before each step
        kl = np.mean([np.mean(old - log_prob(act, net.forward(th, obs), ls)) for net, th, ls, obs, act, old in mine])
        assert record["approx_kl"] == pytest.approx(kl, rel=1e-12, abs=1e-15)
        # max_ratio_dev: over the whole batch (one epoch's minibatches), the policy after the update
        net = mine[0][0]
        obs = np.concatenate([c[3] for c in mine[:per_epoch]])
        act = np.concatenate([c[4] for c in mine[:per_epoch]])
        old = np.concatenate([c[5] for c in mine[:per_epoch]])
        assert len(obs) == cfg.envs * cfg.steps
        theta_end, log_std_end = ends[i]
        ratio = np.exp(log_prob(act, net.forward(theta_end, obs), log_std_end) - old)
        assert record["max_ratio_dev"] == pytest.approx(np.max(np.abs(ratio - 1.0)), rel=1e-12)
        assert record["max_ratio_dev"] > 0.0
