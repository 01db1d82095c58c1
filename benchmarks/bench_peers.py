"""quad2d's environments in another RL library: Stable-Baselines3's check_env and PPO, beside quad2d's own learners.

Run with the peers environment (``make bench-peers`` creates ``.venv-peers``
from ``benchmarks/peers/requirements-peers.txt`` and runs this)::

    .venv-peers/bin/python benchmarks/bench_peers.py --merge

It is opt-in: torch and Stable-Baselines3 (SB3) are not in the book's
environment, and nothing in ``make book`` or ``make test`` imports them.

What it measures, in one run, on one core (``torch.set_num_threads(1)``,
one BLAS thread for quad2d's learners):

1. SB3's ``check_env`` on ``quad2d/Hover-v0`` and ``quad2d/Race-v0``
   (``gymnasium.make``): the number of warnings it gives (target: none).
2. SB3 PPO on ``quad2d/Hover-v0`` with SB3's default hyperparameters
   (:data:`SB3_PPO`, written out: those of the PPO paper's continuous-control
   (MuJoCo) experiments, which SB3 takes as its defaults), :data:`N_ENVS`
   sub-environments, by two routes:

   a. ``dummy``: :data:`N_ENVS` single envs (``gymnasium.make``) in SB3's
      ``DummyVecEnv``, stepped one after the other;
   b. ``native``: the adapter (``benchmarks/peers/sb3_adapter.py``) over
      quad2d's native vector env, which steps all of them at once.

3. quad2d's own PPO and ES (``quad2d.learn.ppo.train_ppo``,
   ``quad2d.learn.es.train_es``, their default settings, seed 0).

Every learner is evaluated after each of its updates by quad2d's own
``quad2d.learn.evaluate`` on the same :data:`EVAL_EPISODES` held-out starts
(seeds from ``quad2d.learn.curves.CURVE_SEED``; the training starts lie at or
above ``TRAIN_SEED_BASE``) and stops at 95 % success.  The seconds are
training time only (the evaluations left out), the env steps those the
learner simulated; SB3 is capped at ``--sb3-steps`` env steps per route.
The rows go to ``benchmarks/results.json`` with ``--merge`` (the other rows
are kept), as ``bench_learn.py --merge`` does.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE / "peers"))

import benchlib  # noqa: E402
from benchlib import Result, Target, skipped, standalone  # noqa: E402

ENV_ID = "quad2d/Hover-v0"
#: Success rate to reach, and the evaluation that measures it.
TARGET_SUCCESS = 0.95
EVAL_EPISODES = 1000
#: Sub-environments of both SB3 routes.
N_ENVS = 8
#: Env-step cap of each SB3 route (default of ``--sb3-steps``).
SB3_MAX_STEPS = 2_000_000
#: SB3 PPO's hyperparameters: SB3's own defaults (SB3 2.9.2, ``PPO.__init__``), written out.
SB3_PPO = {"learning_rate": 3e-4, "n_steps": 2048, "batch_size": 64, "n_epochs": 10, "gamma": 0.99,
           "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5,
           "policy_kwargs": {"log_std_init": 0.0}}
#: quad2d's learners' iteration budgets (those of ``bench_learn.py``).
QUAD2D_ITERATIONS = {"ppo": 250, "es": 150}


def _success(policy) -> float:
    """Success rate of ``policy`` on the :data:`EVAL_EPISODES` held-out starts."""
    from quad2d.learn import evaluate
    from quad2d.learn.curves import CURVE_SEED

    return evaluate(policy, ENV_ID, EVAL_EPISODES, CURVE_SEED)["success_rate"]


def check_envs() -> list:
    """SB3's ``check_env`` on both ids: one row each, its value the number of warnings."""
    import gymnasium as gym
    from stable_baselines3.common.env_checker import check_env

    import quad2d.envs

    rows = []
    for env_id in quad2d.envs.ENV_IDS:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(gym.make(env_id), warn=True)
        messages = sorted({str(w.message) for w in caught})
        rows.append(Result(id=f"peers_check_env_{env_id.split('/')[1].split('-')[0].lower()}",
                           name=f"SB3 check_env on {env_id}: warnings", value=float(len(messages)),
                           unit="warnings", target=Target("value", "<=", 0.0), details={"warnings": messages}))
    return rows


def _sb3_env(route: str):
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    import quad2d.envs  # noqa: F401  (registers the ids)
    from sb3_adapter import sb3_vec_env

    if route == "dummy":
        return DummyVecEnv([lambda: gym.make(ENV_ID) for _ in range(N_ENVS)])
    return sb3_vec_env(ENV_ID, N_ENVS)


def train_sb3(route: str, max_steps: int) -> dict:
    """SB3 PPO by one route until 95 % success or ``max_steps`` env steps; the curve and totals."""
    import torch
    from stable_baselines3 import PPO

    from quad2d.learn.evaluate import TRAIN_SEED_BASE
    from sb3_adapter import SB3Policy

    torch.set_num_threads(1)
    model = PPO("MlpPolicy", _sb3_env(route), device="cpu", seed=TRAIN_SEED_BASE, verbose=0, **SB3_PPO)
    chunk = SB3_PPO["n_steps"] * N_ENVS  # one rollout and one update per learn() call
    seconds, points = 0.0, []
    while model.num_timesteps < max_steps:
        t0 = time.perf_counter()
        model.learn(total_timesteps=chunk, reset_num_timesteps=False)
        seconds += time.perf_counter() - t0
        points.append({"env_steps": int(model.num_timesteps), "seconds": seconds,
                       "success_rate": _success(SB3Policy(model))})
        print(f"   sb3 {route}: {points[-1]['env_steps']} steps, {seconds:.0f} s, "
              f"success {points[-1]['success_rate']:.3f}", flush=True)
        if points[-1]["success_rate"] >= TARGET_SUCCESS:
            break
    return {"points": points, "env_steps": int(model.num_timesteps), "seconds": seconds,
            "cap_env_steps": int(max_steps)}


