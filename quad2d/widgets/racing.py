"""A race in the animation player: racers flying a track's gates, side by side.

:func:`animate_race` shows several single runs over one
:class:`quad2d.race.Track` in the player of :mod:`~quad2d.widgets.animation`
(the same :class:`~quad2d.widgets.animation.QuadAnimation` widget; its synced
trait ``race`` carries :func:`race_payload`).  The player draws the gates (both
posts as discs, the opening, an arrow along the normal), each racer in its own
colour of the book's Okabe-Ito palette (:data:`quad2d.plotting.PALETTE`) with
its trail, marks the gates each racer has passed in its current lap, and keeps
a lap timer: the time, and each racer's lap time once it has finished its lap
(or the time of its crash).  The camera is fixed on the whole track.

The pass times, lap times and crash times are computed here, by the race rules
of :func:`quad2d.race.follow` on every sample of each run; the player only
compares them with the time shown.  Each racer keeps its own time grid (the
player interpolates each on its own and holds a racer that has stopped at its
last sample); a run is thinned to at most ``max_frames`` samples so that a
page with a race stays small.
"""

from __future__ import annotations

import math

import numpy as np

from ..plotting import PALETTE, style
from ..race.gates import follow
from ..race.tracks import Track
from ..simulate import Trajectory
from .animation import QuadAnimation, _check_trajectory, _decimals_for, _frame_indices, _rounded, _whole

__all__ = ["animate_race", "race_payload", "RACER_COLORS", "MAX_RACE_FRAMES"]

#: The racers' colours in order, by name in :data:`quad2d.plotting.PALETTE`
#: (yellow is left out: it is too light on white).
RACER_COLORS = ("blue", "vermillion", "bluish_green", "orange", "reddish_purple", "sky_blue", "black")

#: Default number of samples each racer is thinned to (600 samples of t, y, z,
#: phi are about 17 KB of page per racer).
MAX_RACE_FRAMES = 600

#: Rounding of a racer's path in the payload: 1 mm and 1 mrad.
RACE_DECIMALS = 3

#: Rounding of the pass, lap and crash times: 1 microsecond.
TIME_DECIMALS = 6


def _check_track(track) -> None:
    if not isinstance(track, Track):
        raise ValueError(
            "track must be a quad2d.race.Track (from make_track, load_track or builtin_track), "
            f"got {type(track).__name__}"
        )


def _racer_list(racers) -> list:
    """``racers`` as a list of (name, Trajectory) pairs, checked."""
    if isinstance(racers, dict):
        items = list(racers.items())
    else:
        try:
            items = list(racers)
        except TypeError:
            raise ValueError(
                f"racers must be a dict or a list of (name, Trajectory) pairs, got {type(racers).__name__}"
            ) from None
    if not items:
        raise ValueError("racers is empty: give at least one (name, Trajectory) pair")
    if len(items) > len(RACER_COLORS):
        raise ValueError(f"at most {len(RACER_COLORS)} racers can be shown apart, got {len(items)}")
    names = set()
    for k, item in enumerate(items):
        if not (isinstance(item, (tuple, list)) and len(item) == 2):
            raise ValueError(f"racer {k} must be a (name, Trajectory) pair, got {item!r}")
        name, traj = item
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"racer {k}'s name must be a non-empty string, got {name!r}")
        if name in names:
            raise ValueError(f"two racers are called {name!r}: each needs its own name")
        names.add(name)
        if isinstance(traj, Trajectory) and np.ndim(traj.x) == 3:
            raise ValueError(
                f"racer {name!r} is a batch of {np.shape(traj.x)[1]} runs (x of shape {np.shape(traj.x)}); "
                "a racer is one run, x of shape (n, 6): take one, e.g. "
                "dataclasses.replace(traj, x=traj.x[:, k], u=traj.u[:, k])"
            )
        try:
            _check_trajectory(traj)
        except ValueError as exc:
            raise ValueError(f"racer {name!r}: {exc}") from None
    return items


