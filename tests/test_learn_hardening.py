"""quad2d.learn against hostile or careless input: policy files, configs, seeds, output paths, divergence.

Each test holds a defect found by fuzzing: a crafted file that asked for gigabytes, a training lost to an
unwritable ``--out``, a NaN policy saved, an unclear traceback or a silently accepted bad value.  Every case
ends in a result or a clear ValueError (``error: ...`` and exit status 2 at the command line).
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest

import quad2d
from quad2d.learn import MLP, Policy, evaluate, load_policy
from quad2d.learn.__main__ import main

ROOT = Path(quad2d.__file__).resolve().parents[1]  # the quad2d under test, for the subprocesses
HOVER, RACE = "quad2d/Hover-v0", "quad2d/Race-v0"


def _parts(widths=(7, 4, 2), **changes) -> dict:
    """The members of a valid policy file (layer widths ``widths``), with some replaced."""
    net = MLP(widths)
    parts = {"sizes": np.array(widths), "theta": np.zeros(net.n_params), "squash": np.array(True),
             "log_std": np.zeros(0), "env_id": np.array(HOVER), "env_kwargs": np.array("{}"), "algo": np.array("es")}
    parts.update(changes)
    return parts


def _write(path, compressed=False, **parts):
    (np.savez_compressed if compressed else np.savez)(path, **parts)
    return path


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "quad2d.learn", *args], capture_output=True, text=True, cwd=cwd,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


# --- resource exhaustion --------------------------------------------------------------------------------------------


def test_a_small_file_asking_for_a_wide_network_is_refused(tmp_path):
    from quad2d.learn.limits import MAX_WIDTH

    sizes = (7, 200_000, 2)  # 2 M parameters in a 17 KB file: 3.2 GB at evaluation
    path = _write(tmp_path / "wide.npz", compressed=True, **_parts(sizes))
    assert path.stat().st_size < 100_000
    with pytest.raises(ValueError, match=rf"layer widths in \[1, {MAX_WIDTH}\]"):
        load_policy(path)


def _npz_with_header_only(path, name_shapes: dict, parts: dict):
    """An npz whose members in ``name_shapes`` have a header claiming that shape and no data."""
    with zipfile.ZipFile(path, "w") as zf:
        for key, value in parts.items():
            buf = io.BytesIO()
            if key in name_shapes:
                np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False,
                                                           "shape": name_shapes[key]})
                buf.write(b"\0" * 64)
            else:
                np.save(buf, value)
            zf.writestr(f"{key}.npy", buf.getvalue())


def test_array_sizes_are_read_from_the_headers_before_any_data(tmp_path):
    from quad2d.learn.limits import MAX_PARAMS

    n = 6 * 10**7  # 480 MB of theta claimed, 64 bytes stored
    path = tmp_path / "huge.npz"
    _npz_with_header_only(path, {"theta": (n,)}, _parts((7, 6_000_000, 2)))
    tracemalloc.start()
    with pytest.raises(ValueError, match=f"more than the limit of {MAX_PARAMS}"):
        load_policy(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 10 * 2**20  # nothing near the claimed size was allocated


def test_the_limits_refuse_what_a_file_may_not_ask_for_and_keep_what_train_writes(tmp_path):
    from quad2d.learn.limits import MAX_SUBSTEPS, MAX_WIDTH

    ok = Policy(MLP((7, MAX_WIDTH, 2)), np.zeros(MLP((7, MAX_WIDTH, 2)).n_params), env_kwargs={"substeps": 3})
    ok.save(tmp_path / "ok.npz")
    back = load_policy(tmp_path / "ok.npz")
    assert back.net.sizes == (7, MAX_WIDTH, 2) and back.env_kwargs == {"substeps": 3}
    Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params), env_kwargs={"substeps": MAX_SUBSTEPS + 1}).save(
        tmp_path / "slow.npz")
    with pytest.raises(ValueError, match=r"env_kwargs\['substeps'\] must be a whole number in \[1, 100\]"):
        load_policy(tmp_path / "slow.npz")


@pytest.mark.parametrize("options, message", [
    ({"substeps": 1e8}, r"substeps'\] must be a whole number"),
    ({"max_steps": 10**9}, r"max_steps'\] must be a whole number"),
    ({"foo": 1}, r"options \['foo'\] that a policy file may not set"),
    ({"num_envs": 10**12}, r"options \['num_envs'\]"),
    ({"vectorization_mode": "sync"}, r"options \['vectorization_mode'\]"),
    ({"laps": 3}, r"options \['laps'\]"),  # a Race option in a Hover file
])
def test_env_options_in_a_file_are_limited_to_known_ones(tmp_path, options, message):
    path = _write(tmp_path / "p.npz", **_parts(env_kwargs=np.array(json.dumps(options))))
    with pytest.raises(ValueError, match=message):
        load_policy(path)


def test_evaluations_and_trainings_too_large_for_memory_are_refused_up_front():
    from quad2d.learn.evaluate import evaluate_race
    from quad2d.learn.es import ESConfig, train_es
    from quad2d.learn.ppo import PPOConfig, train_ppo

    policy = Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params))
    with pytest.raises(ValueError, match=r"10\d* hover episodes would need about .* of memory"):
        evaluate(policy, HOVER, episodes=10**9)
    racer = Policy(MLP((13, 4, 2)), np.zeros(MLP((13, 4, 2)).n_params), env_id=RACE)
    with pytest.raises(ValueError, match="race episodes would need about .* GiB of memory"):
        evaluate_race(racer, episodes=900_000)
    with pytest.raises(ValueError, match="PPO with 1000000000000 sub-environments .* would need about .* PiB"):
        train_ppo(config=PPOConfig(envs=10**12))
    with pytest.raises(ValueError, match="ES with .* would need about"):
        train_es(config=ESConfig(pairs=10**6, starts=10**6))


def test_the_command_line_names_the_memory_of_too_many_episodes(tmp_path, capsys):
    Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params)).save(tmp_path / "p.npz")
    assert main(["evaluate", str(tmp_path / "p.npz"), "--episodes", str(10**9)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: evaluating 1000000000 hover episodes would need about") and "TiB" in err


# --- work lost ------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("out, message", [
    ("{tmp}", "is a directory"),
    ("", "must name a file"),
    ("dir/", "must name a file"),
    ("/proc/policy.npz", "cannot write --out"),
    ("/proc", "is a directory"),
    ("nowhere/x.npz", "does not exist"),
])
def test_an_unwritable_out_is_refused_before_training(tmp_path, out, message):
    (tmp_path / "dir").mkdir()
    before = sorted(os.listdir(tmp_path))
    res = _cli("train", HOVER, "--algo", "es", "--iterations", "1", "--out", out.format(tmp=tmp_path), cwd=tmp_path)
    assert res.returncode == 2 and f"error: " in res.stderr and message in res.stderr, res.stderr
    assert "ES [" not in res.stderr  # no training ran
    assert sorted(os.listdir(tmp_path)) == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused_before_training(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        res = _cli("train", HOVER, "--algo", "es", "--iterations", "1", "--out", str(folder / "p.npz"), cwd=tmp_path)
    finally:
        folder.chmod(0o700)
    assert res.returncode == 2 and "cannot write --out" in res.stderr and "ES [" not in res.stderr


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow that the guard stops
def test_a_diverging_training_stops_with_an_error_and_saves_nothing(tmp_path):
    from quad2d.learn.ppo import PPOConfig, train_ppo
    from quad2d.learn.train import train

    cfg = PPOConfig(iterations=3, envs=8, steps=8, minibatch=32, init_log_std=1e3)
    with pytest.raises(ValueError, match="training diverged: ppo's parameters are not finite after iteration 1"):
        train_ppo(HOVER, 0, cfg)
    import quad2d.learn.presets as presets

    original = presets._PRESETS.copy()
    presets._PRESETS[(HOVER, "ppo")] = lambda: cfg
    try:
        with pytest.raises(ValueError, match="training diverged"):
            train(HOVER, "ppo", 0, tmp_path / "p.npz")
    finally:
        presets._PRESETS.clear()
        presets._PRESETS.update(original)
    assert os.listdir(tmp_path) == []


def test_a_policy_with_non_finite_parameters_is_never_saved(tmp_path):
    net = MLP((7, 4, 2))
    theta = np.zeros(net.n_params)
    theta[3] = np.nan
    with pytest.raises(ValueError, match="non-finite parameters: it is not saved"):
        Policy(net, theta).save(tmp_path / "p.npz")
    with pytest.raises(ValueError, match="non-finite"):
        Policy(net, np.zeros(net.n_params), log_std=[0.0, np.inf]).save(tmp_path / "p.npz")
    assert os.listdir(tmp_path) == []


def test_a_save_killed_half_way_leaves_nothing_after_the_next_save(tmp_path):
    out = tmp_path / "p.npz"
    code = ("import os, numpy as np\n"
            "from quad2d.learn import MLP, Policy\n"
            "np.savez = lambda *a, **k: os.kill(os.getpid(), 9)\n"
            f"Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params)).save({str(out)!r})\n")
    res = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == -signal.SIGKILL
    assert [p for p in os.listdir(tmp_path) if p.startswith(".policy-")]  # the killed save's leftover
    Policy(MLP((7, 4, 2)), np.zeros(MLP((7, 4, 2)).n_params)).save(out)
    assert os.listdir(tmp_path) == ["p.npz"]


# --- unclear errors, silent acceptance ------------------------------------------------------------------------------


@pytest.mark.parametrize("changes, message", [
    ({"theta": np.zeros(MLP((7, 4, 2)).n_params, dtype=complex)}, "theta must be a 1-d array of real numbers"),
    ({"theta": np.array(["0.0"] * MLP((7, 4, 2)).n_params)}, "theta must be a 1-d array of real numbers"),
    ({"squash": np.array("no")}, "squash must be True or False"),
    ({"sizes": np.array([7.0, 4.0, 2.0])}, "sizes must be a 1-d array of whole numbers"),
    ({"sizes": np.array([7, 4, 3]), "theta": np.zeros(MLP((7, 4, 3)).n_params)}, "must end in 2 outputs"),
    ({"algo": np.array("sac")}, "algo must be one of"),
    ({"env_id": np.array("quad2d/Swim-v0")}, "env_id must be one of"),
    ({"env_kwargs": np.array("[1, 2]")}, "env_kwargs must be a JSON object"),
    ({"env_kwargs": np.array("[" * 50_000 + "]" * 50_000)}, "not a valid quad2d policy file"),
])
def test_policy_files_of_the_wrong_kind_are_refused(tmp_path, changes, message):
    path = _write(tmp_path / "p.npz", **_parts(**changes))
    with pytest.raises(ValueError, match=message):
        load_policy(path)


def test_an_empty_policy_file_is_refused_clearly(tmp_path, capsys):
    (tmp_path / "empty.npz").write_bytes(b"")
    with pytest.raises(ValueError, match="not a valid quad2d policy file .the file is empty"):
        load_policy(tmp_path / "empty.npz")
    assert main(["evaluate", str(tmp_path / "empty.npz")]) == 2
    assert capsys.readouterr().err.startswith("error: ")


@pytest.mark.parametrize("env_id, n_obs", [(HOVER, 7), (RACE, 13)])
@pytest.mark.parametrize("seed", [-1, 10**6, 10**6 - 5])
def test_hover_and_race_evaluations_take_the_same_seeds(tmp_path, capsys, env_id, n_obs, seed):
    Policy(MLP((n_obs, 4, 2)), np.zeros(MLP((n_obs, 4, 2)).n_params), env_id=env_id).save(tmp_path / "p.npz")
    assert main(["evaluate", str(tmp_path / "p.npz"), "--episodes", "10", "--seed", str(seed)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: seed must be a whole number in [0, 999990] (the first start of the evaluation")


def test_a_bad_training_seed_says_what_it_seeds_and_the_range(tmp_path, capsys):
    assert main(["train", HOVER, "--algo", "es", "--seed", "-1", "--out", str(tmp_path / "p.npz")]) == 2
    err = capsys.readouterr().err
    assert "seed must be a whole number in [0, " in err and "it seeds the training" in err


@pytest.mark.parametrize("algo, changes, message", [
    ("es", {"lr": 0.0}, "ESConfig.lr must be a finite positive number"),
    ("es", {"sigma": 0.0}, "ESConfig.sigma must be a finite positive number"),
    ("es", {"iterations": -1}, r"ESConfig.iterations must be a whole number >= 1"),
    ("es", {"hidden": (32, 0)}, r"ESConfig.hidden\[1\] must be a whole number in \[1, 4096\]"),
    ("ppo", {"minibatch": -3}, "PPOConfig.minibatch must be a whole number >= 1"),
    ("ppo", {"minibatch": 0}, "PPOConfig.minibatch must be a whole number >= 1"),
    ("ppo", {"epochs": 0}, "PPOConfig.epochs must be a whole number >= 1"),
    ("ppo", {"gamma": 1.5}, r"PPOConfig.gamma must be a number in \[0, 1\]"),
    ("ppo", {"lr": -1e-3}, "PPOConfig.lr must be a finite positive number"),
    ("ppo", {"init_log_std": float("nan")}, "PPOConfig.init_log_std must be a finite real number"),
    ("bptt", {"horizon": -5}, "BPTTConfig.horizon must be a whole number >= 1 or None"),
    ("bptt", {"iterations": 2.0}, "BPTTConfig.iterations must be a whole number"),
    ("reinforce", {"envs": True}, "ReinforceConfig.envs must be a whole number"),
])
def test_configs_refuse_bad_values_when_made(algo, changes, message):
    from quad2d.learn.learners import LEARNERS

    with pytest.raises(ValueError, match=message):
        LEARNERS[algo].config(**changes)


def test_a_config_changed_after_it_was_made_is_checked_again_by_the_learner():
    from quad2d.learn.ppo import PPOConfig, train_ppo

    cfg = PPOConfig(iterations=1, envs=4, steps=4)
    cfg.minibatch = 0
    with pytest.raises(ValueError, match="PPOConfig.minibatch must be a whole number >= 1"):
        train_ppo(HOVER, 0, cfg)


def test_training_refuses_a_seed_that_is_not_a_whole_number(tmp_path):
    from quad2d.learn.es import train_es
    from quad2d.learn.train import train

    with pytest.raises(ValueError, match="seed must be a whole number"):
        train(HOVER, "es", 1.7, tmp_path / "p.npz", iterations=1)
    with pytest.raises(ValueError, match="seed must be a whole number"):
        train_es(HOVER, 1.7)
    assert os.listdir(tmp_path) == []


def test_bptt_refuses_an_env_it_cannot_differentiate_before_building_it(monkeypatch):
    import quad2d.learn.bptt as bptt

    monkeypatch.setattr(bptt, "make_vec", lambda *a, **k: pytest.fail("an env was built"))
    with pytest.raises(ValueError, match=r"BPTT differentiates the reward and observation of \['quad2d/Hover-v0'\]"):
        bptt.train_bptt(RACE)
    with pytest.raises(ValueError, match="rotor actions"):
        bptt.train_bptt(HOVER, env_kwargs={"action_mode": "rate"})


def test_numpy_integers_are_whole_numbers_everywhere(tmp_path):
    from quad2d.learn.parallel import Run, train_many
    from quad2d.learn.ppo import PPOConfig
    from quad2d.learn.train import train

    i = np.int64
    summary = train(HOVER, "es", i(3), tmp_path / "p.npz", iterations=i(1))
    assert summary["iterations"] == 1 and summary["seed"] == 3 and type(summary["seed"]) is int
    policy = load_policy(tmp_path / "p.npz")
    assert evaluate(policy, HOVER, episodes=i(4), seed=i(2))["episodes"] == 4
    cfg = PPOConfig(iterations=i(1), envs=i(4), steps=i(4), minibatch=i(8))
    assert type(cfg.envs) is int
    (run,) = train_many([Run(HOVER, "ppo", i(0), cfg)], processes=i(1))
    assert len(run[1]) == 1


# --- one registry, names that mean what they say ---------------------------------------------------------------------


def test_one_registry_of_learners_feeds_the_command_line_the_presets_and_train():
    from quad2d.learn import learners, presets, train
    from quad2d.learn.__main__ import _parser

    algo_action = next(a for a in _parser()._subparsers._group_actions[0].choices["train"]._actions
                       if a.dest == "algo")
    assert sorted(algo_action.choices) == list(learners.ALGOS) == sorted(learners.LEARNERS) == list(train.ALGOS)
    for name, learner in learners.LEARNERS.items():
        assert train.learner(name) is learner.train
        assert type(presets.config(HOVER, name)) is learner.config


def test_rollout_reports_termination_by_its_name():
    from quad2d.learn.evaluate import make_vec, rollout
    from quad2d.learn.ppo import value_loss
    import inspect

    class Fall:
        def act(self, obs):
            return -np.ones((obs.shape[0], 2))  # rotors off: every episode ends on the ground

    res = rollout(Fall(), make_vec(HOVER, 3), seed=0)
    assert "crashed" not in res and res["terminated"].all() and (res["steps"] < 250).all()
    assert "phi" not in inspect.signature(value_loss).parameters


def test_the_package_docstring_counts_its_learners():
    import quad2d.learn
    from quad2d.learn.learners import LEARNERS

    assert len(LEARNERS) == 4 and "four learners" in quad2d.learn.__doc__


# --- bounded fuzzing: every input ends in a result or a clear error -------------------------------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

FUZZ = settings(deadline=None, max_examples=int(os.environ.get("FUZZ_N", 25)), suppress_health_check=list(HealthCheck), derandomize=not os.environ.get("FUZZ_N"))

#: Values of every kind a careless caller or a crafted file might give.
ODD = st.one_of(st.integers(-3, 3), st.integers(-10**13, 10**13), st.floats(allow_nan=True, allow_infinity=True),
                st.booleans(), st.none(), st.text(max_size=5), st.integers(0, 5).map(np.int64),
                st.just((32,)), st.just((0,)), st.just([8, 8]), st.just(1 + 2j))


def _tiny_presets(monkeypatch):
    """Small settings for every learner and env, so that a fuzzed training takes milliseconds."""
    import quad2d.learn.presets as presets
    from quad2d.learn.bptt import BPTTConfig
    from quad2d.learn.es import ESConfig
    from quad2d.learn.ppo import PPOConfig
    from quad2d.learn.reinforce import ReinforceConfig

    tiny = {"es": lambda: ESConfig(iterations=1, pairs=1, starts=1, hidden=(4,)),
            "ppo": lambda: PPOConfig(iterations=1, envs=2, steps=4, minibatch=8, hidden=(4,)),
            "bptt": lambda: BPTTConfig(iterations=1, batch=2, horizon=3, hidden=(4,)),
            "reinforce": lambda: ReinforceConfig(iterations=1, envs=2, hidden=(4,))}
    table = {(env, algo): make for env in (HOVER, RACE) for algo, make in tiny.items()}
    monkeypatch.setattr(presets, "_PRESETS", table)
    monkeypatch.setattr(presets, "_ENV_KWARGS", {})


def _arguments():
    number = st.one_of(st.integers(-2, 3), st.sampled_from([10**6 - 1, 10**6, 10**9, 10**12, -10**9]),
                       st.sampled_from(["1.5", "x", "", "nan"]))
    train = st.tuples(st.just("train"), st.sampled_from([HOVER, RACE, "quad2d/Swim-v0"]),
                      st.sampled_from(["--algo"]), st.sampled_from(["es", "ppo", "bptt", "reinforce", "sac"]),
                      st.sampled_from(["--seed"]), number.map(str),
                      st.sampled_from(["--out"]), st.sampled_from(["p.npz", "", "dir/", "dir", "/proc/p.npz",
                                                                   "nowhere/p.npz"]),
                      st.sampled_from([[], ["--iterations", "1"], ["--iterations", "0"], ["--laps", "2"],
                                       ["--laps", "-1"], ["--track", "reversal"], ["--action-mode", "rate"],
                                       ["--no-gusts"]]))
    evaluate = st.tuples(st.just("evaluate"), st.sampled_from(["hover.npz", "racer.npz", "empty.npz", "missing.npz"]),
                         st.sampled_from(["--episodes"]), number.map(str), st.sampled_from(["--seed"]),
                         number.map(str),
                         st.sampled_from([[], ["--perturbation", "mass"], ["--env", RACE], ["--env", HOVER],
                                          ["--env", "quad2d/Swim-v0"]]))

    def flat(parts):
        out = []
        for p in parts:
            out.extend(p if isinstance(p, list) else [p])
        return out

    return st.one_of(train, evaluate).map(flat)


@FUZZ
@given(argv=_arguments())
def test_fuzzed_command_lines_end_in_a_result_or_a_clear_error(tmp_path_factory, argv):
    folder = tmp_path_factory.mktemp("cli")
    (folder / "dir").mkdir()
    (folder / "empty.npz").write_bytes(b"")
    for name, env_id, n_obs in [("hover.npz", HOVER, 7), ("racer.npz", RACE, 13)]:
        net = MLP((n_obs, 4, 2))
        Policy(net, net.init(np.random.default_rng(0)), env_id=env_id).save(folder / name)
    before = sorted(os.listdir(folder))
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        _tiny_presets(mp)
        try:
            status = main(argv)
        except SystemExit as exit_:  # argparse's own refusal: exit 2 with a usage message
            status = exit_.code
        if status != 0:
            assert status == 2
            assert sorted(os.listdir(folder)) == before  # having written nothing


CONFIG_FIELDS = {"es": ("iterations", "pairs", "starts", "sigma", "lr", "hidden", "weight_decay", "anneal"),
                 "ppo": ("iterations", "envs", "steps", "epochs", "minibatch", "gamma", "lam", "clip", "lr",
                         "lr_value", "hidden", "init_log_std", "entropy_coef", "max_grad", "anneal"),
                 "bptt": ("iterations", "batch", "horizon", "lr", "hidden", "clip"),
                 "reinforce": ("iterations", "envs", "gamma", "lr", "hidden", "init_log_std")}


@FUZZ
@given(data=st.data())
def test_fuzzed_configs_are_made_or_refused_with_a_value_error(data):
    from quad2d.learn.learners import LEARNERS

    algo = data.draw(st.sampled_from(sorted(CONFIG_FIELDS)))
    fields = data.draw(st.dictionaries(st.sampled_from(CONFIG_FIELDS[algo]), ODD, max_size=3))
    try:
        cfg = LEARNERS[algo].config(**fields)
    except ValueError:
        return
    for name, value in fields.items():  # what was accepted is a number of the right kind, stored as such
        kept = getattr(cfg, name)
        assert not isinstance(kept, np.generic) and not isinstance(kept, complex)
        if isinstance(value, float) and not np.isfinite(value):
            pytest.fail(f"{name}={value} accepted")


_JSON = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(-10**9, 10**9), st.floats(allow_nan=False),
                               st.text(max_size=6)),
                     lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                                  max_size=3), max_leaves=6)
_OPTIONS = st.dictionaries(st.sampled_from(["action_mode", "substeps", "max_steps", "gusts", "domain_randomisation",
                                            "target", "track", "laps", "reward", "dt", "foo"]),
                           st.one_of(_JSON, st.sampled_from(["rate", "rotors", "loop", "reversal", "distance"])),
                           max_size=2)


def _member():
    shapes = st.sampled_from([(), (0,), (2,), (3,), (42,), (2, 21)])
    kinds = st.sampled_from(["<f8", "<i8", "<c16", "|b1", "<U3", "<f4"])
    return st.tuples(kinds, shapes).map(lambda ks: np.zeros(ks[1], dtype=ks[0]))


@FUZZ
@given(data=st.data())
def test_fuzzed_policy_files_load_and_evaluate_or_are_refused(tmp_path_factory, data):
    env_id = data.draw(st.sampled_from([HOVER, RACE]))
    n_obs = 7 if env_id == HOVER else 13
    parts = _parts((n_obs, 4, 2), env_id=np.array(env_id))
    parts["env_kwargs"] = np.array(json.dumps(data.draw(_OPTIONS)))
    for key in data.draw(st.lists(st.sampled_from(sorted(parts)), max_size=2, unique=True)):
        parts[key] = data.draw(_member())
    if data.draw(st.booleans()):
        parts.pop(data.draw(st.sampled_from(sorted(parts))))
    path = tmp_path_factory.mktemp("files") / "p.npz"
    np.savez(path, **parts)
    try:
        policy = load_policy(path)
    except ValueError as err:
        assert "not a valid quad2d policy file" in str(err)
        return
    try:
        report = evaluate(policy, policy.env_id, episodes=2, seed=0, env_kwargs=policy.env_kwargs)
    except ValueError:
        return
    assert report["episodes"] == 2


@pytest.mark.parametrize("call, message", [
    (lambda: __import__("quad2d.learn.es", fromlist=["x"]).centred_ranks([3.0]), r"P >= 2"),
    (lambda: MLP((7, 2.5, 2)), r"sizes\[1\] must be a whole number >= 1 \(a layer width\), got 2.5"),
    (lambda: MLP((7, 4, 2), squash="no"), "squash must be True or False"),
    (lambda: __import__("quad2d.learn.ppo", fromlist=["x"]).gae(np.zeros((2, 1)), np.zeros((2, 1)),
                                                                  np.zeros((2, 1)), np.zeros((2, 1), bool), 1.5, 0.9),
     r"gamma must be a number in \[0, 1\]"),
    (lambda: __import__("quad2d.learn.reinforce", fromlist=["x"]).rewards_to_go(np.zeros((2, 1)),
                                                                                 np.ones((2, 1), bool), -0.1),
     r"gamma must be a number in \[0, 1\]"),
    (lambda: __import__("quad2d.learn.adam", fromlist=["x"]).Adam(3, lr=float("nan")), "lr must be"),
    (lambda: __import__("quad2d.learn.adam", fromlist=["x"]).Adam(3, b1=1.0), "b1 and b2 must be below 1"),
    (lambda: __import__("quad2d.learn.curves", fromlist=["x"]).LapCurve(every=0), "every must be a whole number"),
    (lambda: __import__("quad2d.learn.evaluate", fromlist=["x"]).ControllerPolicy(None), "controller must be"),
    (lambda: __import__("quad2d.learn.evaluate", fromlist=["x"]).make_vec(HOVER, 2.0), "num_envs must be"),
    (lambda: __import__("quad2d.learn.flights", fromlist=["x"]).fly(None, HOVER, seed=-3), "seed must be"),
])
def test_the_smaller_public_functions_check_their_numbers_too(call, message):
    with pytest.raises(ValueError, match=message):
        call()
