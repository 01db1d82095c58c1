"""quad2d.learn.experiment and the learners' step accounting.

The env steps a learner reports are counted here a second way, by a wrapper around its vector env that
counts the steps of every episode from its reset up to the step that ended it; the experiment runner's
results are compared between one and two processes bit for bit, and its statistics against closed forms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import quad2d.learn as learn
from quad2d.learn import es, ppo, reinforce
from quad2d.learn.bptt import BPTTConfig, train_bptt
from quad2d.learn.es import ESConfig, train_es
from quad2d.learn.experiment import (Experiment, SeedRun, censored_median_ci, collapses, final_success, run_seeds,
                                     steps_to_level, success_band)
from quad2d.learn.ppo import PPOConfig, train_ppo
from quad2d.learn.reinforce import ReinforceConfig, train_reinforce
from quad2d.learn.stats import wilson_interval

SHORT = {"max_steps": 60}


class CountingEnv:
    """A vector env that counts each episode's steps up to the one that ended it (and nothing after)."""

    def __init__(self, envs):
        self._envs = envs
        self.taken = 0
        self.simulated = 0
        self._running = np.zeros(envs.num_envs, dtype=bool)

    def __getattr__(self, name):
        return getattr(self._envs, name)

    def reset(self, *args, **kwargs):
        self._running[:] = True
        return self._envs.reset(*args, **kwargs)

    def step(self, actions):
        out = self._envs.step(actions)
        self.taken += int(self._running.sum())
        self.simulated += self._envs.num_envs
        # with autoreset a sub-environment starts a new episode after its end: that one is not the learner's
        self._running &= ~(out[2] | out[3])
        return out


def _counting(monkeypatch, module):
    made = []

    def make(*args, **kwargs):
        made.append(CountingEnv(original(*args, **kwargs)))
        return made[-1]

    original = module.make_vec
    monkeypatch.setattr(module, "make_vec", make)
    return made


def test_es_counts_only_the_steps_its_episodes_took(monkeypatch):
    made = _counting(monkeypatch, es)
    # large perturbations: many members crash long before the time limit
    _, history = train_es(seed=1, config=ESConfig(iterations=3, pairs=3, starts=2, sigma=2.0), env_kwargs=SHORT)
    envs = made[0]
    assert history[-1]["env_steps"] == envs.taken
    assert envs.taken < 3 * envs.num_envs * 60  # some episodes crashed: the old count (every slot to the limit) is wrong


def test_reinforce_counts_no_steps_after_an_episode_ended(monkeypatch):
    made = _counting(monkeypatch, reinforce)
    _, history = train_reinforce(seed=2, config=ReinforceConfig(iterations=3, envs=8, init_log_std=1.0),
                                 env_kwargs=SHORT)
    envs = made[0]
    assert history[-1]["env_steps"] == envs.taken
    assert envs.taken < envs.simulated == 3 * 8 * 60  # it flies the whole batch to the limit, counts less


def test_ppo_counts_every_transition_it_collects(monkeypatch):
    made = _counting(monkeypatch, ppo)
    _, history = train_ppo(seed=0, config=PPOConfig(iterations=2, envs=4, steps=40, minibatch=32), env_kwargs=SHORT)
    # every step of a rollout is a transition of some episode (a new one starts where one ended)
    assert history[-1]["env_steps"] == made[0].simulated == 2 * 4 * 40


def test_bptt_counts_its_rollouts_which_do_not_end():
    _, history = train_bptt(seed=0, config=BPTTConfig(iterations=2, batch=3, horizon=7))
    assert [h["env_steps"] for h in history] == [21, 42]


TINY = ESConfig(iterations=6, pairs=2, starts=2)


def _tiny(processes, **kw):
    args = dict(config=TINY, budget_env_steps=700, curve_every=2, curve_episodes=10, after=2, final_episodes=20,
                env_kwargs=SHORT, processes=processes)
    args.update(kw)
    return run_seeds("es", [3, 4], **args)


