"""The animation widget: a planar quadcopter trajectory played in the browser.

:class:`QuadAnimation` is an `anywidget <https://anywidget.dev>`_ whose front
end (``player.js``, plain JavaScript) draws the vehicle in the yz-plane, its
trail, both thrust arrows and a strip chart of y, z and phi, and plays it with
its own controls.  All playback happens in the browser, so an executed
notebook keeps a working animation in a static page with no kernel.  Python
only sends the trajectory: one synced dict of rounded lists.  The ground line
z = 0 is drawn only if no drawn part of the vehicle (its centre of mass and
both arm ends) goes below it, so a run simulated without a ground never flies
through a drawn one.

A batch (x of shape (n, N, 6)) is shown as a cloud: one vehicle (or the mean
of all) drawn in full, up to :data:`MAX_VEHICLES` others drawn faded with
their trails, and the strip chart shaded between percentiles of all N.  The
batch is thinned to at most :data:`MAX_FRAMES` samples and its faded paths are
packed as 16-bit integers, so a page with such an animation stays small.
"""

from __future__ import annotations

import base64
import math
import numbers
from pathlib import Path
from typing import Any

import anywidget
import numpy as np
import traitlets

from .._checks import positive_number
from ..dynamics import thrusts_from_inputs
from ..params import Params
from ..simulate import Trajectory

__all__ = [
    "QuadAnimation",
    "animate",
    "trajectory_payload",
    "auto_view_for",
    "AUTO_FIT_EXTENT",
    "VIEWS",
    "MAX_VEHICLES",
    "MAX_FRAMES",
    "BAND_PERCENTILES",
    "unpack",
]

_HERE = Path(__file__).parent
_DEFAULT = Params()

#: Accepted values of :attr:`QuadAnimation.view`.
VIEWS = ("follow", "fit", "auto")

#: Largest extent of a path, m (its y or z range), that view "auto" still fits
#: in one picture; a longer path is followed by the camera.
AUTO_FIT_EXTENT = 5.0

#: Rounding of the payload: positions to 0.1 mm and angles to 0.1 mrad.
POSITION_DECIMALS = 4
ANGLE_DECIMALS = 4

#: Default number of faded vehicles drawn from a batch (besides the highlighted one).
MAX_VEHICLES = 100

#: Default number of samples a batch is thinned to (a single run keeps all of them).
MAX_FRAMES = 300

#: Percentiles of all N vehicles between which the strip chart of a batch is shaded.
BAND_PERCENTILES = (5, 95)

#: Rounding of the percentile bands: 1 mm and 1 mrad.
BAND_DECIMALS = 3

#: Levels of the 16-bit packing of the faded paths (0 ... 65535).
_LEVELS = 65535


