"""Edges of the public API found by reading the code and by fuzzing it.

Each test pins one behaviour at an edge: a callable that is falsy, a trajectory
compared with ``==``, a run that blows up or spins too fast for an adaptive
solver, a number a float cannot hold, a value that is not a number at all.
The last test fuzzes simulate's arguments with hypothesis: whatever it is
given, it returns a finite trajectory or raises a ValueError, nothing else.
"""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import quad2d
from quad2d import ALL_METHODS, METHODS, NonFiniteStateError, Params, simulate
from quad2d.control import LQR, CascadedPD, figure_eight
from quad2d.disturbances import force_pulse, one_minus_cosine_gust
from quad2d.montecarlo import landing

P = Params()
HOVER = [P.m * P.g, 0.0]
T11 = np.linspace(0.0, 1.0, 11)


class FalsyPolicy:
    """A callable whose ``len`` is 0, so ``bool(policy)`` is False."""

    def __init__(self, value):
        self.value = value

    def __len__(self):
        return 0

    def __call__(self, t, x=None):
        return self.value


def test_falsy_callables_are_called_not_read_as_arrays():
    traj = simulate(np.zeros(6), FalsyPolicy(HOVER), T11)
    assert np.all(traj.x == 0.0)
    pushed = simulate(np.zeros(6), HOVER, T11, disturbance=FalsyPolicy([0.0, 0.8, 0.0]))
    assert pushed.z[-1] > 0.0  # 0.8 N up on a vehicle at hover climbs
    blown = simulate(np.zeros(6), HOVER, T11, Params(drag=0.5), wind=FalsyPolicy([1.0, 0.0]))
    assert blown.y[-1] > 0.0  # drag pulls it along with the wind


def test_trajectory_equality_is_identity_and_never_raises():
    a = simulate(np.zeros(6), HOVER, T11)
    b = simulate(np.zeros(6), HOVER, T11)
    assert a == a and a != b and np.array_equal(a.x, b.x)
    assert len({a, b}) == 2  # hashable


def test_non_finite_state_error_stores_the_method():
    with pytest.raises(NonFiniteStateError) as info:
        simulate([0, 0, 0, 1e308, 0, 0], [0.0, 0.0], T11, method="rk4")
    assert info.value.method == "rk4" and info.value.step == 0


@pytest.mark.parametrize("method", ALL_METHODS)
def test_non_finite_state_error_names_the_same_step_in_every_record_mode(method):
    # A thrust difference whose angular acceleration (l / I) u2 overflows: step 0's result is not finite.
    steps = {}
    for record in ("all", "final", 3):
        with pytest.raises(NonFiniteStateError) as info:
            simulate(np.zeros(6), [0.0, 1e306], T11, method=method, record=record)
        steps[record] = info.value.step
    assert set(steps.values()) == {0}, steps
    with pytest.raises(ValueError) as info:  # rk45 may give up on its step budget first
        simulate(np.zeros(6), [1e306, 0.0], np.linspace(0.0, 1e3, 11), method=method, record="final")
    if isinstance(info.value, NonFiniteStateError):
        assert 0 <= info.value.step <= 9  # a step of the grid (steps 0-9), not a sample index
    else:
        assert method == "rk45" and "changes too fast" in str(info.value)


def test_force_pulse_and_gust_refuse_a_nan_start():
    for make in (force_pulse, one_minus_cosine_gust):
        size = 3 if make is force_pulse else 2
        with pytest.raises(ValueError, match="t_start must be a finite"):
            make(np.ones(size), float("nan"), 1.0)


@pytest.mark.parametrize("method", ["rk45", "dop853"])
def test_adaptive_methods_stop_a_fast_spin_with_a_clear_error(method, monkeypatch):
    # Bounded work, counted in solver steps (not seconds): the error comes within the step budget.
    from quad2d import adaptive

    spent = []
    original = adaptive.Work.spend

    def counting(self, steps_here, t, h):
        spent.append(self.limit)
        original(self, steps_here, t, h)

    monkeypatch.setattr(adaptive.Work, "spend", counting)
    budget = max(adaptive.MIN_STEPS, adaptive.STEPS_PER_INTERVAL * (len(T11) - 1))
    for u in (HOVER, lambda t, x: HOVER):  # one solve, and interval by interval
        spent.clear()
        with pytest.raises(ValueError, match="changes too fast for rtol") as info:
            simulate([0, 0, 0, 0, 0, 1e6], u, T11, method=method)
        assert "fixed-step method" in str(info.value)
        assert 0 < len(spent) <= budget, (len(spent), budget)


