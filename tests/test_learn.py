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
from quad2d.learn.evaluate import make_vec, rollout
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
    # the env steps the episodes took: at most 100 per episode (fewer after a crash), counted iteration by iteration
    steps = [r["env_steps"] for r in history]
    assert 0 < steps[0] and all(b > a for a, b in zip(steps, steps[1:]))
    assert all(b - a <= 32 * 4 * 100 for a, b in zip([0] + steps, steps))


def test_lqr_baseline_succeeds_through_the_env():
    lqr = LQR(Params.realistic(), target=(0.0, 2.0))
    res = evaluate(ControllerPolicy(lqr), episodes=50, seed=0)
    assert res["success_rate"] == 1.0 and res["final_error_p99"] < 0.01


def test_controller_policy_passes_the_episode_time():
    p, seen = Params.realistic(), []

    def hover(t, x):
        seen.append(t)
        return np.tile([p.m * p.g, 0.0], (len(x), 1))

    envs = make_vec("quad2d/Hover-v0", 3, {"max_steps": 5})
    rollout(ControllerPolicy(hover), envs, seed=0)
    assert seen == pytest.approx([0.0, 0.02, 0.04, 0.06, 0.08], abs=1e-15)  # a tracker needs the time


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
        (["train", "quad2d/Race-v0", "--algo", "ppo", "--out", "x.npz", "--track", "monaco"], "invalid choice"),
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


def test_evaluate_names_the_envs_it_measures():
    with pytest.raises(ValueError, match="takes quad2d/Hover-v0 or quad2d/Race-v0, got 'quad2d/Swim-v0'"):
        evaluate(None, env_id="quad2d/Swim-v0", episodes=2)


# -- race evaluation -----------------------------------------------------------------------------------------

# Two gates one above the other, their normals pointing up: a vehicle climbing straight up passes both.
COLUMN = [(0.0, 1.5, 1.0, np.pi / 2), (0.0, 3.0, 1.0, np.pi / 2)]
CLIMB = 1.5  # thrust of the climb, in nominal weights


def _column():
    from quad2d.race import make_track

    return make_track(COLUMN, start=(0.0, 0.5), name="column")


def _climber():
    p = Params.realistic()
    return ControllerPolicy(lambda t, x: np.tile([CLIMB * p.m * p.g, 0.0], (len(x), 1)))


def _climb_lap_time(m, T=0.02, z0=0.5):
    """Crossing time of the top gate for a level climb from rest: samples z_k = z0 + a (k T)^2 / 2, then
    the crossing interpolated linearly between the two samples around it (the race rules' definition)."""
    p = Params.realistic()
    a = CLIMB * p.m * p.g / m - p.g
    z = z0 + 0.5 * a * (T * np.arange(400)) ** 2
    k = int(np.argmax(z >= COLUMN[1][1])) - 1
    return T * (k + (COLUMN[1][1] - z[k]) / (z[k + 1] - z[k]))


def test_race_lap_times_are_the_closed_form_ones_nominal_and_with_mass_errors(monkeypatch):
    from quad2d.envs import race
    from quad2d.learn.evaluate import MASS_ERROR, evaluate_race

    monkeypatch.setattr(race, "START_NOISE", np.zeros(6))  # every start at rest at the track's start
    kw = {"track": _column()}
    nominal = evaluate_race(_climber(), episodes=3, seed=0, env_kwargs=kw, return_laps=True)
    assert (nominal["gate_pass_rate"], nominal["finish_rate"], nominal["crash_rate"]) == (1.0, 1.0, 0.0)
    m = Params.realistic().m
    np.testing.assert_allclose(nominal["lap_times"], _climb_lap_time(m), rtol=1e-10)
    assert nominal["lap_time_std"] == pytest.approx(0.0, abs=1e-12)
    heavy = evaluate_race(_climber(), episodes=5, seed=0, env_kwargs=kw, perturbation="mass", return_laps=True)
    masses = m * (1.0 + np.linspace(-MASS_ERROR, MASS_ERROR, 5))  # evenly spread over 0.9 m to 1.1 m
    expected = [_climb_lap_time(mi) for mi in masses]
    np.testing.assert_allclose(heavy["lap_times"], expected, rtol=1e-10)
    assert heavy["lap_time_min"] == pytest.approx(expected[0]) and heavy["lap_time_max"] == pytest.approx(expected[-1])
    assert heavy["lap_time_p50"] == pytest.approx(_climb_lap_time(m), rel=1e-10)


