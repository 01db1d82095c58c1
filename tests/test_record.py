"""simulate(record=...): "all", every k-th and "final" keep the same samples, in little memory."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from quad2d import ALL_METHODS, METHODS, Params, simulate

P = Params()
T = np.linspace(0.0, 1.5, 31)
N_T = T.size
BATCH_X0 = np.random.default_rng(8).normal(scale=0.5, size=(3, 6)) + [0, 2, 0, 0, 0, 0]
RECORDS = [1, 2, 3, 7, 29, 30, 31, 1000, "final"]


def height_hold(t, x):
    """A PD hold to z = 1 m with a small torque; works on (6,) and (N, 6)."""
    z, z_dot = x[..., 1], x[..., 4]
    u1 = P.weight + 2.0 * (1.0 - z) - 1.5 * z_dot
    return np.stack([u1, 1e-4 * np.ones_like(u1)], axis=-1)


def kept(record, n):
    """The sample indices record keeps, by its definition: every k-th and the last."""
    if record == "final":
        return np.array([n - 1])
    return np.array(sorted(set(range(0, n, record)) | {n - 1}))


CASES = {
    "single constant": (np.array([0.0, 1.0, 0.2, 0.5, 0.0, 1.0]), [1.2 * P.weight, 2e-3], {}),
    "single table": (np.zeros(6), np.column_stack([np.linspace(7, 9, N_T), np.linspace(-1e-3, 1e-3, N_T)]), {}),
    "single policy": (np.zeros(6), height_hold, {}),
    "batch constant": (BATCH_X0, [1.1 * P.weight, -2e-4], {}),
    "batch table": (BATCH_X0, [P.weight, 0.0] + np.random.default_rng(2).normal(scale=[0.5, 1e-3], size=(N_T, 3, 2)),
                    {}),
    "batch policy": (BATCH_X0, height_hold, {}),
    "drop on the ground": (np.array([0.0, 1.0, 0.1, 1.0, 0.0, 0.5]), [0.0, 0.0], dict(ground=True)),
    "batch with wind and a disturbance": (
        BATCH_X0, [P.weight, 0.0],
        dict(wind=lambda t: [2.0, 0.0], disturbance=lambda t, x: x[:, :3] * [-0.2, 0.0, 0.0] + [0.0, 0.1, 0.0])),
}


@pytest.mark.parametrize("method", ALL_METHODS)
@pytest.mark.parametrize("case", CASES)
def test_every_record_mode_keeps_the_same_samples(method, case):
    x0, u, kwargs = CASES[case]
    # the references solve each interval on its own when the input changes: a
    # shorter grid keeps them quick
    t, records = (T, RECORDS) if method in METHODS else (T[:11], [3, 10, 11, "final"])
    if not callable(u) and np.ndim(u) > 1:
        u = u[: t.size]
    params = Params(drag=0.3) if "wind" in kwargs else P
    full = simulate(x0, u, t, params, method=method, **kwargs)
    assert full.t.shape == t.shape
    assert np.array_equal(simulate(x0, u, t, params, method=method, record="all", **kwargs).x, full.x)
    for record in records:
        idx = kept(record, t.size)
        part = simulate(x0, u, t, params, method=method, record=record, **kwargs)
        assert np.array_equal(part.t, t[idx]), record
        assert np.array_equal(part.u, full.u[idx]), record
        if method in METHODS or callable(u) or kwargs:
            assert np.array_equal(part.x, full.x[idx]), record
        else:
            # one adaptive solve over the grid, read off its dense output at the
            # kept times: the same steps, so the same states to rounding
            np.testing.assert_allclose(part.x, full.x[idx], rtol=1e-15, atol=1e-15)
        assert part.events == full.events
        assert part.x.shape == (idx.size, *np.shape(x0))


@pytest.mark.parametrize("method", ALL_METHODS)
def test_final_is_the_last_sample_of_all(method):
    full = simulate(BATCH_X0, height_hold, T, method=method)
    final = simulate(BATCH_X0, height_hold, T, method=method, record="final")
    assert final.t.shape == (1,) and final.t[0] == T[-1]
    assert final.x.shape == (1, 3, 6) and final.u.shape == (1, 3, 2)
    assert np.array_equal(final.x[0], full.x[-1]) and np.array_equal(final.u[0], full.u[-1])
    assert len(final) == 1


def test_a_record_of_two_samples_on_a_two_sample_grid():
    traj = simulate(np.zeros(6), [P.weight + 1.0, 0.0], [0.0, 0.1], record=5)
    assert np.array_equal(traj.t, [0.0, 0.1])


def test_the_policy_still_sees_every_sample():
    seen = []

    def policy(t, x):
        seen.append(t)
        return height_hold(t, x)

    simulate(np.zeros(6), policy, T, record="final")
    assert seen == list(T)


def test_numpy_integers_are_accepted():
    traj = simulate(np.zeros(6), [P.weight, 0.0], T, record=np.int64(10))
    assert np.array_equal(traj.t, T[[0, 10, 20, 30]])


@pytest.mark.parametrize("record", [0, -3, 2.0, 1.5, np.float64(3.0), True, False, None,
                                    "last", "ALL", "every", [1], (2,)])
def test_bad_record_values_raise(record):
    with pytest.raises(ValueError, match=r'record must be "all", "final" or a whole number k >= 1'):
        simulate(np.zeros(6), [P.weight, 0.0], T, record=record)


# --- with the post's crash rule -----------------------------------------------

POST_T = np.linspace(0.0, 15.0, 1000)
SCENARIO_B = [P.weight + 0.5, 5e-5]


@pytest.mark.parametrize("record", [1, 3, 10, 333, "final"])
def test_a_crashed_run_keeps_its_last_sample_above_ground(record):
    # scenario B goes below ground at sample 701: "all" keeps samples 0..700,
    # and every mode keeps sample 700, the last one above ground.
    full = simulate(np.zeros(6), SCENARIO_B, POST_T, stop_below_ground=True)
    assert full.event == "ground" and len(full) == 701
    part = simulate(np.zeros(6), SCENARIO_B, POST_T, stop_below_ground=True, record=record)
    idx = kept(record, 701)
    assert part.event == "ground"
    assert np.array_equal(part.t, full.t[idx])
    assert np.array_equal(part.x, full.x[idx]) and np.array_equal(part.u, full.u[idx])


def test_a_run_that_starts_below_ground_keeps_nothing_in_any_mode():
    for record in ("all", 3, "final"):
        traj = simulate([0, -1.0, 0, 0, 0, 0], [0.0, 0.0], T, stop_below_ground=True, record=record)
        assert traj.event == "ground" and len(traj) == 0 and traj.x.shape == (0, 6)


# --- memory ------------------------------------------------------------------

MEMORY_N = 20_000
MEMORY_T = np.linspace(0.0, 1.0, 1001)
FULL_BYTES = MEMORY_T.size * MEMORY_N * 6 * 8  # the states a full record would hold


@pytest.mark.parametrize("params, u", [
    (P, [P.weight, 1e-3]),
    (Params(F_max=6.0), [P.weight, 1e-3]),  # a constant input under rotor limits
    (P, lambda t, x: np.array([P.weight, 1e-3])),
], ids=["constant", "constant with F_max", "policy"])
def test_final_record_of_a_large_batch_needs_little_memory(params, u):
    x0 = np.zeros((MEMORY_N, 6))
    x0[:, 1] = np.linspace(1.0, 2.0, MEMORY_N)
    tracemalloc.start()
    try:
        traj = simulate(x0, u, MEMORY_T, params, record="final")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert traj.x.shape == (1, MEMORY_N, 6)
    # a few dozen state-sized arrays at most, not one per sample
    assert peak < 0.05 * FULL_BYTES, f"peak {peak / 1e6:.1f} MB of {FULL_BYTES / 1e6:.0f} MB"
    # and the run is right: a level vehicle under u2 spins up at (l / I) u2
    np.testing.assert_allclose(traj.phi_dot[0], P.l * 1e-3 / P.I * MEMORY_T[-1], rtol=1e-12)
