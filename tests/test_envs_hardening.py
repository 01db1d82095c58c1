"""The environments made fast and strict: bit-for-bit references, the batched step's twin, refused options.

* The fast step (in-place RK4 on a (6, N) array, cached coefficients, one ``sin``/``cos`` per state, the
  one-vehicle path on floats) gives exactly the numbers of the step it replaced: digests of a few hundred
  random-action steps of both vector envs and both single envs (domain randomisation and gusts on), and of
  the parameters after two PPO iterations, recorded from the code before the change (NumPy 2.4.6 on x86-64;
  skipped on another NumPy, whose ``sin``/``exp`` may round differently), and a step-by-step comparison with
  the package's own field and RK4 rule.
* Every env option and reset argument is checked: a ValueError (or Gymnasium's ``ResetNeeded``) saying what
  was expected, never NaN in an observation and never another exception (a bounded Hypothesis search too).
"""

from __future__ import annotations

import hashlib
import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quad2d.envs
from quad2d import Params
from quad2d.control._base import _allocate
from quad2d.dynamics import clip_thrusts as _saturate, vector_field as _field
from quad2d.envs import RATE_MAX, QuadBatch
from quad2d.envs.core import FLOAT_TRIG_EXACT
from quad2d.integrators import rk4_step

# -- bit for bit: digests recorded before the fast step ------------------------------------------------------

REFERENCE_NUMPY = "2.4.6"
REFERENCE = {
    ("vector", "quad2d/Hover-v0", "rotors"): "b1855bb8977572c6dd674873188297ef92e36e8ac3392bda45b83204ddf0309c",
    ("single", "quad2d/Hover-v0", "rotors"): "103126c0f100603997ffced6679ad45cc11fb047d34f465cadeac6ea12e2d9fa",
    ("vector", "quad2d/Hover-v0", "rate"): "30654f720deb7b3d3a5ab43f219d2547327e66965cc584e6588e1c2adaef5703",
    ("single", "quad2d/Hover-v0", "rate"): "05758cf6d81eff9c0109bc9227931606a7ecdf6d2d8e1505b0ab75f9dc855707",
    ("vector", "quad2d/Race-v0", "rotors"): "8227850ff665ca987f165701c3ce9a72603df853c762503b1fb0f1d4c31adff9",
    ("single", "quad2d/Race-v0", "rotors"): "1bd589ad599828d54bd33ada5ef07bc58012de04878fc534d2db040a35437bbe",
    ("vector", "quad2d/Race-v0", "rate"): "adbbc0529629f16b5fff36268054913b8e9f8a00f6665e2f0be76cd80a30a4e8",
    ("single", "quad2d/Race-v0", "rate"): "f36436ce0b83bc2e252365548d6872936b69c781679486a976cb1a0a7e5e185f",
    ("ppo", "quad2d/Hover-v0"): "e301af700e1ec37bb6df63ba107c820152ba7eb4a063a3b8c5fca9ffccb2edf9",
    ("ppo", "quad2d/Race-v0"): "fd8f4a4749457afe8c9e1507189031c4253f8e5b78733fe27de74f38f3b512e1",
}
needs_reference_numpy = pytest.mark.skipif(np.__version__ != REFERENCE_NUMPY,
                                           reason=f"digests recorded with NumPy {REFERENCE_NUMPY}")


def _feed(h, value) -> None:
    """Hash a nest of dicts, lists and arrays: keys, dtypes, shapes and bytes."""
    if isinstance(value, dict):
        for k in sorted(value):
            h.update(k.encode())
            _feed(h, value[k])
    elif isinstance(value, (list, tuple)):
        for v in value:
            _feed(h, v)
    else:
        a = np.asarray(value)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())


