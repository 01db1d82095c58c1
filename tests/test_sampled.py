"""The sample and hold shared by the MPCs (quad2d.control.SampledController), on a controller whose solve is known.

The toy's "plan" from state ``x`` at sample time ``t`` for vehicle ``i`` is ``[x[1] + j, t + 10 i]`` at step
``j``, so every returned input says which sample, which state and which vehicle it came from.
"""

from __future__ import annotations

import numpy as np
import pytest

from quad2d import Params, simulate
from quad2d.control import MPC, SampledController, TrackingMPC
from quad2d.control.sampled import PERIOD_SLACK

DT = 0.1


class Toy(SampledController):
    """Plans ``[x[1] + j, t + 10 i]``; the solves whose count is in ``fail`` find no solution."""

    MAX_VEHICLES = 4

    def __init__(self, horizon=4, dt=DT, fail=()):
        super().__init__(Params(), horizon, dt, last_resort="spare")
        self.fail = set(fail)
        self.solved_at: list = []

    def _prepare(self, t):
        return ("sample", t)

    def _solve_vehicle(self, i, x, context):
        tag, t = context
        assert tag == "sample"
        count = self.stats["solves"]
        self.stats["solves"] += 1
        self.solved_at.append((t, i))
        if count in self.fail:
            return self._fall_back(i, [-1.0, -2.0])
        N = self.horizon
        plan = np.stack([x[1] + np.arange(N), np.full(N, t + 10.0 * i)], axis=1)
        return self._store(i, plan, np.tile(x, (N + 1, 1)), warm=("warm", count))


def state(z):
    return np.array([0.0, z, 0.0, 0.0, 0.0, 0.0])


def test_the_input_is_held_between_samples_whatever_the_state():
    ctrl = Toy()
    got = [ctrl.command(0.01 * k, state(float(k))) for k in range(35)]  # a new state at every call
    solves = [0, 10, 20, 30]  # the calls on the samples of 0.1 s
    assert [t for t, _ in ctrl.solved_at] == pytest.approx([0.01 * k for k in solves], abs=0)
    for k, u in enumerate(got):
        last = max(s for s in solves if s <= k)
        np.testing.assert_array_equal(u, [float(last), 0.01 * last])  # the input of the last solve
    assert ctrl.stats["solves"] == ctrl.stats["solved"] == 4


def test_a_sample_is_recomputed_within_the_slack_and_not_before():
    ctrl = Toy()
    ctrl.command(0.0, state(1.0))
    ctrl.command(DT * (1.0 - 2.0 * PERIOD_SLACK), state(2.0))  # just before the sample: held
    assert ctrl.stats["solves"] == 1
    ctrl.command(DT * (1.0 - 0.5 * PERIOD_SLACK), state(3.0))  # on it, to rounding: solved
    assert ctrl.stats["solves"] == 2 and ctrl.plan[0, 0] == 3.0


def test_a_grid_that_does_not_divide_the_period_resolves_at_the_first_call_after_each_period():
    ctrl = Toy()
    for k in range(13):
        ctrl.command(0.03 * k, state(0.0))
    assert [round(t, 9) for t, _ in ctrl.solved_at] == [0.0, 0.12, 0.24, 0.36]  # a period after the last solve


def test_simulate_sees_a_piecewise_constant_input():
    ctrl = Toy(horizon=3, dt=0.05)
    traj = simulate(state(1.0), ctrl, np.linspace(0.0, 0.5, 51), Params(), method="rk4")  # step 0.01 s
    u = traj.u[:-1].reshape(10, 5, 2)
    assert np.array_equal(u, np.repeat(u[:, :1], 5, axis=1))
    np.testing.assert_allclose(u[:, 0, 1], 0.05 * np.arange(10), atol=1e-12)  # each solved at its sample
    np.testing.assert_array_equal(u[:, 0, 0], traj.z[:-1:5])  # from the state at that sample
    assert ctrl.stats["solves"] == 11


