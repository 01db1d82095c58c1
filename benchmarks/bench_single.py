"""One trajectory: 1000 RK4 steps of quad2d.simulate against the source post's Euler loop.

Run from the repository root::

    python benchmarks/bench_single.py

The baseline, :func:`post_style_euler`, is the source post's way of
simulating, re-implemented here: a dynamics function that builds a new NumPy
array of six derivatives at every call, and a Python loop
``x[i + 1] = x[i] + f(x[i], u[i]) * dt`` over a preallocated (n, 6) array.
quad2d does four evaluations of the dynamics per step (RK4) where the loop
does one; the target is that a full quad2d RK4 run costs at most 1.5 times
the post's Euler loop.  Both fly the post's first scenario (u1 = m g + 0.01 N,
u2 = 0) on ``np.linspace(0, 15, 1000)`` and keep every sample.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import quad2d
from benchlib import Result, Target, best_time, standalone

MAX_RATIO = 1.5
N_SAMPLES = 1000


def post_style_euler(params, n_samples: int = N_SAMPLES) -> np.ndarray:
    """The post's loop, in its style, on the post's first scenario; returns x, (n, 6)."""
    m, g, l, I = params.m, params.g, params.l, params.I  # noqa: E741

    def f(x, u):
        _y, _z, phi, y_dot, z_dot, phi_dot = x
        return np.array([y_dot, z_dot, phi_dot,
                         -u[0] / m * np.sin(phi), u[0] / m * np.cos(phi) - g, u[1] / I * l])

    t = np.linspace(0.0, 15.0, n_samples)
    dt = t[1] - t[0]
    x = np.zeros((n_samples, 6))
    u = np.zeros((n_samples, 2))
    u[:, 0] = m * g + 0.01
    for i in range(n_samples - 1):
        x[i + 1] = x[i] + f(x[i], u[i]) * dt
    return x


def measure(repeats: int = 100) -> list:
    params = quad2d.Params()
    t = np.linspace(0.0, 15.0, N_SAMPLES)
    u = [params.weight + 0.01, 0.0]

    def run_quad2d():
        return quad2d.simulate(np.zeros(6), u, t, params, method="rk4")

    # Both compute the same climb (to Euler's accuracy): a sanity check, not a test.
    dz = abs(float(run_quad2d().z[-1] - post_style_euler(params)[-1, 1]))
    best_q = best_p = float("inf")
    for _ in range(repeats):
        best_q = min(best_q, best_time(run_quad2d, 1))
        best_p = min(best_p, best_time(lambda: post_style_euler(params), 1))
    return [Result(
        id="single_rk4_1000",
        name=f"one trajectory, {N_SAMPLES - 1} RK4 steps",
        value=1e3 * best_q, unit="ms",
        target=Target("ratio", "<=", MAX_RATIO),
        ratio=best_q / best_p, ratio_of="quad2d RK4 / post's Euler loop",
        details={"steps": N_SAMPLES - 1, "repeats": repeats, "post_loop_ms": 1e3 * best_p,
                 "final_height_difference_m": dz},
    )]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=100, help="timed runs of each side (best kept)")
    args = parser.parse_args(argv)
    return standalone(measure(args.repeats))


if __name__ == "__main__":
    sys.exit(main())
