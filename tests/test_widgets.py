"""Python side of the animation widget and the explorer (the browser side is tested over the built site)."""

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("anywidget")
pytest.importorskip("ipywidgets")

import quad2d  # noqa: E402
from quad2d.widgets import Explorer, QuadAnimation, animate  # noqa: E402
from quad2d.widgets.animation import AUTO_FIT_EXTENT, trajectory_payload  # noqa: E402

P = quad2d.Params()
T = np.linspace(0, 15, 1000)


@pytest.fixture(scope="module")
def climb():
    """The post's scenario A: slightly more thrust than the weight, no torque."""
    return quad2d.simulate(np.zeros(6), [P.weight + 0.01, 0.0], T)


@pytest.fixture(scope="module")
def flip():
    """The post's scenario B: a small constant torque, stopped at the ground."""
    return quad2d.simulate(np.zeros(6), [P.weight + 0.5, 5e-5], T, stop_below_ground=True)


def _record_messages(widget):
    sent = []
    widget._send = lambda msg, buffers=None: sent.append(msg)
    return sent


# ---------------------------------------------------------------- payload


@pytest.mark.parametrize("name", ["climb", "flip"])
def test_payload_round_trips_the_trajectory(name, request):
    traj = request.getfixturevalue(name)
    data = animate(traj).trajectory
    assert len(data["t"]) == len(traj)
    np.testing.assert_allclose(data["t"], traj.t, rtol=0, atol=5.1e-5)
    assert np.all(np.diff(data["t"]) > 0), "rounded times must stay increasing"
    np.testing.assert_allclose(data["y"], traj.y, rtol=0, atol=5.1e-5)
    np.testing.assert_allclose(data["z"], traj.z, rtol=0, atol=5.1e-5)
    np.testing.assert_allclose(data["phi"], traj.phi, rtol=0, atol=5.1e-5)
    assert data["event"] == traj.event
    # every entry is a plain float (JSON number), not a NumPy scalar
    assert all(type(v) is float for key in ("t", "y", "z", "phi", "F1", "F2") for v in data[key])


def test_thrusts_match_the_trajectory(flip):
    data = animate(flip).trajectory
    F1, F2 = flip.thrusts
    atol = 0.51e-5 * P.weight
    np.testing.assert_allclose(data["F1"], F1, rtol=0, atol=atol)
    np.testing.assert_allclose(data["F2"], F2, rtol=0, atol=atol)
    # u2 = 5e-5 N survives the rounding: F1 - F2 = u2, so the +y rotor pushes harder
    np.testing.assert_allclose(np.subtract(data["F1"], data["F2"]), 5e-5, atol=2 * atol)


def test_thrust_per_input_table():
    u = np.column_stack([np.linspace(6.0, 9.0, 50), np.linspace(-1e-4, 1e-4, 50)])
    traj = quad2d.simulate(np.zeros(6), u, np.linspace(0, 1, 50))
    data = trajectory_payload(traj)
    np.testing.assert_allclose(np.add(data["F1"], data["F2"]), u[:, 0], atol=1e-4)
    np.testing.assert_allclose(np.subtract(data["F1"], data["F2"]), u[:, 1], atol=1e-4)


def test_arrow_scale_comes_from_the_params():
    params = quad2d.Params(m=1.2, l=0.3)
    traj = quad2d.simulate(np.zeros(6), [params.weight, 0.0], np.linspace(0, 1, 20), params=params)
    anim = animate(traj)
    assert anim.l == pytest.approx(0.3)
    assert anim.weight == pytest.approx(1.2 * params.g)
    # hover: each rotor carries half the weight, drawn as an arrow of length l
    np.testing.assert_allclose(anim.trajectory["F1"], params.weight / 2, atol=1e-4)
    np.testing.assert_allclose(anim.trajectory["z"], 0.0, atol=1e-9)


def test_widget_state_is_small(climb, flip):
    for traj in (climb, flip):
        anim = animate(traj)
        state = json.dumps(anim.get_state())
        assert len(state) < 100_000, f"widget state of {len(state)} bytes"
        # the data is most of it, and each number is short
        data = json.dumps(anim.trajectory)
        assert len(data) / (6 * len(traj)) < 9.5