def test_plan_predicted_and_counters_of_one_vehicle():
    ctrl = Toy(horizon=3)
    assert ctrl.plan is None and ctrl.predicted is None
    ctrl.command(0.0, state(2.0))
    np.testing.assert_array_equal(ctrl.plan, [[2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
    assert ctrl.predicted.shape == (4, 6) and np.all(ctrl.predicted[:, 1] == 2.0)
    assert ctrl._warm == [("warm", 0)]
    plan = ctrl.plan
    plan[:] = 99.0  # a copy: the stored plan is untouched
    assert ctrl.plan[0, 0] == 2.0
    assert list(ctrl.stats) == ["solves", "solved", "fallbacks", "shifted", "spare", "iterations", "status"]


def test_a_failed_solve_shifts_the_last_plan_then_takes_the_last_resort():
    ctrl = Toy(horizon=3, fail={1, 2, 3, 4})
    got = [ctrl.command(DT * k, state(5.0 + k)) for k in range(6)]
    np.testing.assert_array_equal(got[0], [5.0, 0.0])  # solved
    np.testing.assert_array_equal(got[1], [6.0, 0.0])  # the plan one sample on
    np.testing.assert_array_equal(got[2], [7.0, 0.0])  # two samples on: the last step of the plan
    np.testing.assert_array_equal(got[3], [-1.0, -2.0])  # no plan left
    np.testing.assert_array_equal(got[4], [-1.0, -2.0])
    np.testing.assert_array_equal(got[5], [10.0, 0.5])  # solved again
    s = ctrl.stats
    assert (s["solves"], s["solved"], s["fallbacks"], s["shifted"], s["spare"]) == (6, 2, 4, 2, 2)
    assert ctrl.fallbacks == 4


def test_reset_and_a_call_back_in_time_start_a_new_run():
    ctrl = Toy(horizon=3)
    ctrl.command(0.0, state(1.0))
    ctrl.command(0.05, state(9.0))  # held
    ctrl.reset()
    assert ctrl.plan is None
    np.testing.assert_array_equal(ctrl.command(0.05, state(9.0)), [9.0, 0.05])  # solved at once after a reset
    np.testing.assert_array_equal(ctrl.command(0.06, state(8.0)), [9.0, 0.05])  # and held
    np.testing.assert_array_equal(ctrl.command(0.0, state(4.0)), [4.0, 0.0])  # earlier: a new run
    # a new run forgets the plan: the solve that fails has none to shift
    other = Toy(horizon=3, fail={1})
    other.command(0.5, state(1.0))
    np.testing.assert_array_equal(other.command(0.0, state(2.0)), [-1.0, -2.0])
    assert other.stats["spare"] == 1 and other.stats["shifted"] == 0
    assert other._warm == [None] and np.all(other.plan == 0.0)


def test_a_batch_is_the_vehicles_one_by_one_with_their_own_plans():
    X = np.stack([state(1.0), state(2.0), state(3.0)])
    ctrl = Toy(horizon=2, fail={4})  # the second vehicle's second solve fails
    U0 = ctrl.command(0.0, X)
    assert U0.shape == (3, 2) and ctrl.plan.shape == (3, 2, 2) and ctrl.predicted.shape == (3, 3, 6)
    np.testing.assert_array_equal(U0, [[1.0, 0.0], [2.0, 10.0], [3.0, 20.0]])
    for i in range(3):  # what one controller per vehicle gives
        np.testing.assert_array_equal(Toy(horizon=2).command(0.0, X[i]), U0[i] - [0.0, 10.0 * i])
    np.testing.assert_array_equal(ctrl.command(0.05, X + 7.0), U0)  # held, every vehicle
    U1 = ctrl.command(0.1, X)
    # vehicle 1 failed: its own plan, shifted
    np.testing.assert_allclose(U1, [[1.0, 0.1], [3.0, 10.0], [3.0, 20.1]], rtol=0, atol=1e-12)
    assert ctrl.stats["shifted"] == 1 and ctrl._warm[1] == ("warm", 1)
    assert [i for _, i in ctrl.solved_at] == [0, 1, 2, 0, 1, 2]
    ctrl.command(0.2, X[0])  # another shape: a new run of one vehicle
    assert ctrl.plan.shape == (2, 2)
    with pytest.raises(ValueError, match="Toy solves one problem per vehicle and serves at most 4 vehicles"):
        ctrl.command(0.3, np.tile(state(1.0), (5, 1)))


def test_bad_arguments_are_refused():
    for kwargs, match in (({"horizon": 0}, "horizon"), ({"dt": 0.0}, "dt"), ({"horizon": 2.5}, "horizon")):
        with pytest.raises(ValueError, match=match):
            Toy(**kwargs)
    with pytest.raises(ValueError, match="last_resort"):
        SampledController(Params(), last_resort="solves")
    with pytest.raises(ValueError, match="horizon"):
        SampledController(Params(), horizon=SampledController.MAX_HORIZON + 1)
    assert "seconds" in SampledController(Params(), timed=True).stats


def test_the_mpcs_share_the_base():
    assert issubclass(MPC, SampledController) and issubclass(TrackingMPC, SampledController)
    from quad2d.race import ContouringMPC

    assert issubclass(ContouringMPC, SampledController)
    assert (MPC.problem, TrackingMPC.problem, ContouringMPC.problem) == ("QP", "NLP", "NLP")
