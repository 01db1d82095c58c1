"""Race tracks as data: an ordered list of gates in the vertical (y, z) plane.

A :class:`Gate` is an opening of width ``w`` between two posts, centred at
``(y, z)``; its normal ``n = (cos(angle), sin(angle))`` (angle counter-clockwise
from the +y axis, rad) is the direction in which it must be flown through.
The posts stand at ``centre -+ (w / 2) t`` with ``t = (-sin(angle), cos(angle))``,
the opening's direction; each post is a disc of radius ``post_radius`` (m).
Seen from the side, a gate with ``angle = 0`` is a vertical opening flown
through from left to right (its posts are its bottom and top bars), and one
with ``angle = pi / 2`` a horizontal opening flown through upwards.

A :class:`Track` is the gates in the order they must be passed, where the
vehicle starts (at rest and level, its arm clear of every post), its arena (the ground z = 0, walls ``y_min``,
``y_max`` and a ceiling ``z_max``) and the posts' radius.  Make one with
:func:`make_track` from a list, :func:`load_track` from a small JSON file, or
take a built-in one with :func:`builtin_track` (:data:`BUILTIN`).

What is read is bounded, so that no input can exhaust the machine: at most
:data:`MAX_GATES` gates; every length (coordinates of the gates, the start and
the arena's walls, widths, the posts' radius) within :data:`COORDINATE_LIMIT`
in magnitude; a track file of at most :data:`MAX_FILE_BYTES` bytes, nested at
most :data:`MAX_JSON_DEPTH` levels deep.  Anything else is refused with a
:class:`ValueError` that says what was expected.
"""

from __future__ import annotations

import itertools
import json
import math
import numbers
import os
import re
import reprlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..params import Params

__all__ = ["Gate", "Track", "make_track", "load_track", "builtin_track", "BUILTIN", "DEFAULT_POST_RADIUS",
           "MAX_GATES", "COORDINATE_LIMIT", "MAX_FILE_BYTES", "MAX_JSON_DEPTH"]

#: Radius of each gate post, m (a 5 cm bar), unless a track sets its own.
DEFAULT_POST_RADIUS = 0.05
#: Most gates a track may have; :func:`make_track` and :func:`load_track` refuse more
#: (validating this many takes well under a second).
MAX_GATES = 10_000
#: Largest magnitude of any length of a track, m (1000 km): the coordinates of the gates'
#: centres, of the start and of the arena's walls, the gates' widths and the posts' radius.
#: Within it the geometry's products (about 1e13 m^2 at most) are far from overflowing a float.
COORDINATE_LIMIT = 1e6
#: Largest track file :func:`load_track` reads, bytes (8 MiB; a track of ``MAX_GATES``
#: gates written with ``json.dumps(track.to_dict(), indent=2)`` takes about 2 MB).
MAX_FILE_BYTES = 8 * 2**20
#: Deepest nesting of JSON arrays and objects :func:`load_track` reads (a track needs 4:
#: the track, its gates, a gate, its centre).
MAX_JSON_DEPTH = 8


@dataclass(frozen=True)
class Gate:
    """One gate: an opening between two posts, flown through along its normal.

    Attributes
    ----------
    center : tuple of float
        Centre ``(y, z)`` of the opening, m.
    width : float
        Distance between the two posts' centres, m.
    angle : float
        Direction of the normal, rad, counter-clockwise from the +y axis
        (0: fly through from -y to +y; pi / 2: upwards).
    """

    center: tuple
    width: float
    angle: float

    @property
    def normal(self) -> np.ndarray:
        """Unit normal ``n = (cos(angle), sin(angle))``, the direction of passage, shape (2,)."""
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def tangent(self) -> np.ndarray:
        """Unit direction of the opening ``t = (-sin(angle), cos(angle))``, shape (2,)."""
        return np.array([-math.sin(self.angle), math.cos(self.angle)])

    @property
    def posts(self) -> np.ndarray:
        """Centres of the two posts, ``centre - (w / 2) t`` then ``centre + (w / 2) t``, m, shape (2, 2)."""
        c = np.asarray(self.center, dtype=float)
        half = 0.5 * self.width * self.tangent
        return np.stack([c - half, c + half])