def _check_trajectory(traj) -> None:
    if not isinstance(traj, Trajectory):
        raise ValueError(
            "expected a quad2d.Trajectory (the result of quad2d.simulate), "
            f"got {type(traj).__name__}"
        )
    n = len(traj.t)
    x, u = np.asarray(traj.x), np.asarray(traj.u)
    if x.ndim == 3:
        if x.shape[0] != n or x.shape[2] != 6 or x.shape[1] < 1:
            raise ValueError(
                "a batch trajectory needs x of shape (n, N, 6) for n = len(t) = "
                f"{n}; got x of shape {x.shape}"
            )
        expected_u: tuple[int, ...] = (n, x.shape[1], 2)
    elif x.ndim == 2 and x.shape == (n, 6):
        expected_u = (n, 2)
    else:
        raise ValueError(
            "the animation shows a trajectory with x of shape (n, 6), or (n, N, 6) "
            f"for a batch of N vehicles, with n = len(t) = {n}; got x of shape {x.shape}"
        )
    if n == 0:
        raise ValueError("the trajectory has no samples (did it start below ground?)")
    t = np.asarray(traj.t)
    if t.ndim != 1 or not np.issubdtype(t.dtype, np.number) or not np.all(np.isfinite(t)):
        raise ValueError(f"the trajectory's t must be a 1-D array of finite times (s), got {traj.t!r}")
    if n > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmin(np.diff(t) > 0))
        raise ValueError(
            "the trajectory's t must be strictly increasing (s); "
            f"t[{k}] = {float(t[k])!r} is followed by t[{k + 1}] = {float(t[k + 1])!r}"
        )
    if u.shape != expected_u:
        raise ValueError(f"the trajectory's u must have shape {expected_u}, got {u.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
        raise ValueError("the trajectory holds non-finite states or inputs")


def _whole(value, name: str, least: int, allow_none: bool = False):
    if value is None and allow_none:
        return None
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or value < least:
        extra = " or None" if allow_none else ""
        raise ValueError(f"{name} must be a whole number >= {least}{extra}, got {value!r}")
    return int(value)


def _check_highlight(highlight, n_vehicles: int):
    if highlight is None or (isinstance(highlight, str) and highlight == "mean"):
        return highlight
    if (
        not isinstance(highlight, numbers.Integral)
        or isinstance(highlight, bool)
        or not 0 <= int(highlight) < n_vehicles
    ):
        raise ValueError(
            f'highlight must be a vehicle index 0 ... {n_vehicles - 1}, "mean" or None, '
            f"got {highlight!r}"
        )
    return int(highlight)


def _drawn_params(traj: Trajectory, highlight) -> Params:
    """The parameters the player draws with (arm length, arrow scale): the run's, or with
    per-vehicle parameters those of the highlighted vehicle (vehicle 0 for the mean or none)."""
    params = traj.params
    if params.n_vehicles is None:
        return params
    return params.vehicle(highlight if isinstance(highlight, int) and traj.x.ndim == 3 else 0)


def _frame_indices(n: int, max_frames) -> np.ndarray:
    """At most ``max_frames`` sample indices, evenly spread, always the first and the last."""
    if max_frames is None or n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_frames)).astype(int))


def _spread(count: int, total: int, skip) -> np.ndarray:
    """``count`` indices of ``range(total)`` without ``skip``, evenly spread."""
    pool = np.array([j for j in range(total) if j != skip], dtype=int)
    if count >= pool.size:
        return pool
    return pool[np.unique(np.round(np.linspace(0, pool.size - 1, count)).astype(int))]


