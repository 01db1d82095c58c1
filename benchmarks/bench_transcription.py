"""The time-optimal lap by direct transcription (CasADi/IPOPT) against the SLSQP lap of the same track.

Run from the repository root::

    python benchmarks/bench_transcription.py                     # the loop and the reversal track
    python benchmarks/bench_transcription.py --track loop --merge  # one track, its rows into results.json

For each built-in track, :func:`quad2d.race.time_optimal` (SLSQP on a flat
path, the realistic vehicle, default settings) is solved first; then
:func:`quad2d.race.transcription.time_optimal_transcribed` (multiple shooting,
20 intervals a segment, default settings) from three initial guesses: that
SLSQP lap, straight lines through the gates' centres, and the same lines with
the body rolled so that the thrust points to the middle of the track.  Two
rows a track:

* the transcribed lap: its lap time, with the SLSQP lap time and their ratio
  (target: no slower than the SLSQP lap, ratio <= 1, since the flat family is
  inside the transcription's up to its grid), which guess won, the body angle's
  range (inverted flight is allowed) and each run's IPOPT status, iterations,
  solve seconds and lap time;
* the solve: wall-clock seconds of all IPOPT runs (information; the SLSQP
  solve's seconds in the details).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from benchlib import Result, Target, failed, standalone

#: Control intervals per segment of the benchmark's transcription.
NODES_PER_GATE = 20
TRACKS = ("loop", "reversal")


def measure_track(track_name: str) -> list:
    """The SLSQP lap and the transcribed lap of one built-in track: two rows."""
    from quad2d import Params
    from quad2d.race import builtin_track, time_optimal
    from quad2d.race.transcription import time_optimal_transcribed

    track = builtin_track(track_name)
    params = Params.realistic()
    slsqp = time_optimal(track, params)
    cpu0 = time.process_time()
    lap = time_optimal_transcribed(track, params, nodes_per_gate=NODES_PER_GATE,
                                   guesses=(slsqp, "straight", "inward"))
    cpu = time.process_time() - cpu0
    name = f"time-optimal lap of the {track_name!r} track by direct transcription ({NODES_PER_GATE} intervals a gate)"
    if not lap.success:
        return [failed(f"race_transcribed_{track_name}", name, "s", f"no run succeeded: {lap.status}")]
    runs = [{"guess": r.guess, "status": r.status, "iterations": r.iterations, "solve_s": r.solve_seconds,
             "lap_time_s": r.lap_time, "success": r.success, "phi_min_deg": math.degrees(r.phi_min),
             "phi_max_deg": math.degrees(r.phi_max)} for r in lap.runs]
    phi_min, phi_max = lap.phi_range
    return [
        Result(id=f"race_transcribed_{track_name}", name=name, value=lap.lap_time, unit="s",
               target=Target("ratio", "<=", 1.0), ratio=lap.lap_time / slsqp.lap_time,
               ratio_of="transcribed lap / SLSQP lap",
               details={"slsqp_lap_time_s": slsqp.lap_time, "winner": lap.guess, "inverted": lap.inverted,
                        "phi_min_deg": math.degrees(phi_min), "phi_max_deg": math.degrees(phi_max),
                        "segment_times_s": lap.durations.tolist(), "check": lap.check, "runs": runs}),
        Result(id=f"race_transcribed_{track_name}_solve", name=f"{name}: IPOPT, all three guesses",
               value=lap.solve_time, unit="s",
               details={"cpu_s": cpu, "slsqp_solve_s": slsqp.solve_time,
                        "iterations": sum(r.iterations for r in lap.runs)}),
    ]


def measure(tracks=TRACKS) -> list:
    return [row for name in tracks for row in measure_track(name)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--track", choices=TRACKS, action="append", help="built-in track (repeatable; default: both)")
    parser.add_argument("--merge", action="store_true",
                        help="also put the rows into benchmarks/results.json (replacing rows with the same ids)")
    args = parser.parse_args(argv)
    rows = measure(tuple(args.track or TRACKS))
    if args.merge:
        from bench_learn import merge

        merge(rows)
    return standalone(rows)


if __name__ == "__main__":
    sys.exit(main())
