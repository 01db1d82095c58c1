"""quad2d.learn speaks Gymnasium only: learners and evaluation through wrapped envs, and ControllerPolicy's observe."""

from __future__ import annotations

import ast
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorWrapper
from gymnasium.wrappers.vector import RecordEpisodeStatistics

import quad2d.envs
from quad2d import Params
from quad2d.control import LQR
from quad2d.envs import env_attr
from quad2d.learn import ControllerPolicy, ESConfig, evaluate, train_es
from quad2d.learn.bptt import episode_loss_and_gradient, train_bptt
from quad2d.learn.evaluate import evaluate_race, rollout
from quad2d.learn.mlp import MLP
from quad2d.learn.ppo import PPOConfig, train_ppo
from quad2d.learn.reinforce import ReinforceConfig, train_reinforce

ROOT = Path(__file__).resolve().parents[1]
HOVER = "quad2d/Hover-v0"
SHORT = {"max_steps": 60}
PPO = PPOConfig(iterations=2, envs=4, steps=40, minibatch=32)


class Passthrough(VectorWrapper):
    """A user's own trivial wrapper: counts the steps, changes nothing."""

    def __init__(self, env):
        super().__init__(env)
        self.steps = 0

    def step(self, actions):
        self.steps += 1
        return self.env.step(actions)


def _wrapped(kind: str, n: int, **kwargs):
    native = quad2d.envs.make_vec(HOVER, n, **kwargs)
    if kind == "record":
        return RecordEpisodeStatistics(native)
    if kind == "own":
        return Passthrough(native)
    if kind == "both":
        return Passthrough(RecordEpisodeStatistics(native))
    assert kind == "sync"
    return gym.make_vec(HOVER, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **kwargs)


def _same_training(a, b):
    (pa, ha), (pb, hb) = a, b
    assert np.array_equal(pa.theta, pb.theta)
    assert (pa.log_std is None and pb.log_std is None) or np.array_equal(pa.log_std, pb.log_std)
    assert (pa.env_id, pa.env_kwargs, pa.algo) == (pb.env_id, pb.env_kwargs, pb.algo)
    drop = lambda h: [{k: v for k, v in r.items() if k != "seconds"} for r in h]  # noqa: E731
    assert str(drop(ha)) == str(drop(hb))  # the same numbers (NaN included)


@pytest.mark.parametrize("kind", ["record", "own", "both"])
def test_ppo_through_wrappers_is_bit_for_bit_the_native_training(kind):
    native = train_ppo(HOVER, seed=0, config=PPO, env_kwargs=SHORT)
    envs = _wrapped(kind, PPO.envs, **SHORT)
    wrapped = train_ppo(envs, seed=0, config=PPO)
    _same_training(native, wrapped)
    if kind == "own":
        assert envs.steps == PPO.iterations * PPO.steps  # the learner really stepped through the wrapper
    if kind == "record":  # the wrapper saw every episode end (each sub-env flies 80 steps of 60-step episodes)
        assert envs.episode_count >= PPO.envs


def test_es_and_reinforce_through_a_wrapper_are_the_native_training():
    es = ESConfig(iterations=2, pairs=2, starts=2)
    _same_training(train_es(HOVER, seed=3, config=es, env_kwargs=SHORT),
                   train_es(_wrapped("own", 2 * es.pairs * es.starts, **SHORT), seed=3, config=es))
    rf = ReinforceConfig(iterations=2, envs=4)
    _same_training(train_reinforce(HOVER, seed=4, config=rf, env_kwargs=SHORT),
                   train_reinforce(_wrapped("record", rf.envs, **SHORT), seed=4, config=rf))


@pytest.fixture(scope="module")
def policy():
    return train_ppo(HOVER, seed=1, config=PPO, env_kwargs=SHORT)[0]


@pytest.mark.parametrize("kind", ["record", "own", "sync"])
def test_evaluate_through_wrappers_equals_native(policy, kind):
    n, seed = 12, 5
    native = evaluate(policy, HOVER, episodes=n, seed=seed, env_kwargs=SHORT)
    assert evaluate(policy, _wrapped(kind, n, **SHORT), seed=seed) == native
    lqr = lambda: ControllerPolicy(LQR(Params.realistic(), target=(0.0, 2.0)))  # noqa: E731
    classical = evaluate(lqr(), HOVER, episodes=n, seed=seed, env_kwargs=SHORT)
    assert evaluate(lqr(), _wrapped(kind, n, **SHORT), episodes=n, seed=seed) == classical
    assert classical["success_rate"] > 0.0  # an evaluation that flies, not one that crashes at once


