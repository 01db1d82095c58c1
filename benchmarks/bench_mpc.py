"""Linear MPC in the loop: the time of one control step against the 20 ms budget of 50 Hz.

Run from the repository root::

    python benchmarks/bench_mpc.py
    python benchmarks/bench_mpc.py --repeats 1 --horizons 10 20   # quicker

:class:`quad2d.control.MPC` (rotors of at most m g each, ``|phi| <= 0.6`` rad,
``z >= 0.5`` m, sample period 0.02 s) flies 6 s with RK4 from a start where
LQR's command saturates (2 m to the side, 1 m low, tilted 0.4 rad), on a grid
of 0.02 s, so every call of the controller is a QP solve.  Each call is timed
with ``time.perf_counter``; the run is repeated and each step keeps its
shortest time over the repeats (as :func:`benchlib.best_time` does for a whole
run), which takes out the load of other processes, not the cost of a hard
step.  For horizons of 10, 20 and 40 samples two rows: the median step, and
the slowest step after the first (those are warm started from the previous
solution); the first, cold, solve is in the details, with OSQP's iteration
counts and the number of fallbacks.  Target: 20 ms, a 50 Hz loop.

Nonlinear MPC (:class:`quad2d.control.TrackingMPC`, CasADi and IPOPT, two RK4
steps per sample in the transcription) is timed the same way following the
figure eight (amplitude 1 m, period 6 s) from a start 1 m off it, with rotors
of at most 0.7 m g each, so that the plan rides the limits: for horizons of
10 and 20 samples, the median step and the slowest warm-started one.

The contouring racer (:class:`quad2d.race.ContouringMPC`, horizon 20, on the
built-in "loop" track with the environments' vehicle) is timed over its lap
(the samples until it passes the last gate): the median and the slowest
warm-started step, with the lap time in the details.
"""

from __future__ import annotations

import argparse
import gc
import sys
import time

import numpy as np

import quad2d
from benchlib import Result, Target, standalone
from quad2d.control import MPC, TrackingMPC, figure_eight

BUDGET_MS = 20.0  # one sample of a 50 Hz loop
HORIZONS = (10, 20, 40)
NONLINEAR_HORIZONS = (10, 20)
START = np.array([-2.0, 1.0, -0.4, 0.0, 0.0, 0.0])
TARGET = (0.0, 2.0)


def closed_loop_times(make, start, t: np.ndarray, params, repeats: int) -> tuple:
    """Fly a fresh controller ``make()`` over the grid ``t`` (RK4), ``repeats`` times, timing each of its calls.

    ``start`` is the initial state (6,), or a function of the controller that gives it. Returns the per-step
    times (s, each step's shortest over the repeats), the solver iterations of each step (from the controller's
    ``stats["iterations"]``), and the last run's controller and trajectory.
    """
    best = np.full(len(t), np.inf)
    for _ in range(repeats):
        ctrl = make()
        x0 = start(ctrl) if callable(start) else start
        times, iterations = [], []

        def policy(t, x):
            before = ctrl.stats["iterations"]
            t0 = time.perf_counter()
            u = ctrl(t, x)
            times.append(time.perf_counter() - t0)
            iterations.append(ctrl.stats["iterations"] - before)
            return u

        gc.collect()
        traj = quad2d.simulate(x0, policy, t, params, method="rk4")
        best = np.minimum(best, times)
    return best, np.array(iterations), ctrl, traj


def step_times(horizon: int, repeats: int) -> tuple:
    """Per-step times (s, the shortest over the repeats), OSQP iterations per step, and the last run's stats."""
    params = quad2d.Params(F_max=quad2d.Params().weight)
    best, iterations, ctrl, _ = closed_loop_times(
        lambda: MPC(params, target=TARGET, horizon=horizon, dt=0.02, phi_max=0.6, z_min=0.5),
        START, np.linspace(0.0, 6.0, 301), params, repeats)
    return best, iterations, ctrl.stats


def tracking_step_times(horizon: int, repeats: int) -> tuple:
    """:func:`step_times` for the nonlinear tracking MPC: per-step times (s), IPOPT iterations, stats."""
    params = quad2d.Params(F_max=0.7 * quad2d.Params().weight)
    path = figure_eight(amplitude=1.0, period=6.0)
    best, iterations, ctrl, _ = closed_loop_times(
        lambda: TrackingMPC(params, reference=path, horizon=horizon, dt=0.02),
        lambda ctrl: ctrl.reference_state(0.0) + np.array([1.0, -0.5, 0.0, 0.0, 0.0, 0.0]),
        np.linspace(0.0, 6.0, 301), params, repeats)
    return best, iterations, ctrl.stats