def _vector_digest(env_id, action_mode, n=8, steps=300, max_steps=40, seed=3) -> str:
    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", action_mode=action_mode,
                        max_steps=max_steps, domain_randomisation=True, gusts=True)
    rng = np.random.default_rng(seed)
    h = hashlib.sha256()
    _feed(h, list(envs.reset(seed=seed)))
    for _ in range(steps):
        _feed(h, list(envs.step(rng.uniform(-1.0, 1.0, (n, 2)))))
        _feed(h, [envs.unwrapped.batch.u, envs.unwrapped.state, envs.unwrapped._elapsed])
    _feed(h, envs.unwrapped.final_states)
    return h.hexdigest()


def _single_digest(env_id, action_mode, steps=300, max_steps=40, seed=5) -> str:
    env = gym.make(env_id, action_mode=action_mode, max_steps=max_steps, domain_randomisation=True, gusts=True)
    rng = np.random.default_rng(seed)
    h = hashlib.sha256()
    _feed(h, list(env.reset(seed=seed)))
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1.0, 1.0, 2).astype(np.float32))
        _feed(h, [obs, float(r), bool(term), bool(trunc), info])
        if term or trunc:
            _feed(h, list(env.reset()))
    return h.hexdigest()


def _ppo_digest(env_id) -> str:
    from quad2d.learn.ppo import PPOConfig, train_ppo
    from quad2d.learn.presets import env_kwargs

    cfg = PPOConfig(iterations=2, envs=32, steps=32, minibatch=256, anneal=True)
    policy, history = train_ppo(env_id, seed=0, config=cfg, env_kwargs=env_kwargs("quad2d/Race-v0", "ppo"))
    h = hashlib.sha256()
    _feed(h, [policy.theta, policy.log_std, [r["mean_return"] for r in history]])
    return h.hexdigest()


@needs_reference_numpy
@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("mode", ["rotors", "rate"])
def test_vector_env_steps_are_bit_for_bit_those_recorded_before(env_id, mode):
    assert _vector_digest(env_id, mode) == REFERENCE[("vector", env_id, mode)]


@needs_reference_numpy
@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("mode", ["rotors", "rate"])
def test_single_env_steps_are_bit_for_bit_those_recorded_before(env_id, mode):
    assert _single_digest(env_id, mode) == REFERENCE[("single", env_id, mode)]


@needs_reference_numpy
@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
def test_two_ppo_iterations_give_the_parameters_recorded_before(env_id):
    assert _ppo_digest(env_id) == REFERENCE[("ppo", env_id)]


# -- bit for bit: the batched step against the package's field and RK4 rule ----------------------------------

def _reference_advance(x, action, params, mode, dt, substeps, kd_phi, d):
    """The step as the package's parts compose it: :func:`_field`, :func:`rk4_step`, allocate and saturate."""
    dd = None if d is None else (d[:, 0], d[:, 1], d[:, 2])
    F_max = params.F_max
    if mode == "rotors":
        F1, F2 = (action[:, 0] + 1.0) * (0.5 * F_max), (action[:, 1] + 1.0) * (0.5 * F_max)
        f = _field((F1 + F2, F1 - F2), params, dd)
        for _ in range(substeps):
            x = rk4_step(f, x, dt)
        return x, (F1 + F2, F1 - F2)
    u1 = (action[:, 0] + 1.0) * F_max
    rate_des = action[:, 1] * RATE_MAX
    for _ in range(substeps):
        u2 = kd_phi * (rate_des - x[5])
        u = _saturate(_allocate(np.stack([u1, u2], axis=-1), F_max), F_max)
        x = rk4_step(_field((u[:, 0], u[:, 1]), params, dd), x, dt)
    return x, (u[:, 0], u[:, 1])


