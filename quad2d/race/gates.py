"""Gate geometry, written once and vectorised over a batch of vehicles.

Between two samples ``x0`` and ``x1`` of a vehicle's state the centre C and
both rotor tips ``C -+ l (cos(phi), sin(phi))`` are taken to move on straight
lines (the sampled motion, as in any segment-crossing test).  Then, for every
gate of a track:

* **crossing**: the path of C crosses the gate's line between the posts,
  ``|t . (C - c)| < w / 2``, in the direction of the normal ``n`` (from
  ``n . (C - c) < 0`` to ``>= 0``); crossing it the other way is a
  wrong-way crossing and passes nothing;
* **post contact**: the arm, swept from its pose at ``x0`` to its pose at
  ``x1`` (the region covered by the segments between the interpolated tips),
  comes within ``post_radius`` of a post's centre.

A crossing without post contact is a pass: the whole vehicle went through the
opening, since an arm that straddled the gate's line with a tip beyond a post
would have swept across that post.  Touching a post, any part of the vehicle
below the ground ``z = 0``, or the centre leaving the arena is a crash.
:func:`race_step` applies these rules to one step of N vehicles, gates in
order (two gates can be passed in one step); :func:`follow` to a whole run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_float_array, check_finite, positive_number
from .tracks import Track

__all__ = ["rotor_tips", "crossings", "post_contacts", "race_step", "follow", "RaceLog", "gate_crossings",
           "swept_post_contacts"]


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _states(x, name: str) -> np.ndarray:
    x = as_float_array(x, name)
    if x.ndim == 0 or x.shape[-1] != 6:
        raise ValueError(f"{name} must have shape (6,) or (N, 6) ([y, z, phi, y_dot, z_dot, phi_dot]), got {x.shape}")
    check_finite(x, name)
    return x


def rotor_tips(x, l: float):
    """Positions of the two rotor tips, ``C + l (cos(phi), sin(phi))`` (rotor 1) and ``C - ...`` (rotor 2).

    Parameters
    ----------
    x : array_like, shape (..., 6)
        State(s) ``[y, z, phi, y_dot, z_dot, phi_dot]``.
    l : float
        Arm length, m.

    Returns
    -------
    tip1, tip2 : ndarray, shape (..., 2)
        ``(y, z)`` of the +y arm's tip (F1's rotor) and of the -y arm's tip, m.

    Examples
    --------
    >>> tip1, tip2 = rotor_tips([0.0, 1.0, 0.0, 0, 0, 0], 0.25)
    >>> tip1.tolist(), tip2.tolist()
    ([0.25, 1.0], [-0.25, 1.0])
    """
    x = _states(x, "x")
    l = positive_number(l, "l", "m")
    c = x[..., 0:2]
    arm = l * np.stack([np.cos(x[..., 2]), np.sin(x[..., 2])], axis=-1)
    return c + arm, c - arm


def gate_crossings(g, c0, c1):
    """Crossings of each gate's opening by the centre's straight path over one step, without input checks.

    The kernel of :func:`crossings`, :func:`race_step` and the racing environment.

    Parameters
    ----------
    g : dict
        The track's gate arrays (:meth:`Track.arrays <quad2d.race.Track.arrays>`): ``center``,
        ``normal``, ``tangent`` (G, 2) and ``half_width`` (G,), m.
    c0, c1 : ndarray, shape (N, 2)
        Centres of the vehicles at the step's start and end, m.

    Returns
    -------
    forward, backward : ndarray of bool, shape (N, G)
        The path crosses the opening along the gate's normal (or against it).
    s : ndarray, shape (N, G)
        Fraction of the step at which the path meets the gate's line, in [0, 1].
    """
    rel0 = c0[:, None, :] - g["center"]  # (N, G, 2)
    rel1 = c1[:, None, :] - g["center"]
    d0, d1 = _dot(rel0, g["normal"]), _dot(rel1, g["normal"])
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(d0 != d1, d0 / (d0 - d1), 0.0)
    lateral = _dot(rel0 + s[..., None] * (rel1 - rel0), g["tangent"])
    inside = np.abs(lateral) < g["half_width"]
    forward = (d0 < 0.0) & (d1 >= 0.0) & inside
    backward = (d0 >= 0.0) & (d1 < 0.0) & inside
    return forward, backward, np.clip(s, 0.0, 1.0)


def _point_segment_distance(p, a, b):
    """Distance from points p to segments a-b, all broadcasting (..., 2)."""
    ab = b - a
    n2 = _dot(ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.where(n2 > 0.0, _dot(p - a, ab) / n2, 0.0)
    lam = np.clip(lam, 0.0, 1.0)
    q = a + lam[..., None] * ab
    return np.hypot(*np.moveaxis(p - q, -1, 0))


def _swept_hits(p, a0, b0, a1, b1, radius):
    """Whether the arm swept from a0-b0 to a1-b1 (tips moving on lines) comes within radius of points p.

    A point lies on the arm at fraction s of the step, ``A(s) + lam (B(s) - A(s))``
    with ``0 <= s, lam <= 1``, when ``cross(B(s) - A(s), p - A(s)) = 0``, a
    quadratic in s; near misses are measured to the region's edges (the arm at
    both samples and the two tips' paths).
    """
    da, db = a1 - a0, b1 - b0
    D0, dD = b0 - a0, db - da
    q = p - a0
    qa = -_cross(dD, da)
    qb = _cross(dD, q) - _cross(D0, da)
    qc = _cross(D0, q)
    hit = np.zeros(np.broadcast_shapes(qa.shape, qb.shape, qc.shape), dtype=bool)
    scale = np.abs(qa) + np.abs(qb) + np.abs(qc)
    with np.errstate(divide="ignore", invalid="ignore"):
        linear = np.abs(qa) <= 1e-12 * scale
        disc = qb * qb - 4.0 * qa * qc
        root = np.sqrt(np.maximum(disc, 0.0))
        candidates = (
            np.where(linear, -qc / qb, (-qb - root) / (2.0 * qa)),
            np.where(linear, np.nan, (-qb + root) / (2.0 * qa)),
        )
        real = linear | (disc >= 0.0)
        for s in candidates:
            ok = real & (s >= 0.0) & (s <= 1.0)
            s = np.where(ok, s, 0.0)[..., None]
            a = a0 + s * da
            D = D0 + s * dD
            n2 = _dot(D, D)
            lam = np.where(n2 > 0.0, _dot(p - a, D) / n2, -1.0)
            hit |= ok & (lam >= 0.0) & (lam <= 1.0)
    near = np.minimum.reduce([
        _point_segment_distance(p, a0, b0),
        _point_segment_distance(p, a1, b1),
        _point_segment_distance(p, a0, a1),
        _point_segment_distance(p, b0, b1),
    ])
    return hit | (near <= radius)


def swept_post_contacts(g, tips0, tips1, radius):
    """Whether each vehicle's arm, swept over one step, touches a post of each gate; no input checks.

    The kernel of :func:`post_contacts`, :func:`race_step` and the racing environment.
    Every point of the swept arm is within l of the centre's path (the
    interpolated arm is never longer than l), so only the posts within
    ``l + radius`` of that path need the full test.

    Parameters
    ----------
    g : dict
        The track's gate arrays; ``posts`` (G, 2, 2), m.
    tips0, tips1 : tuple of 2 ndarrays, shape (N, 2)
        The rotor tips at the step's start and end (:func:`rotor_tips`), m.
    radius : float
        Post radius, m.

    Returns
    -------
    ndarray of bool, shape (N, G)
    """
    n, G = tips0[0].shape[0], g["posts"].shape[0]
    c0, c1 = 0.5 * (tips0[0] + tips0[1]), 0.5 * (tips1[0] + tips1[1])
    l = 0.5 * np.hypot(*(tips0[0] - tips0[1]).T)  # (N,)
    posts = g["posts"].reshape(1, 2 * G, 2)
    near = _point_segment_distance(posts, c0[:, None, :], c1[:, None, :]) <= (l + radius)[:, None] * (1 + 1e-9)
    hits = np.zeros((n, 2 * G), dtype=bool)
    k, j = np.nonzero(near)
    if k.size:
        hits[k, j] = _swept_hits(posts[0, j], tips0[0][k], tips0[1][k], tips1[0][k], tips1[1][k], radius)
    return hits.reshape(n, G, 2).any(axis=-1)


def _pair_of_states(x0, x1):
    x0, x1 = _states(x0, "x0"), _states(x1, "x1")
    if x0.shape != x1.shape:
        raise ValueError(f"x0 and x1 must have the same shape, got {x0.shape} and {x1.shape}")
    return x0.reshape(-1, 6), x1.reshape(-1, 6), x0.shape[:-1]


def _check_track(track):
    if not isinstance(track, Track):
        raise ValueError(f"track must be a quad2d.race.Track (make_track, builtin_track), got {type(track).__name__}")


def crossings(track: Track, x0, x1):
    """Which gates the centre's path crosses between two samples, and which way.

    Parameters
    ----------
    track : Track
    x0, x1 : array_like, shape (6,) or (N, 6)
        States at the two samples (only the centre's position is used here).

    Returns
    -------
    forward, backward : ndarray of bool, shape (G,) or (N, G)
        The path of C crosses gate k's opening along its normal (forward) or
        against it (backward, the wrong way).
    fraction : ndarray, shape (G,) or (N, G)
        Where along the step the centre meets the gate's line, in [0, 1].
    """
    _check_track(track)
    x0, x1, batch = _pair_of_states(x0, x1)
    fwd, bwd, s = gate_crossings(track.arrays(), x0[:, :2], x1[:, :2])
    G = track.n_gates
    return fwd.reshape(*batch, G), bwd.reshape(*batch, G), s.reshape(*batch, G)


def post_contacts(track: Track, x0, x1, l: float):
    """Which gates' posts the arm touches while moving from one sample to the next.

    Parameters
    ----------
    track : Track
        Supplies the posts and their radius ``track.post_radius`` (m).
    x0, x1 : array_like, shape (6,) or (N, 6)
        States at the two samples.
    l : float
        Arm length, m.

    Returns
    -------
    ndarray of bool, shape (G,) or (N, G)
        The swept arm comes within ``post_radius`` of a post of gate k.
    """
    _check_track(track)
    x0, x1, batch = _pair_of_states(x0, x1)
    hits = swept_post_contacts(track.arrays(), rotor_tips(x0, l), rotor_tips(x1, l), track.post_radius)
    return hits.reshape(*batch, track.n_gates)


def race_step(track: Track, x0, x1, l: float, next_gate):
    """One step of a race for N vehicles: gates passed in order, and crashes.

    Parameters
    ----------
    track : Track
    x0, x1 : array_like, shape (N, 6)
        States at the start and the end of the step.
    l : float
        Arm length, m.
    next_gate : array_like of int, shape (N,)
        Index of the gate each vehicle must pass next; after the last gate
        comes the first again (the next lap).

    Returns
    -------
    next_gate : ndarray of int, shape (N,)
        The gate each vehicle must pass next after the step.
    passed : ndarray of int, shape (N,)
        Gates passed during the step (0, 1 or more), in order.
    crashed : ndarray of bool, shape (N,)
        A post was touched, part of the vehicle (centre or a rotor tip) is
        below the ground at ``x1``, or its centre left the arena.
    """
    _check_track(track)
    x0, x1, _ = _pair_of_states(x0, x1)
    n = x0.shape[0]
    nxt = np.asarray(next_gate)
    if nxt.shape != (n,) or nxt.dtype.kind not in "iu" or np.any((nxt < 0) | (nxt >= track.n_gates)):
        raise ValueError(f"next_gate must be whole numbers in [0, {track.n_gates}), one per vehicle, shape ({n},)")
    g = track.arrays()
    tips0, tips1 = rotor_tips(x0, l), rotor_tips(x1, l)
    forward, _, s = gate_crossings(g, x0[:, :2], x1[:, :2])
    contact = swept_post_contacts(g, tips0, tips1, track.post_radius).any(axis=1)
    # Gates in order: the next one, then (later in the same step) the one after, ...
    nxt = nxt.astype(int).copy()
    passed = np.zeros(n, dtype=int)
    since = np.full(n, -1.0)
    rows = np.arange(n)
    for _ in range(track.n_gates):
        ok = forward[rows, nxt] & (s[rows, nxt] >= since) & ~contact
        if not ok.any():
            break
        since = np.where(ok, s[rows, nxt], since)
        passed += ok
        nxt = np.where(ok, (nxt + 1) % track.n_gates, nxt)
    y_min, y_max, z_max = track.arena
    low = np.minimum(np.minimum(tips1[0][:, 1], tips1[1][:, 1]), x1[:, 1])
    outside = (x1[:, 0] < y_min) | (x1[:, 0] > y_max) | (x1[:, 1] > z_max)
    return nxt, passed, contact | (low < 0.0) | outside


@dataclass(frozen=True)
class RaceLog:
    """What happened in a run over a track, per vehicle.

    Attributes
    ----------
    gate_times : list of list of float
        For each vehicle, the times (s) at which it passed gates, in order
        (interpolated within the step at the centre's crossing).
    crash_time : ndarray, shape (N,)
        Time of the sample after which the vehicle crashed, s (NaN: no crash).
    n_gates : int
        Gates in a lap of the track.
    """

    gate_times: list
    crash_time: np.ndarray
    n_gates: int

    @property
    def passed(self) -> np.ndarray:
        """Gates passed by each vehicle before its crash or the end of the run, shape (N,)."""
        return np.array([len(t) for t in self.gate_times])

    @property
    def lap_time(self) -> np.ndarray:
        """Time at which each vehicle passed the last gate of its first lap, s (NaN: not done), shape (N,)."""
        return np.array([t[self.n_gates - 1] if len(t) >= self.n_gates else np.nan for t in self.gate_times])

    @property
    def finished(self) -> np.ndarray:
        """Whether each vehicle completed a lap (every gate in order) without crashing first, shape (N,)."""
        return np.isfinite(self.lap_time)


def follow(track: Track, t, x, l: float) -> RaceLog:
    """Apply the race rules to a whole run, sample after sample.

    A vehicle that crashes stops counting gates.  Passing the last gate of a
    lap completes it (so ``RaceLog.lap_time`` is the first lap's time).

    Parameters
    ----------
    track : Track
    t : array_like, shape (n,)
        Sample times, s (e.g. ``Trajectory.t``).
    x : array_like, shape (n, 6) or (n, N, 6)
        States at the samples (e.g. ``Trajectory.x``), one vehicle or N.
    l : float
        Arm length, m.

    Returns
    -------
    RaceLog

    Examples
    --------
    A vehicle sliding level and fast straight through both gates of a track:

    >>> from quad2d.race import make_track
    >>> track = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.5))
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> x = np.zeros((11, 6)); x[:, 0] = -1.0 + 5.0 * t; x[:, 1] = 1.5
    >>> follow(track, t, x, 0.25).gate_times
    [[0.2, 0.8]]
    """
    _check_track(track)
    t = as_float_array(t, "t")
    x = _states(x, "x")
    if t.ndim != 1 or x.shape[0] != t.size or x.ndim not in (2, 3):
        raise ValueError(f"t must be (n,) and x (n, 6) or (n, N, 6) with the same n; got {t.shape} and {x.shape}")
    xs = x if x.ndim == 3 else x[:, None, :]
    n = xs.shape[1]
    nxt = np.zeros(n, dtype=int)
    alive = np.ones(n, dtype=bool)
    crash_time = np.full(n, np.nan)
    times: list[list[float]] = [[] for _ in range(n)]
    g = track.arrays()
    for i in range(t.size - 1):
        if not alive.any():
            break
        new_next, passed, crashed = race_step(track, xs[i], xs[i + 1], l, nxt)
        _, _, s = gate_crossings(g, xs[i][:, :2], xs[i + 1][:, :2])
        for k in np.flatnonzero(alive & (passed > 0)):
            for j in range(passed[k]):
                gate = (nxt[k] + j) % track.n_gates
                times[k].append(float(t[i] + s[k, gate] * (t[i + 1] - t[i])))
        nxt = np.where(alive, new_next, nxt)
        newly = alive & crashed
        crash_time[newly] = t[i]
        alive &= ~crashed
    return RaceLog(times, crash_time, track.n_gates)
