"""Nonlinear tracking MPC: linear MPC's problem near hover, its own model's predictions, the rotor limits
held, the path followed, and a solver that fails without the controller failing."""

from __future__ import annotations

import numpy as np
import pytest

from quad2d import Params, simulate, thrusts_from_inputs
from quad2d.control import MPC, TrackingMPC, figure_eight
from quad2d.control.nmpc import MAX_SUBSTEPS, rk4_step_function

P = Params(F_max=Params().weight)  # each rotor at most m g: thrust-to-weight 2
TARGET = (0.3, 2.0)
PATH = figure_eight(amplitude=1.0, period=6.0)


def hold(t):
    """A reference that stands still at TARGET."""
    zero = np.zeros(2)
    return np.array(TARGET), zero, zero, zero, zero


def test_near_hover_it_solves_linear_mpcs_problem_up_to_second_order():
    """Standing still at a point, the NLP is linear MPC's QP plus the model's nonlinear terms: the two first
    inputs differ, relative to the correction, by an amount proportional to the distance from hover."""
    nmpc = TrackingMPC(P, reference=hold, horizon=20, dt=0.02, substeps=4)
    mpc = MPC(P, target=TARGET, horizon=20, dt=0.02)
    u_hover = np.array([P.weight, 0.0])
    gaps = []
    for s in (1e-2, 1e-3, 1e-4):
        nmpc.reset()
        mpc.reset()
        x = np.array([TARGET[0] + s, TARGET[1] - s, 2.0 * s, 0.0, 0.0, 0.0])
        du_n, du_l = nmpc.command(0.0, x) - u_hover, mpc.command(0.0, x) - u_hover
        gaps.append(np.abs(du_n - du_l).max() / np.abs(du_l).max())
    assert gaps[-1] < 2e-4
    for big, small in zip(gaps, gaps[1:]):
        assert 8.0 < big / small < 12.0  # first order in the deviation: the gap is the second-order term


def test_its_prediction_is_the_model_flown_by_simulate():
    """The plan's predicted states are the model under the plan's inputs, as simulate integrates it (RK4)."""
    nmpc = TrackingMPC(P, reference=PATH, horizon=12, dt=0.02, substeps=2)
    x0 = nmpc.reference_state(0.0) + np.array([0.2, -0.1, 0.05, 0.0, 0.0, 0.0])
    nmpc.command(0.0, x0)
    plan, predicted = nmpc.plan, nmpc.predicted
    t = np.arange(0, 2 * len(plan) + 1) * 0.01  # two RK4 steps per sample
    table = np.repeat(plan, 2, axis=0)
    traj = simulate(x0, lambda tk, x: table[min(int(round(tk / 0.01)), len(table) - 1)], t, P, method="rk4")
    assert np.abs(traj.x[::2] - predicted).max() < 1e-6  # IPOPT's constraint tolerance


def test_it_follows_the_path_within_the_rotor_limits():
    """Rotors of 0.7 m g each (thrust-to-weight 1.4) and a start 1 m off the path: the plan rides the limits."""
    P = Params(F_max=0.7 * Params().weight)
    nmpc = TrackingMPC(P, reference=PATH, horizon=15, dt=0.02)
    x0 = nmpc.reference_state(0.0) + np.array([1.0, -0.5, 0.0, 0.0, 0.0, 0.0])
    commands = []

    def policy(t, x):
        u = nmpc.command(t, x)
        commands.append(u)
        return u

    t = np.linspace(0.0, 6.0, 301)
    traj = simulate(x0, policy, t, P, method="rk4")
    F = np.stack(thrusts_from_inputs(np.array(commands)), axis=-1)
    assert F.min() >= -1e-6 and F.max() <= P.F_max + 1e-6
    assert np.isclose(F.max(), P.F_max, atol=1e-3) or np.isclose(F.min(), 0.0, atol=1e-3)  # a limit was reached
    error = np.hypot(*(traj.x[:, :2] - PATH(t)[0]).T)
    assert error[0] > 1.0 and error[t >= 3.0].max() < 5e-3
    assert nmpc.fallbacks == 0 and nmpc.stats["solved"] == nmpc.stats["solves"] == 301


def test_a_solver_that_fails_falls_back_without_raising():
    """IPOPT allowed one iteration: no solve converges, the first sample takes the feed-forward input, and the
    controller keeps flying finite, limited commands, counting every fallback."""
    nmpc = TrackingMPC(P, reference=PATH, horizon=10, ipopt_options={"max_iter": 1})
    x0 = nmpc.reference_state(0.0) + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    u = nmpc(0.0, x0)
    assert np.all(np.isfinite(u))
    assert nmpc.stats["fallbacks"] == nmpc.stats["feedforward"] == 1 and nmpc.stats["solved"] == 0
    traj = simulate(x0, nmpc, np.linspace(0.0, 0.4, 21), P, method="rk4")
    assert np.all(np.isfinite(traj.x))
    # simulate's call at t = 0 holds the first sample's input; the 20 samples after it each fell back
    assert nmpc.fallbacks == nmpc.stats["solves"] == nmpc.stats["feedforward"] == 1 + 20