@pytest.mark.parametrize("n", [1, 2, 7])
@pytest.mark.parametrize("mode", ["rotors", "rate"])
@pytest.mark.parametrize("per_vehicle", [False, True])
@pytest.mark.parametrize("gust", [False, True])
def test_advance_is_the_packages_rk4_on_the_packages_field_bit_for_bit(n, mode, per_vehicle, gust):
    rng = np.random.default_rng(n + 10 * per_vehicle + 100 * gust)
    nominal = Params.realistic()
    batch = QuadBatch(n, nominal, mode, dt=0.007, substeps=3)
    params = nominal
    if per_vehicle:
        values = np.column_stack([nominal.m * rng.uniform(0.8, 1.2, n), nominal.I * rng.uniform(0.8, 1.2, n),
                                  nominal.F_max * rng.uniform(0.8, 1.2, n), rng.uniform(0.0, 0.1, n)])
        batch.set_params(np.arange(n), values)
        params = batch.params
    batch.set_state(np.arange(n), rng.normal(0.0, 1.0, (n, 6)))
    x = batch.x
    for step in range(6):
        batch.d = np.column_stack([rng.normal(0.0, 1.0, (n, 2)), np.zeros(n)]) if gust else None
        action = rng.uniform(-1.0, 1.0, (n, 2))
        if step == 2:
            action[:, 1] = 1.0  # the limits bite: saturated rate commands
        x, u = _reference_advance(x, action, params, mode, batch.dt, batch.substeps, batch.kd_phi, batch.d)
        batch.advance(action)
        for k in range(6):
            assert np.array_equal(batch.x[k], x[k]), (step, k)
        assert np.array_equal(batch.u, np.stack(u, axis=-1))
        if step == 3:  # a reset of some vehicles keeps the others' cached angles right
            index = np.arange(0, n, 2)
            batch.set_state(index, rng.normal(0.0, 1.0, (len(index), 6)))
            x = batch.x


def test_advance_never_writes_into_an_older_state():
    batch = QuadBatch(5, Params.realistic())
    before = batch.x
    kept = [c.copy() for c in before]
    batch.advance(np.full((5, 2), 0.3))
    assert batch.x is not before and all(np.array_equal(a, b) for a, b in zip(before, kept))


def test_sin_cos_is_numpys_of_the_present_angles():
    rng = np.random.default_rng(1)
    batch = QuadBatch(9, Params.realistic())
    batch.set_state(np.arange(9), rng.normal(0.0, 2.0, (9, 6)))
    s, c = batch.sin_cos()
    assert np.array_equal(s, np.sin(batch.x[2])) and np.array_equal(c, np.cos(batch.x[2]))
    assert not s.flags.writeable
    batch.set_state(np.array([3]), rng.normal(0.0, 2.0, (1, 6)))
    assert np.array_equal(batch.sin_cos()[0], np.sin(batch.x[2]))


def test_the_float_path_uses_math_only_where_it_equals_numpy():
    probe = np.random.default_rng(2).normal(0.0, 3.0, 500)
    agree = all(math.sin(v) == s for v, s in zip(probe.tolist(), np.sin(probe).tolist()))
    assert FLOAT_TRIG_EXACT or not agree


# -- defects found by fuzzing: each refused with a clear message ---------------------------------------------

def _vec(env_id="quad2d/Hover-v0", n=3, **kw):
    return quad2d.envs.make_vec(env_id, n, **kw)


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("kw, message", [
    ({"dt": float("nan")}, "dt must be"), ({"dt": -0.01}, "dt must be"), ({"dt": 0.0}, "dt must be"),
    ({"dt": 5.0}, "dt must be"), ({"dt": "0.01"}, "dt must be"),
    ({"substeps": 10**6}, "substeps"), ({"max_steps": 10**13}, "max_steps"), ({"max_steps": 0}, "max_steps"),
    ({"domain_randomisation": {"m": 1.0}}, "pair"), ({"gusts": {"size": 0.2}}, "pairs"),
])
def test_bad_env_options_are_refused(env_id, kw, message):
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **kw)
    with pytest.raises(ValueError, match=message):
        _vec(env_id, **kw)