def test_race_evaluation_with_gusts_follows_each_episodes_own_flight():
    import gymnasium as gym

    from quad2d.learn.evaluate import evaluate_race
    from quad2d.race import follow

    track = _column()
    seed, n = 3, 6
    lqr = lambda: ControllerPolicy(LQR(Params.realistic(), target=(0.0, 4.0)))  # up the column from any start
    report = evaluate_race(lqr(), episodes=n, seed=seed, env_kwargs={"track": track}, perturbation="gust",
                           return_laps=True)
    nominal = evaluate_race(lqr(), episodes=n, seed=seed, env_kwargs={"track": track}, return_laps=True)
    assert nominal["finish_rate"] == 1.0
    passed = late = early = 0
    for i in range(n):  # the same episode flown alone: a single env with gusts, seeded seed + i
        env = gym.make("quad2d/Race-v0", track=track, gusts=True).unwrapped
        ctrl = lqr()
        ctrl.env = env
        obs, _ = env.reset(seed=seed + i)
        states, done = [env.state], False
        while not done:
            obs, _, term, trunc, info = env.step(ctrl.act(obs[None])[0])
            states.append(env.state)
            done = term or trunc
        passed += info["gates_passed"]
        log = follow(track, 0.02 * np.arange(len(states)), np.array(states), Params.realistic().l)
        lap = log.lap_time[0]
        # (LQR's products over a batch of 6 and of 1 may differ in the last bit)
        assert report["lap_times"][i] == (pytest.approx(lap, rel=1e-9) if np.isfinite(lap) else None)
        # causality: a gust that starts after the lap leaves it alone; one that starts before changes it
        if env.gust[2] > nominal["lap_times"][i]:
            assert report["lap_times"][i] == nominal["lap_times"][i]
            late += 1
        elif env.gust[2] < nominal["lap_times"][i] - 0.02:
            assert report["lap_times"][i] != nominal["lap_times"][i]
            early += 1
    assert report["gate_pass_rate"] == passed / (2 * n)
    assert report["finish_rate"] > 0.5 and late and early


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"episodes": 0}, "episodes must be"),
        ({"seed": -1}, "seed must be"),
        ({"seed": 10**6 - 5, "episodes": 10}, "seed must be"),
        ({"perturbation": "wind"}, "perturbation must be"),
    ],
)
def test_race_evaluation_refuses_bad_input(kw, message):
    from quad2d.learn.evaluate import evaluate_race

    with pytest.raises(ValueError, match=message):
        evaluate_race(_climber(), **kw)


def test_a_trained_racer_evaluates_the_same_from_its_file(tmp_path):
    from quad2d.learn.evaluate import evaluate_race
    from quad2d.learn.ppo import train_ppo
    from quad2d.learn.presets import config
    from quad2d.learn.train import train

    kw = {"track": "loop", "max_steps": 100}
    out = tmp_path / "racer.npz"
    train("quad2d/Race-v0", "ppo", 4, out, iterations=2, env_kwargs=kw)
    racer, _ = train_ppo("quad2d/Race-v0", 4, config("quad2d/Race-v0", "ppo", 2), kw)
    loaded = load_policy(out)
    assert loaded.env_kwargs == kw
    runs = [evaluate_race(loaded, episodes=20, seed=0, perturbation="both", return_laps=True) for _ in range(2)]
    assert runs[0] == runs[1] == evaluate_race(racer, episodes=20, seed=0, perturbation="both", return_laps=True)
    assert evaluate(loaded, "quad2d/Race-v0", episodes=20, seed=0) == evaluate_race(racer, episodes=20, seed=0)


