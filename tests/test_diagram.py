"""Tests of quad2d.diagram: the free-body diagram shows the book's conventions."""

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from quad2d import Params  # noqa: E402
from quad2d.diagram import FORCE_SCALE, free_body_diagram  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def _arrows(ax):
    """Named arrows of the diagram: gid -> (tail, tip) in data coordinates."""
    return {
        t.get_gid(): (np.asarray(t.xyann, dtype=float), np.asarray(t.xy, dtype=float))
        for t in ax.texts
        if t.get_gid() is not None
    }


def test_returns_axes_with_every_label():
    ax = free_body_diagram(phi=0.3)
    assert isinstance(ax, matplotlib.axes.Axes)
    texts = {t.get_text() for t in ax.texts}
    for expected in ["$y$", "$z$", "$x$", "$C$", "$F_1$", "$F_2$", "$m g$", r"$\phi$", "$l$"]:
        assert expected in texts, expected
    assert sum(t.get_text() == "$l$" for t in ax.texts) == 2  # one per arm
    assert ax.get_aspect() == 1.0
    assert not ax.axison


def test_draws_on_a_given_axes():
    fig, ax = plt.subplots()
    assert free_body_diagram(0.1, ax=ax) is ax


@pytest.mark.parametrize("phi", [0.3, -0.7, 1.2])
def test_thrusts_point_along_the_rotated_body_z_axis_from_the_arm_ends(phi):
    p = Params()
    F1, F2 = 3.0, 2.0
    ax = free_body_diagram(phi=phi, params=p, F1=F1, F2=F2)
    arrows = _arrows(ax)
    e_y = np.array([math.cos(phi), math.sin(phi)])
    e_z = np.array([-math.sin(phi), math.cos(phi)])
    per_newton = FORCE_SCALE * p.l / p.weight
    for name, force, side in (("F1", F1, 1.0), ("F2", F2, -1.0)):
        tail, tip = arrows[name]
        direction = tip - tail
        np.testing.assert_allclose(direction / np.linalg.norm(direction), e_z, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(direction), per_newton * force, rtol=1e-12)
        # The tail lies on the line through the arm end along e_z: its body-y
        # coordinate is +l for F1 (the +y arm) and -l for F2.
        np.testing.assert_allclose(tail @ e_y, side * p.l, atol=1e-12)
        assert tail @ e_z >= 0  # at the rotor, above the arm


@pytest.mark.parametrize("phi", [0.0, 0.5])
def test_weight_points_straight_down_from_C_with_length_scaled_by_mg(phi):
    p = Params(m=1.5)
    tail, tip = _arrows(free_body_diagram(phi=phi, params=p))["weight"]
    np.testing.assert_allclose(tail, [0.0, 0.0])
    np.testing.assert_allclose(tip, [0.0, -FORCE_SCALE * p.l])


def test_world_axes_point_right_and_up():
    arrows = _arrows(free_body_diagram(phi=0.3))
    (ty, hy), (tz, hz) = arrows["axis_y"], arrows["axis_z"]
    d_y, d_z = hy - ty, hz - tz
    assert d_y[0] > 0 and d_y[1] == 0
    assert d_z[1] > 0 and d_z[0] == 0


def test_angle_arc_turns_the_way_phi_does():
    up = _arrows(free_body_diagram(phi=0.4))["phi"]
    down = _arrows(free_body_diagram(phi=-0.4))["phi"]
    assert (up[1] - up[0])[1] > 0  # counter-clockwise: the arc ends moving up
    assert (down[1] - down[0])[1] < 0


def test_hover_default_splits_the_weight_between_rotors():
    p = Params()
    arrows = _arrows(free_body_diagram(phi=0.2, params=p))
    for name in ("F1", "F2"):
        tail, tip = arrows[name]
        np.testing.assert_allclose(np.linalg.norm(tip - tail), 0.5 * FORCE_SCALE * p.l)


def test_view_contains_every_arrow():
    ax = free_body_diagram(phi=0.9, F1=6.0, F2=1.0)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for tail, tip in _arrows(ax).values():
        for point in (tail, tip):
            assert x0 < point[0] < x1 and y0 < point[1] < y1


@pytest.mark.parametrize("phi", [float("nan"), float("inf"), -float("inf"), "0.3", None])
def test_bad_phi_raises(phi):
    with pytest.raises(ValueError, match="phi"):
        free_body_diagram(phi=phi)


def test_bad_thrusts_and_params_raise():
    with pytest.raises(ValueError, match="F1"):
        free_body_diagram(F1=-1.0)
    with pytest.raises(ValueError, match="F2"):
        free_body_diagram(F2=float("nan"))
    with pytest.raises(ValueError, match="Params"):
        free_body_diagram(params={"l": 0.5})