def test_adaptive_batch_shares_one_step_size_within_the_tolerances():
    # Documented: a vehicle's result depends on the rest of its batch, within the tolerances.
    x0 = np.array([[0.0, 1.0, 0.1, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0, 40.0]])
    batch = simulate(x0, HOVER, T11, method="rk45", rtol=1e-6, atol=1e-9)
    alone = simulate(x0[0], HOVER, T11, method="rk45", rtol=1e-6, atol=1e-9)
    exact = simulate(x0[0], HOVER, T11, method="dop853", rtol=1e-13, atol=1e-13)
    assert not np.array_equal(batch.x[:, 0], alone.x)
    assert np.max(np.abs(batch.x[-1, 0] - exact.x[-1])) < 1e-4
    assert "one step-size control" in " ".join(quad2d.adaptive.__doc__.split())


@pytest.mark.parametrize("method", ["rk45", "dop853"])
def test_interval_solves_leave_no_solver_behind(method):
    gc.collect()
    gc.disable()
    try:
        simulate(np.zeros((50, 6)), lambda t, x: np.broadcast_to(HOVER, (len(x), 2)), T11,
                 method=method, record="final")
        solvers = [o for o in gc.get_objects() if type(o).__name__ in ("RK45", "DOP853")]
    finally:
        gc.enable()
    assert solvers == []


def test_events_follow_record_and_keep_each_vehicle_s_first_touchdown():
    # A batch that lands, hops up on a thrust pulse and lands again.
    x0 = np.zeros((20, 6))
    x0[:, 1] = np.linspace(0.1, 0.5, 20)
    hop = lambda t, x: np.broadcast_to([20.0 if 0.5 < t % 1.0 < 0.6 else 0.0, 0.0], (len(x), 2))  # noqa: E731
    t = np.linspace(0.0, 4.0, 801)
    full = simulate(x0, hop, t, method="rk4", ground=True)
    final = simulate(x0, hop, t, method="rk4", ground=True, record="final")
    assert len(full.events) > 3 * 20 >= len(final.events)
    for k in range(20):
        mine = [e for e in full.events if e.vehicle == k]
        kept = [e for e in final.events if e.vehicle == k]
        first_touchdown = next(e for e in mine if e.kind == "touchdown")
        assert first_touchdown in kept and mine[-1] in kept
        assert set(kept) <= set(mine)
    assert [e.t for e in final.events] == sorted(e.t for e in final.events)


def test_landing_on_a_final_only_record_says_what_to_do():
    fall = simulate([0, 1.0, 0, 0, 0, 0], [0.0, 0.0], np.linspace(0, 1, 101), record="final")
    with pytest.raises(ValueError, match="at least two samples.*record="):
        landing(fall)


@pytest.mark.parametrize("call, name", [
    (lambda: simulate([10**400, 0, 0, 0, 0, 0], HOVER, T11), "x0"),
    (lambda: simulate(np.zeros(6), [10**400, 0], T11), "u"),
    (lambda: simulate(np.zeros(6), HOVER, [0, 10**400]), "t"),
    (lambda: simulate(np.zeros(6), lambda t, x: [10**400, 0], T11), "the input returned by the policy"),
    (lambda: simulate(np.zeros(6), HOVER, T11, disturbance=[10**400, 0, 0]), "disturbance"),
    (lambda: simulate(np.zeros(6), HOVER, T11, method="rk45", rtol=10**400), "rtol"),
    (lambda: Params(m=10**400), "Params.m"),
    (lambda: CascadedPD(omega_pos=10**400), "omega_pos"),
    (lambda: CascadedPD(omega_pos=1e300), "omega_pos"),
    (lambda: CascadedPD(omega_att=1e300), "omega_att"),
    (lambda: figure_eight(period=1e-300), "period"),
    (lambda: force_pulse([0, 0, 1], 10**400, 1.0), "t_start"),
])
def test_numbers_beyond_float_range_give_value_errors_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        call()