# ------------------------------------------------------------------- view


def test_auto_view_fits_the_climb_and_follows_the_flip(climb, flip):
    a = animate(climb)
    b = animate(flip)
    assert (a.view, b.view) == ("auto", "auto")
    assert a.effective_view == "fit"
    assert b.effective_view == "follow"
    # the rule behind it: the climb stays within the fit extent, the flip goes far left
    assert np.ptp(climb.z) < AUTO_FIT_EXTENT < -flip.y[-1]


def test_explicit_view_overrides_auto(flip):
    anim = animate(flip, view="fit")
    assert anim.effective_view == "fit"
    anim.view = "follow"
    assert anim.effective_view == "follow"


# --------------------------------------------------------- set_trajectory


def test_set_trajectory_replaces_the_data_in_one_message(climb, flip):
    anim = animate(climb)
    sent = _record_messages(anim)
    anim.set_trajectory(flip)
    assert len(sent) == 1
    assert sent[0]["method"] == "update"
    assert len(sent[0]["state"]["trajectory"]["t"]) == len(flip) == len(anim.trajectory["t"])
    assert anim.trajectory["event"] == "ground"
    assert anim.trajectory["y"][-1] == pytest.approx(flip.y[-1], abs=1e-4)
    assert anim.effective_view == "follow"


def test_set_trajectory_sends_new_params_with_the_data(climb):
    params = quad2d.Params(l=0.25)
    other = quad2d.simulate(np.zeros(6), [params.weight, 0.0], np.linspace(0, 2, 30), params=params)
    anim = animate(climb)
    sent = _record_messages(anim)
    anim.set_trajectory(other)
    assert len(sent) == 1
    assert sent[0]["state"]["l"] == pytest.approx(0.25)
    assert len(sent[0]["state"]["trajectory"]["t"]) == 30


def test_empty_widget_then_trajectory(climb):
    anim = QuadAnimation()
    assert anim.trajectory == {}
    anim.set_trajectory(climb)
    assert len(anim.trajectory["z"]) == len(climb)


# ------------------------------------------------------------- bad inputs


def test_not_a_trajectory_raises(climb):
    with pytest.raises(ValueError, match="quad2d.Trajectory"):
        animate(climb.x)
    with pytest.raises(ValueError, match="quad2d.Trajectory"):
        animate(None)
    with pytest.raises(ValueError, match="quad2d.Trajectory"):
        QuadAnimation().set_trajectory({"t": [0.0]})


def test_batch_raises_with_a_hint():
    x0 = np.zeros((3, 6))
    batch = quad2d.simulate(x0, [P.weight, 0.0], np.linspace(0, 1, 10))
    with pytest.raises(ValueError, match=r"one vehicle.*\(n, 6\).*batch of 3"):
        animate(batch)


def test_empty_trajectory_raises():
    below = quad2d.simulate([0, -1, 0, 0, 0, 0], [P.weight, 0.0], np.linspace(0, 1, 10),
                            stop_below_ground=True)
    assert len(below) == 0
    with pytest.raises(ValueError, match="no samples"):
        animate(below)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"view": "zoom"}, "view must be one of"),
        ({"speed": 0.0}, "speed must be a finite positive"),
        ({"speed": float("nan")}, "speed must be a finite positive"),
        ({"trail": -1.0}, "trail must be a finite positive"),
        ({"height": 10}, "height must be between"),
        ({"width": 640.5}, "width must be an integer"),
        ({"title": 3}, "title must be a string"),
        ({"autoplay": "yes"}, "autoplay must be True or False"),
    ],
)
def test_bad_options_raise(climb, kwargs, match):
    with pytest.raises(ValueError, match=match):
        animate(climb, **kwargs)


def test_bad_trait_assignment_raises_value_error(climb):
    anim = animate(climb)
    with pytest.raises(ValueError, match="view must be one of"):
        anim.view = "sideways"
    with pytest.raises(ValueError, match="speed"):
        anim.speed = -2.0
    assert (anim.view, anim.speed) == ("auto", 1.0)


# ------------------------------------------------------------- front end


