"""The Gymnasium environments: API conformance, physics, vector == singles, reward, termination, errors."""

from __future__ import annotations

import inspect
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import quad2d.envs
from quad2d import Params, simulate
from quad2d.envs import HoverVectorEnv, RATE_MAX
from quad2d.envs.hover import BOX, REWARD_WEIGHTS, TARGET


MODES = [
    pytest.param({"action_mode": "rotors"}, id="rotors"),
    pytest.param({"action_mode": "rate"}, id="rate"),
    pytest.param({"action_mode": "rotors", "domain_randomisation": True}, id="rotors-dr"),
    pytest.param({"action_mode": "rate", "domain_randomisation": True}, id="rate-dr"),
    pytest.param({"action_mode": "rotors", "domain_randomisation": True,
                  "gusts": {"size": (0.5, 1.0), "start": (0.0, 0.2)}}, id="rotors-dr-gusts"),  # early, strong gusts
]
P = Params.realistic()
HOVER_ROTORS = 2.0 * (0.5 * P.m * P.g) / P.F_max - 1.0  # each rotor's command for hover


def _single(**kw):
    return gym.make("quad2d/Hover-v0", **kw).unwrapped


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("kw", MODES)
def test_check_env_passes_silently(env_id, kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, render_mode="rgb_array", **kw).unwrapped)


