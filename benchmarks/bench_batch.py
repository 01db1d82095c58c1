"""Batched RK4 throughput: quad2d.simulate against a plain NumPy RK4 written here.

Run from the repository root::

    python benchmarks/bench_batch.py

N vehicles start from different states near the origin and fly the source
post's second input (u1 = m g + 0.5 N, u2 = 5e-5 N) with fixed RK4 steps of
15/999 s.  ``quad2d.simulate(..., method="rk4", record="final")`` is timed
against :func:`reference_rk4`, the same equations integrated the obvious way
on (N, 6) arrays.  Throughput is in drone-steps per second (N times the
number of steps, divided by the time); each side is run a few times and the
best time is kept.  The target: quad2d reaches at least 0.9 of the reference.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import quad2d
from benchlib import Result, Target, best_time, standalone

MIN_RATIO = 0.9
DT = 15 / 999  # s, the post's step
# Vehicles, steps and timed runs of each side per size: about 1e6 to 1e7
# drone-steps a run, so that the largest batch takes seconds, not minutes; more
# runs of the short ones, so that their best is not spoilt by other programs.
SIZES = ((1_000, 1_000, 12), (10_000, 1_000, 5), (100_000, 100, 5))


def reference_field(X, u, params):
    """f(x, u) for a batch, the obvious way: X (N, 6), u = [u1, u2] (N)."""
    m, g, l, I = params.m, params.g, params.l, params.I  # noqa: E741
    phi = X[:, 2]
    return np.column_stack([
        X[:, 3],
        X[:, 4],
        X[:, 5],
        -u[0] / m * np.sin(phi),
        u[0] / m * np.cos(phi) - g,
        np.full(len(X), u[1] / I * l),
    ])


def reference_rk4(X0, u, t, params):
    """Classical RK4 over the grid t with u held constant; returns the final (N, 6) state."""
    X = X0.copy()
    for i in range(len(t) - 1):
        dt = t[i + 1] - t[i]
        k1 = reference_field(X, u, params)
        k2 = reference_field(X + 0.5 * dt * k1, u, params)
        k3 = reference_field(X + 0.5 * dt * k2, u, params)
        k4 = reference_field(X + dt * k3, u, params)
        X = X + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return X


def initial_states(N: int, seed: int = 0) -> np.ndarray:
    """N states near hover at the origin: small random angles and velocities."""
    rng = np.random.default_rng(seed)
    X0 = np.zeros((N, 6))
    X0[:, 2] = rng.uniform(-0.1, 0.1, N)  # phi, rad
    X0[:, 3:] = rng.uniform(-0.5, 0.5, (N, 3))  # y_dot, z_dot (m/s), phi_dot (rad/s)
    return X0


def measure(repeats=None) -> list:
    """One row per batch size; ``repeats`` overrides the timed runs per side of SIZES."""
    params = quad2d.Params()
    u = np.array([params.weight + 0.5, 5e-5])  # [u1, u2], N
    results = []
    for N, steps, runs in SIZES:
        runs = runs if repeats is None else repeats
        t = DT * np.arange(steps + 1)
        X0 = initial_states(N)
        # Same answer first (else the timing compares different work).
        final = quad2d.simulate(X0, u, t, params, method="rk4", record="final").x[-1]
        ref = reference_rk4(X0, u, t, params)
        err = float(np.max(np.abs(final - ref)))
        if not err <= 1e-9 * max(1.0, float(np.max(np.abs(ref)))):
            raise AssertionError(f"quad2d and the reference RK4 disagree by {err} for N = {N}")
        # Interleave the two, so both see the same load on a shared machine.
        best_q = best_r = float("inf")
        for _ in range(runs):
            best_q = min(best_q, best_time(
                lambda: quad2d.simulate(X0, u, t, params, method="rk4", record="final"), 1))
            best_r = min(best_r, best_time(lambda: reference_rk4(X0, u, t, params), 1))
        rate_q, rate_r = N * steps / best_q, N * steps / best_r
        results.append(Result(
            id=f"rk4_batch_{N}",
            name=f"batched RK4, N = {N:.0e}".replace("e+0", "e"),
            value=rate_q, unit="drone-steps/s",
            target=Target("ratio", ">=", MIN_RATIO),
            ratio=rate_q / rate_r, ratio_of="quad2d / reference",
            details={"N": N, "steps": steps, "repeats": runs, "best_time_s": best_q,
                     "reference_rate": rate_r, "reference_best_time_s": best_r,
                     "max_abs_difference": err},
        ))
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, help="timed runs of each side, best kept (default: per size)")
    args = parser.parse_args(argv)
    return standalone(measure(args.repeats))


if __name__ == "__main__":
    sys.exit(main())
