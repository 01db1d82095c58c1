"""Tests of quad2d.plotting: the three-panel figure shows the trajectory's own numbers."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from quad2d import Params, simulate  # noqa: E402
from quad2d.plotting import plot_states  # noqa: E402

P = Params()
T = np.linspace(0.0, 15.0, 1000)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def traj_A():
    return simulate(np.zeros(6), [P.weight + 0.01, 0.0], T)


@pytest.fixture(scope="module")
def traj_B():
    return simulate(np.zeros(6), [P.weight + 0.5, 5e-5], T, stop_below_ground=True)


def lines_by_label(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_three_panels_each_with_a_twin_sharing_time(traj_A):
    fig = plot_states(traj_A)
    assert len(fig.axes) == 6
    main, twins = fig.axes[:3], fig.axes[3:]
    for ax, twin in zip(main, twins):
        # a twin has the same position and shares the x axis with its panel
        assert np.allclose(ax.get_position().bounds, twin.get_position().bounds)
        assert twin.get_shared_x_axes().joined(ax, twin)
    assert main[0].get_shared_x_axes().joined(main[0], main[2])
    assert [ax.get_title(loc="left") for ax in main] == ["Positions", "Velocities", "Inputs"]
    assert tuple(fig.get_size_inches()) == (9.0, 7.0)


def test_line_data_are_the_trajectory_columns(traj_B):
    fig = plot_states(traj_B)
    main, twins = fig.axes[:3], fig.axes[3:]
    expected = [
        (main[0], "$y$", traj_B.y),
        (main[0], "$z$", traj_B.z),
        (twins[0], r"$\phi$", traj_B.phi),
        (main[1], r"$\dot y$", traj_B.y_dot),
        (main[1], r"$\dot z$", traj_B.z_dot),
        (twins[1], r"$\dot\phi$", traj_B.phi_dot),
        (main[2], "$u_1$", traj_B.u1),
        (twins[2], "$u_2$", traj_B.u2),
    ]
    for ax, label, column in expected:
        line = lines_by_label(ax)[label]
        np.testing.assert_array_equal(line.get_xdata(), traj_B.t)
        np.testing.assert_array_equal(line.get_ydata(), column)
    # B stops at the ground, so the time axis ends there, with a tick each second
    assert main[2].get_xlim() == (0.0, traj_B.t[-1])
    ticks = main[2].get_xticks()
    np.testing.assert_allclose(np.diff(ticks), 1.0)


def test_one_legend_per_panel_naming_left_and_right_quantities(traj_A):
    fig = plot_states(traj_A)
    labels = [[t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes[:3]]
    assert labels == [
        ["$y$", "$z$", r"$\phi$"],
        [r"$\dot y$", r"$\dot z$", r"$\dot\phi$"],
        ["$u_1$", "$u_2$"],
    ]


def test_u2_is_readable_next_to_u1(traj_B):
    # u2 is 5e-5 N next to u1 of about 8 N: on its own axis it spans a visible
    # part of the panel instead of lying flat on zero.
    fig = plot_states(traj_B)
    lo, hi = fig.axes[5].get_ylim()
    assert lo < traj_B.u2[0] < hi and hi - lo < 1e-3
    lo1, hi1 = fig.axes[2].get_ylim()
    assert lo1 <= 0.0 < traj_B.u1[0] < hi1
    # the two constant lines are at different heights of the panel
    height_u1 = (traj_B.u1[0] - lo1) / (hi1 - lo1)
    height_u2 = (traj_B.u2[0] - lo) / (hi - lo)
    assert abs(height_u1 - height_u2) > 0.1


def test_reference_drawn_dashed_on_each_state(traj_B):
    ref = simulate(np.zeros(6), [P.weight + 0.5, 5e-5], T, method="rk4")
    fig = plot_states(traj_B, reference=ref.x, reference_label="RK4")
    n = len(traj_B)
    dashed = [line for ax in fig.axes for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(dashed) == 6
    ydata = sorted((tuple(line.get_ydata()[:3]) for line in dashed))
    assert ydata == sorted(tuple(ref.x[:3, k]) for k in range(6))
    for line in dashed:
        assert len(line.get_xdata()) == n  # the full-grid reference is cut at the crash
    assert "RK4" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_reference_trajectory_keeps_its_own_times(traj_A):
    coarse = simulate(np.zeros(6), [P.weight + 0.01, 0.0], np.linspace(0, 15, 31))
    fig = plot_states(traj_A, reference=coarse)
    z_ref = lines_by_label(fig.axes[0])["$z$ (reference)"]
    np.testing.assert_array_equal(z_ref.get_xdata(), coarse.t)
    np.testing.assert_array_equal(z_ref.get_ydata(), coarse.z)


def test_title_and_given_figure(traj_A):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 5))
    out = plot_states(traj_A, title="Scenario A", fig=fig)
    assert out is fig
    assert fig.get_suptitle() == "Scenario A"


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((1000, 6)),  # states without times: not a Trajectory
        "trajectory",
    ],
)
def test_not_a_trajectory_raises(bad):
    with pytest.raises(ValueError, match="quad2d.Trajectory"):
        plot_states(bad)


def test_batch_and_empty_trajectories_raise():
    batch = simulate(np.zeros((3, 6)), [P.weight, 0.0], T[:10])
    with pytest.raises(ValueError, match=r"shape \(n, 6\)"):
        plot_states(batch)
    empty = simulate([0, -1.0, 0, 0, 0, 0], [P.weight, 0.0], T[:10], stop_below_ground=True)
    assert len(empty) == 0
    with pytest.raises(ValueError, match="no samples"):
        plot_states(empty)


@pytest.mark.parametrize("bad_ref", [np.zeros((999, 6)), np.zeros((1000, 5)), [["a"] * 6]])
def test_bad_reference_raises(traj_A, bad_ref):
    with pytest.raises(ValueError, match="reference"):
        plot_states(traj_A, reference=bad_ref)


def test_bad_figure_raises(traj_A):
    with pytest.raises(ValueError, match="Figure"):
        plot_states(traj_A, fig="not a figure")
    used = plt.figure()
    used.add_subplot()
    with pytest.raises(ValueError, match="empty"):
        plot_states(traj_A, fig=used)


def test_importing_quad2d_does_not_import_matplotlib():
    import os
    import subprocess
    import sys

    import quad2d

    root = os.path.dirname(os.path.dirname(quad2d.__file__))
    env = dict(os.environ, PYTHONPATH=root)
    code = "import sys, quad2d; print('matplotlib' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.strip() == "False"
