"""quad2d.learn: gradients against finite differences, Jacobians against SymPy, learning, files, command line."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad2d import Params
from quad2d.control import LQR
from quad2d.dynamics import _field
from quad2d.integrators import METHODS
from quad2d.learn import MLP, ControllerPolicy, ESConfig, Policy, evaluate, load_policy, train_es
from quad2d.learn.bptt import episode_loss_and_gradient
from quad2d.learn.differentiable import field_jacobians, rk4_vjp
from quad2d.learn.es import centred_ranks
from quad2d.learn.evaluate import make_vec
from quad2d.learn.gaussian import log_prob, surrogate
from quad2d.learn.ppo import gae, value_loss
from quad2d.learn.reinforce import rewards_to_go

ROOT = Path(__file__).resolve().parents[1]
RNG = np.random.default_rng(2026)


def _fd_directional(fun, theta, direction, eps=1e-6):
    return (fun(theta + eps * direction) - fun(theta - eps * direction)) / (2 * eps)


@pytest.mark.parametrize("squash", [True, False])
def test_mlp_backward_matches_finite_differences(squash):
    net = MLP((5, 7, 6, 3), squash=squash)
    theta = net.init(RNG, output_scale=1.0)
    x, w = RNG.normal(size=(11, 5)), RNG.normal(size=(11, 3))
    y, cache = net.forward(theta, x, cache=True)
    grad = net.backward(theta, cache, w)
    for _ in range(3):
        d = RNG.normal(size=theta.size)
        assert grad @ d == pytest.approx(_fd_directional(lambda t: np.sum(w * net.forward(t, x)), theta, d), rel=1e-7)
    gx = net.input_gradient(theta, cache, w)
    d = RNG.normal(size=x.shape)
    fd = (np.sum(w * net.forward(theta, x + 1e-6 * d)) - np.sum(w * net.forward(theta, x - 1e-6 * d))) / 2e-6
    assert np.sum(gx * d) == pytest.approx(fd, rel=1e-7)


def test_population_forward_is_each_members_forward():
    net = MLP((4, 8, 2))
    thetas = np.stack([net.init(RNG) for _ in range(3)])
    x = RNG.normal(size=(3, 5, 4))
    out = net.forward_population(thetas, x)
    for k in range(3):
        np.testing.assert_allclose(out[k], net.forward(thetas[k], x[k]), rtol=1e-13)


@pytest.mark.parametrize("clip", [None, 0.2])
def test_surrogate_gradients_match_finite_differences(clip):
    net = MLP((4, 6, 2), squash=False)
    theta, log_std = net.init(RNG, output_scale=1.0), np.array([-0.3, 0.2])
    obs, act, adv = RNG.normal(size=(40, 4)), RNG.normal(size=(40, 2)), RNG.normal(size=40)
    old = log_prob(act, net.forward(theta, obs), log_std) + RNG.normal(scale=0.3, size=40)  # ratios away from 1
    _, g_theta, g_std, info = surrogate(net, theta, log_std, obs, act, old, adv, clip, entropy_coef=0.01)
    if clip is not None:
        assert 0.0 < info["clip_fraction"] < 1.0  # both branches are exercised
    loss_t = lambda t: surrogate(net, t, log_std, obs, act, old, adv, clip, 0.01)[0]
    loss_s = lambda s: surrogate(net, theta, s, obs, act, old, adv, clip, 0.01)[0]
    d = RNG.normal(size=theta.size)
    assert g_theta @ d == pytest.approx(_fd_directional(loss_t, theta, d), rel=1e-5)
    e = RNG.normal(size=2)
    assert g_std @ e == pytest.approx(_fd_directional(loss_s, log_std, e), rel=1e-5)


def test_value_loss_gradient_matches_finite_differences():
    net = MLP((3, 5, 1), squash=False)
    phi = net.init(RNG, output_scale=1.0)
    obs, targets = RNG.normal(size=(20, 3)), RNG.normal(size=20)
    _, grad = value_loss(net, phi, obs, targets)
    d = RNG.normal(size=phi.size)
    assert grad @ d == pytest.approx(_fd_directional(lambda p: value_loss(net, p, obs, targets)[0], phi, d), rel=1e-7)


def test_gaussian_log_prob_is_the_normal_density():
    a, mu, log_std = np.array([[0.3, -0.1]]), np.array([[0.0, 0.2]]), np.array([-1.0, 0.5])
    s = np.exp(log_std)
    density = np.prod(np.exp(-0.5 * ((a - mu) / s) ** 2) / (s * np.sqrt(2 * np.pi)))
    assert log_prob(a, mu, log_std)[0] == pytest.approx(np.log(density), rel=1e-12)


def test_gae_with_lambda_one_is_the_discounted_return_minus_the_value():
    r = np.array([[1.0], [2.0], [3.0]])
    v = np.array([[0.5], [0.2], [0.1]])
    v1 = np.array([[0.2], [0.1], [9.0]])
    done = np.array([[False], [False], [True]])
    adv = gae(r, v, v1, done, gamma=0.9, lam=1.0)
    assert adv[0, 0] == pytest.approx(1 + 0.9 * 2 + 0.81 * 3 - 0.5)
    assert adv[2, 0] == pytest.approx(3 - 0.1)  # the episode ended: no bootstrap
    G = rewards_to_go(r, ~np.zeros_like(done), 0.9)
    assert G[0, 0] == pytest.approx(1 + 0.9 * 2 + 0.81 * 3)


def test_centred_ranks_ignore_the_scale_of_returns():
    x = RNG.normal(size=9)
    np.testing.assert_array_equal(centred_ranks(x), centred_ranks(1e6 * x + 3))
    assert centred_ranks(x).sum() == pytest.approx(0.0, abs=1e-12)


def test_field_jacobians_equal_sympys():
    from quad2d import symbolic
    import sympy as sm

    x, u, f = symbolic.state_space()
    p = Params.realistic()
    values = symbolic.parameter_values(p)
    A_sym = sm.lambdify([list(x), list(u)], f.jacobian(x).subs(values), "numpy")
    B_sym = sm.lambdify([list(x), list(u)], f.jacobian(u).subs(values), "numpy")
    xs, us = RNG.normal(size=(4, 6)), RNG.uniform(0, 10, size=(4, 2))
    A, B = field_jacobians(xs, us, p)
    for k in range(4):
        np.testing.assert_allclose(A[k], np.array(A_sym(xs[k], us[k]), dtype=float), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(B[k], np.array(B_sym(xs[k], us[k]), dtype=float), rtol=1e-13, atol=1e-15)


def test_rk4_vjp_matches_finite_differences_with_drag():
    p = dataclasses.replace(Params.realistic(), drag=0.05)
    x = tuple(RNG.normal(size=(6, 3)))
    u = tuple(RNG.uniform(1, 8, size=(2, 3)))
    lam = tuple(RNG.normal(size=(6, 3)))
    gx, gu = rk4_vjp(x, u, p, 0.01, lam)
    J = lambda x, u: np.sum(np.stack(lam) * np.stack(METHODS["rk4"](_field(u, p), x, 0.01)), axis=0)
    for i in range(8):
        xp, xm, up, um = list(x), list(x), list(u), list(u)
        if i < 6:
            xp[i], xm[i] = x[i] + 1e-6, x[i] - 1e-6
        else:
            up[i - 6], um[i - 6] = u[i - 6] + 1e-6, u[i - 6] - 1e-6
        fd = (J(tuple(xp), tuple(up)) - J(tuple(xm), tuple(um))) / 2e-6
        np.testing.assert_allclose((gx + gu)[i], fd, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("kw", [{}, {"domain_randomisation": True}])
def test_bptt_gradient_matches_finite_differences(kw):
    envs = make_vec("quad2d/Hover-v0", 3, kw)
    envs.reset(seed=1)
    x0 = envs.state
    net = MLP((7, 8, 2))
    theta = net.init(np.random.default_rng(0), output_scale=1.0)
    _, grad = episode_loss_and_gradient(net, theta, envs, x0, 20)
    loss = lambda t: episode_loss_and_gradient(net, t, envs, x0, 20)[0]
    for _ in range(2):
        d = RNG.normal(size=theta.size)
        assert grad @ d == pytest.approx(_fd_directional(loss, theta, d), rel=1e-6)


def test_bptt_refuses_gusts_it_cannot_differentiate():
    envs = make_vec("quad2d/Hover-v0", 2, {"gusts": True})
    envs.reset(seed=0)
    net = MLP((7, 4, 2))
    with pytest.raises(ValueError, match="no gusts"):
        episode_loss_and_gradient(net, net.init(RNG), envs, envs.state, 5)


def test_es_smoke_run_improves_the_return():
    kw = {"max_steps": 100}
    first = []
    policy, history = train_es(seed=3, config=ESConfig(iterations=15, pairs=16, starts=4), env_kwargs=kw,
                               callback=lambda pol, record: first.append(pol) if not first else None)
    before = evaluate(first[0], episodes=100, seed=0, env_kwargs=kw)["mean_return"]
    after = evaluate(policy, episodes=100, seed=0, env_kwargs=kw)["mean_return"]
    assert after > before + 5.0, (before, after)  # returns out of at most 100
    assert history[-1]["env_steps"] == 15 * 32 * 4 * 100


def test_lqr_baseline_succeeds_through_the_env():
    lqr = LQR(Params.realistic(), target=(0.0, 2.0))
    res = evaluate(ControllerPolicy(lqr), episodes=50, seed=0)
    assert res["success_rate"] == 1.0 and res["final_error_p99"] < 0.01


def test_policy_round_trip_gives_identical_actions(tmp_path):
    net = MLP((7, 16, 2), squash=False)
    pol = Policy(net, net.init(RNG, output_scale=1.0), np.array([-1.0, -0.5]), "quad2d/Hover-v0",
                 {"action_mode": "rate"}, "ppo")
    path = tmp_path / "p.npz"
    pol.save(path)
    back = load_policy(path)
    obs = RNG.normal(size=(50, 7))
    np.testing.assert_array_equal(back.act(obs), pol.act(obs))
    assert (back.env_kwargs, back.algo, back.net.squash) == ({"action_mode": "rate"}, "ppo", False)
    np.testing.assert_array_equal(back.log_std, pol.log_std)
    assert os.listdir(tmp_path) == ["p.npz"]  # no temporary file left


@pytest.mark.parametrize("content", [b"not a zip file", b"PK\x03\x04 broken"])
def test_corrupt_policy_files_are_refused(tmp_path, content):
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="not a valid quad2d policy file"):
        load_policy(path)


def test_policy_file_with_wrong_shapes_is_refused(tmp_path):
    path = tmp_path / "p.npz"
    Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params)).save(path)
    with np.load(path) as data:
        parts = dict(data)
    parts["theta"] = parts["theta"][:-1]
    np.savez(path, **parts)
    with pytest.raises(ValueError, match="theta must have shape"):
        load_policy(path)


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "quad2d.learn", *args], capture_output=True, text=True, cwd=cwd,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


def test_cli_trains_and_evaluates(tmp_path):
    out = tmp_path / "policy.npz"
    res = _cli("train", "quad2d/Hover-v0", "--algo", "es", "--seed", "1", "--out", str(out), "--iterations", "2",
               cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout.strip().splitlines()[-1])
    assert summary["iterations"] == 2 and summary["env_steps"] > 0 and out.exists()
    assert "ES [" in res.stderr  # the progress bar
    res = _cli("evaluate", str(out), "--episodes", "20", "--seed", "5", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    report = json.loads(res.stdout)
    assert {"success_rate", "mean_return", "final_error_p50", "final_error_p90"} <= set(report)
    assert 0.0 <= report["success_rate"] <= 1.0 and report["episodes"] == 20


@pytest.mark.parametrize(
    "args, message",
    [
        (["train", "quad2d/Hover-v0", "--algo", "sgd", "--out", "x.npz"], "invalid choice"),
        (["train", "quad2d/Hoover-v0", "--algo", "es", "--out", "x.npz"], "unknown environment id"),
        (["train", "quad2d/Hover-v0", "--algo", "es", "--out", "nowhere/x.npz"], "does not exist"),
        (["evaluate", "bad.npz"], "not a valid quad2d policy file"),
        (["evaluate", "missing.npz"], "no policy file"),
    ],
)
def test_cli_refuses_bad_input_and_writes_nothing(tmp_path, args, message):
    (tmp_path / "bad.npz").write_bytes(b"garbage")
    before = set(os.listdir(tmp_path))
    res = _cli(*args, cwd=tmp_path)
    assert res.returncode == 2 and message in res.stderr and res.stdout == ""
    assert set(os.listdir(tmp_path)) == before


def _public_learn_objects():
    import importlib
    import inspect

    for mod in ["quad2d.learn", "quad2d.learn.es", "quad2d.learn.ppo", "quad2d.learn.reinforce", "quad2d.learn.bptt",
                "quad2d.learn.gaussian", "quad2d.learn.differentiable", "quad2d.learn.evaluate",
                "quad2d.learn.train", "quad2d.learn.progress", "quad2d.learn.mlp", "quad2d.learn.policy"]:
        module = importlib.import_module(mod)
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                yield pytest.param(obj, id=f"{mod}.{name}")


@pytest.mark.parametrize("obj", list(_public_learn_objects()))
def test_docstrings_pass_the_packages_numpydoc_checks(obj):
    from test_envs import numpydoc_problems

    assert not numpydoc_problems(obj)


def test_evaluate_names_the_env_it_measures():
    from quad2d.learn.evaluate import evaluate

    with pytest.raises(ValueError, match="takes quad2d/Hover-v0, got 'quad2d/Race-v0'"):
        evaluate(None, env_id="quad2d/Race-v0", episodes=2)


def test_training_clock_leaves_the_callbacks_time_out_and_passes_on_a_stop():
    import time

    from quad2d.learn.progress import TrainingClock

    clock = TrainingClock()
    seen = []
    assert clock.report(None, "policy", {}) is False
    assert clock.report(lambda pol, rec: seen.append((pol, rec)) or time.sleep(0.3), "policy", {"k": 1}) is False
    assert seen == [("policy", {"k": 1})]
    assert clock.seconds < 0.2  # the 0.3 s the callback slept is not training time
    assert clock.report(lambda pol, rec: True, "policy", {}) is True