def test_a_recorded_rollout_through_a_wrapper_is_the_native_one(policy):
    a = rollout(policy, quad2d.envs.make_vec(HOVER, 5, **SHORT), 7, record=True)
    b = rollout(policy, _wrapped("both", 5, **SHORT), 7, record=True)
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_race_evaluation_with_a_mass_perturbation_through_a_wrapper_equals_native():
    lqr = lambda: ControllerPolicy(LQR(Params.realistic(), target=(0.0, 2.0)))  # noqa: E731
    n, seed = 5, 2
    native = evaluate_race(lqr(), episodes=n, seed=seed, perturbation="mass", return_laps=True)
    env = Passthrough(quad2d.envs.make_vec("quad2d/Race-v0", n, laps=1))
    assert evaluate_race(lqr(), episodes=n, seed=seed, perturbation="mass", return_laps=True, env=env) == native
    via_evaluate = evaluate(lqr(), Passthrough(quad2d.envs.make_vec("quad2d/Race-v0", n, laps=1)), seed=seed)
    assert via_evaluate == evaluate_race(lqr(), episodes=n, seed=seed)
    with pytest.raises(ValueError, match="gust"):
        evaluate_race(lqr(), episodes=n, perturbation="gust", env=env)
    with pytest.raises(ValueError, match="Race"):
        evaluate_race(lqr(), episodes=3, env=Passthrough(quad2d.envs.make_vec(HOVER, 3)))


def test_given_envs_are_checked_with_clear_errors(policy):
    with pytest.raises(ValueError, match="needs 4 sub-environments"):
        train_ppo(_wrapped("own", 3, **SHORT), config=PPO)
    with pytest.raises(ValueError, match="options for an environment id"):
        train_ppo(_wrapped("own", 4), config=PPO, env_kwargs=SHORT)
    with pytest.raises(ValueError, match="SAME_STEP"):  # Gymnasium's default NEXT_STEP has no final_obs
        evaluate(policy, gym.make_vec(HOVER, num_envs=3, vectorization_mode="sync"))
    with pytest.raises(ValueError, match="VectorEnv"):
        evaluate(policy, object())
    with pytest.raises(ValueError, match="has 3"):
        evaluate(policy, _wrapped("own", 3), episodes=4)


def test_bptt_says_it_needs_the_native_hover_env():
    with pytest.raises(ValueError, match="native"):
        train_bptt(_wrapped("record", 4))
    net = MLP((7, 4, 2), squash=True)
    theta = net.init(np.random.default_rng(0))
    race = quad2d.envs.make_vec("quad2d/Race-v0", 2)
    race.reset(seed=0)
    with pytest.raises(ValueError, match="Hover"):
        episode_loss_and_gradient(net, theta, race, race.state, 3)
    with pytest.raises(ValueError, match="native"):
        episode_loss_and_gradient(net, theta, _wrapped("record", 2), np.zeros((2, 6)), 3)


def test_env_attr_reads_through_wrappers_and_hears_a_wrapper_that_defines_the_name():
    native = quad2d.envs.make_vec(HOVER, 3)
    native.reset(seed=0)
    wrapped = Passthrough(RecordEpisodeStatistics(native))
    assert not hasattr(wrapped, "hover_action")  # Gymnasium 1.x wrappers do not forward attributes
    assert np.array_equal(env_attr(wrapped, "state"), native.state)
    assert np.array_equal(env_attr(wrapped, "hover_action"), native.hover_action)
    assert env_attr(wrapped, "nominal_params") is native.nominal_params

    class Overrides(Passthrough):
        hover_action = np.zeros(2)

    assert np.array_equal(env_attr(Overrides(native), "hover_action"), np.zeros(2))
    with pytest.raises(ValueError, match="public"):
        env_attr(wrapped, "_elapsed")
    with pytest.raises(AttributeError, match="no_such_thing"):
        env_attr(wrapped, "no_such_thing")
    single = gym.make(HOVER)
    single.reset(seed=4)
    assert np.array_equal(env_attr(single, "state"), single.unwrapped.state)


def test_env_attr_of_a_sync_vector_env_stacks_what_the_native_env_gives():
    kw = {"sensor_noise": 1.0}
    native, sync = quad2d.envs.make_vec(HOVER, 3, **kw), _wrapped("sync", 3, **kw)
    native.reset(seed=9), sync.reset(seed=9)
    a = np.full((3, 2), 0.2)
    for _ in range(3):
        native.step(a), sync.step(a)
    for name in ("state", "episode_time", "vehicle_params", "observed_state", "measurement", "applied_input"):
        assert np.array_equal(env_attr(sync, name), getattr(native, name)), name
    assert np.array_equal(env_attr(sync, "hover_action"), native.hover_action)


def test_set_vehicle_params_checks_its_input():
    envs = quad2d.envs.make_vec(HOVER, 2)
    p = Params.realistic()
    envs.set_vehicle_params([1], [[2 * p.m, p.I, p.F_max, p.drag]])
    assert envs.vehicle_params[1, 0] == 2 * p.m and envs.vehicle_params[0, 0] == p.m
    envs.reset(seed=0)  # no domain randomisation: the vehicle is kept
    assert envs.flown_params.m[1] == 2 * p.m
    with pytest.raises(ValueError, match="index"):
        envs.set_vehicle_params([2], [[p.m, p.I, p.F_max, p.drag]])
    with pytest.raises(ValueError, match="shape"):
        envs.set_vehicle_params([0, 1], [[p.m, p.I, p.F_max, p.drag]])