@dataclass(frozen=True)
class Track:
    """A race track: gates to pass in order, a start and an arena.

    Attributes
    ----------
    name : str
        A short name.
    gates : tuple of Gate
        The gates, in the order they must be passed; a lap ends at the last,
        and the next lap goes on to the first again.
    start : tuple of float
        Where the vehicle starts, at rest and level, ``(y, z)``, m.
    post_radius : float
        Radius of every post, m.
    arena : tuple of float
        ``(y_min, y_max, z_max)``, m: leaving ``y_min <= y <= y_max``,
        ``z <= z_max`` (or going below the ground z = 0) is a crash.
    """

    name: str
    gates: tuple
    start: tuple
    post_radius: float = DEFAULT_POST_RADIUS
    arena: tuple = (-10.0, 10.0, 10.0)

    @property
    def n_gates(self) -> int:
        """Number of gates G."""
        return len(self.gates)

    def arrays(self) -> dict:
        """The gates as arrays for vectorised geometry.

        Returns
        -------
        dict
            ``center`` (G, 2) m, ``normal`` (G, 2), ``tangent`` (G, 2),
            ``half_width`` (G,) m and ``posts`` (G, 2, 2) m.
        """
        return {
            "center": np.array([g.center for g in self.gates], dtype=float),
            "normal": np.array([g.normal for g in self.gates]),
            "tangent": np.array([g.tangent for g in self.gates]),
            "half_width": np.array([0.5 * g.width for g in self.gates]),
            "posts": np.array([g.posts for g in self.gates]),
        }

    def to_dict(self) -> dict:
        """The track as plain data, the format :func:`make_track` and :func:`load_track` read.

        Returns
        -------
        dict
        """
        return {
            "name": self.name,
            "start": list(self.start),
            "post_radius": self.post_radius,
            "arena": list(self.arena),
            "gates": [{"center": list(g.center), "width": g.width, "angle": g.angle} for g in self.gates],
        }

    @classmethod
    def from_dict(cls, data, arm_length: float | None = None) -> "Track":
        """The track held by plain data in the format of :meth:`to_dict` (what :func:`load_track` reads), checked.

        Parameters
        ----------
        data : dict
            ``gates`` and ``start``, and optionally ``name``, ``post_radius``
            and ``arena``, as :func:`make_track` takes them.
        arm_length : float, optional
            As in :func:`make_track`.

        Returns
        -------
        Track

        Raises
        ------
        ValueError
            If ``data`` is not such a dict, or the track fails :func:`make_track`'s checks.

        Examples
        --------
        >>> track = builtin_track("loop")
        >>> Track.from_dict(track.to_dict()) == track
        True
        """
        return _from_data(data, "track data", arm_length)


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 60, 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6


def _show(value) -> str:
    """A short ``repr`` of ``value`` for a message (bounded in length and depth, whatever the value)."""
    return _REPR.repr(value)


def _real(value, what: str, limit: float | None = COORDINATE_LIMIT) -> float:
    """``value`` as a float, refusing what is not a finite real number (bools, strings, NaN, inf, huge ints),
    and, if ``limit`` is given, magnitudes beyond it."""
    x = math.nan
    if type(value) is float:  # the common case, quickly
        x = value
    elif isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):  # e.g. an int beyond the range of a float
            pass
    if not math.isfinite(x):
        bound = "" if limit is None else f" of magnitude at most {limit:g} (COORDINATE_LIMIT)"
        raise ValueError(f"{what} must be a finite number{bound}, got {_show(value)}")
    if limit is not None and abs(x) > limit:
        raise ValueError(f"{what} must be a finite number of magnitude at most {limit:g} (COORDINATE_LIMIT), "
                         f"got {_show(value)}")
    return x


def _items(value, n: int, what: str, expected: str) -> list:
    """The n entries of a list, tuple or 1-d array (not a string, a mapping or an iterator), or raise."""
    ok = type(value) in (tuple, list) or (
        isinstance(value, Sequence) and not isinstance(value, (str, bytes, bytearray))) or (
        isinstance(value, np.ndarray) and value.ndim == 1)
    if not ok or len(value) != n:
        raise ValueError(f"{what} must be {expected}, got {_show(value)}")
    return [value[i] for i in range(n)]


