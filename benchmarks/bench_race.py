"""Racing: the baseline's solve time, the race vector env's throughput, and training a racer.

Run from the repository root::

    python benchmarks/bench_race.py
    python benchmarks/bench_race.py --only training --merge   # just the training rows, into results.json

Throughput.  ``quad2d/Race-v0``'s native vector env at N = 1024, stepped with
random actions around hover, against ``quad2d/Hover-v0``'s at the same N and
actions: the ratio is what the race rules (gate crossings, swept arms against
the posts near each vehicle, the observation of the next two gates) add per
step.  An information row: no target.

Baseline.
:func:`quad2d.race.time_optimal` (SLSQP on a flat path through the gates of
``builtin_track("loop")``, the realistic vehicle, default settings) is solved
once; the row is its wall-clock time, with the CPU time of the process, the
lap time found and whether the lap is valid between the samples.  The target
is a solve within a minute.

Training.  PPO learns ``quad2d/Race-v0`` from scratch with seed 0, the tuned
settings (:func:`quad2d.learn.presets.config` and
:func:`~quad2d.learn.presets.env_kwargs`), on one core.  After every
iteration the deterministic policy flies one lap from each of
``LAP_STARTS`` fixed starts (:class:`quad2d.learn.curves.LapCurve`: the
nominal vehicle, seeds from :data:`~quad2d.learn.curves.CURVE_SEED`); the rows are the training seconds
(those evaluations excluded) and env steps at which a lap is first completed,
and at the end of training, whose row holds the final policy's
:func:`~quad2d.learn.evaluate_race` report on 100 unseen starts, nominal and
perturbed (mass, gust, both).  Target: training within 3 minutes, what the
book's build allows.  A last row compares the nominal median lap time with
the time-optimal lap of the same track: target within 10 %.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from benchlib import Result, Target, skipped, standalone

MAX_SECONDS = 60.0
#: Training budget of the book's racer, s.
MAX_TRAINING_SECONDS = 180.0
#: The learned racer's median lap may be this much longer than the time-optimal one (the racing goal).
MAX_LAP_RATIO = 1.1
#: Fixed starts the policy flies after each training iteration.
LAP_STARTS = 8
#: Iterations between the points of the learning curve kept in the results (and the first lap's).
CURVE_EVERY = 10


def _env_rate(env_id: str, N: int, steps: int) -> float:
    """Env-steps per second of a vector env with random actions around hover (no resets)."""
    import gymnasium as gym
    import quad2d.envs  # noqa: F401

    envs = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", max_steps=10**9)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    p = envs.unwrapped.batch.params
    hover = 2.0 * (0.5 * p.m * p.g) / p.F_max - 1.0
    actions = np.clip(hover + 0.05 * rng.standard_normal((steps, N, 2)), -1, 1)
    t0 = time.perf_counter()
    for a in actions:
        envs.step(a)
    return N * steps / (time.perf_counter() - t0)


def throughput(N: int = 1024, steps: int = 200) -> list:
    race, hover = _env_rate("quad2d/Race-v0", N, steps), _env_rate("quad2d/Hover-v0", N, steps)
    return [Result(
        id=f"race_env_{N}", name=f"Race vector env, N = {N}, actions around hover",
        value=race, unit="env-steps/s",
        ratio=hover / race, ratio_of="race env time / hover env time per step",
        details={"N": N, "steps": steps, "hover_rate": hover},
    )]


def _number(x):
    """A float for JSON, None for NaN."""
    return None if x != x else float(x)


#: Time-optimal laps solved in this run, by track name (the training rows compare with them).
_OPTIMAL: dict = {}


def _optimal_lap_time(track) -> float:
    """The time-optimal lap time of a track (a built-in's name or a Track), s, solved once per run."""
    from quad2d import Params
    from quad2d.race import builtin_track, time_optimal

    key = track if isinstance(track, str) else None
    if key not in _OPTIMAL:
        lap = time_optimal(builtin_track(track) if isinstance(track, str) else track, Params.realistic())
        if key is None:
            return lap.lap_time
        _OPTIMAL[key] = lap
    return _OPTIMAL[key].lap_time


def training() -> list:
    """PPO on Race-v0 with the tuned settings: seconds to the first lap and to the final policy."""
    from dataclasses import asdict

    from quad2d.learn import evaluate_race, presets
    from quad2d.learn.curves import LapCurve
    from quad2d.learn.ppo import train_ppo

    env_id = "quad2d/Race-v0"
    cfg, kw = presets.config(env_id, "ppo"), presets.env_kwargs(env_id)
    laps = LapCurve(episodes=LAP_STARTS, every=1, env_kwargs=kw)
    policy, history = train_ppo(env_id, seed=0, config=cfg, env_kwargs=kw, callback=laps)
    last, first = history[-1], laps.first_lap()  # evaluated every iteration; every CURVE_EVERY-th kept
    curve = [[p["iteration"], int(p["env_steps"]), round(p["seconds"], 2), p["finish_rate"], p["gate_pass_rate"]]
             for p in laps.points if p["iteration"] % CURVE_EVERY == 0 or p is first]
    name = "PPO racer: training until it first completes a lap"
    if first is None:
        rows = [skipped("race_ppo_seconds_to_first_lap", name, "s",
                        f"no lap from the {LAP_STARTS} fixed starts in {len(history)} iterations "
                        f"({last['seconds']:.0f} s)")]
    else:
        rows = [Result(id="race_ppo_seconds_to_first_lap", name=name, value=first["seconds"], unit="s",
                       details={"env_steps": int(first["env_steps"]), "iteration": first["iteration"],
                                "finish_rate": first["finish_rate"], "lap_s": first["lap_time"],
                                "starts": LAP_STARTS})]
    reports = {p: evaluate_race(policy, 100, 0, kw, p) for p in ("none", "mass", "gust", "both")}
    rows.append(Result(
        id="race_ppo_seconds_to_final", name=f"PPO racer: training to the final policy ({len(history)} iterations)",
        value=last["seconds"], unit="s", target=Target("value", "<=", MAX_TRAINING_SECONDS),
        details={"env_steps": int(last["env_steps"]), "iterations": len(history), "config": asdict(cfg),
                 "env_kwargs": kw, "final_mean_return": _number(last["mean_return"]), "evaluation": reports,
                 "curve_columns": ["iteration", "env_steps", "seconds", "finish_rate", "gate_pass_rate"],
                 "curve": curve},
    ))
    nominal = reports["none"]
    if nominal["lap_time_p50"] is not None:
        optimal = _optimal_lap_time(kw.get("track", "loop"))
        rows.append(Result(
            id="race_ppo_lap_time", name="PPO racer: median lap time, 100 unseen starts, against the time-optimal lap",
            value=nominal["lap_time_p50"], unit="s", target=Target("ratio", "<=", MAX_LAP_RATIO),
            ratio=nominal["lap_time_p50"] / optimal, ratio_of="learned median lap / time-optimal lap",
            details={"optimal_lap_s": optimal, "finish_rate": nominal["finish_rate"],
                     "gate_pass_rate": nominal["gate_pass_rate"]},
        ))
    return rows


def measure(track_name: str = "loop") -> list:
    return throughput() + baseline(track_name) + training()


def baseline(track_name: str = "loop") -> list:
    from quad2d import Params
    from quad2d.race import builtin_track, time_optimal

    track = builtin_track(track_name)
    cpu0 = time.process_time()
    lap = time_optimal(track, Params.realistic())
    cpu = time.process_time() - cpu0
    _OPTIMAL[track_name] = lap
    return [Result(
        id=f"race_optimal_{track_name}",
        name=f"time-optimal lap of the {track_name!r} track ({track.n_gates} gates), SLSQP",
        value=lap.solve_time, unit="s",
        target=Target("value", "<=", MAX_SECONDS),
        details={"cpu_s": cpu, "lap_time_s": lap.lap_time, "valid": lap.success,
                 "iterations": lap.iterations, "segment_times_s": lap.path.durations.tolist()},
    )]


#: The parts of the benchmark, each a function of the baseline's track name.
PARTS = {"throughput": lambda track: throughput(), "baseline": baseline, "training": lambda track: training()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--track", default="loop", help="built-in track of the baseline (default: loop)")
    parser.add_argument("--only", choices=sorted(PARTS), action="append",
                        help="run only these parts (repeatable; default: all)")
    parser.add_argument("--merge", action="store_true",
                        help="also put the rows into benchmarks/results.json (replacing rows with the same ids)")
    args = parser.parse_args(argv)
    rows = measure(args.track) if not args.only else [r for part in args.only for r in PARTS[part](args.track)]
    if args.merge:
        from bench_learn import merge

        merge(rows)
    return standalone(rows)


if __name__ == "__main__":
    sys.exit(main())
