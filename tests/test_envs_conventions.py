"""Gymnasium's conventions, held by the quad2d envs: episode length, frame rate, autoreset mode, np_random.

Each convention is checked against Gymnasium's own machinery where it has one (``TimeLimit``,
``SyncVectorEnv``), so that an env that only declares it, and does otherwise, fails.
"""

from __future__ import annotations

import copy
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import quad2d.envs
from quad2d.envs import hover, race

IDS = quad2d.envs.ENV_IDS
LENGTH = {"quad2d/Hover-v0": hover.EPISODE_STEPS, "quad2d/Race-v0": race.EPISODE_STEPS}


def _native(env_id, n, **kw):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)


def _sync(env_id, n, **kw):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP}, **kw)


def _wrappers(env) -> list:
    out = []
    while isinstance(env, gym.Wrapper):
        out.append(env)
        env = env.env
    return out


# -- max_episode_steps ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", IDS)
def test_gymnasiums_time_limit_and_the_envs_own_count_end_the_episode_at_the_same_step(env_id):
    env = gym.make(env_id)
    limits = [w for w in _wrappers(env) if isinstance(w, gym.wrappers.TimeLimit)]
    assert len(limits) == 1 and limits[0]._max_episode_steps == LENGTH[env_id] == env.spec.max_episode_steps
    assert env.unwrapped.max_steps == LENGTH[env_id]
    bare = type(env.unwrapped)()  # the same env without the wrappers of gymnasium.make
    # Hold still at the start of each: nothing ends the episode but the count.
    start = ([*hover.TARGET, 0.0, 0.0, 0.0, 0.0] if env_id == "quad2d/Hover-v0"
             else [*env.unwrapped.task.track.start, 0.0, 0.0, 0.0, 0.0])
    hold = env.unwrapped.hover_action.astype(np.float32)
    env.reset(seed=0, options={"state": start})
    bare.reset(seed=0, options={"state": start})
    for k in range(1, LENGTH[env_id] + 1):
        wrapped, own = env.step(hold), bare.step(hold)
        assert np.array_equal(wrapped[0], own[0]) and wrapped[1:4] == own[1:4]
        if wrapped[2]:
            break
        assert wrapped[3] == (k == LENGTH[env_id])


@pytest.mark.parametrize("env_id", IDS)
def test_make_vec_passes_the_registered_length_to_the_native_vector_env(env_id):
    assert _native(env_id, 2).unwrapped.max_steps == LENGTH[env_id] == gym.spec(env_id).max_episode_steps


# -- metadata ------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("substeps", [1, 2, 5])
def test_render_fps_is_the_control_rate_on_the_single_and_the_vector_env(env_id, substeps):
    single, native = gym.make(env_id, substeps=substeps), _native(env_id, 2, substeps=substeps)
    rate = round(1.0 / (0.01 * substeps))
    assert single.metadata["render_fps"] == rate == single.unwrapped.metadata["render_fps"]
    assert native.metadata["render_fps"] == rate
    assert type(single.unwrapped).metadata["render_fps"] == 25  # the class's own dict is not changed


@pytest.mark.parametrize("env_id", IDS)
def test_the_declared_autoreset_mode_is_the_one_gymnasiums_sync_vector_env_runs(env_id):
    native = _native(env_id, 3, max_steps=7)
    sync = _sync(env_id, 3, max_steps=7)
    assert native.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    assert sync.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    o1, _ = native.reset(seed=2)
    o2, _ = sync.reset(seed=2)
    assert np.array_equal(o1, o2)
    rng = np.random.default_rng(2)
    ended = 0
    for _ in range(20):
        a = rng.uniform(-1.0, 1.0, (3, 2)).astype(np.float32)
        r1, r2 = native.step(a), sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y)
        if "_final_obs" in r1[4]:
            mask = r1[4]["_final_obs"]
            assert np.array_equal(mask, r2[4]["_final_obs"])
            assert np.array_equal(np.stack(r1[4]["final_obs"][mask]), np.stack(r2[4]["final_obs"][mask]))
            ended += int(mask.sum())
    assert ended >= 3  # 20 steps of 7-step episodes: every sub-env restarted in the same step it ended


# -- np_random -----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", IDS)
def test_the_single_env_seeds_and_reads_np_random_as_gymnasium_does(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=7)
    assert env.np_random_seed == 7
    first = env.reset(seed=7)[0]
    other = gym.make(env_id).unwrapped
    other.np_random = np.random.default_rng(7)  # Gymnasium's setter: the seed becomes unknown
    assert other.np_random_seed == -1
    assert np.array_equal(other.reset()[0], first)  # a reset without seed draws from the generator given


@pytest.mark.parametrize("env_id", IDS)
def test_the_vector_envs_np_random_is_the_sub_environments_generators_as_in_a_sync_vector_env(env_id):
    native, sync = _native(env_id, 4, max_steps=9), _sync(env_id, 4, max_steps=9)
    native.reset(seed=11)
    sync.reset(seed=11)
    assert native.np_random_seed == sync.np_random_seed == (11, 12, 13, 14)
    rng = np.random.default_rng(0)
    for _ in range(25):  # episodes end and restart, each drawing from its own generator
        a = rng.uniform(-1.0, 1.0, (4, 2)).astype(np.float32)
        native.step(a)
        sync.step(a)
    gens = native.np_random
    assert isinstance(gens, tuple) and len(gens) == 4
    assert [g.bit_generator.state for g in gens] == [g.bit_generator.state for g in sync.np_random]


def test_setting_the_vector_envs_np_random_gives_the_episodes_of_those_generators():
    seeded = _native("quad2d/Race-v0", 3)
    given = _native("quad2d/Race-v0", 3)
    given.unwrapped.np_random = tuple(np.random.default_rng(20 + i) for i in range(3))
    assert given.unwrapped.np_random_seed == (-1, -1, -1)
    assert np.array_equal(given.reset()[0], seeded.reset(seed=20)[0])
    with pytest.raises(ValueError, match="3 numpy.random.Generator"):
        given.unwrapped.np_random = (np.random.default_rng(0),)
    with pytest.raises(ValueError, match="numpy.random.Generator"):
        given.unwrapped.np_random = [0, 1, 2]


def test_np_random_read_before_the_first_reset_is_what_that_reset_draws_from():
    envs = _native("quad2d/Hover-v0", 2).unwrapped
    gens = copy.deepcopy(envs.np_random)  # drawn from fresh entropy on first use, as in Gymnasium
    assert all(isinstance(s, int) and s >= 0 for s in envs.np_random_seed)
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros((2, 2)))
    twin = _native("quad2d/Hover-v0", 2).unwrapped
    twin.np_random = gens
    assert np.array_equal(envs.reset()[0], twin.reset()[0])


# -- Gymnasium's checker -------------------------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_on_both_ids_without_a_warning(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
        check_env(gym.make(env_id).unwrapped, skip_render_check=True)