@pytest.mark.parametrize("target", [(float("nan"), 2.0), (0.0, float("inf")), (1.0,), "here", None])
def test_a_target_must_be_two_finite_numbers(target):
    with pytest.raises(ValueError, match="target"):
        gym.make("quad2d/Hover-v0", target=target)
    with pytest.raises(ValueError, match="target"):
        _vec(target=target)


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
def test_step_before_reset_needs_a_reset(env_id):
    with pytest.raises(gym.error.ResetNeeded):
        _vec(env_id).step(np.zeros((3, 2)))
    with pytest.raises(gym.error.ResetNeeded):
        gym.make(env_id).unwrapped.step(np.zeros(2))


@pytest.mark.parametrize("seed", [1.5, True, "0", [0, 1], [0.5, 1, 2], {"a": 1}])
def test_vector_reset_refuses_a_bad_seed(seed):
    with pytest.raises(ValueError, match="seed"):
        _vec().reset(seed=seed)


@pytest.mark.parametrize("seed", [1.5, True, "0"])
def test_single_reset_refuses_a_bad_seed(seed):
    with pytest.raises(ValueError, match="seed"):
        gym.make("quad2d/Hover-v0").reset(seed=seed)


BAD_OPTIONS = [
    pytest.param({"gust": {}}, "options\\['gust'\\]", id="gust-dict"),
    pytest.param({"gust": "strong"}, "options\\['gust'\\]", id="gust-str"),
    pytest.param({"state": "up"}, "options\\['state'\\]", id="state-str"),
    pytest.param("state", "must be None or a dict", id="str"),
    pytest.param(5, "must be None or a dict", id="int"),
    pytest.param([1], "must be None or a dict", id="list"),
    pytest.param({"stat": None}, "unknown keys", id="unknown-key"),
]


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("options, message", BAD_OPTIONS)
def test_bad_reset_options_are_refused(env_id, options, message):
    with pytest.raises(ValueError, match=message):
        _vec(env_id).reset(seed=0, options=options)
    with pytest.raises(ValueError, match=message):
        gym.make(env_id).reset(seed=0, options=options)


@pytest.mark.parametrize("state", [[0.0, -0.5, 0.0, 0.0, 0.0, 0.0], [0.0, 0.1, 1.2, 0.0, 0.0, 0.0]])
def test_a_start_below_ground_is_refused(state):
    with pytest.raises(ValueError, match="above the ground"):
        gym.make("quad2d/Hover-v0").reset(seed=0, options={"state": state})
    with pytest.raises(ValueError, match="above the ground"):
        _vec().reset(seed=0, options={"state": [state] * 3})


def test_a_start_on_the_ground_level_is_accepted():
    obs, _ = gym.make("quad2d/Hover-v0").reset(seed=0, options={"state": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]})
    assert np.isclose(obs[1], -TARGET_Z)


TARGET_Z = quad2d.envs.hover.TARGET[1]


# -- a bounded search over options and actions --------------------------------------------------------------

_floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64), st.floats(-2.0, 2.0))
_pair = st.one_of(st.tuples(_floats, _floats), _floats, st.just(()), st.lists(_floats, max_size=3))
OPTIONS = st.fixed_dictionaries({}, optional={
    "action_mode": st.sampled_from(["rotors", "rate", "thrust"]),
    "dt": st.one_of(_floats, st.sampled_from([0.01, 0.02, 0.005])),
    "substeps": st.one_of(st.integers(-1, 4), st.sampled_from([2.0, True])),
    "max_steps": st.one_of(st.integers(-1, 6), st.just(2.5)),
    "domain_randomisation": st.one_of(st.booleans(), st.none(), st.dictionaries(
        st.sampled_from(["m", "I", "F_max", "drag", "g"]), _pair, max_size=2)),
    "gusts": st.one_of(st.booleans(), st.none(), st.dictionaries(
        st.sampled_from(["size", "start", "duration", "angle"]), _pair, max_size=2)),
})
ACTIONS = st.lists(st.one_of(st.floats(-1.0, 1.0), st.floats(allow_nan=True, allow_infinity=True)),
                   min_size=2, max_size=2)