def test_a_batch_is_each_vehicle_on_its_own():
    nmpc = TrackingMPC(P, reference=PATH, horizon=8)
    X = nmpc.reference_state(0.0) + np.array([[0.1, 0, 0, 0, 0, 0], [-0.2, 0.1, 0, 0, 0, 0]])
    both = nmpc.command(0.0, X)
    singles = []
    for x in X:
        nmpc.reset()
        singles.append(nmpc.command(0.0, x))
    assert np.allclose(both, np.array(singles), atol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"reference": None}, "reference must be a callable"),
    ({"horizon": 0}, "horizon"),
    ({"substeps": 0}, "substeps"),
    ({"dt": 0.0}, "dt"),
    ({"Q": -np.eye(6)}, "Q"),
    ({"R": np.zeros(2)}, "R"),
    ({"ipopt_options": ["max_iter", 3]}, "ipopt_options"),
])
def test_bad_input_is_a_clear_error(kwargs, match):
    arguments = {"reference": PATH, **kwargs}
    with pytest.raises(ValueError, match=match):
        TrackingMPC(P, **arguments)


def test_more_vehicles_than_it_serves_is_a_clear_error():
    nmpc = TrackingMPC(P, reference=PATH, horizon=4)
    with pytest.raises(ValueError, match="at most"):
        nmpc.command(0.0, np.tile(nmpc.reference_state(0.0), (TrackingMPC.MAX_VEHICLES + 1, 1)))


def test_a_sampled_reference_interpolates_states_and_holds_inputs():
    from quad2d.control import SampledReference

    t = np.array([0.0, 1.0, 3.0])
    x = np.outer([0.0, 1.0, 5.0], np.ones(6))
    ref = SampledReference(t, x, [[1.0, 0.0], [2.0, 0.5]])
    xs, us = ref.states_inputs([0.5, 2.0, 3.0, 10.0])
    assert np.allclose(xs[:, 0], [0.5, 3.0, 5.0, 5.0])
    assert np.allclose(us, [[1.0, 0.0], [2.0, 0.5], [2.0, 0.5], [2.0, 0.5]])
    with pytest.raises(ValueError, match="increase"):
        SampledReference([0.0, 0.0], np.zeros((2, 6)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="shape|must be"):
        SampledReference([0.0, 1.0], np.zeros((3, 6)), np.zeros((1, 2)))


def test_the_path_as_samples_gives_the_path_as_a_function():
    """The same figure eight given as the flatness map's samples on a fine grid: the same plan, to the
    interpolation's error."""
    from quad2d.control import SampledReference, flat_state_and_input

    t = np.arange(0.0, 2.0, 0.001)
    xs, us = flat_state_and_input(*PATH(t), P)
    xs[:, 2] = np.unwrap(xs[:, 2])
    exact = TrackingMPC(P, reference=PATH, horizon=15)
    sampled = TrackingMPC(P, reference=SampledReference(t, xs, us), horizon=15)
    x0 = exact.reference_state(0.0) + np.array([0.2, -0.1, 0.0, 0.0, 0.0, 0.0])
    assert np.allclose(sampled.reference_state(0.3), exact.reference_state(0.3), atol=1e-5)
    assert np.abs(sampled.command(0.0, x0) - exact.command(0.0, x0)).max() < 1e-3 * P.weight


@pytest.mark.parametrize("substeps", [1, 3])
def test_the_casadi_step_is_simulates_rk4_step(substeps):
    """The MPCs' model (rk4_step_function) against simulate(method="rk4"), a second implementation: random
    vehicles (drag included), states and thrusts; ``substeps`` RK4 steps of dt / substeps are ``substeps`` of
    simulate's steps on the grid that splits dt as many times."""
    rng = np.random.default_rng(7)
    dt = 0.03
    for _ in range(20):
        p = Params(m=rng.uniform(0.3, 2.0), l=rng.uniform(0.1, 0.5), I=rng.uniform(0.005, 0.05),
                   drag=rng.uniform(0.0, 0.5))
        step = rk4_step_function(p, dt, substeps)
        x = rng.normal(size=6) * np.array([2.0, 2.0, np.pi, 3.0, 3.0, 5.0])
        F = rng.uniform(0.0, 1.5 * p.weight, size=2)  # no rotor limit: F1 != F2 on either side of hover
        expected = simulate(x, np.array([F[0] + F[1], F[0] - F[1]]), np.linspace(0.0, dt, substeps + 1), p,
                            method="rk4").x[-1]
        got = np.array(step(x, F)).ravel()
        assert np.abs(got - expected).max() < 1e-12
        assert np.abs(got - x).max() > 1e-3  # the vehicle moved: the comparison is not of two copies of x


@pytest.mark.parametrize("args, match", [
    ((Params.per_vehicle(m=[1.0, 2.0]), 0.02, 1), "one vehicle"),
    (("params", 0.02, 1), "params"),
    ((P, 0.0, 1), "dt"),
    ((P, float("nan"), 1), "dt"),
    ((P, 0.02, 0), "substeps"),
    ((P, 0.02, 2.0), "substeps"),
    ((P, 0.02, MAX_SUBSTEPS + 1), "substeps"),
])
def test_the_casadi_step_refuses_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        rk4_step_function(*args)
