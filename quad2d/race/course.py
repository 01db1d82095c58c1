"""The capstones' gate course: four gates as vertical planes, and the times they are passed.

Both capstones (``assignments/capstone_gate_course.ipynb`` and
``assignments/capstone_real_vehicle.ipynb``) fly the same course, defined here once:
four gates, each the vertical plane ``y = y_gate`` with an opening of ``+- half_opening``
about the centre height ``z_gate``, passed in order from ``-y`` to ``+y``.

The rule is simpler than a :class:`~quad2d.race.Track`'s (:mod:`~quad2d.race.gates`):
only the centre counts (no posts, no arm), and the *first* crossing of a gate's plane
after the previous gate decides; if it is outside the opening, the run stops there (a
later crossing inside does not count). :func:`~quad2d.race.gates.gate_crossings`
reports only crossings inside an opening, so it cannot tell a miss from not arriving.

Examples
--------
>>> import numpy as np
>>> from quad2d.race import gate_course, plane_gate_times
>>> course = gate_course()
>>> course.gates[:, 0].tolist()
[2.0, 4.0, 6.0, 8.0]
>>> t = np.linspace(0.0, 1.0, 11)  # s; along z = 1 m at 2 m/s
>>> plane_gate_times(t, 2.0 * t, np.ones_like(t), [[0.5, 1.0], [1.5, 1.2]], 0.25).tolist()
[0.25, 0.75]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_float_array, check_finite, real_number

__all__ = ["GateCourse", "gate_course", "plane_gate_times"]


@dataclass(frozen=True)
class GateCourse:
    """A course of gates that are vertical planes, passed in order towards +y.

    Attributes
    ----------
    gates : ndarray, shape (G, 2)
        Centre ``[y, z]`` of each gate, m, in the order they are passed (``y`` increasing).
    half_opening : float
        Half the height of every opening, m: a gate's plane is passed at height ``z`` when
        ``|z - z_gate| <= half_opening``.
    start : ndarray, shape (6,)
        Initial state ``[y, z, phi, vy, vz, omega]`` (m, m, rad, m/s, m/s, rad/s).
    """

    gates: np.ndarray
    half_opening: float
    start: np.ndarray

    def times(self, t, y, z) -> np.ndarray:
        """Times the gates of this course are passed, in order, up to the first gate missed.

        Parameters
        ----------
        t : array_like, shape (K,)
            Sample times, s, strictly increasing.
        y, z : array_like, shape (K,)
            Position of the vehicle's centre at those times, m.

        Returns
        -------
        ndarray, shape (P,)
            :func:`plane_gate_times` with this course's gates and opening, s.
        """
        return plane_gate_times(t, y, z, self.gates, self.half_opening)


def gate_course() -> GateCourse:
    """The capstones' four-gate course (a fresh copy: its arrays may be changed freely).

    Gates at ``[y, z]`` = (2, 1), (4, 2), (6, 1), (8, 1.5) m, openings of +- 0.25 m, and a start
    hovering level and at rest at ``y = 0``, ``z = 1`` m.

    Returns
    -------
    GateCourse
        The gates (4, 2) in m, the half opening 0.25 m and the initial state (6,).
    """
    return GateCourse(
        gates=np.array([[2.0, 1.0], [4.0, 2.0], [6.0, 1.0], [8.0, 1.5]]),
        half_opening=0.25,
        start=np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
    )


def _samples(value, name: str, n: int | None) -> np.ndarray:
    arr = as_float_array(value, name)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"{name} must be a 1-D array of at least 2 samples, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} must have as many samples as t ({n}), got {arr.size}")
    check_finite(arr, name)
    return arr


def plane_gate_times(t, y, z, gates, half_opening) -> np.ndarray:
    """Times at which a sampled flight passes gates that are vertical planes, in order.

    Between samples the centre is taken to move on a straight line. Gate ``j`` is the plane
    ``y = gates[j, 0]``, crossed towards +y at the first step ``k`` (after the step that passed
    gate ``j - 1``) with ``y[k] < y_gate <= y[k + 1]``; at the fraction
    ``a = (y_gate - y[k]) / (y[k + 1] - y[k])`` of that step the height
    ``z[k] + a (z[k + 1] - z[k])`` must be within ``half_opening`` of ``gates[j, 1]``
    (boundary included), and the gate is passed at ``t[k] + a (t[k + 1] - t[k])``. The first
    gate whose plane is never crossed, or crossed outside its opening, ends the list.

    Parameters
    ----------
    t : array_like, shape (K,)
        Sample times, s, strictly increasing, K >= 2.
    y, z : array_like, shape (K,)
        Horizontal position and height of the vehicle's centre at those times, m.
    gates : array_like, shape (G, 2)
        Centre ``[y, z]`` of each gate, m, in the order they must be passed.
    half_opening : float
        Half the height of every opening, m, >= 0.

    Returns
    -------
    ndarray, shape (P,)
        Times the first ``P <= G`` gates were passed, s, increasing; empty if the first is missed.

    Raises
    ------
    ValueError
        If the samples are not 1-D, finite, of one length (at least 2), or ``t`` is not strictly
        increasing; if ``gates`` is not a finite (G, 2) array; if ``half_opening`` is not a
        finite number >= 0.
    """
    t = _samples(t, "t", None)
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("t must be strictly increasing (sample times, s)")
    y = _samples(y, "y", t.size)
    z = _samples(z, "z", t.size)
    g = as_float_array(gates, "gates")
    if g.ndim != 2 or g.shape[1] != 2:
        raise ValueError(f"gates must have shape (G, 2) holding [y, z] of each centre (m), got shape {g.shape}")
    check_finite(g, "gates")
    half = real_number(half_opening, "half_opening", "m", low=0.0)
    times: list[float] = []
    k0 = 0
    for y_gate, z_gate in g:
        crossing = np.nonzero((y[k0:-1] < y_gate) & (y[k0 + 1:] >= y_gate))[0]
        if crossing.size == 0:
            break
        k = k0 + int(crossing[0])
        a = (y_gate - y[k]) / (y[k + 1] - y[k])
        if abs(z[k] + a * (z[k + 1] - z[k]) - z_gate) > half:
            break
        times.append(float(t[k] + a * (t[k + 1] - t[k])))
        k0 = k + 1
    return np.array(times, dtype=float)