def _counted(records):
    """The records without the measured seconds (which no two runs share)."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in records]


def test_run_seeds_gives_the_same_runs_in_one_process_and_in_two():
    one, two = _tiny(1), _tiny(2)
    for a, b in zip(one.runs, two.runs):
        assert a.seed == b.seed and a.env_steps == b.env_steps and a.iterations == b.iterations
        for field in ("history", "curve", "later"):
            assert _counted(getattr(a, field)) == _counted(getattr(b, field))
        assert np.array_equal(a.policy.theta, b.policy.theta) and a.test == b.test


def test_run_seeds_stops_at_the_budget_and_keeps_the_last_policy_within_it():
    experiment = _tiny(1)
    for run in experiment.runs:
        steps = [h["env_steps"] for h in run.history]
        within = [h for h in run.history if h["env_steps"] <= 700]
        assert run.env_steps == within[-1]["env_steps"] and run.iterations == within[-1]["iteration"]
        assert run.curve[-1]["iteration"] == run.iterations  # the final policy is always evaluated
        if len(within) < TINY.iterations:  # stopped by the budget: then trained `after` more iterations
            assert len(run.history) == len(within) + 2 and steps[len(within)] > 700
            assert [p["iteration"] for p in run.later] == [run.iterations + 1, run.iterations + 2]
        # the final policy is the one of that iteration: its test equals a fresh evaluation of it
        assert run.test == learn.evaluate(run.policy, episodes=20, seed=0, env_kwargs=SHORT)


def test_run_seeds_curve_is_the_evaluation_of_the_policy_at_each_point():
    seen = []
    _, history = train_es(seed=3, config=TINY, env_kwargs=SHORT,
                          callback=lambda pol, rec: seen.append((rec["iteration"], pol)) and False)
    run = _tiny(1, after=0).runs[0]
    policies = dict(seen)
    for point in run.curve:
        expected = learn.evaluate(policies[point["iteration"]], episodes=10, seed=learn.curves.CURVE_SEED,
                                  env_kwargs=SHORT)
        assert point["success_rate"] == expected["success_rate"]
        assert point["final_error_p50"] == expected["final_error_p50"]


@pytest.mark.parametrize("kw, message", [
    ({"budget_env_steps": 0}, "budget_env_steps"),
    ({"budget_env_steps": 10}, "more than the budget"),
    ({"curve_every": 0}, "curve_every"),
    ({"config": PPOConfig()}, "ESConfig"),
    ({"env_id": "quad2d/Race-v0"}, "Hover-v0"),
])
def test_run_seeds_refuses_bad_input(kw, message):
    with pytest.raises(ValueError, match=message):
        _tiny(1, **kw)


def test_run_seeds_refuses_repeated_seeds():
    with pytest.raises(ValueError, match="distinct"):
        run_seeds("es", [1, 1], TINY, 700, env_kwargs=SHORT, processes=1)


def _experiment(curves, tests=None):
    runs = [SeedRun(seed=k, history=[], curve=[{"iteration": i + 1, "env_steps": 100 * (i + 1), "success_rate": s}
                                              for i, s in enumerate(c)],
                    later=[], policy=None, iterations=len(c), env_steps=100 * len(c),
                    test=None if tests is None else tests[k])
            for k, c in enumerate(curves)]
    return Experiment("es", 10_000, [], runs)


def test_steps_to_level_and_collapses_on_known_curves():
    e = _experiment([[0.0, 0.96, 0.1, 1.0], [0.0, 0.5, 0.9, 0.94], [0.97, 0.97, 0.2, 0.1]])
    assert list(steps_to_level(e, 0.95)) == [200.0, math.inf, 100.0]
    c = collapses(e, 0.5)
    assert list(c["count"]) == [1, 0, 1] and c["fraction"] == pytest.approx(2 / 3)
    assert np.allclose(c["largest"], [0.86, 0.0, 0.77])


def test_censored_median_is_an_order_statistic_and_never_stays_never():
    ci = censored_median_ci([5.0, 1.0, 3.0, 2.0, 4.0], resamples=2000)
    assert ci["estimate"] == 3.0 and ci["reached"] == 5
    assert ci["low"] in (1.0, 2.0, 3.0) and ci["high"] in (3.0, 4.0, 5.0)
    # the lower median of [1, inf] is 1; a resample is all inf with probability 1/4, so the upper bound is never
    two = censored_median_ci([1.0, math.inf], resamples=4000)
    assert two["estimate"] == 1.0 and two["low"] == 1.0 and two["high"] == math.inf
    assert censored_median_ci([math.inf, math.inf, 2.0])["estimate"] == math.inf
    with pytest.raises(ValueError, match="non-negative"):
        censored_median_ci([1.0, float("nan")])


def test_final_success_uses_wilson_per_seed_and_bootstraps_over_seeds():
    tests = [{"success_rate": r, "episodes": 200} for r in (0.5, 0.9, 1.0)]
    out = final_success(_experiment([[0.1]] * 3, tests))
    assert out["wilson"][0] == pytest.approx(wilson_interval(100, 200))
    assert out["pooled"] == pytest.approx(wilson_interval(480, 600))
    assert out["median"].estimate == 0.9 and out["median"].low <= 0.9 <= out["median"].high
    with pytest.raises(ValueError, match="final_episodes"):
        final_success(_experiment([[0.1]] * 2))


def test_success_band_holds_each_run_at_its_final_success():
    band = success_band(_experiment([[0.0, 1.0], [0.0, 0.0, 0.5]]), resamples=200)
    assert list(band.grid) == [100, 200, 300]
    assert band.runs[0].tolist() == [0.0, 1.0, 1.0] and band.runs[1].tolist() == [0.0, 0.0, 0.5]