def test_cli_trains_and_evaluates_a_racer(tmp_path, capsys):
    from quad2d.learn.__main__ import main
    from quad2d.learn.evaluate import evaluate_race

    out = tmp_path / "racer.npz"
    assert main(["train", "quad2d/Race-v0", "--algo", "ppo", "--seed", "0", "--out", str(out), "--track", "reversal",
                 "--laps", "2", "--gusts", "--domain-randomisation", "--iterations", "1"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["env"] == "quad2d/Race-v0" and summary["iterations"] == 1
    racer = load_policy(out)
    assert racer.env_kwargs == {"track": "reversal", "laps": 2, "gusts": True, "domain_randomisation": True}
    assert main(["evaluate", str(out), "--episodes", "10", "--seed", "3", "--perturbation", "mass"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report == evaluate_race(racer, episodes=10, seed=3, perturbation="mass")
    assert report["track"] == "reversal" and report["episodes"] == 10 and report["perturbation"] == "mass"


def test_cli_racer_options_start_from_the_tuned_ones_of_that_learner(tmp_path, capsys):
    from quad2d.learn.__main__ import main

    out = tmp_path / "racer.npz"
    assert main(["train", "quad2d/Race-v0", "--algo", "ppo", "--out", str(out), "--no-gusts", "--iterations", "1"]) == 0
    assert load_policy(out).env_kwargs == {"domain_randomisation": True, "gusts": False}
    assert main(["train", "quad2d/Race-v0", "--algo", "es", "--out", str(out), "--iterations", "1"]) == 0
    assert load_policy(out).env_kwargs == {}  # nothing tuned for ES on Race-v0: the env's defaults
    capsys.readouterr()


@pytest.mark.parametrize(
    "args, message",
    [
        (["train", "quad2d/Hover-v0", "--algo", "es", "--out", "x.npz", "--track", "loop"], "options of quad2d/Race-v0"),
        (["train", "quad2d/Race-v0", "--algo", "ppo", "--out", "x.npz", "--laps", "0"], "laps must be"),
        (["evaluate", "hover.npz", "--perturbation", "gust"], "--perturbation is for quad2d/Race-v0"),
        (["evaluate", "racer.npz", "--episodes", "0"], "episodes must be"),
        (["evaluate", "hover.npz", "--env", "quad2d/Race-v0"], "the policy takes 7 observations"),
        (["evaluate", "racer.npz", "--env", "quad2d/Hover-v0"], "the policy takes 13 observations"),
    ],
)
def test_cli_refuses_bad_race_options(tmp_path, monkeypatch, capsys, args, message):
    from quad2d.learn.__main__ import main

    monkeypatch.chdir(tmp_path)
    for name, env_id, n_obs in [("hover.npz", "quad2d/Hover-v0", 7), ("racer.npz", "quad2d/Race-v0", 13)]:
        net = MLP((n_obs, 4, 2))
        Policy(net, net.init(RNG), env_id=env_id).save(tmp_path / name)
    before = set(os.listdir(tmp_path))
    assert main(args) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.out == ""
    assert set(os.listdir(tmp_path)) == before


def _tiny_race_runs():
    from quad2d.learn.parallel import Run
    from quad2d.learn.ppo import PPOConfig

    cfg = PPOConfig(iterations=3, envs=16, steps=16, minibatch=64)
    return [Run("quad2d/Race-v0", "ppo", seed, cfg, {"domain_randomisation": True, "gusts": True},
                {"episodes": 4, "every": 1}) for seed in (0, 1)]


def test_runs_trained_side_by_side_equal_the_runs_trained_here():
    from quad2d.learn.parallel import train_many

    runs = _tiny_race_runs()
    apart, here = train_many(runs, processes=2), train_many(runs, processes=1)
    for (p1, h1, c1), (p2, h2, c2) in zip(apart, here):
        assert np.array_equal(p1.theta, p2.theta) and np.array_equal(p1.log_std, p2.log_std)
        np.testing.assert_array_equal([r["mean_return"] for r in h1], [r["mean_return"] for r in h2])  # NaN: none ended
        assert [len(c1), len(c2)] == [3, 3]
        assert [p["gate_pass_rate"] for p in c1] == [p["gate_pass_rate"] for p in c2]
    assert not np.array_equal(apart[0][0].theta, apart[1][0].theta)  # two seeds, two policies


def test_lap_curve_records_the_race_evaluation_of_the_policy_as_it_stands():
    from quad2d.learn import evaluate_race
    from quad2d.learn.curves import CURVE_SEED, LapCurve

    net = MLP((13, 8, 2), squash=True)
    policy = Policy(net, net.init(np.random.default_rng(0)), env_id="quad2d/Race-v0")
    curve = LapCurve(episodes=4, every=2)
    assert curve(policy, {"iteration": 1, "env_steps": 10, "seconds": 0.1}) is False and curve.points == []
    curve(policy, {"iteration": 2, "env_steps": 20, "seconds": 0.2})
    report = evaluate_race(policy, 4, CURVE_SEED)
    point = curve.points[0]
    assert point["env_steps"] == 20 and point["gate_pass_rate"] == report["gate_pass_rate"]
    assert point["finish_rate"] == report["finish_rate"] == 0.0 and np.isnan(point["lap_time"])
    assert curve.first_lap() is None


def test_train_many_refuses_bad_input():
    from quad2d.learn.parallel import Run, train_many

    with pytest.raises(ValueError, match="non-empty sequence"):
        train_many([])
    with pytest.raises(ValueError, match="processes"):
        train_many(_tiny_race_runs(), processes=0)
    with pytest.raises(ValueError, match="unknown algorithm"):
        train_many([Run("quad2d/Race-v0", "sac", 0)], processes=1)


def test_a_recorded_flight_is_the_closed_form_climb_and_ends_at_the_lap():
    from quad2d.learn.flights import fly
    from quad2d.race import follow

    track = _column()
    run = fly(_climber(), state=[0.0, 0.5, 0.0, 0.0, 0.0, 0.0], env_kwargs={"track": track})
    p = Params.realistic()
    a = CLIMB * p.m * p.g / p.m - p.g
    assert run.event is None and run.method == "rk4" and run.x.shape == (run.t.size, 6) == (run.u.shape[0], 6)
    np.testing.assert_allclose(np.diff(run.t), 0.02)
    np.testing.assert_allclose(run.z, 0.5 + 0.5 * a * run.t**2, atol=1e-12)  # RK4 is exact on a parabola
    np.testing.assert_allclose(run.u[:, 0], CLIMB * p.m * p.g)
    log = follow(track, run.t, run.x, p.l)
    assert log.finished[0] and log.lap_time[0] == pytest.approx(_climb_lap_time(p.m), rel=1e-10)
    assert run.t[-1] - 0.02 < log.lap_time[0] <= run.t[-1]  # the episode ends at the step of the last gate


def test_a_recorded_flight_that_hits_the_ground_is_a_crash():
    from quad2d.learn.flights import fly

    falling = ControllerPolicy(lambda t, x: np.zeros((len(x), 2)))
    run = fly(falling, state=[0.0, 0.5, 0.0, 0.0, 0.0, 0.0], env_kwargs={"track": _column()})
    assert run.event == "crash" and run.z[-1] < 0.5 and run.t[-1] == pytest.approx(0.02 * (run.t.size - 1))
    hover_fall = fly(falling, "quad2d/Hover-v0", state=[0.0, 0.5, 0.0, 0.0, 0.0, 0.0], env_kwargs={})
    assert hover_fall.event == "crash" and hover_fall.t[-1] < 1.0  # Hover reports no "crashed": its end says it


def test_controller_policy_converts_thrusts_with_the_nominal_rotor_limit():
    # Like for like with a learned policy: on randomised vehicles the controller knows only the nominal
    # vehicle, so its thrusts become rotor fractions of the nominal limit, not of each vehicle's own.
    p = Params.realistic()
    asked = 0.4 * p.F_max  # N per rotor

    def constant(t, x):
        return np.tile([2.0 * asked, 0.0], (len(x), 1))

    envs = make_vec("quad2d/Hover-v0", 64, {"domain_randomisation": True, "max_steps": 3})
    envs.reset(seed=0)
    policy = ControllerPolicy(constant)
    policy.env = envs
    own = envs.vehicle_params[:, 2]
    assert np.ptp(own) > 0.1 * p.F_max  # the vehicles' own limits differ
    action = policy.act(None)
    assert np.array_equal(action, np.full((64, 2), 2.0 * asked / p.F_max - 1.0))
