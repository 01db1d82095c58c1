"""Peak memory of a large batch: N = 1e5 vehicles, 1000 RK4 steps, record="final".

Run from the repository root::

    python benchmarks/bench_memory.py

Two measurements, each in a fresh Python process so that nothing else is
counted:

* the tracemalloc peak: the most memory NumPy and Python had allocated at once
  during the simulate call, above what was allocated when it started;
* the RSS increase: the process's peak resident set size during the call
  (Linux's ``VmHWM``, reset just before it; this also covers memory tracemalloc
  cannot see, such as the allocator's own) minus its resident size just before
  the call.

Both exclude the (N, 6) initial state, which the caller owns.  Target: 200 MB
(10**6 bytes) each.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from benchlib import Result, Target, standalone

MAX_MB = 200.0
N = 100_000
STEPS = 1000
DT = 15 / 999  # s


def _child(mode: str) -> dict:
    """Run the simulation once in this process and report its memory, MB."""
    import resource
    import time

    import numpy as np

    import quad2d

    params = quad2d.Params()
    rng = np.random.default_rng(0)
    X0 = np.zeros((N, 6))
    X0[:, 2] = rng.uniform(-0.1, 0.1, N)
    t = DT * np.arange(STEPS + 1)
    u = np.array([params.weight + 0.5, 5e-5])
    if mode == "tracemalloc":
        import tracemalloc

        tracemalloc.start()
        base = tracemalloc.get_traced_memory()[0]
        t0 = time.perf_counter()
        traj = quad2d.simulate(X0, u, t, params, method="rk4", record="final")
        elapsed = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return {"peak_mb": (peak - base) / 1e6, "seconds": elapsed, "final_shape": list(traj.x.shape)}
    # Linux: reset this process's high-water mark, so that it starts at the
    # current RSS; then VmHWM after the call is the peak during it.  (ru_maxrss
    # is no use here: it keeps the parent's RSS at the fork that started us.)
    try:
        Path("/proc/self/clear_refs").write_text("5")
        source = "VmHWM after resetting it (/proc/self/clear_refs)"
    except OSError:
        source = "ru_maxrss (may include the parent's RSS at fork)"
    rss0 = _status_kib("VmRSS") * 1024
    t0 = time.perf_counter()
    traj = quad2d.simulate(X0, u, t, params, method="rk4", record="final")
    elapsed = time.perf_counter() - t0
    if source.startswith("VmHWM"):
        peak = _status_kib("VmHWM") * 1024
    else:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # KiB on Linux
    return {"peak_mb": (peak - rss0) / 1e6, "rss_before_mb": rss0 / 1e6, "peak_rss_mb": peak / 1e6,
            "peak_source": source, "seconds": elapsed, "final_shape": list(traj.x.shape)}


def _status_kib(field: str) -> int:
    """A memory figure of this process from /proc/self/status, KiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise OSError(f"no {field} in /proc/self/status")


def _in_subprocess(mode: str) -> dict:
    here = Path(__file__).resolve().parent
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(here.parent), str(here), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", mode],
                         capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def measure() -> list:
    rows = []
    for mode, name in (("tracemalloc", "tracemalloc peak"), ("rss", "peak RSS increase")):
        r = _in_subprocess(mode)
        rows.append(Result(
            id=f"memory_{mode}",
            name=f"memory, N = 1e5, {STEPS} RK4 steps, record='final' ({name})",
            value=r["peak_mb"], unit="MB",
            target=Target("value", "<=", MAX_MB),
            ratio=r["peak_mb"] / MAX_MB, ratio_of="value / limit",
            details={"N": N, "steps": STEPS, **r},
        ))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", choices=["tracemalloc", "rss"], help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(_child(args.child)))
        return 0
    return standalone(measure())


if __name__ == "__main__":
    sys.exit(main())