def _frame_statistics(x: np.ndarray, u: np.ndarray, idx: np.ndarray):
    """Over all vehicles at the samples ``idx``: mean state (k, 6), mean input (k, 2), bands (2, k, 3).

    The bands are the :data:`BAND_PERCENTILES` of y, z and phi.  The samples
    are taken a chunk at a time, so a large batch is never copied whole.
    """
    n_vehicles = x.shape[1]
    chunk = max(1, 2_000_000 // (6 * n_vehicles))  # samples per chunk: about 16 MB of states
    mean_x = np.empty((idx.size, 6))
    mean_u = np.empty((idx.size, 2))
    band = np.empty((2, idx.size, 3))
    for a in range(0, idx.size, chunk):
        rows = idx[a:a + chunk]
        states = x[rows]  # (c, N, 6)
        mean_x[a:a + chunk] = _overflow_safe(lambda v: v.mean(axis=1), states, n_vehicles)
        mean_u[a:a + chunk] = _overflow_safe(lambda v: v.mean(axis=1), u[rows], n_vehicles)
        band[:, a:a + chunk] = _overflow_safe(
            lambda v: np.percentile(v, BAND_PERCENTILES, axis=1), states[:, :, :3], 2
        )
    return mean_x, mean_u, band


def _pack(values: np.ndarray) -> dict:
    """Quantize ``values`` to 16 bits over their range; base64 of little-endian uint16.

    The front end reads value = lo + q (hi - lo) / 65535 for each code q, so
    the rounding error is at most (hi - lo) / 131070.
    """
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return {"lo": 0.0, "hi": 0.0, "data": ""}
    lo, hi = float(values.min()), float(values.max())
    scale = hi / _LEVELS - lo / _LEVELS if hi > lo else 1.0  # so: no overflow of hi - lo
    codes = np.clip(np.round(values / scale - lo / scale), 0, _LEVELS).astype("<u2")
    return {"lo": lo, "hi": hi, "data": base64.b64encode(codes.tobytes()).decode("ascii")}


def unpack(packed: dict) -> np.ndarray:
    """Decode a path packed for the front end (the inverse of the 16-bit packing, to within its rounding).

    Parameters
    ----------
    packed : dict
        ``{"lo", "hi", "data"}`` as in ``trajectory_payload(batch)["batch"]["y"]``.

    Returns
    -------
    ndarray, shape (M * n,)
        The values, vehicle after vehicle (reshape to (M, n)).
    """
    codes = np.frombuffer(base64.b64decode(packed["data"]), dtype="<u2").astype(float)
    lo, hi = float(packed["lo"]), float(packed["hi"])
    with np.errstate(over="ignore", invalid="ignore"):
        values = lo + codes * (hi / _LEVELS - lo / _LEVELS)
        # near the float limit lo + 65535 step can overflow: weigh the ends instead
        near_limit = ~np.isfinite(values)
        f = codes[near_limit] / _LEVELS
        values[near_limit] = lo * (1 - f) + hi * f
    return values


def _decimals_for(resolution: float) -> int:
    """Decimal places that resolve ``resolution`` (a positive number)."""
    return max(0, int(-math.floor(math.log10(resolution))))


#: Magnitude from which the payload keeps numbers as they are: a float this
#: large has no digits after the decimal point to round, and np.round would
#: overflow to inf on the way (it multiplies by 10**decimals).
_ROUND_LIMIT = 1e15


def _rounded(values: np.ndarray, decimals: int) -> list:
    # np.round divides an exact integer by 10**decimals, so each float is the
    # one nearest to a short decimal and json writes it in few characters.
    values = np.asarray(values, dtype=float)
    small = np.abs(values) < _ROUND_LIMIT
    out = values.copy()
    out[small] = np.round(values[small], decimals)
    return out.tolist()


def _overflow_safe(statistic, values: np.ndarray, count: int) -> np.ndarray:
    """``statistic(values)`` (a mean or percentiles over ``count`` values), computed on
    values scaled down by a power of two where it overflowed (scaling by 2**k is exact)."""
    with np.errstate(over="ignore", invalid="ignore"):
        result = np.asarray(statistic(values), dtype=float)
        if not np.all(np.isfinite(result)):
            k = 2 + int(math.ceil(math.log2(max(count, 1))))
            result = np.asarray(statistic(np.ldexp(values, -k)), dtype=float)
            result = np.ldexp(result, k)
    return result


def auto_view_for(y: np.ndarray, z: np.ndarray) -> str:
    """The view "auto" stands for: ``"fit"`` for a path within :data:`AUTO_FIT_EXTENT`, else ``"follow"``.

    Parameters
    ----------
    y, z : ndarray, shape (n,)
        Path of the centre of mass C, m.

    Returns
    -------
    str
        ``"fit"`` if both ``y`` and ``z`` span at most ``AUTO_FIT_EXTENT``
        metres, ``"follow"`` otherwise.

    Examples
    --------
    >>> auto_view_for(np.zeros(3), np.array([0.0, 0.5, 1.4]))
    'fit'
    >>> auto_view_for(np.array([0.0, -60.0, -123.0]), np.zeros(3))
    'follow'
    """
    with np.errstate(over="ignore"):  # a span beyond the float range is inf: "follow"
        extent = max(float(np.ptp(y)), float(np.ptp(z)))
    return "fit" if extent <= AUTO_FIT_EXTENT else "follow"


def trajectory_payload(
    traj: Trajectory,
    *,
    highlight=0,
    max_vehicles: int = MAX_VEHICLES,
    max_frames: int | None = None,
) -> dict:
    """The data the player needs from a trajectory, as JSON-ready rounded lists.

    Parameters
    ----------
    traj : Trajectory
        A single run, x of shape (n, 6), or a batch, x of shape (n, N, 6).
    highlight : int, "mean" or None, optional
        Batch only: the vehicle drawn in full (with its thrust arrows, readout
        and strip-chart curves), the mean of all N vehicles, or none.  Default
        vehicle 0.  Ignored for a single run.
    max_vehicles : int, optional
        Batch only: at most this many other vehicles are drawn faded
        (default :data:`MAX_VEHICLES`), evenly spread over the batch.
    max_frames : int or None, optional
        Keep at most this many samples, evenly spread, always the first and
        the last (the player interpolates between them).  Default: all the
        samples of a single run, :data:`MAX_FRAMES` for a batch.

    Returns
    -------
    dict
        ``t`` (s), ``y``, ``z`` (m), ``phi`` (rad), ``F1``, ``F2`` (N): lists
        of floats for the run (the highlighted vehicle or the mean of a batch).
        Positions are rounded to 1e-4 m, phi to 1e-4 rad, thrusts to 1e-5 of
        the weight m g and times finely enough to stay increasing.  Also
        ``event`` (``"ground"`` or None) and ``auto_view`` (see
        :func:`auto_view_for`).  A batch adds ``highlight`` and ``batch``:
        ``n_vehicles`` (N), ``shown`` (indices of the faded vehicles), their
        paths ``y``, ``z``, ``phi`` packed as 16-bit codes (see
        :func:`unpack`), vehicle after vehicle, and ``band``: the
        ``percentiles`` of all N vehicles and, for each of y, z, phi, the lower
        and upper band as two lists (rounded to 1 mm and 1 mrad).

    Raises
    ------
    ValueError
        If ``traj`` is not a :class:`quad2d.Trajectory` with finite values, or
        an option is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> import quad2d
    >>> p = quad2d.Params()
    >>> traj = quad2d.simulate(np.zeros(6), [p.weight, 0.0], np.linspace(0, 1, 5))
    >>> payload = trajectory_payload(traj)
    >>> payload["t"], payload["F1"][0], payload["auto_view"]
    ([0.0, 0.25, 0.5, 0.75, 1.0], 3.924, 'fit')

    A batch of 500 vehicles over 1000 samples, thinned for the page:

    >>> x0 = np.zeros((500, 6))
    >>> x0[:, 2] = np.linspace(-0.01, 0.01, 500)  # initial tilts, rad
    >>> cloud = quad2d.simulate(x0, [p.weight, 0.0], np.linspace(0, 2, 1000))
    >>> payload = trajectory_payload(cloud, highlight="mean")
    >>> len(payload["t"]), payload["batch"]["n_vehicles"], len(payload["batch"]["shown"])
    (300, 500, 100)
    """
    _check_trajectory(traj)
    batch = traj.x.ndim == 3
    max_vehicles = _whole(max_vehicles, "max_vehicles", 0)
    max_frames = _whole(max_frames, "max_frames", 2, allow_none=True)
    if batch:
        highlight = _check_highlight(highlight, traj.x.shape[1])
        if max_frames is None:
            max_frames = MAX_FRAMES
    idx = _frame_indices(len(traj.t), max_frames)
    t = np.asarray(traj.t, dtype=float)[idx]
    dt_min = float(np.min(np.diff(t))) if t.size > 1 else 1.0
    t_decimals = min(9, max(4, _decimals_for(dt_min / 100.0)))
    if batch:
        mean_x, mean_u, band = _frame_statistics(traj.x, traj.u, idx)
        if isinstance(highlight, int):
            path, u = traj.x[idx, highlight], traj.u[idx, highlight]
        else:  # the mean of the states, not a simulated run
            path, u = mean_x, mean_u
        with np.errstate(over="ignore"):  # checked below
            F1, F2 = thrusts_from_inputs(u)
    else:
        path = traj.x[idx]
        with np.errstate(over="ignore"):
            F1, F2 = thrusts_from_inputs(traj.u[idx])
    y, z, phi = path[:, 0], path[:, 1], path[:, 2]
    f_decimals = _decimals_for(1e-5 * _drawn_params(traj, highlight).weight)
    payload: dict[str, Any] = {
        "t": _rounded(t, t_decimals),
        "y": _rounded(y, POSITION_DECIMALS),
        "z": _rounded(z, POSITION_DECIMALS),
        "phi": _rounded(phi, ANGLE_DECIMALS),
        "F1": _rounded(F1, f_decimals),
        "F2": _rounded(F2, f_decimals),
        "event": traj.event,
    }
    for key in ("F1", "F2"):
        if not np.all(np.isfinite(payload[key])):
            raise ValueError(
                f"the trajectory's rotor thrust {key} (from its inputs u) overflows the float range; "
                "the player can only show finite thrusts"
            )
    if not batch:
        payload["auto_view"] = auto_view_for(traj.y, traj.z)
    else:
        n_vehicles = traj.x.shape[1]
        shown = _spread(max_vehicles, n_vehicles, highlight if isinstance(highlight, int) else None)
        ghosts = traj.x[idx[:, None], shown[None, :], :3]  # (frames, M, 3): y, z, phi
        bands: dict[str, list] = {"percentiles": list(BAND_PERCENTILES)}
        for j, name in enumerate(("y", "z", "phi")):
            bands[name] = [_rounded(band[0, :, j], BAND_DECIMALS), _rounded(band[1, :, j], BAND_DECIMALS)]
        payload["highlight"] = highlight
        payload["batch"] = {
            "n_vehicles": n_vehicles,
            "shown": shown.tolist(),
            "y": _pack(ghosts[:, :, 0].T),
            "z": _pack(ghosts[:, :, 1].T),
            "phi": _pack(ghosts[:, :, 2].T),
            "band": bands,
        }
        # the view "auto" stands for: from every path drawn
        payload["auto_view"] = auto_view_for(
            np.concatenate([y, ghosts[:, :, 0].ravel()]), np.concatenate([z, ghosts[:, :, 1].ravel()])
        )
    return payload


class _Checked(traitlets.TraitType):
    """A trait whose every new value goes through ``check(value)``, which returns
    the value to keep or raises a ValueError saying what was expected (a plain
    traitlets type would raise its own TraitError before any check of ours)."""

    def __init__(self, default_value, check, **kwargs):
        self._check = check
        super().__init__(default_value=default_value, **kwargs)

    def validate(self, obj, value):
        return self._check(value)


def _view(value):
    if not isinstance(value, str) or value not in VIEWS:
        raise ValueError(f"view must be one of {VIEWS}, got {value!r}")
    return value


def _trail(value):
    if value is None:
        return None
    try:
        return positive_number(value, "trail", "s")
    except ValueError:
        raise ValueError(f"trail must be a finite positive number (s) or None, got {value!r}") from None


def _px(name: str):
    def check(value):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise ValueError(f"{name} must be an integer number of px, got {value!r}")
        if not 120 <= value <= 4000:
            raise ValueError(f"{name} must be between 120 and 4000 px, got {value!r}")
        return int(value)

    return check


def _title(value):
    if not isinstance(value, str):
        raise ValueError(f"title must be a string, got {type(value).__name__}")
    return value


def _flag(value):
    if not isinstance(value, bool):
        raise ValueError(f"autoplay must be True or False, got {value!r}")
    return value


def _for_the_page(source: str) -> str:
    """``player.js`` as the page gets it: without comment lines, blank lines and indentation.

    A page holds one copy of the module per animation, so this keeps pages
    light; the code itself is unchanged (the file has no multi-line strings).
    """
    lines = (line.strip() for line in source.splitlines())
    return "\n".join(line for line in lines if line and not line.startswith("//")) + "\n"


class QuadAnimation(anywidget.AnyWidget):
    """A played-in-the-browser animation of a planar quadcopter trajectory, or of a batch.

    Build it with :func:`animate`; display it as the last expression of a cell.
    The front end keeps its own play/pause, scrub, speed and view controls, so
    the animation also plays in a static page with no kernel.

    Parameters
    ----------
    traj : Trajectory, optional
        The run or batch to show (see :meth:`set_trajectory`); empty if omitted.
    highlight, max_vehicles, max_frames : optional
        How a batch is shown and thinned, see :func:`trajectory_payload`.
    **traits
        Initial values of the traits below.

    Attributes
    ----------
    trajectory : dict
        The payload of :func:`trajectory_payload`: ``t, y, z, phi, F1, F2``
        lists, ``event`` and ``auto_view``; for a batch also ``highlight``
        and ``batch``.
    l : float
        Arm length, m (from ``traj.params``).
    weight : float
        Weight m g, N; a rotor thrust of m g / 2 is drawn as an arrow of length l.
    view : {"auto", "follow", "fit"}
        Camera: ``"follow"`` centres the vehicle, ``"fit"`` shows the whole
        path, ``"auto"`` fits a path within :data:`AUTO_FIT_EXTENT` metres and
        follows a longer one.
    speed : float
        Playback rate, simulated seconds per real second.
    trail : float or None
        Seconds of path drawn behind the vehicle; None for all of it so far.
    title : str
        Shown above the scene.
    height, width : int
        Height of the scene and width of the widget, px (the widget shrinks to
        a narrower page).
    autoplay : bool
        Start playing as soon as a trajectory arrives.
    race : dict
        A race instead of a trajectory: the payload of
        :func:`quad2d.widgets.racing.race_payload` (the track's gates and each
        racer's run, pass times and lap or crash time), made by
        :func:`quad2d.widgets.animate_race`; empty for a single trajectory.
        When it holds racers the player shows the race and ignores ``trajectory``.
    """

    _esm = _for_the_page((_HERE / "player.js").read_text(encoding="utf-8"))
    _css = (_HERE / "player.css").read_text(encoding="utf-8")

    trajectory = traitlets.Dict().tag(sync=True)
    l = _Checked(_DEFAULT.l, lambda v: positive_number(v, "l", "m")).tag(sync=True)  # noqa: E741  (the arm length, as in the math)
    weight = _Checked(_DEFAULT.weight, lambda v: positive_number(v, "weight", "N")).tag(sync=True)
    view = _Checked("auto", _view).tag(sync=True)
    speed = _Checked(1.0, lambda v: positive_number(v, "speed", "playback rate")).tag(sync=True)
    trail = _Checked(None, _trail, allow_none=True).tag(sync=True)
    title = _Checked("", _title).tag(sync=True)
    height = _Checked(360, _px("height")).tag(sync=True)
    width = _Checked(640, _px("width")).tag(sync=True)
    autoplay = _Checked(False, _flag).tag(sync=True)
    race = traitlets.Dict().tag(sync=True)

    def __init__(
        self,
        traj: Trajectory | None = None,
        *,
        highlight=0,
        max_vehicles: int = MAX_VEHICLES,
        max_frames: int | None = None,
        **traits,
    ):
        if traits.get("title") is None:
            traits.pop("title", None)
        super().__init__(**traits)
        if traj is not None:
            self.set_trajectory(traj, highlight=highlight, max_vehicles=max_vehicles, max_frames=max_frames)

    def set_trajectory(
        self,
        traj: Trajectory,
        *,
        highlight=0,
        max_vehicles: int = MAX_VEHICLES,
        max_frames: int | None = None,
    ) -> None:
        """Show another trajectory: one message to the front end, which redraws and rewinds.

        Parameters
        ----------
        traj : Trajectory
            A single run, x of shape (n, 6), or a batch, x of shape (n, N, 6);
            its ``params`` give l and m g (per-vehicle parameters: those of
            the highlighted vehicle, or of vehicle 0).
        highlight, max_vehicles, max_frames : optional
            How a batch is shown and thinned, see :func:`trajectory_payload`.

        Raises
        ------
        ValueError
            If ``traj`` is not a :class:`quad2d.Trajectory` or an option is out
            of range.
        """
        payload = trajectory_payload(
            traj, highlight=highlight, max_vehicles=max_vehicles, max_frames=max_frames
        )
        with self.hold_sync():  # l, weight and the data travel in one update
            drawn = _drawn_params(traj, highlight)
            self.l = drawn.l
            self.weight = drawn.weight
            self.trajectory = payload

    @property
    def effective_view(self) -> str:
        """The camera in use: :attr:`view`, with ``"auto"`` resolved for the current path."""
        if self.race.get("racers"):
            return "fit"  # a race is shown whole
        if self.view != "auto":
            return self.view
        return self.trajectory.get("auto_view", "fit")


def animate(
    traj: Trajectory,
    view: str = "auto",
    speed: float = 1.0,
    title: str | None = None,
    trail: float | None = None,
    height: int = 360,
    width: int = 640,
    autoplay: bool = False,
    *,
    highlight=0,
    max_vehicles: int = MAX_VEHICLES,
    max_frames: int | None = None,
) -> QuadAnimation:
    """Animate a simulated run, or a batch of runs, in the notebook (and in the static page built from it).

    Parameters
    ----------
    traj : Trajectory
        One run from :func:`quad2d.simulate`, x of shape (n, 6), or a batch,
        x of shape (n, N, 6).  The arm length and weight come from
        ``traj.params``.
    view : {"auto", "follow", "fit"}, optional
        Camera, see :class:`QuadAnimation`; ``"auto"`` fits a short path and
        follows a long one.
    speed : float, optional
        Playback rate (1.0 = real time); the player also offers 0.25x to 4x.
    title : str, optional
        Caption above the scene.
    trail : float, optional
        Seconds of trail behind the vehicle; the whole path so far by default.
    height, width : int, optional
        Scene height and widget width, px.
    autoplay : bool, optional
        Start playing when shown.
    highlight : int, "mean" or None, optional
        Batch only: the vehicle drawn in full (default 0), the mean of all
        vehicles, or none; the others are drawn faded.
    max_vehicles : int, optional
        Batch only: at most this many faded vehicles (default
        :data:`MAX_VEHICLES`).
    max_frames : int or None, optional
        At most this many samples are sent to the page; default all of a single
        run and :data:`MAX_FRAMES` of a batch.

    Returns
    -------
    QuadAnimation
        The widget; display it as the last expression of a cell.

    Raises
    ------
    ValueError
        If ``traj`` is not a :class:`quad2d.Trajectory` or an option is out of
        range.

    Examples
    --------
    >>> import numpy as np
    >>> import quad2d
    >>> p = quad2d.Params()
    >>> traj = quad2d.simulate(np.zeros(6), [p.weight + 0.01, 0.0], np.linspace(0, 15, 1000))
    >>> anim = animate(traj, title="slow climb")
    >>> len(anim.trajectory["t"]), anim.effective_view
    (1000, 'fit')

    A batch: 200 vehicles with slightly different initial tilts, the mean drawn in full:

    >>> x0 = np.zeros((200, 6))
    >>> x0[:, 2] = np.linspace(-0.02, 0.02, 200)  # rad
    >>> cloud = quad2d.simulate(x0, [p.weight + 0.01, 0.0], np.linspace(0, 15, 1000))
    >>> anim = animate(cloud, highlight="mean", max_vehicles=50)
    >>> len(anim.trajectory["t"]), len(anim.trajectory["batch"]["shown"])
    (300, 50)
    """
    _check_trajectory(traj)
    return QuadAnimation(
        traj,
        highlight=highlight,
        max_vehicles=max_vehicles,
        max_frames=max_frames,
        view=view,
        speed=speed,
        title=title,
        trail=trail,
        height=height,
        width=width,
        autoplay=autoplay,
    )
