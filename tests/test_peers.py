"""The Stable-Baselines3 adapter (``benchmarks/peers/sb3_adapter.py``) without SB3, and the appendix's code.

The adapter's logic runs here on :class:`StubVecEnv` (the part of SB3's
``VecEnv`` base it relies on), against a second implementation: single
environments from ``gymnasium.make`` seeded ``s + i``, which give sub-environment
i's episodes bit for bit.  Neither torch nor SB3 is imported (they are not in
the book's environment); the one test that compares the stub with SB3's own
base class runs only where SB3 is installed (``make bench-peers``'s venv).
"""

from __future__ import annotations

import ast
import json
import re
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import quad2d.envs

ROOT = Path(__file__).resolve().parents[1]
PEERS = ROOT / "benchmarks" / "peers"
sys.path.insert(0, str(PEERS))

import sb3_adapter  # noqa: E402
from sb3_adapter import NativeVecEnvAdapter, StubVecEnv, SB3Policy, adapter_class, sb3_vec_env  # noqa: E402

APPENDIX = ROOT / "book" / "appendix_libraries.ipynb"
N = 4


def _adapter(**kwargs):
    return sb3_vec_env("quad2d/Hover-v0", N, base=StubVecEnv, **kwargs)


def _singles(seed: int, **kwargs):
    envs = [gym.make("quad2d/Hover-v0", **kwargs) for _ in range(N)]
    obs = np.stack([env.reset(seed=seed + i)[0] for i, env in enumerate(envs)])
    return envs, obs


def _drive(adapter, singles, actions, steps):
    """Step the adapter and the single envs with the same actions; yield what both gave."""
    for k in range(steps):
        a = actions(k)
        obs, rewards, dones, infos = adapter.step(a)
        expected = []
        for i, env in enumerate(singles):
            o, r, term, trunc, info = env.step(a[i])
            nxt = env.reset()[0] if (term or trunc) else o
            expected.append((o, r, term, trunc, info, nxt))
        yield obs, rewards, dones, infos, expected


def test_reset_follows_sb3_seeding_and_the_single_envs():
    adapter = _adapter()
    assert adapter.seed(7) == [7, 8, 9, 10]
    obs = adapter.reset()
    _, expected = _singles(7)
    assert obs.shape == (N, 7) and obs.dtype == np.float32
    np.testing.assert_array_equal(obs, expected)
    assert adapter._seeds == [None] * N  # used once, as SB3 does
    assert len(adapter.reset_infos) == N and set(adapter.reset_infos[0]) == {"position_error", "speed"}
    again = adapter.reset()  # no seed: each generator goes on
    assert not np.array_equal(again, obs)


def test_steps_match_the_single_envs_with_terminal_observation_and_time_limit():
    """Random actions over 600 steps: crashes and time-limit cuts, each mapped as SB3 expects."""
    adapter = _adapter(max_steps=60)
    adapter.seed(3)
    adapter.reset()
    singles, _ = _singles(3, max_steps=60)
    rng = np.random.default_rng(0)
    table = rng.uniform(-1.0, 1.0, (600, N, 2)).astype(np.float32)
    seen = {"terminated": 0, "truncated": 0}
    for obs, rewards, dones, infos, expected in _drive(adapter, singles, lambda k: table[k], 600):
        assert obs.shape == (N, 7) and rewards.dtype == np.float32 and dones.dtype == bool
        assert isinstance(infos, list) and len(infos) == N
        for i, (o, r, term, trunc, info, nxt) in enumerate(expected):
            assert dones[i] == (term or trunc)
            assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
            assert rewards[i] == np.float32(r)
            np.testing.assert_array_equal(obs[i], nxt)  # SAME_STEP: already the next episode's start
            if dones[i]:
                np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["position_error"] == info["position_error"]
                seen["terminated" if term else "truncated"] += 1
            else:
                assert "terminal_observation" not in infos[i]
    assert seen["terminated"] > 0 and seen["truncated"] > 0


def test_a_time_limit_cut_is_flagged_and_its_last_observation_kept():
    adapter = _adapter(max_steps=5)
    adapter.seed(0)
    start = adapter.reset()
    hover = np.tile(adapter.venv.hover_action, (N, 1))
    for _ in range(4):
        obs, _, dones, infos = adapter.step(hover)
        assert not dones.any() and not any(info["TimeLimit.truncated"] for info in infos)
    last, _, dones, infos = adapter.step(hover)
    assert dones.all() and all(info["TimeLimit.truncated"] for info in infos)
    terminal = np.stack([info["terminal_observation"] for info in infos])
    assert not np.array_equal(terminal, last)  # the returned observation is the next episode's
    assert not np.array_equal(terminal, start)
    singles, _ = _singles(0, max_steps=5)
    for i, env in enumerate(singles):
        for _ in range(5):
            o, *_ = env.step(hover[i])
        np.testing.assert_array_equal(terminal[i], o)


def test_a_crash_is_done_but_not_a_time_limit_cut():
    adapter = _adapter()
    adapter.seed(1)
    adapter.reset()
    off = -np.ones((N, 2), dtype=np.float32)  # rotors off: every vehicle falls
    for _ in range(250):
        _, _, dones, infos = adapter.step(off)
        if dones.any():
            break
    assert dones.any()
    for i in np.flatnonzero(dones):
        assert infos[i]["TimeLimit.truncated"] is False and "terminal_observation" in infos[i]


