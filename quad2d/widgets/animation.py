"""The animation widget: a planar quadcopter trajectory played in the browser.

:class:`QuadAnimation` is an `anywidget <https://anywidget.dev>`_ whose front
end (``player.js``, plain JavaScript) draws the vehicle in the yz-plane, its
trail, both thrust arrows and a strip chart of y, z and phi, and plays it with
its own controls.  All playback happens in the browser, so an executed
notebook keeps a working animation in a static page with no kernel.  Python
only sends the trajectory: one synced dict of rounded lists.
"""

from __future__ import annotations

import math
import numbers
from pathlib import Path

import anywidget
import numpy as np
import traitlets

from ..params import Params
from ..simulate import Trajectory

__all__ = ["QuadAnimation", "animate", "trajectory_payload", "auto_view_for", "AUTO_FIT_EXTENT", "VIEWS"]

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


def _check_trajectory(traj) -> None:
    if not isinstance(traj, Trajectory):
        raise ValueError(
            "expected a quad2d.Trajectory (the result of quad2d.simulate), "
            f"got {type(traj).__name__}"
        )
    if traj.x.ndim == 3:
        raise ValueError(
            "the animation shows one vehicle, a trajectory with x of shape (n, 6); "
            f"got x of shape {traj.x.shape}, a batch of {traj.x.shape[1]} vehicles. "
            "Pick one, e.g. Trajectory(t=traj.t, x=traj.x[:, k], u=traj.u[:, k], "
            "event=traj.event, params=traj.params, method=traj.method)"
        )
    if traj.x.ndim != 2 or traj.x.shape != (len(traj.t), 6):
        raise ValueError(
            "the animation shows one vehicle, a trajectory with x of shape (n, 6) "
            f"for n = len(t) = {len(traj.t)}; got x of shape {traj.x.shape}"
        )
    if len(traj.t) == 0:
        raise ValueError("the trajectory has no samples (did it start below ground?)")
    if traj.u.shape != (len(traj.t), 2):
        raise ValueError(
            f"the trajectory's u must have shape (n, 2) = {(len(traj.t), 2)}, got {traj.u.shape}"
        )
    if not (np.all(np.isfinite(traj.x)) and np.all(np.isfinite(traj.u))):
        raise ValueError("the trajectory holds non-finite states or inputs")


def _decimals_for(resolution: float) -> int:
    """Decimal places that resolve ``resolution`` (a positive number)."""
    return max(0, int(-math.floor(math.log10(resolution))))


def _rounded(values: np.ndarray, decimals: int) -> list:
    # np.round divides an exact integer by 10**decimals, so each float is the
    # one nearest to a short decimal and json writes it in few characters.
    return np.round(values, decimals).tolist()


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
    extent = max(float(np.ptp(y)), float(np.ptp(z)))
    return "fit" if extent <= AUTO_FIT_EXTENT else "follow"


def trajectory_payload(traj: Trajectory) -> dict:
    """The data the player needs from a trajectory, as JSON-ready rounded lists.

    Parameters
    ----------
    traj : Trajectory
        A single run, x of shape (n, 6).

    Returns
    -------
    dict
        ``t`` (s), ``y``, ``z`` (m), ``phi`` (rad), ``F1``, ``F2`` (N): lists
        of n floats.  Positions are rounded to 1e-4 m, phi to 1e-4 rad, thrusts
        to 1e-5 of the weight m g and times finely enough to stay increasing.
        Also ``event`` (``"ground"`` or None) and ``auto_view`` (see
        :func:`auto_view_for`).

    Raises
    ------
    ValueError
        If ``traj`` is not a single-vehicle :class:`quad2d.Trajectory`.

    Examples
    --------
    >>> import numpy as np
    >>> import quad2d
    >>> p = quad2d.Params()
    >>> traj = quad2d.simulate(np.zeros(6), [p.weight, 0.0], np.linspace(0, 1, 5))
    >>> payload = trajectory_payload(traj)
    >>> payload["t"], payload["F1"][0], payload["auto_view"]
    ([0.0, 0.25, 0.5, 0.75, 1.0], 3.924, 'fit')
    """
    _check_trajectory(traj)
    t = np.asarray(traj.t, dtype=float)
    dt_min = float(np.min(np.diff(t))) if t.size > 1 else 1.0
    t_decimals = min(9, max(4, _decimals_for(dt_min / 100.0)))
    F1, F2 = traj.thrusts
    f_decimals = _decimals_for(1e-5 * traj.params.weight)
    return {
        "t": _rounded(t, t_decimals),
        "y": _rounded(traj.y, POSITION_DECIMALS),
        "z": _rounded(traj.z, POSITION_DECIMALS),
        "phi": _rounded(traj.phi, ANGLE_DECIMALS),
        "F1": _rounded(F1, f_decimals),
        "F2": _rounded(F2, f_decimals),
        "event": traj.event,
        "auto_view": auto_view_for(traj.y, traj.z),
    }


def _positive(value, name: str, unit: str, allow_none: bool = False):
    if value is None and allow_none:
        return None
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if ok:
        ok = math.isfinite(float(value)) and float(value) > 0
    if not ok:
        extra = " or None" if allow_none else ""
        raise ValueError(f"{name} must be a finite positive number ({unit}){extra}, got {value!r}")
    return value