def test_record_and_the_ground_switches_are_checked():
    huge = simulate(np.zeros(6), HOVER, T11, record=2**63)
    assert huge.t.tolist() == [0.0, 1.0]
    for name in ("ground", "stop_below_ground"):
        for bad in ("no", np.array([True, False]), 1, None):
            with pytest.raises(ValueError, match=f"{name} must be True or False"):
                simulate(np.zeros(6), HOVER, T11, **{name: bad})
    assert simulate(np.zeros(6), HOVER, T11, ground=np.True_).events == ()


@pytest.mark.parametrize("kwargs, name", [
    (dict(x0=["0", "1", "0", "0", "0", "0"]), "x0"),
    (dict(x0=np.array(["0", "1", "0", "0", "0", "0"], dtype=object)), "x0"),
    (dict(x0=np.zeros(6, dtype="datetime64[D]")), "x0"),
    (dict(x0=np.zeros(6, dtype="timedelta64[s]")), "x0"),
    (dict(x0=np.ma.masked_array(np.zeros(6), mask=[0, 1, 0, 0, 0, 0])), "x0"),
    (dict(u=lambda t, x: ["1", "2"]), "the input returned by the policy"),
    (dict(u=np.array(["8", "0"])), "u"),
    (dict(t=["0", "1"]), "t"),
])
def test_what_is_not_a_real_number_is_refused(kwargs, name):
    args = dict(x0=np.zeros(6), u=HOVER, t=T11) | kwargs
    with pytest.raises(ValueError, match=f"^{name} must be"):
        simulate(**args)


def test_a_controller_at_an_extreme_state_blames_the_state_not_u():
    lqr = LQR(P)
    x = [1.7e308, 1.7e308, 0, 1.7e308, 1.7e308, 0]
    with pytest.raises(ValueError, match="controller's command overflowed.*state") as info:
        lqr(0.0, x)
    assert "u must be finite" not in str(info.value)
    with pytest.raises(ValueError, match="controller's .*overflowed"):
        simulate(x, lqr, T11, method="rk4")


def test_a_weight_that_overflows_is_refused():
    with pytest.raises(ValueError, match="weight"):
        Params(m=1e200, g=1e200)


def test_a_package_controller_is_trusted_and_a_user_subclass_is_checked():
    class Broken(LQR):
        def _command(self, t, x):
            return np.zeros(3)

    assert LQR(P)._unchecked is not None and Broken(P)._unchecked is None
    with pytest.raises(ValueError, match="policy must return an input of shape"):
        simulate(np.zeros(6), Broken(P), T11)


_number = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**400, 10**400),
    st.text(max_size=3), st.booleans(), st.none(), st.complex_numbers(max_magnitude=10.0),
)


@settings(max_examples=150, deadline=None)
@given(x0=st.lists(_number, min_size=5, max_size=7), u=st.lists(_number, min_size=1, max_size=3),
       t_end=_number, method=st.sampled_from(list(METHODS)),
       record=st.one_of(st.sampled_from(["all", "final", "some"]), st.integers(-2, 2**64)),
       ground=st.one_of(st.booleans(), st.none(), st.text(max_size=2)))
def test_fuzzed_arguments_give_a_finite_trajectory_or_a_value_error(x0, u, t_end, method, record, ground):
    try:
        t = np.linspace(0.0, t_end, 5)
    except Exception:
        t = [0.0, t_end]
    try:
        traj = simulate(x0, u, t, method=method, record=record, ground=ground)
    except ValueError:
        return
    assert np.all(np.isfinite(traj.x)) and np.all(np.isfinite(traj.u))
    assert traj.x.shape == (len(traj.t), 6) and math.isfinite(float(traj.t[-1]))