def _racer_colors(colors, count: int) -> list:
    """Hex colours of ``count`` racers from ``colors`` (or :data:`RACER_COLORS`): each a name in
    :data:`~quad2d.plotting.PALETTE` or a key of :func:`~quad2d.plotting.style` (its colour)."""
    if colors is None:
        return [PALETTE[c] for c in RACER_COLORS[:count]]
    if isinstance(colors, str):
        raise ValueError(f"colors must be a list of colour names, one per racer, got the string {colors!r}")
    names = list(colors)
    if len(names) != count:
        raise ValueError(f"colors must name one colour per racer ({count}), got {len(names)}")
    hexes = []
    for c in names:
        if isinstance(c, str) and c in PALETTE:
            hexes.append(PALETTE[c])
            continue
        try:
            hexes.append(style(c)["color"])  # a line's colour in the book's figures
        except ValueError:
            raise ValueError(
                f"each colour must be a name in quad2d.plotting.PALETTE {sorted(PALETTE)} "
                f"or a key of quad2d.plotting.style, got {c!r}"
            ) from None
    if len(set(hexes)) != count:
        raise ValueError(f"the racers need distinct colours, got {names} (colours {hexes})")
    return hexes


def _optional_time(value: float):
    return None if not math.isfinite(value) else round(float(value), TIME_DECIMALS)


def _track_payload(track: Track) -> dict:
    gates = track.arrays()
    return {
        "name": track.name,
        "post_radius": float(track.post_radius),
        "arena": [float(a) for a in track.arena],
        "start": [float(s) for s in track.start],
        "gates": [
            {
                "center": gates["center"][k].tolist(),
                "normal": np.round(gates["normal"][k], 12).tolist(),
                "width": float(g.width),
                "posts": gates["posts"][k].tolist(),
            }
            for k, g in enumerate(track.gates)
        ],
    }


def _racer_payload(track: Track, name: str, traj: Trajectory, color: str, max_frames: int) -> dict:
    l = float(traj.params.vehicle(0).l)  # noqa: E741  (the arm length, as in the math)
    log = follow(track, traj.t, traj.x, l)
    t = np.asarray(traj.t, dtype=float)
    crash = float(log.crash_time[0])
    last = len(t) - 1
    if math.isfinite(crash):
        # the crash happened in the step from t = crash_time on: the racer stops at its end
        last = min(last, int(np.searchsorted(t, crash)) + 1)
    idx = _frame_indices(last + 1, max_frames)
    ts = t[idx]
    dt_min = float(np.min(np.diff(ts))) if ts.size > 1 else 1.0
    t_decimals = min(9, max(4, _decimals_for(dt_min / 100.0)))
    path = np.asarray(traj.x, dtype=float)[idx]
    return {
        "name": name,
        "color": color,
        "l": l,
        "t": _rounded(ts, t_decimals),
        "y": _rounded(path[:, 0], RACE_DECIMALS),
        "z": _rounded(path[:, 1], RACE_DECIMALS),
        "phi": _rounded(path[:, 2], RACE_DECIMALS),
        "gate_times": [round(s, TIME_DECIMALS) for s in log.gate_times[0]],
        "lap_time": _optional_time(float(log.lap_time[0])),
        "crash_time": _optional_time(crash),
    }


