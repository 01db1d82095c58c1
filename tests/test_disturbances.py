"""Wind and disturbance profiles, alone and acting through simulate."""

from __future__ import annotations

import numpy as np
import pytest

from quad2d import Params, simulate
from quad2d.disturbances import combine_winds, force_pulse, one_minus_cosine_gust, steady_wind


def test_gust_is_smooth_bump_with_its_peak_at_mid_window():
    w = one_minus_cosine_gust([4.0, -1.0], t_start=2.0, duration=1.0)
    ts = np.linspace(1.0, 4.0, 301)
    wy = np.array([w(t)[0] for t in ts])
    assert wy.max() == pytest.approx(4.0)
    assert ts[np.argmax(wy)] == pytest.approx(2.5)
    assert np.all(wy[(ts < 2.0) | (ts > 3.0)] == 0.0)
    # No jump anywhere: steps bounded by the largest slope, peak pi / duration.
    assert np.max(np.abs(np.diff(wy))) <= 4.0 * np.pi * 0.01 * (1 + 1e-9)
    assert w(2.01)[0] < 0.01 and w(2.99)[0] < 0.01  # it starts and ends at zero
    assert w(2.5)[1] == pytest.approx(-1.0)


def test_combined_winds_add():
    w = combine_winds(steady_wind([1.0, 0.5]), one_minus_cosine_gust([2.0, 0.0], 0.0, 2.0))
    assert w(1.0).tolist() == [3.0, 0.5]
    assert w(5.0).tolist() == [1.0, 0.5]


def test_a_gust_pushes_a_hovering_vehicle_downwind_through_drag():
    p = Params(drag=0.2)
    t = np.linspace(0.0, 3.0, 601)
    x0 = np.zeros((6,))
    calm = simulate(x0, [p.weight, 0.0], t, p, method="rk4")
    gusty = simulate(x0, [p.weight, 0.0], t, p, method="rk4", wind=one_minus_cosine_gust([5.0, 0.0], 0.5, 1.0))
    assert np.all(calm.y == 0.0)
    assert gusty.y[-1] > 0.05  # pushed towards +y, the way the air moved
    # Without drag the air cannot push.
    no_drag = simulate(x0, [p.weight, 0.0], t, Params(), method="rk4",
                       wind=one_minus_cosine_gust([5.0, 0.0], 0.5, 1.0))
    assert np.all(no_drag.y == 0.0)


def test_force_pulse_gives_the_impulse_it_carries():
    p = Params()
    t = np.linspace(0.0, 1.0, 1001)
    traj = simulate(np.zeros(6), [p.weight, 0.0], t, p, method="rk4",
                    disturbance=force_pulse([0.4, 0.0, 0.0], t_start=0.2, duration=0.1))
    # impulse 0.4 N x 0.1 s = 0.04 N s -> velocity 0.04 / m
    assert traj.y_dot[-1] == pytest.approx(0.04 / p.m, rel=2e-2)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: steady_wind([1.0]), r"velocity must have shape \(2,\)"),
        (lambda: one_minus_cosine_gust([1.0, 0.0], 0.0, 0.0), "duration must be a finite positive"),
        (lambda: one_minus_cosine_gust([np.nan, 0.0], 0.0, 1.0), "peak must be finite"),
        (lambda: force_pulse([1.0, 2.0], 0.0, 1.0), r"force must have shape \(3,\)"),
        (lambda: combine_winds(), "one or more callables"),
    ],
)
def test_bad_profiles_raise_value_error(make, match):
    with pytest.raises(ValueError, match=match):
        make()
