"""Python side of the animation widget and the explorer (the browser side is tested over the built site)."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("anywidget")
pytest.importorskip("ipywidgets")

import quad2d  # noqa: E402
import quad2d.widgets  # noqa: E402
from quad2d.widgets import Explorer, QuadAnimation, animate  # noqa: E402
from quad2d.widgets.animation import (  # noqa: E402
    AUTO_FIT_EXTENT,
    BAND_PERCENTILES,
    MAX_FRAMES,
    MAX_VEHICLES,
    trajectory_payload,
    unpack,
)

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


# ------------------------------------------------------------------ batch


@pytest.fixture(scope="module")
def tilted_cloud():
    """Scenario B for 1000 vehicles whose initial tilt and velocity are uncertain (vehicle 0 nominal)."""
    rng = np.random.default_rng(7)
    x0 = np.zeros((1000, 6))
    x0[1:, 2] = rng.normal(0.0, 0.02, 999)  # phi, rad
    x0[1:, 3:5] = rng.normal(0.0, 0.1, (999, 2))  # y_dot, z_dot, m/s
    return quad2d.simulate(x0, [P.weight + 0.5, 5e-5], T, method="rk4")


@pytest.fixture(scope="module")
def hover_cloud():
    """300 vehicles at hover thrust, 1 m up, with small initial tilts: they drift apart sideways."""
    rng = np.random.default_rng(3)
    x0 = np.zeros((300, 6))
    x0[:, 1] = 1.0
    x0[:, 2] = rng.normal(0.0, 0.01, 300)
    return quad2d.simulate(x0, [P.weight, 0.0], np.linspace(0, 5, 500), method="rk4")


def _frames(n, max_frames):
    return np.unique(np.round(np.linspace(0, n - 1, max_frames)).astype(int))


def test_batch_is_thinned_to_the_defaults(tilted_cloud):
    data = animate(tilted_cloud).trajectory
    assert len(data["t"]) == MAX_FRAMES < len(tilted_cloud)
    assert data["t"][0] == 0.0 and data["t"][-1] == pytest.approx(15.0)
    assert np.all(np.diff(data["t"]) > 0)
    batch = data["batch"]
    assert batch["n_vehicles"] == 1000
    assert len(batch["shown"]) == MAX_VEHICLES
    assert 0 not in batch["shown"], "the highlighted vehicle is drawn in full, not faded"
    gaps = np.diff(batch["shown"])
    assert gaps.min() >= 9 and gaps.max() <= 11, "the faded vehicles are spread over the whole batch"


def test_batch_paths_survive_the_packing(tilted_cloud):
    data = animate(tilted_cloud).trajectory
    idx = _frames(len(tilted_cloud), MAX_FRAMES)
    np.testing.assert_allclose(data["t"], tilted_cloud.t[idx], atol=5.1e-5)
    shown = data["batch"]["shown"]
    for j, name in enumerate(("y", "z", "phi")):
        packed = data["batch"][name]
        exact = tilted_cloud.x[idx][:, shown, j].T  # (M, frames)
        decoded = unpack(packed).reshape(exact.shape)
        step = (packed["hi"] - packed["lo"]) / 65535
        assert packed["lo"] == exact.min() and packed["hi"] == exact.max()
        assert np.max(np.abs(decoded - exact)) <= 0.5 * step * (1 + 1e-9)
    # the vehicles really spread: hundreds of metres between the extreme landing sites
    assert data["batch"]["y"]["hi"] - data["batch"]["y"]["lo"] > 100


def test_packing_is_little_endian_uint16_base64():
    traj = quad2d.simulate(np.zeros((3, 6)), [P.weight, 0.0], np.linspace(0, 1, 2))
    x = traj.x.copy()
    x[:, 1:, 0] = [[0.0, 0.0], [2.0, 1.0]]  # y of vehicles 1 and 2 at both samples
    packed = trajectory_payload(quad2d.Trajectory(t=traj.t, x=x, u=traj.u, event=None))["batch"]["y"]
    assert packed == {"lo": 0.0, "hi": 2.0, "data": "AAD//wAAAIA="}  # codes 0, 65535, 0, 32768
    np.testing.assert_allclose(unpack(packed), [0.0, 2.0, 0.0, 1.0], atol=2 / 65535)


def test_highlight_picks_the_drawn_run(tilted_cloud):
    idx = _frames(len(tilted_cloud), MAX_FRAMES)
    k = 17
    one = animate(tilted_cloud, highlight=k).trajectory
    assert one["highlight"] == k and k not in one["batch"]["shown"]
    np.testing.assert_allclose(one["y"], tilted_cloud.y[idx, k], atol=5.1e-5)
    np.testing.assert_allclose(one["phi"], tilted_cloud.phi[idx, k], atol=5.1e-5)
    F1, F2 = tilted_cloud.thrusts
    np.testing.assert_allclose(np.subtract(one["F1"], one["F2"]), 5e-5, atol=1e-4)
    np.testing.assert_allclose(one["F1"], F1[idx, k], atol=1e-4)
    mean = animate(tilted_cloud, highlight="mean").trajectory
    assert mean["highlight"] == "mean"
    np.testing.assert_allclose(mean["z"], tilted_cloud.z[idx].mean(axis=1), atol=5.1e-5)
    assert len(mean["batch"]["shown"]) == MAX_VEHICLES
    none = animate(tilted_cloud, highlight=None).trajectory
    assert none["highlight"] is None
    assert none["y"] == mean["y"], "with nothing highlighted the mean path still steers the camera"


def test_band_holds_percentiles_of_all_vehicles(tilted_cloud, hover_cloud):
    data = animate(tilted_cloud).trajectory
    idx = _frames(len(tilted_cloud), MAX_FRAMES)
    band = data["batch"]["band"]
    assert band["percentiles"] == list(BAND_PERCENTILES)
    for j, name in enumerate(("y", "z", "phi")):
        expected = np.percentile(tilted_cloud.x[idx][:, :, j], BAND_PERCENTILES, axis=1)
        np.testing.assert_allclose(band[name], expected, atol=5.1e-4)
        assert np.all(np.array(band[name][0]) <= np.array(band[name][1]))
    # Physics: all start at the same place, so the height band starts closed and opens up.
    z_lo, z_hi = np.array(band["z"])
    assert z_hi[0] - z_lo[0] == 0.0 and z_hi[-1] - z_lo[-1] > 10.0
    # At hover thrust the tilt stays as it started (no torque) and the sideways spread grows.
    hover = animate(hover_cloud).trajectory["batch"]["band"]
    phi_width = np.subtract(hover["phi"][1], hover["phi"][0])
    np.testing.assert_allclose(phi_width, phi_width[0], atol=2e-3)
    y_width = np.subtract(hover["y"][1], hover["y"][0])
    assert y_width[0] == 0.0 and np.all(np.diff(y_width) >= -1e-3) and y_width[-1] > 1.0


def test_batch_state_stays_small_whatever_n_and_N(tilted_cloud):
    sizes = []
    for traj in (tilted_cloud, quad2d.simulate(np.zeros((3000, 6)), [P.weight + 0.5, 5e-5],
                                                np.linspace(0, 15, 3000), method="rk4")):
        anim = animate(traj)
        sizes.append(len(json.dumps(anim.get_state())))
    assert max(sizes) < 400_000, sizes
    # 100 vehicles x 300 samples x (y, z, phi) at 16 bits, in base64: the bulk, whatever N and n
    assert len(json.dumps(animate(tilted_cloud).trajectory["batch"])) < 100 * 300 * 3 * 2 * 4 / 3 + 40_000
    fewer = len(json.dumps(animate(tilted_cloud, max_vehicles=20, max_frames=100).get_state()))
    assert fewer < 80_000


def test_small_batch_is_kept_whole():
    x0 = np.zeros((3, 6))
    x0[:, 0] = [0.0, 1.0, 2.0]
    batch = quad2d.simulate(x0, [P.weight, 0.0], np.linspace(0, 1, 50))
    data = trajectory_payload(batch)
    assert len(data["t"]) == 50 and data["batch"]["shown"] == [1, 2]
    assert trajectory_payload(batch, highlight=1)["batch"]["shown"] == [0, 2]
    assert trajectory_payload(batch, highlight="mean")["batch"]["shown"] == [0, 1, 2]
    alone = trajectory_payload(batch, max_vehicles=0)
    assert alone["batch"]["shown"] == [] and alone["batch"]["y"]["data"] == ""
    # at hover thrust nobody moves: every faded vehicle stays where it started
    y = unpack(data["batch"]["y"]).reshape(2, 50)
    np.testing.assert_allclose(y, [[1.0] * 50, [2.0] * 50])


def test_single_run_payload_has_no_batch_part(climb):
    data = animate(climb).trajectory
    assert "batch" not in data and "highlight" not in data
    assert len(data["t"]) == len(climb), "a single run keeps every sample by default"
    thinned = animate(climb, max_frames=100).trajectory
    assert len(thinned["t"]) == 100 and thinned["t"][-1] == pytest.approx(15.0)
    np.testing.assert_allclose(thinned["z"], climb.z[_frames(1000, 100)], atol=5.1e-5)


def test_auto_view_of_a_batch_looks_at_every_path():
    x0 = np.zeros((2, 6))
    x0[1, 3] = 2.0  # vehicle 1 drifts sideways at 2 m/s, vehicle 0 hovers
    batch = quad2d.simulate(x0, [P.weight, 0.0], np.linspace(0, 5, 100))
    assert animate(batch, highlight=0).effective_view == "follow"
    assert animate(batch, highlight=0, max_vehicles=0).effective_view == "fit"


def test_set_trajectory_switches_between_batch_and_single(climb, hover_cloud):
    anim = animate(climb)
    sent = _record_messages(anim)
    anim.set_trajectory(hover_cloud, highlight="mean", max_vehicles=10)
    assert len(sent) == 1 and len(sent[0]["state"]["trajectory"]["batch"]["shown"]) == 10
    anim.set_trajectory(climb)
    assert "batch" not in anim.trajectory and len(sent) == 2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"highlight": 3}, r"highlight must be a vehicle index 0 \.\.\. 2"),
        ({"highlight": -1}, "highlight must be a vehicle index"),
        ({"highlight": "median"}, "highlight must be"),
        ({"highlight": True}, "highlight must be"),
        ({"max_vehicles": -1}, "max_vehicles must be a whole number >= 0"),
        ({"max_vehicles": 2.5}, "max_vehicles must be a whole number"),
        ({"max_frames": 1}, "max_frames must be a whole number >= 2"),
    ],
)
def test_bad_batch_options_raise(kwargs, match):
    batch = quad2d.simulate(np.zeros((3, 6)), [P.weight, 0.0], np.linspace(0, 1, 10))
    with pytest.raises(ValueError, match=match):
        animate(batch, **kwargs)


def test_batch_with_mismatched_inputs_raises():
    batch = quad2d.simulate(np.zeros((3, 6)), [P.weight, 0.0], np.linspace(0, 1, 10))
    broken = quad2d.Trajectory(t=batch.t, x=batch.x, u=batch.u[:, 0], event=None)
    with pytest.raises(ValueError, match=r"u must have shape \(10, 3, 2\)"):
        animate(broken)
    with pytest.raises(ValueError, match=r"\(n, N, 6\)"):
        animate(quad2d.Trajectory(t=batch.t, x=batch.x[:, :, :4], u=batch.u, event=None))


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


@pytest.mark.parametrize(
    "traits, match",
    [
        ({"speed": "2"}, r"speed must be a finite positive number \(playback rate\), got '2'"),
        ({"trail": "1"}, "trail must be a finite positive number"),
        ({"l": [0.5]}, "l must be a finite positive number"),
        ({"height": "360"}, "height must be an integer number of px"),
        ({"width": True}, "width must be an integer number of px"),
        ({"view": 3}, "view must be one of"),
        ({"title": 3}, "title must be a string"),
        ({"autoplay": 1}, "autoplay must be True or False"),
    ],
)
def test_wrong_trait_types_raise_a_value_error(traits, match):
    with pytest.raises(ValueError, match=match):
        QuadAnimation(**traits)
    anim = QuadAnimation()
    with pytest.raises(ValueError, match=match):
        setattr(anim, *next(iter(traits.items())))


def test_traits_keep_their_types(climb):
    anim = animate(climb, speed=2, trail=3, height=400)
    assert (anim.speed, anim.trail, anim.height) == (2.0, 3.0, 400)
    assert type(anim.speed) is float and type(anim.height) is int


@pytest.mark.parametrize(
    "t, match",
    [
        ([0.0, 1.0, 1.0], r"t must be strictly increasing.*t\[1\] = 1.0 is followed by t\[2\] = 1.0"),
        ([0.0, 2.0, 1.0], "t must be strictly increasing"),
        ([0.0, float("nan"), 2.0], "t must be a 1-D array of finite times"),
    ],
)
def test_animate_names_a_bad_time_grid(climb, t, match):
    bad = quad2d.Trajectory(t=np.array(t), x=climb.x[:3], u=climb.u[:3], event=None)
    with pytest.raises(ValueError, match=match):
        animate(bad)


def test_payload_of_huge_finite_states_stays_finite():
    # finite states near the float limit: rounding must not turn them into inf (JSON has no inf)
    t = np.linspace(0, 1, 4)
    x = np.zeros((4, 6))
    x[:, 0] = [0.0, 1.8e304, -1e308, 1.7e308]
    x[:, 1] = [0.12345678, 2.0e305, 3.0, 1e16 + 0.5]
    single = quad2d.Trajectory(t=t, x=x, u=np.full((4, 2), [P.weight, 0.0]), event=None)
    data = trajectory_payload(single)
    json.dumps(data, allow_nan=False)
    assert data["y"] == [0.0, 1.8e304, -1e308, 1.7e308]
    assert data["z"][0] == 0.1235 and data["z"][1] == 2.0e305 and data["z"][3] == 1e16 + 0.5
    xb = np.stack([x, x, x / 2], axis=1)  # (4, 3, 6): the sum over vehicles overflows
    batch = quad2d.Trajectory(t=t, x=xb, u=np.full((4, 3, 2), [P.weight, 0.0]), event=None)
    for highlight in (0, "mean"):
        data = trajectory_payload(batch, highlight=highlight)
        json.dumps(data, allow_nan=False)
        assert np.all(np.isfinite(data["y"]))
        for key in ("y", "z"):
            packed = data["batch"][key]
            assert np.all(np.isfinite(unpack(packed)))
            shown = data["batch"]["shown"]
            np.testing.assert_allclose(unpack(packed), xb[:, shown, "yz".index(key)].T.ravel(),
                                       rtol=0, atol=packed["hi"] / 65535 - packed["lo"] / 65535)
    mean = trajectory_payload(batch, highlight="mean")
    exact = (xb[:, :, 0].astype(np.longdouble).sum(axis=1) / 3).astype(float)  # wider exponent range
    np.testing.assert_allclose(mean["y"], exact, rtol=1e-12)


def test_thrusts_beyond_the_float_range_are_refused():
    t = np.linspace(0, 1, 3)
    u = np.array([[1e308, 1e308]] * 3)  # F1 = (u1 + u2) / 2 overflows
    traj = quad2d.Trajectory(t=t, x=np.zeros((3, 6)), u=u, event=None)
    with pytest.raises(ValueError, match="rotor thrust F1"):
        trajectory_payload(traj)


# ------------------------------------------------------------- front end


NODE = shutil.which("node")
READ_PAYLOAD = Path(__file__).parent / "js" / "read_payload.mjs"


def _player_reads(payload, l=P.l, times=()):
    """What the front end (player.js, run by Node) makes of a payload."""
    if NODE is None:
        pytest.fail("Node.js is needed to test the player's JavaScript (it also installs the vendored JS)")
    message = json.dumps({"payload": payload, "l": l, "times": list(times), "source": QuadAnimation._esm},
                         allow_nan=False)
    out = subprocess.run([NODE, str(READ_PAYLOAD)], input=message, capture_output=True, text=True,
                         timeout=60, check=True)
    return json.loads(out.stdout)


def test_the_shipped_front_end_is_player_js_without_its_comments():
    source = (Path(quad2d.widgets.__file__).parent / "player.js").read_text(encoding="utf-8")
    code = [line.strip() for line in source.splitlines() if line.strip() and not line.strip().startswith("//")]
    assert QuadAnimation._esm.splitlines() == code
    assert len(QuadAnimation._esm) < 0.8 * len(source), "a page carries one copy per animation"
    assert ".quad2d-player" in QuadAnimation._css
    # the cross-language tests below run the shipped text, which keeps every export
    seen = _player_reads(trajectory_payload(quad2d.simulate(np.zeros(6), [P.weight, 0.0], np.linspace(0, 1, 3))))
    assert seen["n"] == 3 and seen["ground"]


def test_player_reads_the_payload_as_python_wrote_it(flip):
    data = animate(flip).trajectory
    times = [0.0, 3.3, float(flip.t[-1])]
    seen = _player_reads(data, times=times)
    assert seen["n"] == len(flip)
    assert seen["view"] == "follow"
    for time, state in zip(times, seen["states"]):
        for key in ("y", "z", "phi"):
            expected = np.interp(time, flip.t, getattr(flip, key))
            assert state[key] == pytest.approx(expected, abs=1e-4), (time, key)
    assert seen["bounds"]["ymin"] == pytest.approx(flip.y.min(), abs=1e-4)
    assert seen["bounds"]["zmax"] == pytest.approx(flip.z.max(), abs=1e-4)


def test_player_unpacks_a_batch_as_python_does(tilted_cloud):
    data = animate(tilted_cloud, max_vehicles=20, max_frames=50).trajectory
    seen = _player_reads(data)
    assert seen["cloud"]["m"] == 20 and seen["cloud"]["total"] == 1000
    for key in ("y", "z", "phi"):
        np.testing.assert_allclose(seen["cloud"][key], unpack(data["batch"][key]), rtol=1e-12, atol=1e-12)


def _lowest_drawn_point(traj):
    """Lowest of C and both arm ends over the samples, m (numpy, independent of the player)."""
    return float(np.min(traj.z - traj.params.l * np.abs(np.sin(traj.phi))))


def test_the_player_draws_no_ground_that_the_vehicle_goes_through():
    t = np.linspace(0, 3, 301)
    start = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    runs = {
        "falls through z = 0": quad2d.simulate(start, [0.0, 0.0], t),
        "lands on the ground": quad2d.simulate(start, [0.0, 0.0], t, ground=True),
        "stopped at the ground": quad2d.simulate(start, [0.0, 0.0], t, stop_below_ground=True),
        "hovers": quad2d.simulate(start, [P.weight, 0.0], t),
        # C stays above 0.3 m, but an arm end dips below the ground as the vehicle turns
        "turns low": quad2d.Trajectory(t=t, x=np.column_stack([0 * t, 0.3 + 0 * t, 0.5 * t, 0 * t, 0 * t, 0 * t + 0.5]),
                                       u=np.full((t.size, 2), [P.weight, 0.0]), event=None),
    }
    for name, traj in runs.items():
        shown = _player_reads(animate(traj).trajectory, l=traj.params.l)["ground"]
        assert shown == (_lowest_drawn_point(traj) >= -1e-3), name
    assert not _player_reads(animate(runs["falls through z = 0"]).trajectory)["ground"]
    assert not _player_reads(animate(runs["turns low"]).trajectory)["ground"]
    assert _player_reads(animate(runs["lands on the ground"]).trajectory)["ground"]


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


def test_explorer_status_line_has_no_negative_zero():
    # a hair less thrust than the weight, no ground: z ends a few micrometres below zero
    ex = Explorer(u1=P.weight - 1e-5, u2=-1e-9, duration=1.0, n=50, stop_below_ground=False)
    assert -0.005 < ex.trajectory.z[-1] < 0 and -0.0005 < ex.trajectory.phi[-1] < 0
    assert "z = 0.00 m" in ex.status.value and "phi = 0.000 rad" in ex.status.value
    assert "-0.0" not in ex.status.value
    ex.u1_slider.value = P.weight - 0.8  # a real descent keeps its sign
    assert "z = -0." in ex.status.value


# ------------------------------------------------------------------- race

from quad2d.plotting import PALETTE, style  # noqa: E402
from quad2d.race import builtin_track, follow, make_track  # noqa: E402
from quad2d.widgets import animate_race  # noqa: E402
from quad2d.widgets.racing import MAX_RACE_FRAMES, race_payload  # noqa: E402

LOOP = builtin_track("loop")
THETA0 = 0.3  # rad before the first gate, where the racers start on their ellipse


def _ellipse_run(period, dt, laps=1.1, params=P):
    """A vehicle flown by hand round the loop track's ellipse y = 3 sin(theta), z = 3 - 1.8 cos(theta).

    theta = 0, pi/2, pi, 3 pi/2 are the centres of the loop's four gates, each
    crossed along its normal; theta grows at 2 pi / period (rad/s) from -THETA0,
    and the arm lies along the velocity, so it passes the openings end on.
    Gate k is passed at t = (k pi/2 + THETA0) / omega.
    """
    omega = 2 * np.pi / period
    t = np.arange(0.0, laps * period + dt / 2, dt)
    theta = -THETA0 + omega * t
    y, z = 3 * np.sin(theta), 3 - 1.8 * np.cos(theta)
    vy, vz = 3 * omega * np.cos(theta), 1.8 * omega * np.sin(theta)
    phi = np.unwrap(np.arctan2(vz, vy))
    x = np.column_stack([y, z, phi, vy, vz, np.gradient(phi, t)])
    return quad2d.Trajectory(t=t, x=x, u=np.full((t.size, 2), [params.weight, 0.0]), event=None, params=params)


def _crash_run(dt=0.01):
    """Level, at the height of the loop's first gate's lower post (z = 0.7 m): it hits the post."""
    t = np.arange(0.0, 2.0 + dt / 2, dt)
    x = np.zeros((t.size, 6))
    x[:, 0], x[:, 1], x[:, 3] = -2.0 + 2.0 * t, 0.7, 2.0
    return quad2d.Trajectory(t=t, x=x, u=np.full((t.size, 2), [P.weight, 0.0]), event=None)


@pytest.fixture(scope="module")
def racers():
    return {
        "fast": _ellipse_run(2.0, 0.005),
        "slow": _ellipse_run(3.0, 0.01),
        "crash": _crash_run(),
    }


def test_race_payload_gates_match_the_track(racers):
    race = animate_race(LOOP, racers).race
    g = LOOP.arrays()
    sent = race["track"]
    assert sent["post_radius"] == LOOP.post_radius and sent["arena"] == list(LOOP.arena)
    assert len(sent["gates"]) == LOOP.n_gates == 4
    for k, gate in enumerate(sent["gates"]):
        np.testing.assert_allclose(gate["center"], g["center"][k], atol=1e-12)
        np.testing.assert_allclose(gate["normal"], g["normal"][k], atol=1e-12)
        np.testing.assert_allclose(gate["posts"], g["posts"][k], atol=1e-12)
        assert gate["width"] == LOOP.gates[k].width
        assert np.linalg.norm(gate["normal"]) == pytest.approx(1.0)


def test_race_pass_times_are_the_race_rules(racers):
    race = animate_race(LOOP, racers).race
    assert [r["name"] for r in race["racers"]] == ["fast", "slow", "crash"]
    for sent, (name, traj) in zip(race["racers"], racers.items()):
        log = follow(LOOP, traj.t, traj.x, traj.params.l)
        np.testing.assert_allclose(sent["gate_times"], log.gate_times[0], rtol=0, atol=5e-7)
        assert sent["l"] == traj.params.l
    for sent, period in zip(race["racers"][:2], (2.0, 3.0)):
        # the hand-made runs cross gate k at theta = k pi / 2, to within a sample's interpolation
        omega = 2 * np.pi / period
        expected = [(k * np.pi / 2 + THETA0) / omega for k in range(4)]
        np.testing.assert_allclose(sent["gate_times"][:4], expected, atol=2e-3)
        assert sent["lap_time"] == pytest.approx(sent["gate_times"][3], abs=1e-6)
        assert sent["crash_time"] is None
    crash = race["racers"][2]
    log = follow(LOOP, racers["crash"].t, racers["crash"].x, P.l)
    assert crash["gate_times"] == [] and crash["lap_time"] is None
    assert crash["crash_time"] == pytest.approx(float(log.crash_time[0]), abs=1e-6)
    # shown up to the end of the step in which it crashed, then held there
    assert crash["t"][-1] == pytest.approx(float(log.crash_time[0]) + 0.01, abs=1e-9)
    assert crash["y"][-1] + P.l >= -0.05 - 1e-3, "its arm reached the post (at y = 0, radius 5 cm)"


def test_race_racers_get_distinct_colours_of_the_palette(racers):
    race = animate_race(LOOP, racers).race
    colours = [r["color"] for r in race["racers"]]
    assert len(set(colours)) == 3 and set(colours) <= set(PALETTE.values())
    chosen = animate_race(LOOP, racers, colors=["sky_blue", "orange", "black"]).race
    assert [r["color"] for r in chosen["racers"]] == [PALETTE["sky_blue"], PALETTE["orange"], PALETTE["black"]]
    # or as the chapter's figures draw the racers' lines
    keyed = animate_race(LOOP, racers, colors=["open_loop", "flatness", "ppo"]).race
    assert [r["color"] for r in keyed["racers"]] == [style(k)["color"] for k in ("open_loop", "flatness", "ppo")]


def test_race_keeps_each_racers_own_time_grid_thinned(racers):
    race = animate_race(LOOP, racers, max_frames=100).race
    for sent, traj in zip(race["racers"], racers.values()):
        assert 2 < len(sent["t"]) <= 100
        assert sent["t"][0] == traj.t[0] and np.all(np.diff(sent["t"]) > 0)
        np.testing.assert_allclose(sent["y"], np.interp(sent["t"], traj.t, traj.y), atol=5.1e-4)
        np.testing.assert_allclose(sent["phi"], np.interp(sent["t"], traj.t, traj.phi), atol=5.1e-4)
    fast, slow = race["racers"][:2]
    assert fast["t"][-1] == pytest.approx(racers["fast"].t[-1]) and slow["t"][-1] == pytest.approx(racers["slow"].t[-1])
    whole = race_payload(LOOP, {"fast": racers["fast"]}, max_frames=None)["racers"][0]
    assert len(whole["t"]) == len(racers["fast"])


def test_player_reads_the_race_as_python_wrote_it(racers):
    race = animate_race(LOOP, racers).race
    times = [0.0, 0.4, 1.0, 1.63, 2.5, 3.3]
    message = json.dumps({"race": race, "times": times, "source": QuadAnimation._esm}, allow_nan=False)
    if NODE is None:
        pytest.fail("Node.js is needed to test the player's JavaScript")
    seen = json.loads(subprocess.run([NODE, str(READ_PAYLOAD)], input=message, capture_output=True, text=True,
                                     timeout=60, check=True).stdout)
    assert seen["nGates"] == 4 and seen["t0"] == 0.0
    assert seen["t1"] == pytest.approx(max(traj.t[-1] for traj in racers.values()))
    for got, sent, traj in zip(seen["racers"], race["racers"], racers.values()):
        for k, time in enumerate(times):
            # each racer on its own grid, held at its last sample
            for key in ("y", "z"):
                expected = np.interp(time, sent["t"], sent[key])
                assert got["states"][k][key] == pytest.approx(expected, abs=1e-9)
            assert got["states"][k]["held"] == (time >= sent["t"][-1])
            passed = sum(1 for s in sent["gate_times"] if s <= time)
            assert len(got["passed"][k]) == (0 if passed == 0 else (passed - 1) % 4 + 1)
            status = got["status"][k]
            if sent["lap_time"] is not None and time >= sent["lap_time"]:
                assert status == {"state": "finished", "text": f"lap {sent['lap_time']:.2f} s"}
            elif sent["crash_time"] is not None and time >= sent["crash_time"]:
                assert status == {"state": "crashed", "text": f"crashed at {sent['crash_time']:.2f} s"}
    assert seen["racers"][0]["status"][-1]["state"] == "finished"
    assert seen["racers"][2]["status"][-1]["state"] == "crashed"


def _json_bytes(value):
    return len(json.dumps(value).encode("utf-8"))


def test_race_page_stays_small():
    # the chapter's race: 3 racers over about 3 s, sampled every 5 ms (600 samples each)
    three = {f"racer {k}": _ellipse_run(3.0 + 0.1 * k, 0.005, laps=1.0) for k in range(3)}
    anim = animate_race(LOOP, three)
    size = _json_bytes(anim.race)
    assert size < 120_000, f"race payload of {size} bytes"
    assert _json_bytes(anim.get_state()) < size + 60_000, "the rest of the widget: the player's code, the style"
    # ten seconds each: thinned to MAX_RACE_FRAMES samples per racer by default
    long = {f"racer {k}": _ellipse_run(10.0 + 0.1 * k, 0.005, laps=1.0) for k in range(3)}
    race = animate_race(LOOP, long).race
    assert all(len(r["t"]) == MAX_RACE_FRAMES for r in race["racers"])
    assert _json_bytes(race) < 150_000
    whole = race_payload(LOOP, long, max_frames=None)
    assert _json_bytes(whole) > 2 * _json_bytes(race), "the thinning is what keeps it small"


def test_race_widget_is_the_one_player(racers):
    anim = animate_race(LOOP, racers, title="three", speed=0.5, height=500)
    assert isinstance(anim, QuadAnimation)
    assert anim.trajectory == {} and anim.effective_view == "fit"
    assert (anim.title, anim.speed, anim.height) == ("three", 0.5, 500)
    assert animate(racers["fast"]).race == {}, "a single run's player holds no race"


def _batch(traj, N=2):
    return quad2d.Trajectory(t=traj.t, x=np.repeat(traj.x[:, None], N, axis=1),
                             u=np.repeat(traj.u[:, None], N, axis=1), event=None)


@pytest.mark.parametrize(
    "track, build, match",
    [
        ("loop", lambda r: {}, "racers is empty"),
        ("loop", lambda r: [], "racers is empty"),
        ("loop", lambda r: {"both": _batch(r["fast"])}, "racer 'both' is a batch of 2 runs"),
        ("loop", lambda r: {"x": r["fast"].x}, "racer 'x': expected a quad2d.Trajectory"),
        ("loop", lambda r: [r["fast"]], r"racer 0 must be a \(name, Trajectory\) pair"),
        ("loop", lambda r: [("a", r["fast"]), ("a", r["slow"])], "two racers are called 'a'"),
        ("loop", lambda r: {"": r["fast"]}, "name must be a non-empty string"),
        (LOOP.to_dict(), lambda r: {"fast": r["fast"]}, "track must be a quad2d.race.Track"),
        ("nothing", lambda r: {"fast": r["fast"]}, "track must be a quad2d.race.Track"),
    ],
)
def test_race_bad_input_raises(racers, track, build, match):
    track = LOOP if track == "loop" else track
    with pytest.raises(ValueError, match=match):
        animate_race(track, build(racers))


def test_race_nan_and_bad_options_raise(racers):
    bad = racers["fast"].x.copy()
    bad[10, 1] = np.nan
    nan_run = quad2d.Trajectory(t=racers["fast"].t, x=bad, u=racers["fast"].u, event=None)
    with pytest.raises(ValueError, match="racer 'nan': the trajectory holds non-finite"):
        animate_race(LOOP, {"ok": racers["fast"], "nan": nan_run})
    with pytest.raises(ValueError, match="max_frames must be a whole number >= 2"):
        animate_race(LOOP, racers, max_frames=1)
    with pytest.raises(ValueError, match="distinct colours"):
        animate_race(LOOP, racers, colors=["blue", "blue", "orange"])
    with pytest.raises(ValueError, match=r"a name in quad2d.plotting.PALETTE \[.*\] or a key of quad2d.plotting.style"):
        animate_race(LOOP, racers, colors=["blue", "#123456", "orange"])
    with pytest.raises(ValueError, match="distinct colours"):
        animate_race(LOOP, racers, colors=["lqr", "blue", "orange"])  # LQR's line is blue
    with pytest.raises(ValueError, match="one colour per racer"):
        animate_race(LOOP, racers, colors=["blue"])
    with pytest.raises(ValueError, match="at most 7 racers"):
        animate_race(LOOP, {f"r{k}": racers["fast"] for k in range(8)})
    two_gates = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.5))
    assert len(animate_race(two_gates, {"fast": racers["fast"]}).race["track"]["gates"]) == 2