def race_payload(track: Track, racers, *, max_frames: int | None = MAX_RACE_FRAMES, colors=None) -> dict:
    """The data the player needs to show a race, as JSON-ready lists.

    Parameters
    ----------
    track : quad2d.race.Track
        The gates, in order, their posts' radius and the arena.
    racers : dict or sequence of (str, Trajectory)
        The racers in order (legend and colours): a name and one run each,
        x of shape (n, 6) (the runs may have different lengths and time grids).
        The arm length of each comes from its ``params``.
    max_frames : int or None, optional
        Each racer is thinned to at most this many samples, evenly spread,
        always the first and the last (default :data:`MAX_RACE_FRAMES`; None
        keeps them all).  Pass and crash times come from every sample.
    colors : sequence of str, optional
        One colour per racer, distinct: a name of
        :data:`quad2d.plotting.PALETTE` (``"blue"``) or a key of
        :func:`quad2d.plotting.style` (``"ppo"``: the colour of that line in
        the book's figures); default the first of :data:`RACER_COLORS`.

    Returns
    -------
    dict
        ``track``: ``name``, ``post_radius`` (m), ``arena`` ``[y_min, y_max,
        z_max]`` (m), ``start`` ``[y, z]`` (m) and ``gates``, each with its
        ``center`` ``[y, z]`` (m), unit ``normal`` ``[n_y, n_z]`` (the direction
        of passage), ``width`` (m, between the posts' centres) and ``posts``
        ``[[y, z], [y, z]]`` (m).  ``racers``: for each, ``name``, ``color``
        (hex), ``l`` (arm length, m), the samples ``t`` (s), ``y``, ``z`` (m,
        rounded to 1 mm) and ``phi`` (rad, to 1 mrad); ``gate_times``, the
        times (s) it passed gates, in order over its laps, as
        :func:`quad2d.race.follow` finds them; ``lap_time`` (s, the first
        lap's, or None) and ``crash_time`` (s, or None).  A racer that crashed
        is shown up to the sample after its crash.

    Raises
    ------
    ValueError
        If ``track`` is not a Track, there is no racer (or more than
        :data:`RACER_COLORS` has colours), a racer is not a (name, single-run
        Trajectory) pair with finite values, two share a name, or
        ``max_frames`` or ``colors`` is out of range.

    Examples
    --------
    Two vehicles sliding level through both gates of a small track, one twice as fast:

    >>> import numpy as np
    >>> import quad2d
    >>> from quad2d.race import make_track
    >>> track = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.5))
    >>> def slide(speed):
    ...     t = np.linspace(0.0, 5.0 / speed, 51)
    ...     x = np.zeros((51, 6)); x[:, 0] = -1.0 + speed * t; x[:, 1] = 1.5
    ...     return quad2d.Trajectory(t, x, np.zeros((51, 2)), None)
    >>> race = race_payload(track, {"fast": slide(5.0), "slow": slide(2.5)})
    >>> [(r["name"], r["gate_times"], r["lap_time"]) for r in race["racers"]]
    [('fast', [0.2, 0.8], 0.8), ('slow', [0.4, 1.6], 1.6)]
    """
    _check_track(track)
    items = _racer_list(racers)
    max_frames = _whole(max_frames, "max_frames", 2, allow_none=True)
    hexes = _racer_colors(colors, len(items))
    return {
        "track": _track_payload(track),
        "racers": [_racer_payload(track, name, traj, c, max_frames) for (name, traj), c in zip(items, hexes)],
    }


def animate_race(
    track: Track,
    racers,
    *,
    title: str | None = None,
    speed: float = 1.0,
    trail: float | None = None,
    height: int = 440,
    width: int = 640,
    autoplay: bool = False,
    max_frames: int | None = MAX_RACE_FRAMES,
    colors=None,
) -> QuadAnimation:
    """Animate a race: several runs over one track's gates, in the notebook and in the static page.

    Parameters
    ----------
    track : quad2d.race.Track
        The track flown (e.g. ``quad2d.race.builtin_track("loop")``).
    racers : dict or sequence of (str, Trajectory)
        The racers in order, ``{name: run}`` or ``[(name, run), ...]``: each
        one run, x of shape (n, 6), on its own time grid (s).  A racer that
        stops early (a crash, or the end of its run) is held at its last
        sample.
    title : str, optional
        Caption above the scene.
    speed : float, optional
        Playback rate (1.0 = real time); the player also offers 0.25x to 4x.
    trail : float, optional
        Seconds of trail behind each racer; the whole path so far by default.
    height, width : int, optional
        Scene height and widget width, px.
    autoplay : bool, optional
        Start playing when shown.
    max_frames : int or None, optional
        At most this many samples per racer go to the page (default
        :data:`MAX_RACE_FRAMES`); None sends them all.
    colors : sequence of str, optional
        One distinct colour per racer, a name of :data:`quad2d.plotting.PALETTE`
        or a key of :func:`quad2d.plotting.style` (so a racer has the colour
        of its line in the chapter's figures); default :data:`RACER_COLORS`
        in order.

    Returns
    -------
    QuadAnimation
        The player, its ``race`` trait holding :func:`race_payload`; display
        it as the last expression of a cell.

    Raises
    ------
    ValueError
        On a bad track, racer or option, see :func:`race_payload`.

    Examples
    --------
    >>> import numpy as np
    >>> import quad2d
    >>> from quad2d.race import make_track
    >>> track = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.5))
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> x = np.zeros((11, 6)); x[:, 0] = -1.0 + 5.0 * t; x[:, 1] = 1.5
    >>> run = quad2d.Trajectory(t, x, np.zeros((11, 2)), None)
    >>> anim = animate_race(track, {"slider": run}, title="one racer")
    >>> anim.race["racers"][0]["lap_time"], len(anim.race["track"]["gates"])
    (0.8, 2)
    """
    payload = race_payload(track, racers, max_frames=max_frames, colors=colors)
    return QuadAnimation(
        race=payload, view="fit", speed=speed, title=title, trail=trail, height=height, width=width,
        autoplay=autoplay,
    )

