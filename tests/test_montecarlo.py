"""quad2d.montecarlo: sampling initial states, finding landings, summarising outcomes."""

import math

import numpy as np
import pytest

import quad2d
from quad2d.montecarlo import STATE_NAMES, landing, sample_states, summary

P = quad2d.Params()


# ----------------------------------------------------------- sample_states


def test_samples_have_the_asked_mean_and_spread():
    mean = {"z": 2.0, "phi": 0.1}
    std = {"phi": 0.02, "y_dot": 0.5}
    x0 = sample_states(40_000, mean=mean, std=std, seed=11)
    assert x0.shape == (40_000, 6)
    # components without a spread sit exactly at their mean
    for name in ("y", "z", "z_dot", "phi_dot"):
        j = STATE_NAMES.index(name)
        assert np.all(x0[:, j] == mean.get(name, 0.0)), name
    j_phi, j_vy = STATE_NAMES.index("phi"), STATE_NAMES.index("y_dot")
    # 40 000 draws: the sample mean is within 4 standard errors, the std within 2 %
    assert abs(x0[:, j_phi].mean() - 0.1) < 4 * 0.02 / 200
    assert abs(x0[:, j_vy].mean()) < 4 * 0.5 / 200
    assert x0[:, j_phi].std() == pytest.approx(0.02, rel=0.02)
    assert x0[:, j_vy].std() == pytest.approx(0.5, rel=0.02)
    # independent components: no correlation between tilt and velocity
    assert abs(np.corrcoef(x0[:, j_phi], x0[:, j_vy])[0, 1]) < 0.03


def test_array_arguments_equal_the_named_ones():
    named = sample_states(50, mean={"z": 1.0}, std={"phi": 0.01}, seed=3)
    arrays = sample_states(50, mean=[0, 1.0, 0, 0, 0, 0], std=[0, 0, 0.01, 0, 0, 0], seed=3)
    np.testing.assert_array_equal(named, arrays)


def test_seed_makes_draws_reproducible_and_nominal_first_keeps_row_0():
    a = sample_states(20, std={"phi": 0.1}, seed=5)
    b = sample_states(20, std={"phi": 0.1}, seed=np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, sample_states(20, std={"phi": 0.1}, seed=6))
    c = sample_states(20, mean={"z": 3.0}, std={"phi": 0.1}, seed=5, nominal_first=True)
    assert c[0].tolist() == [0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
    assert np.all(c[1:, 2] != 0.0)


def test_samples_feed_simulate_as_a_batch():
    x0 = sample_states(30, mean={"z": 1.0}, std={"z_dot": 0.2}, seed=2)
    traj = quad2d.simulate(x0, [P.weight, 0.0], np.linspace(0, 1, 11), method="rk4")
    assert traj.x.shape == (11, 30, 6)
    # at hover thrust each vehicle keeps its own vertical speed
    np.testing.assert_allclose(traj.z[-1], 1.0 + x0[:, 4] * 1.0, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n": 0}, "n must be a whole number"),
        ({"n": 2.0}, "n must be a whole number"),
        ({"n": 5, "std": {"theta": 0.1}}, r"unknown state components \['theta'\]"),
        ({"n": 5, "std": {"phi": -0.1}}, "std of phi must be >= 0 \\(rad\\)"),
        ({"n": 5, "std": {"phi": "wide"}}, r"std\['phi'\] must be a real number"),
        ({"n": 5, "mean": [0, 0, 0]}, r"mean must have shape \(6,\)"),
        ({"n": 5, "std": [0, 0, np.inf, 0, 0, 0]}, "std must be finite"),
        ({"n": 5, "nominal_first": 1}, "nominal_first must be True or False"),
    ],
)
def test_bad_sampling_arguments_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sample_states(**kwargs)


# ----------------------------------------------------------------- landing


