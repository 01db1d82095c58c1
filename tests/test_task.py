"""The task interface (quad2d.envs.task.Task): who implements it, and that its reads only read.

Per step an env calls ``advance`` (the only call, with ``restart``, that may change a task's memory) and
then the reads ``observe``, ``reward``, ``terminated``, ``info``: these must give the same answer however
often, and in whatever order, they are called, and must leave the task's memory as it was.
"""

from __future__ import annotations

import os
import textwrap

import gymnasium as gym
import numpy as np
import pytest

import quad2d.envs
from quad2d.envs import HoverTask, QuadBatch, RaceTask, Task
from quad2d.envs.base import QuadEnv, QuadVectorEnv

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
IDS = quad2d.envs.ENV_IDS


def _vec(env_id, n=6, **kw):
    return quad2d.envs.make_vec(env_id, n, **kw).unwrapped


def _snapshot(task) -> dict:
    """Every array the task keeps between calls (its memory), copied."""
    out = {}
    for name, value in vars(task).items():
        if isinstance(value, dict):
            for k, v in value.items():
                out[f"{name}.{k}"] = [np.array(a, copy=True) for a in v] if isinstance(v, tuple) else np.array(v, copy=True)
        elif isinstance(value, np.ndarray):
            out[name] = value.copy()
    return out


def _same(a: dict, b: dict) -> bool:
    if a.keys() != b.keys():
        return False
    return all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in a)


def _reads(task, batch, action) -> list:
    return [task.observe(batch), task.reward(batch, action), task.terminated(batch), task.info(batch)]


def _equal_reads(r1, r2) -> bool:
    return (all(np.array_equal(x, y) for x, y in zip(r1[:3], r2[:3]))
            and r1[3].keys() == r2[3].keys() and all(np.array_equal(r1[3][k], r2[3][k]) for k in r1[3]))


# -- who implements the interface -------------------------------------------------------------------------------

@pytest.mark.parametrize("task", [HoverTask(), RaceTask(), RaceTask("loop", laps=2, reward="distance")])
def test_the_built_in_tasks_are_tasks_at_run_time(task):
    assert isinstance(task, Task)


@pytest.mark.parametrize("env_id", IDS)
def test_the_envs_fly_a_task(env_id):
    assert isinstance(gym.make(env_id).unwrapped.task, Task)
    assert isinstance(_vec(env_id, 2).task, Task)


def test_an_object_without_advance_is_not_a_task_and_an_env_refuses_it():
    class NoAdvance:
        observation_space = HoverTask().observation_space

        def __init__(self):
            inner = HoverTask()
            for name in ("sample_starts", "restart", "observe", "reward", "terminated", "info"):
                setattr(self, name, getattr(inner, name))

    assert not isinstance(NoAdvance(), Task)
    with pytest.raises(ValueError, match="Task"):
        QuadEnv(NoAdvance())
    with pytest.raises(ValueError, match="Task"):
        QuadVectorEnv(NoAdvance(), num_envs=2)


def test_race_restarts_through_the_interface_not_by_overriding_reset():
    from quad2d.envs.race import RaceEnv, RaceVectorEnv

    assert RaceEnv.reset is QuadEnv.reset and RaceVectorEnv.reset is QuadVectorEnv.reset
    assert "restart" in Task.__dict__ and callable(RaceTask.restart)


def test_mypy_holds_the_built_in_tasks_to_the_interface_and_refuses_one_that_lacks_a_call(tmp_path):
    api = pytest.importorskip("mypy.api")
    snippet = tmp_path / "tasks_typed.py"
    snippet.write_text(textwrap.dedent('''
        from quad2d.envs.hover import HoverTask
        from quad2d.envs.race import RaceTask
        from quad2d.envs.task import Task


        class Lacking:
            observation_space: object = None

            def observe(self, batch, dtype=None): ...


        def tasks() -> tuple:
            good: tuple[Task, ...] = (HoverTask(), RaceTask())
            bad: Task = Lacking()
            return good, bad
    '''))
    out, err, status = api.run(["--config-file", os.path.join(ROOT, "mypy.ini"), "--no-error-summary",
                                "--cache-dir", os.path.join(ROOT, ".mypy_cache"), str(snippet)])
    errors = [line for line in out.splitlines() if ": error:" in line]
    assert status == 1 and len(errors) == 1, out + err
    assert "tasks_typed.py:15:" in errors[0] and '"Lacking"' in errors[0] and '"Task"' in errors[0]


