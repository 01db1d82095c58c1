"""quad2d/Race-v0: vector == singles, progress reward, gate passes, crashes and laps."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import quad2d.envs  # noqa: F401  (registers the ids)
from quad2d import Params
from quad2d.envs.race import CRASH_PENALTY, DISTANCE_WEIGHT, PASS_BONUS, RATE_WEIGHT, RaceTask
from quad2d.race import builtin_track, make_track

P = Params.realistic()
HOVER = 2.0 * (0.5 * P.m * P.g) / P.F_max - 1.0  # each rotor's command for hover


def _single(**kw):
    return gym.make("quad2d/Race-v0", **kw).unwrapped


@pytest.mark.parametrize("kw", [{}, {"action_mode": "rate", "domain_randomisation": True},
                                {"domain_randomisation": True, "gusts": {"size": (0.5, 1.0), "start": (0.0, 0.2)}}])
def test_vector_env_gives_exactly_the_single_envs_episodes(kw):
    n, seed = 3, 5
    envs = gym.make_vec("quad2d/Race-v0", num_envs=n, vectorization_mode="vector_entry_point", max_steps=30, **kw)
    singles = [_single(max_steps=30, **kw) for _ in range(n)]
    obs, _ = envs.reset(seed=seed)
    assert np.array_equal(obs, np.stack([s.reset(seed=seed + i)[0] for i, s in enumerate(singles)]))
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(90):
        a = np.clip(HOVER + rng.normal(0.0, 0.3, (n, 2)), -1, 1) if not kw else rng.uniform(-1, 1, (n, 2))
        obs, rew, term, trunc, infos = envs.step(a)
        for i, s in enumerate(singles):
            o, r, te, tr, info = s.step(a[i])
            assert (rew[i], term[i], trunc[i]) == (r, te, tr)
            if te or tr:
                ends += 1
                assert np.array_equal(infos["final_obs"][i], o)
                assert infos["final_info"]["gates_passed"][i] == info["gates_passed"]
                o, _ = s.reset()
            assert np.array_equal(obs[i], o)
    assert ends >= n


def test_observation_holds_the_next_gates_posts_in_the_body_frame():
    env = _single()
    track = builtin_track("loop")
    x0 = np.array([-1.0, 1.2, 0.5 * math.pi, 1.0, 0.0, 0.0])  # standing on end, 1 m before gate 0
    obs, _ = env.reset(seed=0, options={"state": x0})
    posts = track.gates[0].posts - x0[:2]  # world frame
    c, s = math.cos(x0[2]), math.sin(x0[2])
    body = np.stack([c * posts[:, 0] + s * posts[:, 1], -s * posts[:, 0] + c * posts[:, 1]], axis=-1)
    assert np.allclose(obs[:4], body.ravel() / 5.0, atol=1e-6)
    assert np.allclose(obs[8:], [0.2, 0.0, 1.0, 0.0, 0.0], atol=1e-6)


def test_progress_is_rewarded_and_a_pass_earns_the_bonus():
    env = _single()
    # Level, 0.2 m before gate 0 (loop: at (0, 1.2), flown to the right), moving at 6 m/s (0.12 m a step).
    obs, info = env.reset(seed=0, options={"state": [-0.2, 1.2, 0.0, 6.0, 0.0, 0.0]})
    hover = np.array([HOVER, HOVER], dtype=np.float32)
    _, r1, term, _, info = env.step(hover)  # 0.12 m closer, not through yet
    assert 0.1 < r1 < 0.13 and info["gates_passed"] == 0 and not term
    _, r2, term, _, info = env.step(hover)
    assert info["gates_passed"] == 1 and not term
    assert PASS_BONUS < r2 < PASS_BONUS + 0.12  # 0.08 m before the centre to 0.04 m past it, and the bonus
    obs, _, _, _, _ = env.step(hover)  # the observation now shows gate 1's posts
    posts = builtin_track("loop").gates[1].posts - env.state[:2]
    assert np.allclose(obs[:4], posts.ravel() / 5.0, atol=1e-5)


def test_the_distance_reward_charges_the_distance_to_the_gate_due_next():
    env = _single(reward="distance")
    hover = np.array([HOVER, HOVER], dtype=np.float32)
    env.reset(seed=0, options={"state": [-0.2, 1.2, 0.0, 6.0, 0.0, 0.0]})
    _, r1, _, _, _ = env.step(hover)  # 0.08 m before gate 0's centre: a small charge, no bonus
    d1 = np.hypot(*(env.state[:2] - builtin_track("loop").gates[0].center))
    first_change = RATE_WEIGHT * 2 * HOVER**2  # the action moved from zero to hover
    assert math.isclose(r1, -DISTANCE_WEIGHT * d1 - first_change, rel_tol=0, abs_tol=1e-6) and 0.07 < d1 < 0.09
    _, r2, _, _, info = env.step(hover)  # through gate 0: the bonus, and now the far gate 1 is charged
    d2 = np.hypot(*(env.state[:2] - builtin_track("loop").gates[1].center))
    assert info["gates_passed"] == 1 and d2 > 3.0
    assert math.isclose(r2, PASS_BONUS - DISTANCE_WEIGHT * d2, rel_tol=0, abs_tol=1e-6)


def test_a_post_ends_the_episode_with_the_penalty():
    env = _single()
    env.reset(seed=0, options={"state": [-0.1, 1.7, 0.0, 5.0, 0.0, 0.0]})  # straight into the top post
    _, r, term, trunc, info = env.step(np.array([HOVER, HOVER], dtype=np.float32))
    assert term and not trunc and info["crashed"] == 1.0 and r < -CRASH_PENALTY + 1.0


def test_the_episode_ends_after_its_laps():
    two = make_track([(0.0, 1.5, 1.0, 0.0), (0.6, 1.5, 1.0, 0.0)], start=(-1.0, 1.5))
    env = _single(track=two, laps=1)
    env.reset(seed=0, options={"state": [-0.1, 1.5, 0.0, 40.0, 0.0, 0.0]})
    _, r, term, _, info = env.step(np.array([HOVER, HOVER], dtype=np.float32))  # 0.8 m: through both gates
    assert term and info["gates_passed"] == 2 and info["laps"] == 1 and info["crashed"] == 0.0
    assert r > 2 * PASS_BONUS - 1.0


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="unknown track"):
        RaceTask("monaco")
    with pytest.raises(ValueError, match="laps"):
        RaceTask("loop", laps=0)
    with pytest.raises(ValueError, match="track must be"):
        RaceTask(3)
    with pytest.raises(ValueError, match="reward must be one of"):
        RaceTask("loop", reward="speed")
