"""One registry of learners (quad2d.learn.learners.LEARNERS): the command line, the presets and train read it.

Every registered name reaches its training function and configuration class by each route, and an
unknown name is refused with one ValueError listing the names, by each route, before anything runs.
"""

from __future__ import annotations

import re

import pytest

import quad2d.envs
from quad2d.learn import learners, parallel, presets, train
from quad2d.learn.__main__ import _parser, main

NAMES = sorted(learners.LEARNERS)
UNKNOWN = ["sac", "PPO", "", None, 3]


def _listed(message: str) -> bool:
    """Whether an error message names every registered learner, in one list."""
    found = re.search(r"\[(.*?)\]", message)
    return found is not None and sorted(n.strip(" '\"") for n in found.group(1).split(",")) == NAMES


def test_the_registry_is_a_mapping_of_names_to_a_training_function_and_a_config_class():
    assert NAMES == list(learners.ALGOS) and len(NAMES) >= 1
    for name, entry in learners.LEARNERS.items():
        assert entry.name == name and callable(entry.train) and isinstance(entry.config, type)
        assert learners.get(name) is entry


@pytest.mark.parametrize("name", NAMES)
def test_the_command_line_takes_every_registered_learner(name, tmp_path):
    args = _parser().parse_args(["train", "quad2d/Hover-v0", "--algo", name, "--out", str(tmp_path / "p.npz")])
    assert args.algo == name and learners.get(args.algo).train is train.learner(name)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
def test_the_presets_give_every_learner_its_own_config_class_on_every_env(name, env_id):
    cfg = presets.config(env_id, name)
    assert type(cfg) is learners.LEARNERS[name].config
    assert type(presets.config(env_id, name, iterations=2)) is learners.LEARNERS[name].config
    assert presets.config(env_id, name, iterations=2).iterations == 2
    assert isinstance(presets.env_kwargs(env_id, name), dict)


def test_every_tuned_preset_belongs_to_a_registered_learner():
    assert {algo for _, algo in presets._PRESETS} <= set(NAMES)
    assert {algo for _, algo in presets._ENV_KWARGS} <= set(NAMES)
    for env_id, algo in presets._PRESETS:
        assert env_id in quad2d.envs.ENV_IDS


@pytest.mark.parametrize("name", NAMES)
def test_train_reaches_the_registered_training_function(name):
    assert train.learner(name) is learners.LEARNERS[name].train
    assert list(train.ALGOS) == NAMES


@pytest.mark.parametrize("bad", UNKNOWN)
def test_an_unknown_name_gets_one_value_error_listing_the_names_by_every_route(bad, tmp_path):
    out = tmp_path / "p.npz"
    routes = [lambda: learners.get(bad), lambda: train.learner(bad), lambda: presets.config("quad2d/Hover-v0", bad),
              lambda: presets.env_kwargs("quad2d/Hover-v0", bad), lambda: train.train("quad2d/Hover-v0", bad, 0, out),
              lambda: parallel.train_many([parallel.Run("quad2d/Hover-v0", bad, 0)], processes=1)]
    for route in routes:
        with pytest.raises(ValueError) as err:
            route()
        assert "unknown algorithm" in str(err.value) and _listed(str(err.value)), str(err.value)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_the_command_line_refuses_an_unknown_name_with_the_names_and_status_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["train", "quad2d/Hover-v0", "--algo", "sac", "--out", str(tmp_path / "p.npz")])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "sac" in err and all(repr(n) in err for n in NAMES)
    assert list(tmp_path.iterdir()) == []
