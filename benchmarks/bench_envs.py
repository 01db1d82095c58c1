"""The Gymnasium environments' speed, side by side with Gymnasium's own and with a bare NumPy kernel.

Run from the repository root::

    python benchmarks/bench_envs.py            # prints the table; writes nothing
    python benchmarks/bench_envs.py --quick    # fewer steps (a smoke run)

Single env.  ``gymnasium.make("quad2d/Hover-v0")`` and ``"quad2d/Race-v0"``
with all of Gymnasium's default wrappers, stepped with a fixed action (resets
included, as they come): microseconds per step, against ``CartPole-v1`` and
``Pendulum-v1`` made the same way (the ratio is quad2d / CartPole).  Targets:
50 us (Hover) and 100 us (Race).

Vector env.  The native vector env at N = 4096 (``vector_entry_point``):
random actions (the physics, the task's observation, reward and termination
and the resets), then a hover policy's forward pass (a 7-64-64-2 tanh MLP,
:class:`quad2d.learn.mlp.MLP`) in the loop, then Race-v0.  The ratio divides
the env's rate by that of an inline NumPy RK4 kernel doing the same
integration (two RK4 steps of the planar model per action on (N,) arrays, no
observation, no reward, no checks).  Targets: 2.5 M env-steps/s (Hover,
random actions), 1 M/s (Hover with the policy), 0.5 M/s (Race).

Numbers depend on the machine and its load: compare ratios from one run.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from benchlib import Result, Target, standalone

N = 4096
SINGLE_TARGETS = {"quad2d/Hover-v0": 50.0, "quad2d/Race-v0": 100.0}
VECTOR_TARGETS = {"hover_random": 2.5e6, "hover_policy": 1.0e6, "race_random": 0.5e6}


def _single_us(env_id: str, steps: int, **kw) -> float:
    """Microseconds per ``step`` of ``gymnasium.make(env_id)`` (best of three rounds), resets as they come."""
    import gymnasium as gym
    import quad2d.envs  # noqa: F401

    env = gym.make(env_id, **kw)
    env.reset(seed=0)
    space = env.action_space
    action = np.zeros(space.shape, dtype=space.dtype) if hasattr(space, "shape") and space.shape else 0
    if env_id.startswith("quad2d/"):
        action = np.asarray(env.unwrapped.batch.hover_action, dtype=np.float32)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        best = min(best, time.perf_counter() - t0)
    return best / steps * 1e6


def _vector_rate(env_id: str, n: int, steps: int, policy: bool = False) -> float:
    """Env-steps per second of the native vector env with random actions (or a hover policy's)."""
    return _vector_run(env_id, n, steps, policy)[0]


def _vector_run(env_id: str, n: int, steps: int, policy: bool = False) -> tuple:
    """Env-steps per second with random actions (or a hover policy's), and the policy's share of the time."""
    import gymnasium as gym
    import quad2d.envs  # noqa: F401

    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = envs.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (8, n, 2))
    act = None
    if policy:
        from quad2d.learn.mlp import MLP

        net = MLP((obs.shape[1], 64, 64, 2), squash=True)
        theta = net.init(rng, output=envs.unwrapped.batch.hover_action)
        act = lambda o: net.forward(theta, o)  # noqa: E731
    envs.step(actions[0])
    t0, in_policy = time.perf_counter(), 0.0
    for k in range(steps):
        if act is not None:
            t1 = time.perf_counter()
            a = act(obs)
            in_policy += time.perf_counter() - t1
        else:
            a = actions[k % 8]
        obs, *_ = envs.step(a)
    total = time.perf_counter() - t0
    return n * steps / total, in_policy / total


def _kernel_rate(n: int, steps: int) -> float:
    """Env-steps per second of a bare NumPy RK4 of the planar model: 2 steps of 0.01 s per action."""
    m, g, l, inertia, F_max = 0.486, 9.81, 0.25, 0.00383, 7.15
    rng = np.random.default_rng(0)
    x = [rng.normal(0.0, 0.1, n) for _ in range(6)]
    actions = rng.uniform(-1.0, 1.0, (8, n, 2))

    def f(s, acc, phi_ddot):
        return (s[3], s[4], s[5], -acc * np.sin(s[2]), acc * np.cos(s[2]) - g, phi_ddot)

    def rk4(s, acc, phi_ddot, dt):
        a = f(s, acc, phi_ddot)
        b = f([s[i] + 0.5 * dt * a[i] for i in range(6)], acc, phi_ddot)
        c = f([s[i] + 0.5 * dt * b[i] for i in range(6)], acc, phi_ddot)
        e = f([s[i] + dt * c[i] for i in range(6)], acc, phi_ddot)
        return [s[i] + dt / 6.0 * (a[i] + 2.0 * (b[i] + c[i]) + e[i]) for i in range(6)]

    t0 = time.perf_counter()
    for k in range(steps):
        F = (actions[k % 8] + 1.0) * (0.5 * F_max)
        acc, phi_ddot = (F[:, 0] + F[:, 1]) / m, (l / inertia) * (F[:, 0] - F[:, 1])
        for _ in range(2):
            x = rk4(x, acc, phi_ddot, 0.01)
    return n * steps / (time.perf_counter() - t0)


def measure(quick: bool = False) -> list:
    single_steps, vector_steps = (300, 10) if quick else (3000, 60)
    cartpole = _single_us("CartPole-v1", single_steps)
    pendulum = _single_us("Pendulum-v1", single_steps)
    rows = []
    for env_id, limit in SINGLE_TARGETS.items():
        us = _single_us(env_id, single_steps)
        rows.append(Result(
            id=f"env_single_{env_id.split('/')[1].split('-')[0].lower()}_us",
            name=f"{env_id} through gymnasium.make (default wrappers), one step",
            value=us, unit="us", target=Target("value", "<=", limit),
            ratio=us / cartpole, ratio_of="quad2d step / CartPole-v1 step",
            details={"steps": single_steps, "cartpole_us": cartpole, "pendulum_us": pendulum,
                     "ratio_to_pendulum": us / pendulum},
        ))
    kernel = _kernel_rate(N, vector_steps)
    cases = (("hover_random", "quad2d/Hover-v0", False, "random actions"),
             ("hover_policy", "quad2d/Hover-v0", True, "a hover policy's forward pass (7-64-64-2 MLP)"),
             ("race_random", "quad2d/Race-v0", False, "random actions"))
    for key, env_id, policy, what in cases:
        rate, policy_share = _vector_run(env_id, N, vector_steps, policy)
        rows.append(Result(
            id=f"env_vector_{key}_{N}", name=f"{env_id} native vector env, N = {N}, {what}",
            value=rate, unit="env-steps/s", target=Target("value", ">=", VECTOR_TARGETS[key]),
            ratio=rate / kernel, ratio_of="env rate / bare NumPy RK4 kernel rate (same N, 2 RK4 steps per action)",
            details={"N": N, "steps": vector_steps, "kernel_rate": kernel, "policy_share_of_time": policy_share},
        ))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps: a smoke run")
    args = parser.parse_args(argv)
    return standalone(measure(args.quick))


if __name__ == "__main__":
    sys.exit(main())