# -- the reads only read -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", IDS)
def test_reads_twice_and_in_any_order_give_the_same_answer_after_each_step(env_id):
    envs = _vec(env_id, 6, domain_randomisation=True, gusts=True)
    envs.reset(seed=3)
    rng = np.random.default_rng(3)
    for _ in range(40):
        a = rng.uniform(-1.0, 1.0, (6, 2))
        envs.step(a)
        before = _snapshot(envs.task)
        first = _reads(envs.task, envs.batch, a)
        backwards = [envs.task.info(envs.batch), envs.task.terminated(envs.batch), envs.task.reward(envs.batch, a),
                     envs.task.observe(envs.batch)][::-1]
        assert _equal_reads(first, backwards)
        assert _equal_reads(first, _reads(envs.task, envs.batch, a))
        assert _same(before, _snapshot(envs.task))


@pytest.mark.parametrize("env_id", IDS)
def test_reads_of_a_state_not_yet_taken_in_change_nothing_and_equal_what_advance_then_stores(env_id):
    """Fails if a read updates the task's memory (the race rules applied on first look)."""
    task = RaceTask() if env_id == "quad2d/Race-v0" else HoverTask()
    batch = QuadBatch(5, quad2d.Params.realistic())
    rngs = [np.random.default_rng(i) for i in range(5)]
    batch.set_state(np.arange(5), task.sample_starts(rngs))
    task.restart(batch, np.arange(5))
    rng = np.random.default_rng(0)
    for step in range(60):
        a = np.clip(batch.hover_action + rng.normal(0.0, 0.3, (5, 2)), -1.0, 1.0)
        batch.advance(a)
        before = _snapshot(task)
        first = _reads(task, batch, a)
        again = _reads(task, batch, a)
        assert _same(before, _snapshot(task)), f"a read changed the task's memory at step {step}"
        assert _equal_reads(first, again)
        task.advance(batch, a)
        assert _equal_reads(first, _reads(task, batch, a))
        done = task.terminated(batch)
        if done.any():
            index = np.flatnonzero(done)
            batch.set_state(index, task.sample_starts([rngs[i] for i in index]))
            task.restart(batch, index)


def test_a_race_read_before_any_restart_leaves_the_task_without_memory():
    task = RaceTask()
    batch = QuadBatch(3, quad2d.Params.realistic())
    batch.set_state(np.arange(3), task.sample_starts([np.random.default_rng(i) for i in range(3)]))
    first = _reads(task, batch, np.zeros((3, 2)))
    assert task._memory is None
    task.restart(batch, np.arange(3))
    assert _equal_reads(first, _reads(task, batch, np.zeros((3, 2))))


def test_race_rewards_of_a_stepped_env_do_not_move_when_read_again():
    env = gym.make("quad2d/Race-v0").unwrapped
    env.reset(seed=1)
    a = env.hover_action.astype(np.float32) + np.float32(0.05)
    for _ in range(30):
        obs, reward, terminated, _, _ = env.step(a)
        again = float(env.task.reward(env.batch, a[None].astype(float))[0])
        assert again == reward
        assert np.array_equal(env.task.observe(env.batch)[0], obs)
        assert bool(env.task.terminated(env.batch)[0]) == terminated


def test_a_race_task_moved_to_a_batch_of_another_size_reads_fresh_episodes_there():
    task = RaceTask()
    small, large = QuadBatch(2, quad2d.Params.realistic()), QuadBatch(4, quad2d.Params.realistic())
    for batch in (small, large):
        batch.set_state(np.arange(batch.n), task.sample_starts([np.random.default_rng(i) for i in range(batch.n)]))
    task.restart(small, np.arange(2))
    first = _reads(task, large, np.zeros((4, 2)))
    assert first[0].shape == (4, 13) and not first[2].any()
    task.restart(large, np.arange(4))
    assert _equal_reads(first, _reads(task, large, np.zeros((4, 2))))