RESET = st.one_of(st.none(), st.just({}), st.just({"gust": [1.0, 0.0, 0.0, 0.1]}), st.just(3),
                  st.just({"state": [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]}), st.just({"state": [0.0, -1.0]}))


def _ends_well(make, reset, steps):
    """Build, reset and step an env: a ValueError or Gymnasium error, or finite observations, nothing else."""
    try:
        env = make()
    except (ValueError, gym.error.Error):
        return
    try:
        obs, _ = env.reset(seed=0, options=reset)
    except (ValueError, gym.error.Error):
        env = make()  # a fresh one: Gymnasium's checker wrapper keeps a failed first reset's state
        obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(obs))
    for action in steps:
        try:
            obs, r, *_ = env.step(action)
        except (ValueError, gym.error.Error):
            continue
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(env_id=st.sampled_from(quad2d.envs.ENV_IDS), kw=OPTIONS, reset=RESET, actions=st.lists(ACTIONS, max_size=4))
def test_any_options_and_actions_end_in_a_working_env_or_a_value_error(env_id, kw, reset, actions):
    _ends_well(lambda: gym.make(env_id, **kw), reset, [np.array(a) for a in actions])
    n = 2
    vreset = reset if not isinstance(reset, dict) else {k: [v] * n for k, v in reset.items()}
    _ends_well(lambda: _vec(env_id, n, **kw), vreset, [np.array([a] * n) for a in actions])


# -- Gymnasium's conventions -----------------------------------------------------------------------------------

def test_the_vector_envs_declare_their_autoreset_mode_and_frame_rate():
    envs = _vec("quad2d/Race-v0")
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    assert envs.metadata["render_fps"] == round(1.0 / envs.unwrapped.batch.control_period)
    assert gym.make("quad2d/Hover-v0", substeps=4).metadata["render_fps"] == 25


# -- the task interface and the published surface ------------------------------------------------------------

def _memory_copy(task):
    memory = getattr(task, "_memory", None)
    return None if memory is None else {k: np.array(v, copy=True) for k, v in memory.items()}


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
def test_the_tasks_follow_the_task_interface_and_their_reads_change_nothing(env_id):
    envs = _vec(env_id, 6, domain_randomisation=True, gusts=True).unwrapped
    assert isinstance(envs.task, quad2d.envs.Task)
    envs.reset(seed=4)
    rng = np.random.default_rng(4)
    for _ in range(30):
        a = rng.uniform(-1.0, 1.0, (6, 2))
        envs.step(a)
    before = _memory_copy(envs.task)
    first = [envs.task.observe(envs.batch), envs.task.reward(envs.batch, a), envs.task.terminated(envs.batch),
             envs.task.info(envs.batch)]
    again = [envs.task.observe(envs.batch), envs.task.reward(envs.batch, a), envs.task.terminated(envs.batch),
             envs.task.info(envs.batch)]
    after = _memory_copy(envs.task)
    assert hashlib.sha256(repr(first).encode()).digest() == hashlib.sha256(repr(again).encode()).digest()
    for x, y in zip(first[:3], again[:3]):
        assert np.array_equal(x, y)
    if before is not None:
        assert before.keys() == after.keys() and all(np.array_equal(before[k], after[k]) for k in before)


def test_an_object_that_is_not_a_task_is_refused():
    with pytest.raises(ValueError, match="Task"):
        quad2d.envs.QuadVectorEnv(object(), num_envs=2)


