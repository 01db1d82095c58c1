"""Run every benchmark, print one table and write benchmarks/results.json.

Run from the repository root (``make bench`` does)::

    python benchmarks/run.py

The benchmarks, in order (each module also runs on its own):

* ``bench_batch.py``    batched RK4 throughput against a plain NumPy RK4;
* ``bench_single.py``   one 1000-sample RK4 run against the source post's Euler loop;
* ``bench_closed_loop.py`` a package controller in the loop against a bare lambda of the same law;
* ``bench_race.py``     the race vector env's throughput and the racing baseline's solve time;
* ``bench_tracks.py``   validating tracks of up to 10,000 gates;
* ``bench_transcription.py`` the time-optimal lap by direct transcription (CasADi, IPOPT);
* ``bench_memory.py``   peak memory of a 1e5-vehicle batch (in subprocesses);
* ``bench_mpc.py``      the MPC controller's time per control step against the 50 Hz budget;
* ``bench_explorer.py`` the explorer's Python-side update against matplotlib's to_jshtml;
* ``bench_envs.py``     the single and vector envs against CartPole, Pendulum and a bare NumPy RK4;
* ``bench_learn.py``    the Hover vector env against raw simulation, and learning to hover;
* ``bench_site.py``     the book's clean and cached build and its heaviest page
  (slow, last; skipped when ``QUAD2D_BENCH_SKIP_BUILD=1``).

The results, with the machine they were measured on and the date, go to
``benchmarks/results.json`` (``--output`` to write elsewhere).  The exit status
is 1 if any target was missed or a benchmark failed, else 0.  Numbers depend on
the machine and its load: compare ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import sys
import time
import traceback
from pathlib import Path

import benchlib
import bench_batch
import bench_closed_loop
import bench_envs
import bench_explorer
import bench_learn
import bench_memory
import bench_mpc
import bench_race
import bench_single
import bench_tracks
import bench_transcription
import bench_site

SUITE = (
    ("batched RK4", bench_batch.measure),
    ("one trajectory", bench_single.measure),
    ("closed loop", bench_closed_loop.measure),
    ("model predictive control", bench_mpc.measure),
    ("racing baseline", bench_race.measure),
    ("tracks", bench_tracks.measure),
    ("transcribed time-optimal lap", bench_transcription.measure),
    ("memory", bench_memory.measure),
    ("explorer", bench_explorer.measure),
    ("environments", bench_envs.measure),
    ("learning", bench_learn.measure),
    ("book build", bench_site.measure),  # slow: last
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=benchlib.RESULTS_PATH,
                        help="where to write the results (default: benchmarks/results.json)")
    args = parser.parse_args(argv)

    started = benchlib.now_iso()
    machine = benchlib.machine_info()
    print(f"{machine['cpu']}, {machine['cores']} cores; Python {machine['python']}, "
          f"NumPy {machine['numpy']}; load average {machine.get('load_average_at_start')}")
    t0 = time.perf_counter()
    results = []
    for label, measure in SUITE:
        print(f"== {label}", flush=True)
        s0 = time.perf_counter()
        try:
            rows = measure()
        except Exception as exc:  # recorded as a failed row; the others still run
            traceback.print_exc()
            rows = [benchlib.failed(f"error_{label.replace(' ', '_')}", label, "",
                                    f"{type(exc).__name__}: {exc}")]
        print(f"   {time.perf_counter() - s0:.0f} s", flush=True)
        results.extend(rows)
    doc = benchlib.results_document(results, machine, started, time.perf_counter() - t0)
    benchlib.write_results(doc, args.output)
    print()
    print(benchlib.format_table(results))
    print(f"\nwritten to {args.output}")
    missed = [r.name for r in results if r.ok is False]
    if missed:
        print("targets missed or benchmarks failed: " + "; ".join(missed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