def test_make_vec_gives_the_native_vector_env():
    envs = gym.make_vec("quad2d/Hover-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, HoverVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (3, 7) and envs.single_observation_space.contains(obs[0])
    assert envs.action_space.shape == (3, 2)


@pytest.mark.parametrize("kw", MODES)
def test_vector_env_gives_exactly_the_single_envs_episodes(kw):
    n, seed = 4, 123
    envs = HoverVectorEnv(num_envs=n, max_steps=25, **kw)
    singles = [_single(max_steps=25, **kw) for _ in range(n)]
    obs, _ = envs.reset(seed=seed)
    assert np.array_equal(obs, np.stack([s.reset(seed=seed + i)[0] for i, s in enumerate(singles)]))
    rng = np.random.default_rng(0)
    ends = 0
    for t in range(80):  # several episodes each, with crashes and truncations
        a = rng.uniform(-1, 1, (n, 2))
        obs, rew, term, trunc, infos = envs.step(a)
        for i, s in enumerate(singles):
            o, r, te, tr, info = s.step(a[i])
            assert (rew[i], term[i], trunc[i]) == (r, te, tr)
            if te or tr:
                ends += 1
                assert np.array_equal(infos["final_obs"][i], o)
                assert infos["final_info"]["position_error"][i] == info["position_error"]
                o, _ = s.reset()
            assert np.array_equal(obs[i], o)
    assert ends >= 2 * n


def test_physics_is_the_packages_rk4():
    env = _single()
    x0 = np.array([0.3, 2.0, 0.2, 0.1, -0.2, 0.5])
    env.reset(seed=0, options={"state": x0})
    a = np.array([0.2, -0.4])
    env.step(a)
    F = (a + 1.0) * 0.5 * P.F_max
    traj = simulate(x0, [F[0] + F[1], F[0] - F[1]], [0.0, 0.01, 0.02], P, method="rk4")
    np.testing.assert_allclose(env.state, traj.x[-1], rtol=0, atol=1e-12)


def test_rate_mode_tracks_the_commanded_body_rate():
    env = _single(action_mode="rate")
    env.reset(seed=0, options={"state": [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]})
    a = np.array([P.m * P.g / P.F_max - 1.0, 0.25])  # weight-sized collective thrust, 2 rad/s
    for _ in range(15):  # 0.3 s, twelve time constants of the rate loop
        env.step(a)
    assert env.state[5] == pytest.approx(0.25 * RATE_MAX, rel=1e-3)


def test_reward_is_one_at_the_target_and_falls_with_distance():
    env = _single()
    still = [TARGET[0], TARGET[1], 0.0, 0.0, 0.0, 0.0]
    env.reset(seed=0, options={"state": still})
    _, r_at, *_ = env.step(np.array([HOVER_ROTORS, HOVER_ROTORS]))
    assert r_at == pytest.approx(1.0, abs=1e-6)
    d = 0.5
    env.reset(seed=0, options={"state": [TARGET[0] + d, TARGET[1], 0.0, 0.0, 0.0, 0.0]})
    _, r_off, *_ = env.step(np.array([HOVER_ROTORS, HOVER_ROTORS]))
    expected = 0.5 * (np.exp(-d / REWARD_WEIGHTS["position"]) + np.exp(-d / REWARD_WEIGHTS["hold"]))
    assert r_off == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(
    "state, crash",
    [
        ([0.0, 0.01, 0.0, 0.0, -1.0, 0.0], True),  # C hits the ground
        ([0.0, 0.2, 0.9, 0.0, -1.0, 0.0], True),  # a rotor tip hits the ground first (C still above)
        ([BOX["y"] + TARGET[0] - 0.001, 2.0, 0.0, 0.5, 0.0, 0.0], True),  # leaves the box sideways
        ([0.0, TARGET[1] + BOX["z_above"] - 0.001, 0.0, 0.0, 0.5, 0.0], True),  # and above
        ([0.0, 0.5, 0.0, 0.0, 0.0, 0.0], False),
    ],
)
def test_termination_on_crash_and_box(state, crash):
    env = _single()
    env.reset(seed=0, options={"state": state})
    _, _, terminated, truncated, _ = env.step(np.array([HOVER_ROTORS, HOVER_ROTORS]))
    assert terminated is crash and truncated is False
    if state[1] == 0.2:
        assert env.state[1] > 0.0  # C itself is above ground


def test_truncation_at_the_time_limit():
    env = _single(max_steps=3)
    env.reset(seed=0, options={"state": [TARGET[0], TARGET[1], 0.0, 0.0, 0.0, 0.0]})
    hover = np.array([HOVER_ROTORS, HOVER_ROTORS])
    flags = [env.step(hover)[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_domain_randomisation_draws_vehicles_within_the_ranges():
    envs = HoverVectorEnv(num_envs=200, domain_randomisation=True)
    envs.reset(seed=0)
    m = envs.batch.params.m
    assert m.shape == (200,) and 0.8 * P.m <= m.min() < 0.85 * P.m and 1.15 * P.m < m.max() <= 1.2 * P.m
    assert np.all(envs.batch.params.drag <= 0.1)
    plain = HoverVectorEnv(num_envs=2)
    plain.reset(seed=0)
    assert plain.batch.params == P


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
def test_gusts_are_drawn_after_the_start_and_the_vehicle(env_id):
    # Zero-size gusts push nothing: the first episode must be the one of an env without gusts, bit for bit.
    kw = {"domain_randomisation": True, "max_steps": 40}
    plain, gusty = gym.make(env_id, **kw).unwrapped, gym.make(env_id, gusts={"size": (0.0, 0.0)}, **kw).unwrapped
    o1, _ = plain.reset(seed=7)
    o2, _ = gusty.reset(seed=7)
    assert np.array_equal(o1, o2) and plain.batch.params == gusty.batch.params
    assert gusty.gust[3] > 0.0 and np.array_equal(plain.gust, np.zeros(4))
    rng = np.random.default_rng(1)
    for _ in range(40):
        a = np.clip(HOVER_ROTORS + rng.normal(0.0, 0.2, 2), -1, 1)
        assert all(np.array_equal(u, v) for u, v in zip(plain.step(a), gusty.step(a)))


def test_a_gust_changes_the_momentum_by_its_impulse():
    env = _single()
    F = np.array([0.6, -0.4])  # N
    # on during the control steps that start at 0.10, 0.12, ..., 0.28 s: ten steps of 0.02 s
    env.reset(seed=0, options={"state": [0.0, 2.0, 0.0, 0.0, 0.0, 0.0], "gust": [*F, 0.09, 0.2]})
    hover = np.array([HOVER_ROTORS, HOVER_ROTORS])
    for _ in range(25):
        env.step(hover)
    np.testing.assert_allclose(env.state[3:5], F * 0.2 / P.m, rtol=1e-9, atol=1e-12)  # RK4 is exact here
    assert env.state[5] == 0.0  # a gust has no torque
    env.reset(seed=0, options={"state": [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]})  # the next episode has none
    for _ in range(25):
        env.step(hover)
    np.testing.assert_allclose(env.state[3:5], 0.0, atol=1e-12)


def test_gusts_are_drawn_within_their_ranges():
    envs = HoverVectorEnv(num_envs=400, gusts=True)
    envs.reset(seed=0)
    g = envs.gust
    size, angle = np.hypot(g[:, 0], g[:, 1]) / (P.m * P.g), np.arctan2(g[:, 1], g[:, 0])
    assert size.max() <= 0.3 and size.min() < 0.01 and size.max() > 0.29
    assert np.histogram(angle, bins=4, range=(-np.pi, np.pi))[0].min() > 60  # every direction
    assert 0.0 <= g[:, 2].min() < 0.05 and 1.95 < g[:, 2].max() <= 2.0
    assert 0.2 <= g[:, 3].min() < 0.25 and 0.95 < g[:, 3].max() <= 1.0


def test_seeds_give_the_same_starts_and_others_differ():
    a = _single().reset(seed=5)[0]
    assert np.array_equal(a, _single().reset(seed=5)[0])
    assert not np.array_equal(a, _single().reset(seed=6)[0])


def test_render_draws_the_vehicle_where_it_is():
    env = _single(render_mode="rgb_array")
    env.reset(seed=0, options={"state": [-2.0, 1.0, 0.0, 0.0, 0.0, 0.0]})
    left = env.render()
    env.reset(seed=0, options={"state": [2.0, 4.0, 0.0, 0.0, 0.0, 0.0]})
    right = env.render()
    assert left.shape == (240, 320, 3) and left.dtype == np.uint8
    red = lambda f: np.argwhere((f[..., 0] == 200) & (f[..., 1] == 40))  # the +y rotor
    (r1, c1), (r2, c2) = red(left).mean(axis=0), red(right).mean(axis=0)
    assert c2 - c1 == pytest.approx(4.0 * 40, abs=1) and r1 - r2 == pytest.approx(3.0 * 40, abs=1)


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(3), "shape"),
        (np.zeros((1, 2)), "shape"),
        (np.array([0, 0]), "floating-point"),
        (np.array(["a", "b"]), "floating-point"),
        (np.array([np.nan, 0.0]), "NaN"),
        (np.array([1.5, 0.0]), r"\[-1, 1\]"),
    ],
)
def test_bad_actions_are_refused(action, message):
    env = _single()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    envs = HoverVectorEnv(num_envs=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        envs.step(np.stack([action, action]) if action.shape == (2,) else action)


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"action_mode": "thrust"}, "action_mode"),
        ({"params": Params()}, "F_max"),
        ({"max_steps": 0}, "max_steps"),
        ({"domain_randomisation": {"mass": (1, 2)}}, "domain_randomisation"),
        ({"render_mode": "ascii"}, "render_mode"),
        ({"gusts": {"speed": (0, 1)}}, "gusts must be"),
        ({"gusts": {"size": (0.3, 0.1)}}, "gusts ranges"),
        ({"gusts": {"start": (-1.0, 1.0)}}, "gusts ranges"),
        ({"gusts": {"duration": (0.1, np.nan)}}, "gusts ranges"),
    ],
)
def test_bad_options_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        quad2d.envs.HoverEnv(**kw)