def contouring_step_times(repeats: int, horizon: int = 20) -> tuple:
    """Per-step times (s, the shortest over the repeats) of the contouring racer over its lap, and its lap."""
    from quad2d.race import ContouringMPC, ContouringPath, builtin_track, follow

    track = builtin_track("loop")
    params = quad2d.Params.realistic()
    path = ContouringPath.through_gates(track)
    t = np.arange(0.0, 2.6, 0.02)
    x0 = np.array([track.start[0], track.start[1], 0.0, 0.0, 0.0, 0.0])
    best, _, ctrl, traj = closed_loop_times(lambda: ContouringMPC(params, path, horizon=horizon), x0, t, params,
                                            repeats)
    lap = float(follow(track, traj.t, traj.x, params.l).lap_time[0])
    in_lap = int(np.searchsorted(t, lap)) if np.isfinite(lap) else len(t)
    return best[:in_lap], lap, ctrl.stats


def budget_rows(key: str, label: str, ms: np.ndarray, details: dict) -> list:
    """The two rows of one controller against the 20 ms budget: the median step and the slowest warm-started one."""
    median, warm_max = float(np.median(ms)), float(ms[1:].max())
    return [Result(f"{key}_median_N{details['horizon']}", f"{label} (median), horizon {details['horizon']}", median,
                   "ms", Target("value", "<=", BUDGET_MS), ratio=median / BUDGET_MS,
                   ratio_of="value / 20 ms budget", details=details),
            Result(f"{key}_max_N{details['horizon']}", f"{label} (slowest warm-started), horizon {details['horizon']}",
                   warm_max, "ms", Target("value", "<=", BUDGET_MS), ratio=warm_max / BUDGET_MS,
                   ratio_of="value / 20 ms budget", details=details)]


def measure(repeats: int = 3, horizons=HORIZONS, nonlinear_horizons=NONLINEAR_HORIZONS,
            contouring: bool = True) -> list:
    rows = []
    for N in horizons:
        best, iterations, stats = step_times(N, repeats)
        ms = 1e3 * best
        details = {"horizon": N, "dt_s": 0.02, "steps": len(ms), "repeats": repeats,
                   "first_step_ms": float(ms[0]), "max_ms_all_steps": float(ms.max()),
                   "p95_ms": float(np.percentile(ms, 95)),
                   "iterations_median": float(np.median(iterations)), "iterations_max": int(iterations.max()),
                   "iterations_first": int(iterations[0]), "fallbacks": int(stats["fallbacks"]),
                   "qp_variables": 8 * N + 6}
        rows += budget_rows("mpc_step", "MPC step", ms, details)
    for N in nonlinear_horizons:
        best, iterations, stats = tracking_step_times(N, repeats)
        ms = 1e3 * best
        details = {"horizon": N, "dt_s": 0.02, "substeps": 2, "steps": len(ms), "repeats": repeats,
                   "first_step_ms": float(ms[0]), "p95_ms": float(np.percentile(ms, 95)),
                   "iterations_median": float(np.median(iterations)), "iterations_max": int(iterations.max()),
                   "iterations_first": int(iterations[0]), "fallbacks": int(stats["fallbacks"]),
                   "nlp_variables": 8 * N + 6, "solver": "IPOPT (CasADi)"}
        rows += budget_rows("nmpc_step", "Nonlinear MPC step", ms, details)
    if contouring:
        best, lap, stats = contouring_step_times(repeats)
        ms = 1e3 * best
        details = {"horizon": 20, "dt_s": 0.02, "track": "loop", "lap_time_s": lap, "steps": len(ms),
                   "first_step_ms": float(ms[0]), "p95_ms": float(np.percentile(ms, 95)),
                   "fallbacks_whole_run": int(stats["fallbacks"]), "solver": "IPOPT (CasADi)"}
        rows += budget_rows("mpcc_step", "Contouring MPC step", ms, details)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="closed-loop runs per horizon (each step's best kept)")
    parser.add_argument("--horizons", type=int, nargs="+", default=list(HORIZONS), help="horizons to time")
    parser.add_argument("--nonlinear-horizons", type=int, nargs="*", default=list(NONLINEAR_HORIZONS),
                        help="horizons of the nonlinear tracking MPC to time (none: skip it)")
    parser.add_argument("--no-contouring", action="store_true", help="skip the contouring racer")
    args = parser.parse_args(argv)
    rows = measure(args.repeats, args.horizons, args.nonlinear_horizons, not args.no_contouring)
    for r in rows[::2]:
        d = r.details
        if "track" in d:
            print(f"contouring MPC on the loop: lap {d['lap_time_s']:.3f} s, first (cold) step {d['first_step_ms']:.2f} ms, "
                  f"p95 {d['p95_ms']:.2f} ms")
            continue
        kind = "nonlinear MPC" if "solver" in d else "MPC"
        print(f"{kind}, N = {d['horizon']}: first (cold) step {d['first_step_ms']:.2f} ms, p95 {d['p95_ms']:.2f} ms; "
              f"solver iterations median {d['iterations_median']:g}, max {d['iterations_max']}, "
              f"first {d['iterations_first']}; fallbacks {d['fallbacks']}")
    return standalone(rows)


if __name__ == "__main__":
    sys.exit(main())