def test_the_adapter_refuses_what_it_cannot_map():
    class NextStep:
        metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}

    with pytest.raises(ValueError, match="SAME_STEP"):
        adapter_class(StubVecEnv)(NextStep())
    adapter = _adapter()
    adapter.reset()
    with pytest.raises(ValueError, match="step_async"):
        adapter.step_wait()
    adapter._options = [{"state": None}] + [{}] * (N - 1)
    with pytest.raises(ValueError, match="options"):
        adapter.reset()


def test_the_vecenv_helpers():
    adapter = _adapter()
    assert isinstance(adapter, NativeVecEnvAdapter) and isinstance(adapter, StubVecEnv)
    assert adapter.get_attr("render_mode") == [None] * N
    assert adapter.get_attr("max_steps", [0, 2]) == [250, 250]
    assert adapter.env_is_wrapped(gym.Wrapper) == [False] * N
    adapter.set_attr("max_steps", 10)
    assert adapter.venv.max_steps == 10
    with pytest.raises(ValueError, match="all sub-environments"):
        adapter.set_attr("max_steps", 10, indices=[0])
    results = adapter.env_method("reset", seed=0)  # called once on the native env, given for each index
    assert len(results) == N and results[0][0].shape == (N, 7) and results[0] is results[-1]


def test_sb3_policy_is_a_quad2d_policy():
    class Model:  # what SB3's predict returns: actions and a recurrent state
        def predict(self, obs, deterministic=False):
            assert deterministic
            return np.full((obs.shape[0], 2), 3.0) * np.sign(obs[:, :2]), None

    policy = SB3Policy(Model())
    obs = np.array([[1.0, -1.0] + [0.0] * 5, [-2.0, 0.5] + [0.0] * 5])
    np.testing.assert_array_equal(policy.act(obs), [[1.0, -1.0], [-1.0, 1.0]])
    from quad2d.learn import evaluate

    report = evaluate(policy, "quad2d/Hover-v0", episodes=8, seed=0)
    assert report["episodes"] == 8 and 0.0 <= report["success_rate"] <= 1.0


def test_the_stub_has_what_sb3s_base_class_has():
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env")
    real = adapter_class()(quad2d.envs.make_vec("quad2d/Hover-v0", N).unwrapped)
    stub = _adapter()
    assert isinstance(real, vec_env.VecEnv)
    for name in ("num_envs", "reset_infos", "_seeds", "_options", "render_mode", "metadata"):
        assert getattr(real, name) == getattr(stub, name), name
    assert real.seed(5) == stub.seed(5)
    np.testing.assert_array_equal(real.reset(), stub.reset())
    a = np.zeros((N, 2), dtype=np.float32)
    for x, y in zip(real.step(a)[:3], stub.step(a)[:3]):
        np.testing.assert_array_equal(x, y)


# --- the appendix shows the scripts, it does not retype them ---------------------------------------------------

def _appendix_cells():
    return json.loads(APPENDIX.read_text())["cells"]


def test_the_appendix_code_comes_from_the_tested_scripts():
    includes, fences = [], []
    for cell in _appendix_cells():
        if cell["cell_type"] != "markdown":
            continue
        text = re.sub(r"^(`{4,})\{solution\}.*?^\1\s*$", "", "".join(cell["source"]), flags=re.S | re.M)
        for block in re.finditer(r"```+\{literalinclude\}\s+(\S+)\n((?::[\w-]+:.*\n)*)", text):
            options = {k: v.strip().strip('"') for k, v in re.findall(r":([\w-]+):\s*(.*)", block.group(2))}
            includes.append((block.group(1), options))
        fences += re.findall(r"```+(python|py)\b", text)
    assert not fences, "the appendix types code into Markdown (outside its solutions); show it with {literalinclude}"
    assert len(includes) >= 3
    shown = set()
    for path, options in includes:
        target = (APPENDIX.parent / path).resolve()
        assert target.is_file(), path
        assert target.is_relative_to(ROOT / "benchmarks"), path
        shown.add(target.name)
        source = target.read_text()
        if "pyobject" in options:
            names = {node.name for node in ast.walk(ast.parse(source))
                     if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
            names |= {f"{c.name}.{f.name}" for c in ast.walk(ast.parse(source)) if isinstance(c, ast.ClassDef)
                      for f in c.body if isinstance(f, ast.FunctionDef)}
            assert options["pyobject"] in names, (path, options["pyobject"])
        if "start-after" in options:  # Sphinx starts after the first line holding the marker
            assert options["start-after"] in source, (path, options["start-after"])
            source = source.split(options["start-after"], 1)[1]
        if "end-before" in options:
            assert options["end-before"] in source, (path, options["end-before"])
            assert source.index(options["end-before"]) > source.index("\n"), (path, "an empty excerpt")
    assert {"sb3_adapter.py", "bench_peers.py", "cleanrl_ppo_peer.py"} <= shown


def test_the_appendix_imports_no_torch():
    code = "".join("".join(c["source"]) for c in _appendix_cells() if c["cell_type"] == "code")
    assert not re.search(r"^\s*(import|from)\s+(torch|stable_baselines3)\b", code, re.M)
    assert "sb3_adapter" not in code or "StubVecEnv" in code
