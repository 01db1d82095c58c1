"""Time one Explorer update (1000 samples) against a matplotlib to_jshtml animation.

Run from the repository root::

    python benchmarks/bench_explorer.py

It prints a table and exits with status 1 if the Python side of one explorer
update (re-simulation, payload, trait update and the JSON encoding a kernel
would do before sending) takes more than the 50 ms target.  For comparison it
times ``matplotlib.animation.FuncAnimation(...).to_jshtml()`` of the same
trajectory (the RK4 explorer's last run), the usual way to put an animation in
a static page, and the size of what each sends to the page.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

import quad2d
from benchlib import Result, Target, standalone
from quad2d.widgets import Explorer, animate

TARGET_S = 0.050  # s, Python side of one explorer update
N_STEPS = 1000  # samples of the explorer's time grid


def _encode_like_a_kernel(widget):
    """Make ``widget`` JSON-encode every message it sends, as ipykernel's session does."""
    sizes = []

    def send(msg, buffers=None):
        sizes.append(len(json.dumps(msg, ensure_ascii=False, allow_nan=False).encode("utf-8")))

    widget._send = send
    return sizes


def time_explorer(method: str, repeats: int) -> tuple[float, int, quad2d.Trajectory]:
    """Median time of Explorer.update(), the size of its last message (bytes) and its last run."""
    params = quad2d.Params()
    ex = Explorer(params=params, method=method, n=N_STEPS, u1=params.weight + 0.5, u2=5e-5,
                  stop_below_ground=False)
    sizes = _encode_like_a_kernel(ex.animation)
    ex.u1_slider.unobserve(ex._on_change, names="value")  # update() is called below, once
    times = []
    for k in range(repeats + 3):  # 3 warm-up runs
        # a different input each time, so that every update really changes the data
        ex.u1_slider.value = params.weight + 0.5 + 1e-3 * (k % 7)
        t0 = time.perf_counter()
        ex.update()
        times.append(time.perf_counter() - t0)
    return statistics.median(times[3:]), sizes[-1], ex.trajectory


def time_to_jshtml(traj, frames: int = 100) -> tuple[float, int]:
    """Time and size of a matplotlib FuncAnimation(...).to_jshtml() of ``traj``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    l = traj.params.l  # noqa: E741
    idx = np.linspace(0, len(traj) - 1, frames).round().astype(int)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.set_aspect("equal")
    ax.set_xlim(traj.y.min() - 2 * l, traj.y.max() + 2 * l)
    ax.set_ylim(min(traj.z.min(), 0.0) - 2 * l, traj.z.max() + 2 * l)
    ax.axhline(0.0, color="0.4")
    ax.set_xlabel("y (m)")
    ax.set_ylabel("z (m)")
    (path,) = ax.plot([], [], lw=1)
    (arms,) = ax.plot([], [], "k-", lw=3)
    label = ax.set_title("")

    def draw(j):
        i = idx[j]
        y, z, phi = traj.y[i], traj.z[i], traj.phi[i]
        path.set_data(traj.y[: i + 1], traj.z[: i + 1])
        arms.set_data([y - l * np.cos(phi), y + l * np.cos(phi)], [z - l * np.sin(phi), z + l * np.sin(phi)])
        label.set_text(f"t = {traj.t[i]:.2f} s")
        return path, arms, label

    t0 = time.perf_counter()
    html = FuncAnimation(fig, draw, frames=frames, interval=40).to_jshtml()
    elapsed = time.perf_counter() - t0
    plt.close(fig)
    return elapsed, len(html.encode("utf-8"))


def measure(repeats: int = 20, frames: int = 100) -> list:
    params = quad2d.Params()
    t = np.linspace(0, 15, N_STEPS)
    climb = quad2d.simulate(np.zeros(6), [params.weight + 0.01, 0.0], t)
    state_bytes = len(json.dumps(animate(climb).get_state()).encode("utf-8"))
    data_bytes = len(json.dumps(animate(climb).trajectory).encode("utf-8"))

    rows = []
    update = {}
    for method in quad2d.METHODS:
        median, msg_bytes, traj = time_explorer(method, repeats)
        update[method] = (median, traj)
        rows.append(Result(
            id=f"explorer_update_{method}",
            name=f"Explorer.update(), {method}, {N_STEPS} samples",
            value=1e3 * median, unit="ms",
            target=Target("value", "<=", 1e3 * TARGET_S),
            ratio=median / TARGET_S, ratio_of="value / limit",
            details={"statistic": f"median of {repeats}", "message_kB": msg_bytes / 1e3},
        ))
    rows.append(Result(
        id="widget_state_size",
        name=f"widget state of one {N_STEPS}-sample run",
        value=state_bytes / 1e3, unit="KB",
        details={"trajectory_kB": data_bytes / 1e3},
    ))
    rk4_median, rk4_traj = update["rk4"]
    jt, jsize = time_to_jshtml(rk4_traj, frames)
    rows.append(Result(
        id="to_jshtml",
        name=f"matplotlib FuncAnimation.to_jshtml(), {frames} frames of the same run",
        value=jt, unit="s",
        ratio=jt / rk4_median, ratio_of="to_jshtml / Explorer.update() (rk4)",
        details={"frames": frames, "html_kB": jsize / 1e3},
    ))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20, help="timed runs per method")
    parser.add_argument("--frames", type=int, default=100, help="frames of the matplotlib animation")
    args = parser.parse_args(argv)
    return standalone(measure(args.repeats, args.frames))


if __name__ == "__main__":
    sys.exit(main())