def test_front_end_source_is_shipped():
    esm = QuadAnimation._esm
    assert "export default" in esm and "render" in esm
    assert '"Play"' in esm and '"Pause"' in esm and "aria-label" in esm
    for hook in ("quad2d-player", "quad2d-scene", "quad2d-chart", "quad2d-scrub",
                 "dataset.frame", "dataset.nframes", "requestAnimationFrame",
                 "change:trajectory", "devicePixelRatio"):
        assert hook in esm, hook
    assert "import " not in esm.split("export default")[0].replace("imports", ""), "no imports"
    assert "http" not in esm, "no network access"
    assert ".quad2d-player" in QuadAnimation._css


def test_import_quad2d_does_not_import_widget_libraries():
    code = "import sys, quad2d; print(any(m in sys.modules for m in ('anywidget', 'ipywidgets', 'matplotlib')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------- explorer


def test_explorer_update_follows_u1():
    ex = Explorer(duration=5.0, n=400)
    assert isinstance(ex, type(ex.widget)) and ex.animation in ex.children
    before = list(ex.animation.trajectory["z"])
    ex.u1_slider.value = P.weight + 0.5  # the callback re-simulates
    after = ex.animation.trajectory["z"]
    assert after != before
    expected = quad2d.simulate(np.zeros(6), [P.weight + 0.5, 0.0], np.linspace(0, 5, 400))
    np.testing.assert_allclose(after, expected.z, atol=5.1e-5)
    assert ex.trajectory.u1[0] == pytest.approx(P.weight + 0.5)


def test_explorer_hover_button_holds_height():
    ex = Explorer(u1=P.weight + 1.0, duration=3.0, n=100)
    assert ex.animation.trajectory["z"][-1] > 1.0
    ex.hover_button.click()
    assert ex.u1_slider.value == pytest.approx(P.weight)
    np.testing.assert_allclose(ex.animation.trajectory["z"], 0.0, atol=1e-9)


def test_explorer_controls_reach_simulate():
    ex = Explorer(u1=P.weight + 0.5, u2=5e-5, duration=15.0, n=1000, stop_below_ground=True)
    assert ex.trajectory.event == "ground"
    assert "Below ground" in ex.status.value
    assert len(ex.animation.trajectory["t"]) == len(ex.trajectory) < 1000
    ex.ground_checkbox.value = False
    assert ex.trajectory.event is None and len(ex.animation.trajectory["t"]) == 1000
    euler_y = ex.trajectory.y[-1]
    ex.method_dropdown.value = "rk4"
    assert ex.trajectory.method == "rk4"
    assert ex.trajectory.y[-1] != pytest.approx(euler_y, abs=1e-3)
    ex.duration_slider.value = 4.0
    assert ex.animation.trajectory["t"][-1] == pytest.approx(4.0)


def test_explorer_update_returns_the_shown_run():
    ex = Explorer(duration=2.0, n=50)
    sent = _record_messages(ex.animation)
    traj = ex.update()
    assert traj is ex.trajectory
    assert sent == [], "an unchanged run sends nothing"
    ex.u2_slider.value = 1e-4
    assert len(sent) == 1, "one control change, one message"
    np.testing.assert_allclose(sent[0]["state"]["trajectory"]["phi"], ex.trajectory.phi, atol=5.1e-5)
    assert ex.trajectory.phi[-1] > 0, "u2 > 0 turns the vehicle counter-clockwise"


def test_explorer_slider_ranges_bracket_the_weight():
    ex = Explorer()
    assert ex.u1_slider.min == pytest.approx(0.5 * P.weight)
    assert ex.u1_slider.max == pytest.approx(1.5 * P.weight)
    assert ex.u1_slider.value == pytest.approx(P.weight + 0.01)
    assert ex.u2_slider.min < 0 < ex.u2_slider.max
    assert list(ex.method_dropdown.options) == list(quad2d.ALL_METHODS)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"params": {"m": 1.0}}, "params must be a quad2d.Params"),
        ({"method": "leapfrog"}, "method must be one of"),
        ({"duration": 0.0}, "duration must be positive"),
        ({"n": 1}, "n must be an integer"),
        ({"u1": float("inf")}, "u1 must be a finite number"),
        ({"x0": [0, 0, 0]}, r"x0 must have shape \(6,\)"),
    ],
)
def test_explorer_bad_inputs_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Explorer(**kwargs)
