"""Tracks: validating a track of many gates (``make_track``'s checks, the overlap sweep above all).

Run from the repository root::

    python benchmarks/bench_tracks.py
    python benchmarks/bench_tracks.py --merge   # also put the rows into benchmarks/results.json

Rows.  :func:`quad2d.race.make_track` on a row of ``MAX_GATES`` (10,000)
gates 1 m apart, the largest track it accepts: the wall-clock time of the
whole validation, best of three, with the number of gate pairs that reached
the pair test (none: no two gates' boxes meet) against the ``G (G - 1) / 2``
of testing every pair.  Target: well under a second (0.5 s).  Then the same
for a row whose neighbouring bars all need the pair test (bars end to end,
every other one higher: ``G - 1`` pair tests), and, for information, the
known slow case: two families of 5,000 long parallel bars each, close along
every direction the sweep looks along, which costs about G^2 / 4 cheap
interval tests.
"""

from __future__ import annotations

import argparse
import math
import sys

from benchlib import Result, Target, best_time, standalone

#: Budget of validating the largest track, s.
MAX_SECONDS = 0.5


def _counted(build):
    """Run ``build()`` once with the pair test counted: the pairs it was handed."""
    from quad2d.race import tracks

    exact, seen = tracks._segment_gaps, [0]

    def counted(p0, p1, q0, q1):
        seen[0] += len(p0)
        return exact(p0, p1, q0, q1)

    tracks._segment_gaps = counted
    try:
        build()
    finally:
        tracks._segment_gaps = exact
    return seen[0]


def _row(id, name, gates, start, arena, target=None, repeats=3):
    from quad2d.race import make_track

    def build():
        return make_track(gates, start, arena=arena)

    n = len(gates)
    seconds = best_time(build, repeats)
    return Result(id=id, name=name, value=seconds, unit="s", target=target,
                  ratio=None if target is None else seconds / target.limit,
                  ratio_of="" if target is None else "value / limit",
                  details={"gates": n, "pair_tests": _counted(build), "all_pairs": n * (n - 1) // 2,
                           "repeats": repeats})


def measure() -> list:
    from quad2d.race.tracks import MAX_GATES

    n = MAX_GATES
    row = [(float(i), 1.5, 0.5, 0.0) for i in range(n)]
    steps = [(1.04 * k, 1.5 + 0.093 * (k % 2), 1.0, 0.5 * math.pi) for k in range(n)]
    half = n // 2
    families = ([(0.15 * i, 900.0, 1700.0, 0.25 * math.pi) for i in range(half)]
                + [(3000.0 + 0.15 * i, 900.0, 1700.0, -0.25 * math.pi) for i in range(half)])
    return [
        _row(f"tracks_validate_row_{n}", f"make_track: a row of {n} gates 1 m apart", row, (-1.0, 1.0),
             (-2.0, n + 1.0, 5.0), Target("value", "<=", MAX_SECONDS)),
        _row(f"tracks_validate_steps_{n}", f"make_track: {n} bars end to end, every neighbouring pair tested",
             steps, (-2.0, 1.0), (-3.0, 1.04 * n + 2.0, 5.0), Target("value", "<=", MAX_SECONDS)),
        _row(f"tracks_validate_families_{n}", f"make_track: two families of {half} long parallel bars (slow case)",
             families, (-700.0, 1.0), (-800.0, 5000.0, 2000.0), repeats=1),
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--merge", action="store_true",
                        help="also put the rows into benchmarks/results.json (replacing rows with the same ids)")
    args = parser.parse_args(argv)
    rows = measure()
    if args.merge:
        from bench_learn import merge

        merge(rows)
    return standalone(rows)


if __name__ == "__main__":
    sys.exit(main())