class Recording:
    """A controller that records the states it is given, and hovers."""

    def __init__(self):
        self.seen = []
        self.inner = LQR(Params.realistic(), target=(0.0, 2.0))

    def __call__(self, t, x):
        self.seen.append(np.array(x))
        return self.inner(t, x)


@pytest.mark.parametrize("observation", ["state", "estimate"])
def test_sensed_controller_gets_the_observed_state_not_the_true_one(observation):
    envs = RecordEpisodeStatistics(quad2d.envs.make_vec(HOVER, 4, sensor_noise=2.0, observation=observation))
    ctrl = Recording()
    policy = ControllerPolicy(ctrl, observe="sensed")
    policy.env = envs
    obs, _ = envs.reset(seed=3)
    for _ in range(5):
        sensed, true = env_attr(envs, "observed_state"), env_attr(envs, "state")
        obs, *_ = envs.step(policy.act(obs))
        assert np.array_equal(ctrl.seen[-1], sensed)
        assert not np.array_equal(ctrl.seen[-1], true)


def test_sensed_with_exact_sensors_is_the_true_state_and_a_bad_choice_is_refused():
    n, seed = 6, 1
    true = evaluate(ControllerPolicy(Recording()), HOVER, episodes=n, seed=seed, env_kwargs=SHORT)
    assert evaluate(ControllerPolicy(Recording(), observe="sensed"), HOVER, episodes=n, seed=seed,
                    env_kwargs=SHORT) == true
    with pytest.raises(ValueError, match="observe"):
        ControllerPolicy(Recording(), observe="noisy")


def test_observe_true_is_the_controller_of_the_batch_bit_for_bit():
    """A second implementation of the true-state controller, on the batch itself (what the policy used to read)."""
    kw = {"sensor_noise": 1.0, **SHORT}
    policy = ControllerPolicy(Recording(), observe="true")
    res = evaluate(policy, HOVER, episodes=5, seed=2, env_kwargs=kw)
    envs = quad2d.envs.make_vec(HOVER, 5, **kw)
    inner = LQR(Params.realistic(), target=(0.0, 2.0))

    class ByHand:
        def act(self, obs):
            b = envs.batch
            u = inner(float(np.max(envs.episode_time)), b.state)
            F = np.stack([0.5 * (u[:, 0] + u[:, 1]), 0.5 * (u[:, 0] - u[:, 1])], axis=-1)
            return np.clip(2.0 * F / b.nominal.F_max - 1.0, -1.0, 1.0)

    by_hand = rollout(ByHand(), envs, 2)
    assert res["mean_return"] == float(by_hand["return"].mean())
    assert res["final_error_p50"] == float(np.percentile(by_hand["position_error"], 50))


# -- no learner reads a private attribute of an env again ------------------------------------------------------

ENV_NAMES = {"env", "envs", "venv", "vec", "vec_env", "wrapped"}


def _env_like(node) -> bool:
    """An expression that names an env: ``env``, ``envs``, ``self.env``, ``policy.env``, ``*_env(s)``."""
    name = node.id if isinstance(node, ast.Name) else node.attr if isinstance(node, ast.Attribute) else None
    return name is not None and (name in ENV_NAMES or name.endswith("_env") or name.endswith("_envs"))


def _private_reads(path: Path) -> list:
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, ast.Attribute):
            continue
        private = node.attr.startswith("_") and not node.attr.startswith("__")
        if private and _env_like(node.value):
            found.append(f"{path.name}:{node.lineno} .{node.attr}")
        if node.attr == "unwrapped":
            found.append(f"{path.name}:{node.lineno} .unwrapped")
        # the batch of vehicles is the native env's inside; only BPTT, which differentiates it, may read it
        if node.attr == "batch" and _env_like(node.value) and path.name != "bptt.py":
            found.append(f"{path.name}:{node.lineno} .batch")
    return found


def test_the_ast_check_catches_a_private_read(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f(envs, self):\n    return envs._elapsed, self.env._rngs, envs.unwrapped, envs.batch\n")
    assert len(_private_reads(bad)) == 4
    good = tmp_path / "good.py"
    good.write_text("def f(envs, batch):\n    return envs.state, batch._rotor_input, envs.__class__\n")
    assert _private_reads(good) == []


def test_no_learner_reads_a_private_env_attribute():
    files = sorted((ROOT / "quad2d" / "learn").glob("*.py"))
    assert len(files) > 10
    found = [hit for path in files for hit in _private_reads(path)]
    assert found == []