def test_landing_of_free_falls_matches_the_closed_form():
    # No thrust: z = h - g t^2 / 2, y = v t, so each lands at sqrt(2 h / g) at y = v sqrt(2 h / g).
    h = np.array([1.0, 2.0, 5.0, 8.0])
    v = np.array([0.0, 1.0, -2.0, 0.5])
    x0 = np.zeros((4, 6))
    x0[:, 1], x0[:, 3] = h, v
    t = np.linspace(0, 2, 401)  # dt = 5 ms
    fall = quad2d.simulate(x0, [0.0, 0.0], t, method="rk4")
    where = landing(fall)
    t_exact = np.sqrt(2 * h / P.g)
    dt = t[1] - t[0]
    # linear interpolation of a parabola: the time is off by at most g dt^2 / 8 / |z_dot|
    np.testing.assert_allclose(where.t, t_exact, atol=P.g * dt**2 / 8 / (P.g * t_exact.min()))
    np.testing.assert_allclose(where.y, v * where.t, atol=1e-12)
    np.testing.assert_allclose(where.speed, np.hypot(v, P.g * t_exact), rtol=1e-4)
    np.testing.assert_allclose(where.phi, 0.0)


def test_vehicles_that_never_come_down_get_nan():
    x0 = np.zeros((3, 6))
    x0[:, 1] = 1.0
    u = np.zeros((50, 3, 2))
    u[:, 0] = [P.weight, 0.0]  # vehicle 0 hovers
    u[:, 1] = [P.weight + 1.0, 0.0]  # vehicle 1 climbs
    traj = quad2d.simulate(x0, u, np.linspace(0, 1, 50))  # vehicle 2 falls from 1 m
    where = landing(traj)
    assert np.isnan(where.t[0]) and np.isnan(where.y[1]) and np.isnan(where.speed[1])
    assert where.t[2] == pytest.approx(math.sqrt(2 / P.g), abs=2e-2)  # Euler, 20 ms steps
    # the crossing of another height: the climber passes 1.2 m on the way up, never down
    assert np.isnan(landing(traj, level=1.2).t[1])


def test_single_run_landing_agrees_with_the_crash_rule():
    # Scenario B: the crash rule keeps the last sample above the ground; the landing lies within the next step.
    t = np.linspace(0, 15, 1000)
    crash = quad2d.simulate(np.zeros(6), [P.weight + 0.5, 5e-5], t, stop_below_ground=True)
    free = quad2d.simulate(np.zeros(6), [P.weight + 0.5, 5e-5], t)
    where = landing(free)
    assert isinstance(where.t, float)
    k = len(crash) - 1
    assert t[k] < where.t < t[k + 1]
    assert crash.y[-1] > where.y > free.y[k + 1]  # still moving towards -y
    assert 1.0 < where.phi < math.pi / 2


def test_landing_below_a_raised_level_and_bad_input():
    fall = quad2d.simulate([0, 3.0, 0, 0, 0, 0], [0.0, 0.0], np.linspace(0, 1, 1001), method="rk4")
    assert landing(fall, level=1.0).t == pytest.approx(math.sqrt(2 * 2.0 / P.g), abs=1e-6)
    with pytest.raises(ValueError, match="quad2d.Trajectory"):
        landing(fall.x)
    with pytest.raises(ValueError, match="level must be a finite height"):
        landing(fall, level=float("nan"))


# ----------------------------------------------------------------- summary


def test_summary_of_a_normal_sample():
    rng = np.random.default_rng(0)
    s = summary(rng.normal(3.0, 2.0, 100_000), percentiles=(2.5, 50, 97.5))
    assert s["mean"] == pytest.approx(3.0, abs=4 * s["sem"])
    assert s["sem"] == pytest.approx(2.0 / math.sqrt(100_000), rel=0.02)
    assert s["std"] == pytest.approx(2.0, rel=0.01)
    # the central 95 % of a normal distribution: mean +- 1.96 std
    assert s["p2.5"] == pytest.approx(3.0 - 1.96 * 2.0, abs=0.05)
    assert s["p97.5"] == pytest.approx(3.0 + 1.96 * 2.0, abs=0.05)
    assert s["min"] < s["p2.5"] < s["p50"] < s["p97.5"] < s["max"]
    assert all(type(v) is float for k, v in s.items() if k not in ("n", "n_missing"))


def test_summary_leaves_out_and_counts_missing_outcomes():
    s = summary([2.0, np.nan, 4.0, np.nan])
    assert (s["n"], s["n_missing"], s["mean"], s["p50"]) == (2, 2, 3.0, 3.0)
    assert summary([7.0])["std"] == 0.0
    with pytest.raises(ValueError, match="no finite outcome"):
        summary([np.nan, np.nan])
    with pytest.raises(ValueError, match="values must be finite"):
        summary([1.0, np.inf])
    with pytest.raises(ValueError, match=r"percentiles must lie in \[0, 100\]"):
        summary([1.0, 2.0], percentiles=(50, 101))
