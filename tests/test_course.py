"""The capstones' gate course and its timing rule (quad2d.race.course)."""

from __future__ import annotations

import numpy as np
import pytest

from quad2d.race import GateCourse, gate_course, plane_gate_times

# A straight flight sampled every 0.01 s: y = Y0 + VY t, z = Z0 + VZ t (m, s).
T = np.arange(0.0, 5.0 + 1e-9, 0.01)
Y0, VY, Z0, VZ = -0.3, 1.7, 0.8, 0.13


def _line(y_gate):
    """Time and height at which the straight flight meets the plane y = y_gate."""
    time = (y_gate - Y0) / VY
    return time, Z0 + VZ * time


def test_a_straight_flight_through_the_gates_gives_the_closed_form_times():
    planes = np.array([0.9137, 2.05, 4.4, 7.21])  # m, between samples
    heights = np.array([_line(y)[1] for y in planes]) + np.array([0.2, -0.2, 0.0, 0.1])
    times = plane_gate_times(T, Y0 + VY * T, Z0 + VZ * T, np.column_stack([planes, heights]), 0.25)
    np.testing.assert_allclose(times, (planes - Y0) / VY, rtol=0, atol=1e-12)


def test_a_miss_gives_no_time_and_ends_the_list():
    y, z = Y0 + VY * T, Z0 + VZ * T
    _, h = _line(2.0)
    assert plane_gate_times(T, y, z, [[2.0, h + 0.26]], 0.25).size == 0  # just above the opening
    assert plane_gate_times(T, y, z, [[2.0, h - 0.26]], 0.25).size == 0  # just below
    # A missed second gate ends the list even though the third is on the line.
    _, h3 = _line(4.0)
    times = plane_gate_times(T, y, z, [[1.0, _line(1.0)[1]], [2.0, h + 0.3], [4.0, h3]], 0.25)
    np.testing.assert_allclose(times, [(1.0 - Y0) / VY], rtol=0, atol=1e-12)
    # A plane never reached, or flown through backwards, is not passed.
    assert plane_gate_times(T, y, z, [[20.0, 1.0]], 0.25).size == 0
    assert plane_gate_times(T, y[::-1], z[::-1], [[2.0, h]], 0.25).size == 0


def test_only_the_first_crossing_of_a_plane_counts():
    # Through y = 1 m at z = 2 m, back, then through again at z = 1 m: a gate at z = 1 m is missed.
    t = [0.0, 1.0, 2.0, 3.0, 4.0]
    y = [0.0, 2.0, 0.0, 2.0, 3.0]
    z = [2.0, 2.0, 1.0, 1.0, 1.0]
    assert plane_gate_times(t, y, z, [[1.0, 1.0]], 0.25).size == 0
    np.testing.assert_allclose(plane_gate_times(t, y, z, [[1.0, 2.0]], 0.25), [0.5], rtol=0, atol=1e-15)
    # The second gate's plane is searched from the step after the first gate's.
    np.testing.assert_allclose(plane_gate_times(t, y, z, [[1.0, 2.0], [1.0, 1.0]], 0.25), [0.5, 2.5],
                               rtol=0, atol=1e-15)


def test_gates_are_passed_in_order_each_after_the_last():
    y, z = Y0 + VY * T, Z0 + VZ * T
    # The second gate lies behind the first: its plane was crossed before, never after.
    g = [[3.0, _line(3.0)[1]], [1.0, _line(1.0)[1]]]
    np.testing.assert_allclose(plane_gate_times(T, y, z, g, 0.25), [(3.0 - Y0) / VY], rtol=0, atol=1e-12)


def test_the_course_is_the_capstones_and_a_fresh_copy():
    course = gate_course()
    assert isinstance(course, GateCourse)
    np.testing.assert_array_equal(course.gates, [[2.0, 1.0], [4.0, 2.0], [6.0, 1.0], [8.0, 1.5]])
    assert course.half_opening == 0.25
    np.testing.assert_array_equal(course.start, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    assert np.all(np.diff(course.gates[:, 0]) > 0)
    course.gates[0, 1] = 99.0
    assert gate_course().gates[0, 1] == 1.0
    # Flying level at z = 1 m passes the first gate, then misses the second (z = 2 m).
    t = np.arange(0.0, 4.0 + 1e-9, 0.01)
    times = gate_course().times(t, 3.0 * t, np.ones_like(t))
    np.testing.assert_allclose(times, [2.0 / 3.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    ({"t": [0.0]}, "at least 2 samples"),
    ({"t": [0.0, 0.0, 1.0]}, "strictly increasing"),
    ({"y": [0.0, 1.0]}, "as many samples as t"),
    ({"z": [0.0, np.nan, 1.0]}, "finite"),
    ({"gates": [[1.0, 2.0, 3.0]]}, r"shape \(G, 2\)"),
    ({"gates": [[np.inf, 1.0]]}, "finite"),
    ({"half_opening": -0.1}, "half_opening"),
    ({"half_opening": float("nan")}, "half_opening"),
    ({"y": ["a", "b", "c"]}, "real numbers"),
])
def test_bad_input_is_a_value_error(kwargs, match):
    args = {"t": [0.0, 1.0, 2.0], "y": [0.0, 1.0, 2.0], "z": [1.0, 1.0, 1.0], "gates": [[0.5, 1.0]],
            "half_opening": 0.25}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        plane_gate_times(**args)