def train_quad2d(algo: str) -> dict:
    """quad2d's own learner ``algo`` (seed 0, default settings) until 95 % success or its iteration budget."""
    from quad2d.learn.curves import SuccessCurve
    from quad2d.learn.es import ESConfig, train_es
    from quad2d.learn.ppo import PPOConfig, train_ppo

    curve = SuccessCurve(ENV_ID, episodes=EVAL_EPISODES, every=1, stop_at=TARGET_SUCCESS)
    if algo == "ppo":
        _, history = train_ppo(seed=0, config=PPOConfig(iterations=QUAD2D_ITERATIONS["ppo"]), callback=curve)
    else:
        _, history = train_es(seed=0, config=ESConfig(iterations=QUAD2D_ITERATIONS["es"]), callback=curve)
    points = [{"env_steps": int(p["env_steps"]), "seconds": float(p["seconds"]),
               "success_rate": float(p["success_rate"])} for p in curve.points]
    return {"points": points, "env_steps": int(history[-1]["env_steps"]), "seconds": float(history[-1]["seconds"]),
            "cap_iterations": QUAD2D_ITERATIONS[algo]}


#: The learners, by row key: what each is, in words.
LEARNERS = {
    "sb3_dummy": f"SB3 PPO, {N_ENVS} single envs in DummyVecEnv",
    "sb3_native": f"SB3 PPO, adapter over quad2d's native vector env ({N_ENVS} envs)",
    "quad2d_ppo": "quad2d PPO (quad2d.learn.ppo)",
    "quad2d_es": "quad2d ES (quad2d.learn.es)",
}


def rows_of(key: str, run: dict, extra: dict) -> list:
    """The two rows of one learner (seconds and env steps to 95 %), or two skipped rows saying why."""
    hit = next((p for p in run["points"] if p["success_rate"] >= TARGET_SUCCESS), None)
    details = {**extra, "total_env_steps": run["env_steps"], "total_seconds": run["seconds"],
               "steps_per_second": run["env_steps"] / run["seconds"] if run["seconds"] > 0 else None,
               "curve": [[p["env_steps"], round(p["seconds"], 2), p["success_rate"]] for p in run["points"]],
               **{k: v for k, v in run.items() if k.startswith("cap_")}}
    name = f"{LEARNERS[key]}: to 95 % hover success"
    if hit is None:
        best = max((p["success_rate"] for p in run["points"]), default=float("nan"))
        reason = (f"did not reach 95 % within {run['env_steps']} env steps ({run['seconds']:.0f} s); "
                  f"best {best:.1%}")
        return [dict_row(skipped(f"peers_{key}_seconds_to_95", name + " (s)", "s", reason), details),
                dict_row(skipped(f"peers_{key}_steps_to_95", name + " (env steps)", "env steps", reason), details)]
    return [Result(id=f"peers_{key}_seconds_to_95", name=name + " (s)", value=hit["seconds"], unit="s",
                   details=details),
            Result(id=f"peers_{key}_steps_to_95", name=name + " (env steps)", value=float(hit["env_steps"]),
                   unit="env steps", details=details)]


def dict_row(row: Result, details: dict) -> Result:
    """``row`` with ``details`` added to its own."""
    row.details.update(details)
    return row


def measure(sb3_steps: int = SB3_MAX_STEPS, routes=("dummy", "native")) -> list:
    """All rows: check_env on both ids, the SB3 routes, then quad2d's PPO and ES."""
    import stable_baselines3
    import torch

    versions = {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}
    rows = check_envs()
    for route in routes:
        run = train_sb3(route, sb3_steps)
        rows.extend(rows_of(f"sb3_{route}", run, {**versions, "hyperparameters": SB3_PPO, "n_envs": N_ENVS,
                                                    "evaluation_episodes": EVAL_EPISODES}))
    for algo in ("ppo", "es"):
        run = train_quad2d(algo)
        rows.extend(rows_of(f"quad2d_{algo}", run, {"evaluation_episodes": EVAL_EPISODES}))
        print(f"   quad2d {algo}: {run['env_steps']} steps, {run['seconds']:.0f} s", flush=True)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--merge", action="store_true",
                        help="put the rows into benchmarks/results.json (replacing rows with the same ids)")
    parser.add_argument("--sb3-steps", type=int, default=SB3_MAX_STEPS,
                        help=f"env-step cap of each SB3 route (default {SB3_MAX_STEPS})")
    args = parser.parse_args(argv)
    if args.sb3_steps < 1:
        parser.error("--sb3-steps must be a whole number >= 1")
    rows = measure(args.sb3_steps)
    if args.merge:
        from bench_learn import merge  # the one way to merge rows into results.json

        merge(rows)
    return standalone(rows)


if __name__ == "__main__":
    sys.exit(main())
