"""The time-optimal lap by direct transcription (quad2d.race.transcription): closed forms, the replay, the rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("casadi")

import quad2d  # noqa: E402
from quad2d import Params  # noqa: E402
from quad2d.race import follow, make_track, time_optimal  # noqa: E402
from quad2d.race.transcription import time_optimal_transcribed  # noqa: E402

P = Params.realistic()
#: Largest upward acceleration of the vehicle, level at full thrust, m/s^2.
CLIMB = 2.0 * P.F_max / P.m - P.g


def _column(heights, start_z=0.5):
    """Horizontal gates straight above the start, flown upwards."""
    return make_track([(0.0, z, 1.0, math.pi / 2) for z in heights], start=(0.0, start_z))


def _zigzag():
    """Two vertical gates, the second higher and further right: a small track that needs a turn."""
    return make_track([(0.0, 1.5, 1.0, 0.0), (2.0, 2.5, 1.0, 0.0)], start=(-1.5, 1.0))


def test_a_vertical_climb_takes_the_closed_form_time():
    # z'' = (u1 / m) cos(phi) - g <= CLIMB, so no lap reaches height H sooner than sqrt(2 H / CLIMB);
    # full thrust, level, reaches it then, and RK4 is exact for a constant acceleration.
    lap = time_optimal_transcribed(_column([1.5, 3.0]), nodes_per_gate=4, guesses=["straight", "inward"])
    bound = math.sqrt(2.0 * 2.5 / CLIMB)
    assert lap.success and all(run.converged for run in lap.runs)
    assert lap.lap_time >= bound - 1e-7
    assert lap.lap_time == pytest.approx(bound, abs=1e-5)
    assert lap.gate_times[0] == pytest.approx(math.sqrt(2.0 * 1.0 / CLIMB), abs=1e-5)
    assert np.min(lap.F) > 0.999 * P.F_max  # bang: both rotors at full thrust throughout
    assert np.max(np.abs(lap.x[:, 2])) < 1e-6 and np.max(np.abs(lap.x[:, 0])) < 1e-6


def test_the_replay_through_simulate_passes_every_gate_in_the_lap_time():
    lap = time_optimal_transcribed(_zigzag(), nodes_per_gate=10, guesses=["straight"])
    assert lap.success, lap.runs
    x0, t, u = lap.replay_grid()
    F1, F2 = quad2d.thrusts_from_inputs(u)
    assert np.all(F1 >= 0.0) and np.all(F2 >= 0.0) and np.all(F1 <= P.F_max) and np.all(F2 <= P.F_max)
    run = quad2d.simulate(x0, u, t, P, method="rk4")
    nodes = run.x[: lap.x.shape[0] * lap.substeps: lap.substeps]
    assert np.max(np.abs(nodes - lap.x)) < 1e-6  # the same RK4 steps: the replay flies the nodes
    log = follow(lap.track, run.t, run.x, P.l)
    assert log.finished[0] and not np.isfinite(log.crash_time[0])
    assert log.lap_time[0] == pytest.approx(lap.lap_time, abs=1e-6)
    np.testing.assert_allclose(log.gate_times[0], lap.gate_times, atol=1e-6)


def test_the_rules_hold_between_the_nodes_on_a_finer_grid():
    lap = time_optimal_transcribed(_zigzag(), nodes_per_gate=10, guesses=["straight"], refine=16)
    check = lap.check
    assert check["passed"] == 2 and not check["crashed"]
    assert check["post_gap"] > 0.0 and check["ground_gap"] > 0.0 and check["arena_gap"] > 0.0
    # A second grid, 64 RK4 steps per interval, through simulate: the race rules see no contact either.
    x0, t, u = lap.replay_grid()
    fine_t = np.append((t[:-1, None] + np.diff(t)[:, None] * np.arange(8) / 8).ravel(), t[-1])
    fine_u = np.vstack([np.repeat(u[:-1], 8, axis=0), u[-1:]])
    run = quad2d.simulate(x0, fine_u, fine_t, P, method="rk4")
    log = follow(lap.track, run.t, run.x, P.l)
    assert log.finished[0] and log.lap_time[0] == pytest.approx(lap.lap_time, abs=1e-3)


def test_the_optimum_is_no_slower_than_the_slsqp_lap():
    # The flat family of time_optimal is inside the transcription's (up to piecewise-constant thrusts on
    # a grid of 10 intervals a segment, and a sweep margin at the posts): 1 % covers that discretisation.
    track = _zigzag()
    slsqp = time_optimal(track, P, samples=20)
    assert slsqp.success
    lap = time_optimal_transcribed(track, nodes_per_gate=10, guesses=[slsqp, "straight"])
    assert lap.success
    assert lap.lap_time <= 1.01 * slsqp.lap_time
    assert [run.guess for run in lap.runs] == ["lap", "straight"]
    assert lap.lap_time == min(run.lap_time for run in lap.runs if run.success)


def test_an_infeasible_track_is_reported_not_raised():
    # Gate 0 must be crossed downwards at 8 m/s or more, 0.3 m above the ground: no vehicle stops in time.
    track = make_track([(0.0, 0.4, 1.0, -math.pi / 2), (2.0, 1.0, 1.0, 0.0)], start=(0.0, 2.0))
    lap = time_optimal_transcribed(track, nodes_per_gate=4, guesses=["straight"], min_speed=8.0, max_iter=60)
    assert not lap.success and not lap.runs[0].converged
    assert lap.status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert lap.runs[0].violation > 1e-3


@pytest.mark.parametrize("kwargs, message", [
    ({"nodes_per_gate": 1}, "nodes_per_gate"),
    ({"nodes_per_gate": 2.5}, "nodes_per_gate"),
    ({"guesses": ["sideways"]}, "unknown guess"),
    ({"guesses": []}, "at least one"),
    ({"params": Params()}, "F_max"),
    ({"params": Params(m=0.486, l=0.25, I=0.00383, F_max=7.15, lag=0.02)}, "lag"),
    ({"clearance": -0.1}, "clearance"),
    ({"clearance": 0.46}, "too narrow"),
    ({"smoothing": float("nan")}, "smoothing"),
    ({"samples": 0}, "samples"),
])
def test_bad_input_is_refused_clearly(kwargs, message):
    with pytest.raises(ValueError, match=message):
        time_optimal_transcribed(_column([1.5, 3.0]), **kwargs)


def test_a_track_is_required():
    with pytest.raises(ValueError, match="Track"):
        time_optimal_transcribed([(0.0, 1.5, 1.0, 0.0)])