def test_the_vector_env_publishes_what_a_learner_reads():
    envs = _vec("quad2d/Hover-v0", 5, domain_randomisation=True, max_steps=7).unwrapped
    envs.reset(seed=0)
    for _ in range(10):
        envs.step(np.zeros((5, 2)))
    assert np.array_equal(envs.hover_action, envs.batch.hover_action)
    assert envs.control_period == envs.batch.substeps * envs.batch.dt
    assert np.array_equal(envs.elapsed_steps, np.full(5, 3))  # 10 steps of 7-step episodes
    assert np.array_equal(envs.episode_time, 3 * envs.control_period * np.ones(5))
    p = envs.batch.params
    assert np.array_equal(envs.vehicle_params, np.column_stack([p.m, p.I, p.F_max, p.drag]))
    single = gym.make("quad2d/Hover-v0", domain_randomisation=True).unwrapped
    single.reset(seed=0)
    single.step(np.zeros(2))
    assert single.episode_time == single.control_period
    assert np.array_equal(single.vehicle_params, [single.batch.params.m, single.batch.params.I,
                                                  single.batch.params.F_max, single.batch.params.drag])


@pytest.mark.parametrize("env_id, steps", [("quad2d/Hover-v0", 250), ("quad2d/Race-v0", 500)])
def test_the_registration_says_the_episode_length_and_the_envs_keep_it(env_id, steps):
    module = quad2d.envs.hover if env_id.startswith("quad2d/Hover") else quad2d.envs.race
    assert gym.spec(env_id).max_episode_steps == module.EPISODE_STEPS == steps
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == steps and env.unwrapped.max_steps == steps
    assert _vec(env_id).unwrapped.max_steps == steps
    assert _vec(env_id, max_steps=40).unwrapped.max_steps == 40  # the env's own option wins
    assert _vec(env_id, max_episode_steps=60).unwrapped.max_steps == 60


def test_a_hovering_episode_is_truncated_at_the_registered_length_exactly():
    env = gym.make("quad2d/Hover-v0")
    env.reset(seed=0, options={"state": [TARGET_Y, TARGET_Z, 0.0, 0.0, 0.0, 0.0]})
    hover = env.unwrapped.hover_action.astype(np.float32)
    flags = [env.step(hover)[2:4] for _ in range(250)]
    assert flags[:-1] == [(False, False)] * 249 and flags[-1] == (False, True)
    short = gym.make("quad2d/Hover-v0", max_steps=30)
    short.reset(seed=0, options={"state": [TARGET_Y, TARGET_Z, 0.0, 0.0, 0.0, 0.0]})
    assert [short.step(hover)[3] for _ in range(30)] == [False] * 29 + [True]


TARGET_Y = quad2d.envs.hover.TARGET[0]


@pytest.mark.parametrize("track", ["loop", "reversal"])
def test_the_envs_race_rules_are_race_step_bit_for_bit(track):
    from quad2d.envs.race import _race_rules, _tips
    from quad2d.race import builtin_track, race_step, rotor_tips

    t = builtin_track(track)
    g = t.arrays()
    rng = np.random.default_rng(7)
    n, l = 3000, Params.realistic().l
    centres = g["center"][rng.integers(0, t.n_gates, n)]
    x0 = np.column_stack([centres + rng.normal(0.0, 0.6, (n, 2)), rng.normal(0.0, 1.0, n), rng.normal(0.0, 3.0, (n, 3))])
    x1 = x0 + np.column_stack([rng.normal(0.0, 0.3, (n, 2)), rng.normal(0.0, 0.5, n), np.zeros((n, 3))])
    nxt = rng.integers(0, t.n_gates, n)
    tips0 = _tips(x0, (np.sin(x0[:, 2]), np.cos(x0[:, 2])), l)
    tips1 = _tips(x1, (np.sin(x1[:, 2]), np.cos(x1[:, 2])), l)
    for ours, theirs in zip(tips0, rotor_tips(x0, l)):
        assert np.array_equal(ours, theirs)
    expected = race_step(t, x0, x1, l, nxt)
    got = _race_rules(t, g, x0, x1, tips0, tips1, nxt)
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))
    assert expected[1].any() and expected[2].any() and not expected[2].all()  # passes and crashes both occur
