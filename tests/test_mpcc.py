"""Model predictive contouring control: the path by arc length, the plan is the model, the limits held,
every gate passed in order, more progress weight no slower, and a failing solver that does not fail the racer."""

from __future__ import annotations

import numpy as np
import pytest

from quad2d import Params, simulate, thrusts_from_inputs
from quad2d.race import builtin_track, follow
from quad2d.race.mpcc import MAX_VEHICLES, ContouringMPC, ContouringPath

TRACK = builtin_track("loop")
P = Params.realistic()
PATH = ContouringPath.through_gates(TRACK)
X0 = np.array([TRACK.start[0], TRACK.start[1], 0.0, 0.0, 0.0, 0.0])


def race(ctrl: ContouringMPC, duration: float = 2.4, step: float = 0.01):
    commands, fallbacks = [], []

    def policy(t, x):
        u = ctrl(t, x)
        commands.append(ctrl.command(t, x))
        fallbacks.append((t, ctrl.fallbacks))
        return u

    t = np.arange(0.0, duration + 0.5 * step, step)
    traj = simulate(X0, policy, t, P, method="rk4")
    ctrl.fallback_times = [tk for (tk, n), (_, before) in zip(fallbacks[1:], fallbacks[:-1]) if n > before]
    return follow(TRACK, traj.t, traj.x, P.l), traj, np.array(commands)


def test_a_straight_path_has_its_length_and_its_points():
    path = ContouringPath([[0.0, 0.0], [3.0, 4.0]], spacing=0.01)
    assert path.length == pytest.approx(5.0, abs=1e-12)
    assert np.allclose(path.point(2.5), [1.5, 2.0], atol=1e-12)
    assert path.project([3.0, 1.0]) == pytest.approx(2.6, abs=0.01)  # (3, 1) . (0.6, 0.8)


def test_the_path_through_the_gates_crosses_each_centre_along_its_normal():
    for name in ("loop", "reversal"):
        track = builtin_track(name)
        path = ContouringPath.through_gates(track, spacing=0.005)
        for gate, s in zip(track.gates, path.gate_s):
            assert np.allclose(path.point(s), gate.center, atol=0.01)
            direction = path.point(s + 0.02) - path.point(s - 0.02)
            assert np.dot(direction / np.linalg.norm(direction), gate.normal) > 0.999
        assert np.allclose(path.point(0.0), track.start)


@pytest.fixture(scope="module")
def lap():
    ctrl = ContouringMPC(P, PATH, horizon=20, progress=5.0)
    log, traj, commands = race(ctrl)
    return ctrl, log, traj, commands


def test_it_passes_every_gate_in_order_without_a_crash(lap):
    ctrl, log, traj, _ = lap
    assert bool(log.finished[0])
    lap_time = float(log.lap_time[0])
    assert np.isnan(log.crash_time[0]) or log.crash_time[0] > lap_time
    # the fastest lap of the model (chapter 15's direct transcription) takes more than 1.6 s on this track
    assert 1.6 < lap_time < 2.4
    # every solve converged until the lap was done (past the last gate the path's run-out ends the horizon)
    assert not [tk for tk in ctrl.fallback_times if tk <= lap_time]


def test_the_rotor_limits_hold(lap):
    _, _, _, commands = lap
    F = np.stack(thrusts_from_inputs(commands), axis=-1)
    assert F.min() >= -1e-6 and F.max() <= P.F_max + 1e-6
    assert F.max() > 0.99 * P.F_max  # the racer uses the rotors' full range


def test_its_plan_is_the_model_flown_by_simulate():
    ctrl = ContouringMPC(P, PATH, horizon=12)
    ctrl.command(0.0, X0)
    plan, predicted = ctrl.plan, ctrl.predicted
    t = np.arange(0, 2 * len(plan) + 1) * 0.01
    table = np.repeat(plan, 2, axis=0)
    traj = simulate(X0, lambda tk, x: table[min(int(round(tk / 0.01)), len(table) - 1)], t, P, method="rk4")
    assert np.abs(traj.x[::2] - predicted).max() < 1e-5
    progress = ctrl.progress_plan
    assert progress[0] == pytest.approx(PATH.project(X0[:2]))
    assert np.all(np.diff(progress) >= -1e-9)  # progress never runs backwards
    assert progress[-1] > progress[0]


def test_more_weight_on_progress_gives_a_lap_no_slower():
    slow = race(ContouringMPC(P, PATH, horizon=20, progress=1.0))[0]
    fast = race(ContouringMPC(P, PATH, horizon=20, progress=20.0))[0]
    assert bool(slow.finished[0]) and bool(fast.finished[0])
    assert fast.lap_time[0] < slow.lap_time[0]


def test_a_solver_that_fails_falls_back_without_raising():
    ctrl = ContouringMPC(P, PATH, horizon=10, ipopt_options={"max_iter": 1})
    u = ctrl(0.0, X0)
    assert np.allclose(u, [P.m * P.g, 0.0])
    assert ctrl.stats["fallbacks"] == ctrl.stats["hover"] == 1 and ctrl.stats["solved"] == 0


@pytest.mark.parametrize("kwargs, match", [
    ({"horizon": 0}, "horizon"),
    ({"progress": 0.0}, "progress"),
    ({"contour": -1.0}, "contour"),
    ({"corridor": 0.0}, "corridor"),
    ({"v_max": float("nan")}, "v_max"),
    ({"ipopt_options": 3}, "ipopt_options"),
])
def test_bad_settings_are_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ContouringMPC(P, PATH, **kwargs)


def test_bad_paths_and_vehicles_are_clear_errors():
    with pytest.raises(ValueError, match="shape"):
        ContouringPath(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="coincide"):
        ContouringPath(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="ContouringPath"):
        ContouringMPC(P, [[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="F_max"):
        ContouringMPC(Params(), PATH)
    ctrl = ContouringMPC(P, PATH, horizon=5)
    with pytest.raises(ValueError, match="at most"):
        ctrl.command(0.0, np.zeros((MAX_VEHICLES + 1, 6)))


def test_a_batch_is_each_vehicle_on_its_own():
    ctrl = ContouringMPC(P, PATH, horizon=8)
    X = np.stack([X0, X0 + np.array([0.3, 0.2, 0.1, 0.0, 0.0, 0.0])])
    both = ctrl.command(0.0, X)
    assert ctrl.theta.shape == (2,) and ctrl.plan.shape == (2, 8, 2)
    singles = []
    for x in X:
        ctrl.reset()
        singles.append(ctrl.command(0.0, x))
    assert np.allclose(both, np.array(singles), atol=1e-9)


def test_a_start_beside_the_run_out_is_taken_for_the_beginning():
    """On the loop the path's run-out past the last gate passes by the start: a start off the nominal one
    (as the env's start noise gives) is projected near the path's beginning, and the lap is raced in order."""
    x0 = X0 + np.array([0.05, -0.09, -0.09, 0.0, 0.0, 0.0])
    ctrl = ContouringMPC(P, PATH, horizon=20)
    assert PATH.project(x0[:2]) > PATH.gate_s[-1]  # the whole path's nearest point lies on the run-out
    traj = simulate(x0, ctrl, np.arange(0.0, 2.2, 0.01), P, method="rk4")
    log = follow(TRACK, traj.t, traj.x, P.l)
    assert bool(log.finished[0])