def _pair(value, what: str) -> tuple:
    y, z = _items(value, 2, what, "a pair (y, z) of finite numbers in m")
    return (_real(y, f"{what}[0]"), _real(z, f"{what}[1]"))


def _keys(keys) -> str:
    """Dict keys for a message, sorted (keys of any type)."""
    return _show(sorted(keys, key=repr))


def _gate(spec, k: int) -> Gate:
    """A Gate from a Gate, a dict ``{"center", "width", "angle"}`` or a tuple ``(y, z, width, angle)``."""
    where = f"gate {k}"
    if isinstance(spec, Gate):
        center, width, angle = spec.center, spec.width, spec.angle
    elif isinstance(spec, dict):
        missing = {"center", "width", "angle"} - set(spec)
        extra = set(spec) - {"center", "width", "angle"}
        if missing or extra:
            raise ValueError(
                f"{where} must have exactly the keys center, width, angle; "
                f"missing {_keys(missing)}, unknown {_keys(extra)}"
            )
        center, width, angle = spec["center"], spec["width"], spec["angle"]
    elif isinstance(spec, (tuple, list)) and len(spec) == 4:
        center, width, angle = tuple(spec[:2]), spec[2], spec[3]
    else:
        raise ValueError(
            f"{where} must be a Gate, a dict with center, width, angle, or a tuple (y, z, width, angle); "
            f"got {_show(spec)}"
        )
    center = _pair(center, f"{where} center")
    width = _real(width, f"{where} width (m)")
    angle = _real(angle, f"{where} angle (rad)", limit=None)
    if width <= 0.0:
        raise ValueError(f"{where} width must be positive (m), got {width!r}")
    return Gate(center, width, angle)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a, b):
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _point_segment_distances(p, a, b) -> np.ndarray:
    """Distances from points p to segments a-b (a segment of length 0 is the point a), all (K, 2), m: (K,)."""
    ab = b - a
    n2 = _dot(ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.where(n2 > 0.0, _dot(p - a, ab) / n2, 0.0)
    q = a + np.clip(lam, 0.0, 1.0)[:, None] * ab
    return np.hypot(p[:, 0] - q[:, 0], p[:, 1] - q[:, 1])


def _segment_gaps(p0, p1, q0, q1) -> np.ndarray:
    """Smallest distances between segments p0-p1 and q0-q1 in the plane, all (K, 2), m: (K,).

    The pair test of :func:`make_track`'s overlap check (zero where the
    segments cross, else the least of the four endpoint-to-segment distances).
    """
    r, s, d = p1 - p0, q1 - q0, q0 - p0
    denom = _cross(r, s)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a, b = _cross(d, s) / denom, _cross(d, r) / denom
    crossing = (denom != 0.0) & (a >= 0.0) & (a <= 1.0) & (b >= 0.0) & (b <= 1.0)
    gaps = np.minimum.reduce([
        _point_segment_distances(p0, q0, q1), _point_segment_distances(p1, q0, q1),
        _point_segment_distances(q0, p0, p1), _point_segment_distances(q1, p0, p1),
    ])
    return np.where(crossing, 0.0, gaps)


#: Candidate pairs the overlap check handles at once (bounds its memory: about 200 bytes a pair).
_PAIR_CHUNK = 2**17


def _apart_along(normal, center, q0, q1, limit):
    """Whether segment q0-q1 lies wholly beyond ``limit`` on one side of the line through ``center``
    along ``normal`` (all (K, 2)): then nothing on that line comes within ``limit`` of it."""
    s0, s1 = _dot(q0 - center, normal), _dot(q1 - center, normal)
    return (np.minimum(s0, s1) > limit) | (np.maximum(s0, s1) < -limit)


def _first_overlap(posts: np.ndarray, normals: np.ndarray, post_radius: float):
    """The first pair ``(i, j, gap)``, i < j, of gates whose bars (posts included) touch; or None.

    Two gates can touch only if their bars' extents along any direction,
    grown by the posts' radius, overlap.  So the extents along one direction
    (of five: the axes, the diagonals and the bars' median normal; the one
    with the fewest overlaps) are sorted and swept: each gate meets only the
    gates whose extents start before its own ends; of those, only the ones
    whose bounding boxes also meet, and whose bars are not wholly beyond
    ``2 post_radius`` on one side of either bar's line, go to the pair test
    :func:`_segment_gaps`.  A row of well-spaced gates costs O(G log G).
    Long bars close together along every direction (several families of
    long parallel bars) still cost up to G (G - 1) / 2 cheap interval tests,
    in chunks of :data:`_PAIR_CHUNK`.  "First" is in the order ``i``, then
    ``j``, as testing every pair in turn finds it.
    """
    G = posts.shape[0]
    limit = 2.0 * post_radius
    pad = 1e-9 * (post_radius + float(np.max(np.abs(posts))))  # rounding: never miss a pair
    lo, hi = posts.min(axis=1) - (post_radius + pad), posts.max(axis=1) + (post_radius + pad)  # (G, 2)
    centers = 0.5 * (posts[:, 0] + posts[:, 1])
    # Directions to sweep along: the axes, the diagonals and the bars' median normal (across parallel bars).
    turn = np.median(np.arctan2(normals[:, 1], normals[:, 0]) % math.pi)
    sweeps = []
    for u in ([1.0, 0.0], [0.0, 1.0], [math.sqrt(0.5)] * 2, [math.sqrt(0.5), -math.sqrt(0.5)],
              [math.cos(turn), math.sin(turn)]):
        ends_along = posts @ np.array(u)  # (G, 2): the posts projected on u
        low = ends_along.min(axis=1) - (post_radius + pad)
        order = np.argsort(low, kind="stable")
        ends = np.searchsorted(low[order], ends_along.max(axis=1)[order] + (post_radius + pad), side="right")
        counts = np.maximum(ends - np.arange(G) - 1, 0)  # the intervals k+1 .. ends-1 (sorted) meet interval k
        sweeps.append((int(counts.sum()), order, counts))
    _, order, counts = min(sweeps, key=lambda sweep: sweep[0])
    cum = np.concatenate([[0], np.cumsum(counts)])
    best = None
    k0 = 0
    while k0 < G:
        k1 = max(int(np.searchsorted(cum, cum[k0] + _PAIR_CHUNK, side="right")) - 1, k0 + 1)
        n, base = counts[k0:k1], cum[k0:k1] - cum[k0]
        total = int(n.sum())
        reach = int((np.arange(k0, k1) + 1 + n).max())  # the chunk's pairs lie in sorted positions k0 .. reach-1
        if total == 0 or (best is not None and int(order[k0:reach].min()) > best[0]):
            k0 = k1  # no pairs, or none that could come before the overlap found
            continue
        first = np.repeat(np.arange(k0, k1), n)  # sorted positions: box first meets box second
        second = first + 1 + np.arange(total) - np.repeat(base, n)
        k0 = k1
        a, b = order[first], order[second]
        i, j = np.minimum(a, b), np.maximum(a, b)
        keep = np.all((lo[j] <= hi[i]) & (lo[i] <= hi[j]), axis=1)  # the boxes meet
        if best is not None:  # only a pair before the one found can change the answer
            keep &= (i < best[0]) | ((i == best[0]) & (j < best[1]))
        i, j = i[keep], j[keep]
        pi0, pi1, pj0, pj1 = posts[i, 0], posts[i, 1], posts[j, 0], posts[j, 1]
        keep = ~(_apart_along(normals[i], centers[i], pj0, pj1, limit + pad)
                 | _apart_along(normals[j], centers[j], pi0, pi1, limit + pad))
        if not keep.any():
            continue
        i, j = i[keep], j[keep]
        gaps = _segment_gaps(pi0[keep], pi1[keep], pj0[keep], pj1[keep])
        touch = np.flatnonzero(gaps <= limit)
        if touch.size:
            m = touch[np.lexsort((j[touch], i[touch]))[0]]
            best = (int(i[m]), int(j[m]), float(gaps[m]))  # before any earlier best, by the filter above
    return best


def _start_contact(posts: np.ndarray, start: tuple, arm_length: float, post_radius: float):
    """Index of the first gate a level vehicle at rest at ``start`` touches (as :mod:`~quad2d.race.gates`
    defines contact: the arm within ``post_radius`` of a post's centre), or None."""
    from .gates import rotor_tips, swept_post_contacts  # the geometry module; it imports this one

    tips = rotor_tips(np.array([[start[0], start[1], 0.0, 0.0, 0.0, 0.0]]), arm_length)
    hits = swept_post_contacts({"posts": posts}, tips, tips, post_radius)[0]
    return int(np.argmax(hits)) if hits.any() else None


def make_track(gates, start, name: str = "custom", post_radius: float = DEFAULT_POST_RADIUS,
               arena=(-10.0, 10.0, 10.0), arm_length: float | None = None) -> Track:
    """A validated track from a list of gates.

    Parameters
    ----------
    gates : sequence
        From 2 to :data:`MAX_GATES` gates, in the order they are passed, each a
        :class:`Gate`, a dict ``{"center": (y, z), "width": w, "angle": a}``
        or a tuple ``(y, z, w, a)``: centre in m, width between the posts' centres in m,
        normal angle in rad.
    start : (float, float)
        Start position ``(y, z)``, m, above the ground and inside the arena;
        the vehicle starts there at rest and level.
    name : str, optional
        A short name.
    post_radius : float, optional
        Radius of the posts, m (>= 0).
    arena : (float, float, float), optional
        ``(y_min, y_max, z_max)``, m.
    arm_length : float, optional
        Arm length ``l`` of the vehicle that starts there, m (> 0), used only
        to check that it does not start touching a post; default: that of
        :meth:`quad2d.Params.realistic` (0.25 m), the race environments' vehicle.

    Returns
    -------
    Track

    Raises
    ------
    ValueError
        If there are fewer than 2 gates or more than :data:`MAX_GATES`; a
        gate is malformed, has a non-finite (NaN) entry or a width not
        larger than ``2 post_radius`` (no opening); a length is beyond
        :data:`COORDINATE_LIMIT`; two gates overlap (their bars, posts
        included, touch); a post is below the ground; the start is not above
        the ground or lies outside the arena, or a gate does; the level
        vehicle at the start touches a post.

    Notes
    -----
    Two gates are tested against each other only if their bars' extents,
    grown by the posts' radius, meet along several directions (a sorted
    sweep), so a row of G well-spaced gates costs O(G log G), not the
    G (G - 1) / 2 pair tests of trying every pair.  The slow case left is
    long bars close together along every such direction (several families
    of long parallel bars), up to about G^2 / 4 cheap interval tests.

    Examples
    --------
    >>> track = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.0))
    >>> track.n_gates, track.gates[1].posts.tolist()
    (2, [[3.0, 1.0], [3.0, 2.0]])
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be a non-empty string, got {_show(name)}")
    post_radius = _real(post_radius, "post_radius (m)")
    if post_radius < 0.0:
        raise ValueError(f"post_radius must be >= 0 (m), got {post_radius!r}")
    if arm_length is None:
        arm_length = Params.realistic().l
    arm_length = _real(arm_length, "arm_length (m)")
    if arm_length <= 0.0:
        raise ValueError(f"arm_length must be positive (m), got {arm_length!r}")
    if isinstance(gates, (str, bytes, bytearray, dict)):
        raise ValueError(f"gates must be a sequence of gates, got {_show(gates)}")
    try:
        specs = list(itertools.islice(iter(gates), MAX_GATES + 1))
    except TypeError:
        raise ValueError(f"gates must be a sequence of gates, got {_show(gates)}") from None
    if len(specs) < 2:
        raise ValueError(f"a track needs at least 2 gates, got {len(specs)}")
    if len(specs) > MAX_GATES:
        raise ValueError(f"a track has at most MAX_GATES = {MAX_GATES} gates, got more")
    built = [_gate(spec, k) for k, spec in enumerate(specs)]
    y_min, y_max, z_max = (_real(a, f"arena[{i}] (m)") for i, a in
                           enumerate(_items(arena, 3, "arena", "(y_min, y_max, z_max) in m")))
    if not (y_min < y_max and z_max > 0.0):
        raise ValueError(f"arena must have y_min < y_max and z_max > 0 (m), got {_show(arena)}")
    start = _pair(start, "start")
    if start[1] <= 0.0:
        raise ValueError(f"start must be above the ground (z > 0 m), got {start!r}")
    if not (y_min < start[0] < y_max and start[1] < z_max):
        raise ValueError(f"start {start!r} lies outside the arena {(y_min, y_max, z_max)!r}")
    # Every gate alone: an opening, above the ground, inside the arena.  The posts as Gate.posts has them.
    centers = np.array([g.center for g in built])  # (G, 2)
    widths = np.array([g.width for g in built])
    tangents = np.array([[-math.sin(g.angle), math.cos(g.angle)] for g in built])
    half = (0.5 * widths)[:, None] * tangents
    posts = np.stack([centers - half, centers + half], axis=1)  # (G, 2 posts, 2)
    shut = widths <= 2.0 * post_radius
    low = posts[:, :, 1].min(axis=1)
    out = ((posts[..., 0] - post_radius < y_min) | (posts[..., 0] + post_radius > y_max)
           | (posts[..., 1] + post_radius > z_max)).any(axis=1)
    bad = np.flatnonzero(shut | (low < 0.0) | out)
    if bad.size:
        k = int(bad[0])
        if shut[k]:
            raise ValueError(
                f"gate {k} has no opening: its width {built[k].width!r} m is not larger than "
                f"two post radii ({2.0 * post_radius!r} m)"
            )
        if low[k] < 0.0:
            raise ValueError(f"gate {k} is below the ground: a post is at z = {low[k]:.6g} m (z must be >= 0)")
        raise ValueError(f"gate {k} does not fit in the arena {(y_min, y_max, z_max)!r} "
                         f"(posts at {posts[k].tolist()})")
    touched = _start_contact(posts, start, arm_length, post_radius)
    if touched is not None:
        raise ValueError(
            f"start {start!r} touches gate {touched}'s posts (at {posts[touched].tolist()}): a level vehicle "
            f"of arm length {arm_length!r} m there comes within the post radius {post_radius!r} m of a post"
        )
    overlap = _first_overlap(posts, np.stack([tangents[:, 1], -tangents[:, 0]], axis=1), post_radius)
    if overlap is not None:
        i, j, gap = overlap
        raise ValueError(
            f"gates {i} and {j} overlap: their bars come within {gap:.6g} m of each other "
            f"(posts of radius {post_radius!r} m need more than {2.0 * post_radius!r} m)"
        )
    return Track(name, tuple(built), start, post_radius, (y_min, y_max, z_max))


_TRACK_KEYS = ("name", "gates", "start", "post_radius", "arena")


def _from_data(data, where: str, arm_length: float | None = None) -> Track:
    if not isinstance(data, dict) or "gates" not in data or "start" not in data:
        raise ValueError(f"{where} must hold an object with at least the keys gates and start")
    extra = set(data) - set(_TRACK_KEYS)
    if extra:
        raise ValueError(f"{where}: unknown keys {_keys(extra)}; the keys are {sorted(_TRACK_KEYS)}")
    if not isinstance(data["gates"], list):
        raise ValueError(f"{where}: gates must be a list of gates, got {_show(data['gates'])}")
    return make_track(data["gates"], data["start"], data.get("name", "custom"),
                      data.get("post_radius", DEFAULT_POST_RADIUS), data.get("arena", (-10.0, 10.0, 10.0)),
                      arm_length)


#: A JSON string, or what is left of an unterminated one (always matches at a quote, so a scan is linear).
_JSON_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?', re.DOTALL)


def _json_depth(text: str) -> int:
    """Deepest nesting of arrays and objects in JSON text (brackets inside strings not counted)."""
    bare = np.frombuffer(_JSON_STRING.sub("", text).encode("utf-8", "replace"), dtype=np.uint8)
    steps = (np.isin(bare, (ord("["), ord("{"))).astype(np.int32)
             - np.isin(bare, (ord("]"), ord("}"))).astype(np.int32))
    return int(np.cumsum(steps).max(initial=0))


def load_track(path, arm_length: float | None = None) -> Track:
    """A track from a small JSON file, in the format of :meth:`Track.to_dict`.

    Parameters
    ----------
    path : str or pathlib.Path
        A JSON file (UTF-8, at most :data:`MAX_FILE_BYTES` bytes) with an
        object ``{"name": ..., "start": [y, z], "gates": [{"center": [y, z],
        "width": w, "angle": a}, ...]}`` (m, m, rad) and, optionally,
        ``post_radius`` (m) and ``arena`` ``[y_min, y_max, z_max]`` (m).
    arm_length : float, optional
        As in :func:`make_track`.

    Returns
    -------
    Track

    Raises
    ------
    ValueError
        If the file is larger than :data:`MAX_FILE_BYTES`, is not UTF-8 text
        or not valid JSON, nests arrays and objects deeper than
        :data:`MAX_JSON_DEPTH` levels, or the track fails
        :func:`make_track`'s checks.
    OSError
        If the file cannot be read.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a str or a pathlib.Path, got {_show(path)}")
    path = Path(path)
    with path.open("rb") as f:
        raw = f.read(MAX_FILE_BYTES + 1)
    if len(raw) > MAX_FILE_BYTES:
        raise ValueError(f"{path} is larger than MAX_FILE_BYTES = {MAX_FILE_BYTES} bytes: not a track file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path} is not UTF-8 text: {exc}") from None
    depth = _json_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise ValueError(f"{path} nests arrays and objects {depth} levels deep; a track file has at most "
                         f"MAX_JSON_DEPTH = {MAX_JSON_DEPTH}")
    try:
        data = json.loads(text)
    except (ValueError, RecursionError) as exc:  # JSONDecodeError, or an integer literal too long to read
        raise ValueError(f"{path} is not valid JSON: {exc}") from None
    return _from_data(data, str(path), arm_length)


_LOOP = {
    "name": "loop",
    "start": [-3.0, 1.0],
    "arena": [-6.0, 6.0, 7.0],
    "gates": [
        {"center": [0.0, 1.2], "width": 1.0, "angle": 0.0},  # low, flown to the right
        {"center": [3.0, 3.0], "width": 1.0, "angle": 0.5 * math.pi},  # right side, upwards
        {"center": [0.0, 4.8], "width": 1.0, "angle": math.pi},  # high, to the left
        {"center": [-3.0, 3.0], "width": 1.0, "angle": -0.5 * math.pi},  # left side, downwards
    ],
}

_REVERSAL = {
    "name": "reversal",
    "start": [-3.0, 1.0],
    "arena": [-6.0, 6.0, 7.0],
    "gates": [
        {"center": [-1.0, 1.5], "width": 1.0, "angle": 0.0},  # to the right
        {"center": [0.5, 4.0], "width": 1.0, "angle": 0.5 * math.pi},  # climb through
        {"center": [1.7, 4.0], "width": 1.0, "angle": -0.5 * math.pi},  # and straight back down
        {"center": [3.5, 1.5], "width": 1.0, "angle": 0.0},  # then right, low
    ],
}

#: The built-in tracks by name: ``"loop"`` (four gates around a vertical loop,
#: 6 m wide and 3.6 m high) and ``"reversal"`` (a climb through a horizontal
#: gate and straight back down through the one beside it, their centres 1.2 m
#: apart: a tight vertical reversal).
BUILTIN = {"loop": _LOOP, "reversal": _REVERSAL}


def builtin_track(name: str) -> Track:
    """One of the built-in tracks.

    Parameters
    ----------
    name : str
        A key of :data:`BUILTIN`: ``"loop"`` or ``"reversal"``.

    Returns
    -------
    Track

    Examples
    --------
    >>> builtin_track("loop").n_gates
    4
    """
    if not isinstance(name, str) or name not in BUILTIN:
        raise ValueError(f"unknown track {_show(name)}; the built-in tracks are {sorted(BUILTIN)}")
    return _from_data(BUILTIN[name], f"built-in track {name!r}")