class QuadAnimation(anywidget.AnyWidget):
    """A played-in-the-browser animation of one planar quadcopter trajectory.

    Build it with :func:`animate`; display it as the last expression of a cell.
    The front end keeps its own play/pause, scrub, speed and view controls, so
    the animation also plays in a static page with no kernel.

    Parameters
    ----------
    traj : Trajectory, optional
        The run to show (see :meth:`set_trajectory`); empty if omitted.
    **traits
        Initial values of the traits below.

    Attributes
    ----------
    trajectory : dict
        The payload of :func:`trajectory_payload`: ``t, y, z, phi, F1, F2``
        lists, ``event`` and ``auto_view``.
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
    """

    _esm = (_HERE / "player.js").read_text(encoding="utf-8")
    _css = (_HERE / "player.css").read_text(encoding="utf-8")

    trajectory = traitlets.Dict().tag(sync=True)
    l = traitlets.Float(_DEFAULT.l).tag(sync=True)  # noqa: E741  (the arm length, as in the math)
    weight = traitlets.Float(_DEFAULT.weight).tag(sync=True)
    view = traitlets.Unicode("auto").tag(sync=True)
    speed = traitlets.Float(1.0).tag(sync=True)
    trail = traitlets.Float(None, allow_none=True).tag(sync=True)
    title = traitlets.Unicode("").tag(sync=True)
    height = traitlets.Int(360).tag(sync=True)
    width = traitlets.Int(640).tag(sync=True)
    autoplay = traitlets.Bool(False).tag(sync=True)

    def __init__(self, traj: Trajectory | None = None, **traits):
        if traits.get("title") is None:
            traits.pop("title", None)
        super().__init__(**traits)
        if traj is not None:
            self.set_trajectory(traj)

    @traitlets.validate("view")
    def _valid_view(self, proposal):
        if proposal["value"] not in VIEWS:
            raise ValueError(f"view must be one of {VIEWS}, got {proposal['value']!r}")
        return proposal["value"]

    @traitlets.validate("speed")
    def _valid_speed(self, proposal):
        return float(_positive(proposal["value"], "speed", "playback rate"))

    @traitlets.validate("trail")
    def _valid_trail(self, proposal):
        return _positive(proposal["value"], "trail", "s", allow_none=True)

    @traitlets.validate("height", "width")
    def _valid_size(self, proposal):
        value = proposal["value"]
        name = proposal["trait"].name
        if not 120 <= value <= 4000:
            raise ValueError(f"{name} must be between 120 and 4000 px, got {value!r}")
        return value

    @traitlets.validate("l", "weight")
    def _valid_scale(self, proposal):
        name = proposal["trait"].name
        return float(_positive(proposal["value"], name, "m" if name == "l" else "N"))

    def set_trajectory(self, traj: Trajectory) -> None:
        """Show another trajectory: one message to the front end, which redraws and rewinds.

        Parameters
        ----------
        traj : Trajectory
            A single run, x of shape (n, 6); its ``params`` give l and m g.

        Raises
        ------
        ValueError
            If ``traj`` is not a single-vehicle :class:`quad2d.Trajectory`.
        """
        payload = trajectory_payload(traj)
        with self.hold_sync():  # l, weight and the data travel in one update
            self.l = traj.params.l
            self.weight = traj.params.weight
            self.trajectory = payload

    @property
    def effective_view(self) -> str:
        """The camera in use: :attr:`view`, with ``"auto"`` resolved for the current path."""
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
) -> QuadAnimation:
    """Animate a simulated run in the notebook (and in the static page built from it).

    Parameters
    ----------
    traj : Trajectory
        One run from :func:`quad2d.simulate`, x of shape (n, 6).  The arm
        length and weight come from ``traj.params``.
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

    Returns
    -------
    QuadAnimation
        The widget; display it as the last expression of a cell.

    Raises
    ------
    ValueError
        If ``traj`` is not a :class:`quad2d.Trajectory`, is a batch, or an
        option is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> import quad2d
    >>> p = quad2d.Params()
    >>> traj = quad2d.simulate(np.zeros(6), [p.weight + 0.01, 0.0], np.linspace(0, 15, 1000))
    >>> anim = animate(traj, title="slow climb")
    >>> len(anim.trajectory["t"]), anim.effective_view
    (1000, 'fit')
    """
    _check_trajectory(traj)
    if view not in VIEWS:
        raise ValueError(f"view must be one of {VIEWS}, got {view!r}")
    if title is not None and not isinstance(title, str):
        raise ValueError(f"title must be a string or None, got {type(title).__name__}")
    for name, value in (("height", height), ("width", width)):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise ValueError(f"{name} must be an integer number of px, got {value!r}")
    if not isinstance(autoplay, bool):
        raise ValueError(f"autoplay must be True or False, got {autoplay!r}")
    return QuadAnimation(
        traj,
        view=view,
        speed=speed,
        title=title,
        trail=trail,
        height=int(height),
        width=int(width),
        autoplay=autoplay,
    )