@pytest.mark.parametrize("gust", [[1.0, 0.0, 0.5], [1.0, np.nan, 0.5, 0.2], [1.0, 0.0, 0.5, -0.2]])
def test_bad_imposed_gusts_are_refused(gust):
    with pytest.raises(ValueError, match=r"options\['gust'\] must be"):
        _single().reset(seed=0, options={"gust": gust})
    with pytest.raises(ValueError, match=r"options\['gust'\] must be"):
        HoverVectorEnv(num_envs=2).reset(seed=0, options={"gust": [gust, gust]})


def test_unknown_id_is_refused():
    with pytest.raises(ValueError, match="unknown environment id"):
        quad2d.envs.make("quad2d/Hoover-v0")


def test_import_quad2d_leaves_gymnasium_alone():
    code = "import sys, quad2d, quad2d.learn; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def _public_envs_objects():
    import importlib

    seen = set()
    for mod in ["quad2d.envs", "quad2d.envs.core", "quad2d.envs.base", "quad2d.envs.hover", "quad2d.envs.render"]:
        module = importlib.import_module(mod)
        for name in module.__all__:
            obj = getattr(module, name)
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and id(obj) not in seen:
                seen.add(id(obj))
                yield pytest.param(obj, id=f"{mod}.{name}")


@pytest.mark.parametrize("obj", list(_public_envs_objects()))
def test_docstrings_pass_the_packages_numpydoc_checks(obj):
    assert not numpydoc_problems(obj)


def numpydoc_problems(obj) -> list:
    """The numpydoc problems the package's docstring test looks for (tests/test_docstrings.py)."""
    from numpydoc.validate import validate

    from test_docstrings import CHECKS, _attributes, _undocumented

    result = validate(f"{obj.__module__}.{obj.__qualname__}")
    problems = [(code, message) for code, message in result["errors"] if code in CHECKS]
    attributes = _attributes(obj)
    if attributes:
        missing = set(_undocumented(obj)) - attributes
        problems = [(c, m) for c, m in problems if c != "PR01"] + ([("PR01", str(sorted(missing)))] if missing else [])
    return problems
