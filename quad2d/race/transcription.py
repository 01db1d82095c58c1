"""The time-optimal lap on the full planar model, by direct transcription (CasADi and IPOPT).

:func:`~quad2d.race.optimal.time_optimal` searches a family of smooth flat
paths (polynomials through the gates, upright flight); this module drops the
family and optimises the rotor thrusts themselves, on the model of
:mod:`quad2d.dynamics`:

* **multiple shooting**: the lap is cut into segments, start to gate 0, gate 0
  to gate 1, ...; segment j lasts ``T_j`` (a decision variable, s) and holds
  ``nodes_per_gate`` control intervals of length ``h_j = T_j / nodes_per_gate``;
  on each interval the two rotor thrusts ``F1, F2`` are constant (in
  ``[0, F_max]``) and the state at its end is ``substeps`` classical RK4 steps of
  ``h_j / substeps`` from the state at its start, the same rule as
  :func:`quad2d.simulate` with ``method="rk4"``, so a replay on that grid
  (:meth:`TranscribedLap.replay_grid`) flies the very same states;
* **the gates**: gate j is crossed at the last node of segment j: the centre C
  on the gate's line (``n . (C - c) = 0``), within the opening by the posts'
  radius and ``clearance`` (``|t . (C - c)| <= w / 2 - post_radius - clearance``),
  with a velocity of at least ``min_speed`` along the normal ``n``;
* **the posts**: at ``samples`` points of every control interval the arm, the segment
  between the rotor tips ``C -+ l (cos(phi), sin(phi))``, keeps
  ``post_radius + clearance`` from the centre of every post of every gate;
* **the ground and the arena**: at those points both rotor tips and C keep
  ``clearance`` above the ground, and C keeps ``clearance`` inside the walls
  and under the ceiling;
* **the objective**: the lap time ``sum_j T_j``, plus ``smoothing`` times the
  sum of the squared changes of ``F / F_max`` from one interval to the next, a
  small regulariser against chattering on the arcs where a thrust is not at a
  limit (``smoothing = 0`` turns it off).

Nothing restricts the body angle: the vehicle may roll through any angle
and fly inverted.  The problem is not convex (which side of a post, which
way to roll), so it is solved from several initial guesses
(:data:`GUESSES`: the SLSQP lap, straight lines through the gates' centres,
the same with the body rolled so that the thrust points to the middle of the
track) and the best local optimum is kept, with every run's result
(:class:`SolveRun`).  The gap kept from the posts grows with the arm's
speed (by the distance it moves in half the time between two of the
``samples``), so that a fast, spinning arm cannot slip through a post between
them.  After solving, each interval is integrated again from its node with
``refine`` RK4 steps, and the race rules of
:func:`quad2d.race.follow` (posts touched by the swept arm, ground, arena,
gates in order) are applied there: the check between the nodes
(``TranscribedLap.check``).

CasADi is imported inside :func:`time_optimal_transcribed`, so importing this
module needs NumPy only.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_params, positive_number, real_number, whole_number
from ..params import Params
from .tracks import Track

__all__ = ["TranscribedLap", "SolveRun", "time_optimal_transcribed", "GUESSES"]

#: Names of the initial guesses :func:`time_optimal_transcribed` builds itself: ``"slsqp"`` (the lap of
#: :func:`~quad2d.race.optimal.time_optimal`, sampled at the nodes), ``"straight"`` (straight lines through
#: the gates' centres, level, hover thrust) and ``"inward"`` (the same lines, the body rolled so that the
#: thrust points from each node to the centroid of the gates' centres: round a loop it rolls a full turn).
GUESSES = ("slsqp", "straight", "inward")

#: IPOPT statuses counted as converged (a local optimum to IPOPT's tolerance, or to its acceptable level).
_CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class SolveRun:
    """One solve of the transcribed problem from one initial guess.

    Attributes
    ----------
    guess : str
        Which initial guess (a name of :data:`GUESSES`, ``"lap"`` for a given
        :class:`~quad2d.race.optimal.OptimalLap` or ``"warm"`` for a given
        :class:`TranscribedLap`).
    lap_time : float
        Lap time of the point IPOPT returned, s.
    status : str
        IPOPT's return status (``"Solve_Succeeded"``, ``"Infeasible_Problem_Detected"``,
        ``"Maximum_Iterations_Exceeded"``, ...).
    converged : bool
        IPOPT reports a local optimum (``Solve_Succeeded`` or ``Solved_To_Acceptable_Level``).
    success : bool
        Converged, and the lap keeps the race rules between the nodes too (see
        ``TranscribedLap.check``).
    iterations : int
        IPOPT iterations.
    solve_seconds : float
        Wall-clock time of IPOPT's solve, s (the problem's construction excluded).
    violation : float
        Largest violation of a constraint at the returned point (dynamics in
        the state's units, geometry in m or m^2), 0 when all hold.
    phi_min, phi_max : float
        Least and largest body angle over the nodes, rad (beyond ``-+ pi / 2``: inverted).
    check : dict
        The check between the nodes of this run's lap (as ``TranscribedLap.check``;
        empty if IPOPT returned a non-finite point).
    """

    guess: str
    lap_time: float
    status: str
    converged: bool
    success: bool
    iterations: int
    solve_seconds: float
    violation: float
    phi_min: float
    phi_max: float
    check: dict = field(default_factory=dict)


@dataclass(frozen=True)
class TranscribedLap:
    """A lap optimised by direct transcription: its nodes, its thrusts, and how it was found.

    Attributes
    ----------
    track : Track
        The track flown.
    params : Params
        The vehicle.
    durations : ndarray, shape (G,)
        Duration of each segment, s: start to gate 0, gate 0 to gate 1, ...
    t : ndarray, shape (G * nodes_per_gate + 1,)
        Times of the nodes, s; node ``(j + 1) * nodes_per_gate`` is gate j's crossing.
    x : ndarray, shape (G * nodes_per_gate + 1, 6)
        States at the nodes, ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s, rad/s).
    F : ndarray, shape (G * nodes_per_gate, 2)
        Rotor thrusts ``F1, F2`` held over each interval, N, in ``[0, F_max]``.
    nodes_per_gate : int
        Control intervals per segment.
    substeps : int
        RK4 steps per control interval.
    guess : str
        The initial guess the kept run started from.
    status : str
        IPOPT's return status of the kept run.
    success : bool
        The kept run converged and keeps the race rules between the nodes.
    iterations : int
        IPOPT iterations of the kept run.
    solve_time : float
        Wall-clock time of all the runs' solves, s.
    runs : tuple of SolveRun
        Every run, in the order of the guesses.
    check : dict
        The check between the nodes, each interval integrated again from its
        node with ``refine`` RK4 steps: ``post_gap`` (least distance
        from the arm to a post's edge, m), ``ground_gap`` (lowest point of the
        vehicle, m), ``arena_gap`` (least distance of C inside the walls and
        under the ceiling, m), ``node_defect`` (largest difference, m or rad or
        their rates, between an interval's end on the fine grid and the next node), ``passed``
        (gates passed in order on the fine grid by :func:`quad2d.race.follow`),
        ``crashed`` (bool) and ``lap_time`` (s, NaN if not finished), ``refine``.
    settings : dict
        The settings the problem was built with (``clearance``, ``min_speed``, ``smoothing``, ...).
    """

    track: Track
    params: Params
    durations: np.ndarray
    t: np.ndarray
    x: np.ndarray
    F: np.ndarray
    nodes_per_gate: int
    substeps: int
    guess: str
    status: str
    success: bool
    iterations: int
    solve_time: float
    runs: tuple
    check: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    @property
    def lap_time(self) -> float:
        """Time from the start to the crossing of the last gate, s."""
        return float(np.sum(self.durations))

    @property
    def gate_times(self) -> np.ndarray:
        """Times at which the gates are crossed, s, shape (G,)."""
        return np.cumsum(self.durations)

    @property
    def phi_range(self) -> tuple:
        """Least and largest body angle over the nodes, rad (beyond ``-+ pi / 2``: the vehicle flies inverted)."""
        return float(np.min(self.x[:, 2])), float(np.max(self.x[:, 2]))

    @property
    def inverted(self) -> bool:
        """Whether the lap flies inverted at some node (``cos(phi) < 0``: the thrust has a downward component)."""
        return bool(np.any(np.cos(self.x[:, 2]) < 0.0))

    def thrusts(self, t):
        """Rotor thrusts held at times ``t`` (zero-order hold; the last interval's after the lap).

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s (before 0: the first interval's).

        Returns
        -------
        ndarray, shape (n, 2)
            ``F1, F2`` in N.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1 or not np.all(np.isfinite(t)):
            raise ValueError(f"t must be a 1-D array of finite times (s), got shape {t.shape}")
        k = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.F.shape[0] - 1)
        return self.F[k]

    def replay_grid(self, extra_time: float = 0.05):
        """Initial state, time grid and input table that fly the lap open loop in :func:`quad2d.simulate`.

        The grid is the transcription's own RK4 grid (``substeps`` steps per
        control interval, each interval's thrusts held over its steps), so
        ``simulate(x0, u, t, params, method="rk4")`` reproduces the nodes to
        rounding.  After the lap the last thrusts are held for ``extra_time``
        (steps of the last interval's length), so the crossing of the last
        gate, which lies on a node, is seen by :func:`quad2d.race.follow`.

        Parameters
        ----------
        extra_time : float, optional
            Time flown after the lap, s (>= 0).

        Returns
        -------
        x0 : ndarray, shape (6,)
            The start state (at rest, level).
        t : ndarray, shape (n,)
            Sample times, s: the RK4 steps of the lap, then those of ``extra_time``.
        u : ndarray, shape (n, 2)
            ``[u1, u2] = [F1 + F2, F1 - F2]`` held from each sample to the next, N
            (the last row is never applied).
        """
        extra_time = real_number(extra_time, "extra_time", "s", low=0.0)
        M, K = self.substeps, self.F.shape[0]
        fractions = np.arange(M) / M
        steps = np.diff(self.t)  # (K,)
        t = np.append((self.t[:-1, None] + steps[:, None] * fractions).ravel(), self.t[-1])
        F = np.repeat(self.F, M, axis=0)  # (K M, 2)
        h = steps[-1] / M
        extra = int(math.ceil(extra_time / h - 1e-9)) if extra_time > 0.0 else 0
        t = np.concatenate([t, self.t[-1] + h * np.arange(1, extra + 1)])
        F = np.vstack([F, np.repeat(self.F[-1:], extra + 1, axis=0)])
        u = np.stack([F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]], axis=-1)
        assert u.shape[0] == t.size == K * M + extra + 1
        return self.x[0].copy(), t, u


# -- the problem's pieces ----------------------------------------------------------------------


def _field(ca, x, F, params: Params):
    """The model's vector field on CasADi expressions, written as :func:`quad2d.dynamics.vector_field` has it."""
    u1, u2 = F[0] + F[1], F[0] - F[1]
    a = u1 / params.m
    k = params.drag / params.m
    y_ddot = -a * ca.sin(x[2]) - k * x[3]
    z_ddot = a * ca.cos(x[2]) - params.g - k * x[4]
    return ca.vertcat(x[3], x[4], x[5], y_ddot, z_ddot, (params.l / params.I) * u2)


def _rk4(ca, x, F, h, params: Params):
    """One classical RK4 step of length h, as :func:`quad2d.integrators.rk4_step`."""
    a = _field(ca, x, F, params)
    b = _field(ca, x + 0.5 * h * a, F, params)
    c = _field(ca, x + 0.5 * h * b, F, params)
    e = _field(ca, x + h * c, F, params)
    return x + (h / 6.0) * (a + 2.0 * (b + c) + e)


def _arm_post_gap2(ca, x, posts, l: float):
    """Squared distance from each post centre to the arm ``C + s l e``, ``|s| <= 1``, ``e = (cos(phi), sin(phi))``.

    With ``q = C - p``, ``a = e . q`` and ``b = e_perp . q``: ``b^2 + max(|a| - l, 0)^2``
    (continuously differentiable).  posts: (P, 2) numbers; returns a (P,) expression.
    """
    c, s = ca.cos(x[2]), ca.sin(x[2])
    out = []
    for py, pz in posts:
        qy, qz = x[0] - py, x[1] - pz
        along = c * qy + s * qz
        across = -s * qy + c * qz
        out.append(across**2 + ca.fmax(ca.fabs(along) - l, 0.0) ** 2)
    return ca.vertcat(*out)


def _path_constraints(ca, x, posts, track: Track, params: Params, clearance: float, spacing):
    """What must be >= 0 at a sample: post gaps (m^2), tip and centre heights, walls and ceiling (m).

    The gap kept from a post grows by the distance a point of the arm moves in
    half the time ``spacing`` between two samples (s), at most
    ``(|v| + l |phi_dot|) spacing / 2``: then the arm cannot reach the post
    between the samples either (to first order in ``spacing``).
    """
    y_min, y_max, z_max = track.arena
    lift = params.l * ca.sin(x[2])
    tiny = 1e-6  # m/s, rad/s: keeps the square roots smooth at rest
    sweep = 0.5 * spacing * (ca.sqrt(x[3] ** 2 + x[4] ** 2 + tiny**2) + params.l * ca.sqrt(x[5] ** 2 + tiny**2))
    reach = track.post_radius + clearance + sweep
    return ca.vertcat(
        _arm_post_gap2(ca, x, posts, params.l) - reach**2,
        x[1] + lift - clearance, x[1] - lift - clearance, x[1] - clearance,
        x[0] - y_min - clearance, y_max - clearance - x[0], z_max - clearance - x[1],
    )


# -- numerical checks on arrays ------------------------------------------------------------------


def _arm_post_gaps(x: np.ndarray, posts: np.ndarray, l: float) -> np.ndarray:
    """Distances from the arm to the post centres, m: x (n, 6), posts (P, 2) -> (n, P)."""
    q = x[:, None, :2] - posts[None]
    c, s = np.cos(x[:, 2])[:, None], np.sin(x[:, 2])[:, None]
    along = c * q[..., 0] + s * q[..., 1]
    across = -s * q[..., 0] + c * q[..., 1]
    return np.hypot(across, np.maximum(np.abs(along) - l, 0.0))


def _rk4_np(x: np.ndarray, F: np.ndarray, h: np.ndarray, params: Params) -> np.ndarray:
    """RK4 steps of N states at once: x (N, 6), F (N, 2) in N, h (N,) in s."""
    from ..dynamics import rhs

    u = np.stack([F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]], axis=-1)
    hh = h[:, None]
    a = rhs(x, u, params)
    b = rhs(x + 0.5 * hh * a, u, params)
    c = rhs(x + 0.5 * hh * b, u, params)
    e = rhs(x + hh * c, u, params)
    return x + (hh / 6.0) * (a + 2.0 * (b + c) + e)


def _between_nodes(track: Track, params: Params, t, x, F, refine: int) -> dict:
    """Each interval flown again from its node with ``refine`` RK4 steps; the race rules on those samples."""
    from .gates import follow

    K = F.shape[0]
    n = refine
    h = np.diff(t) / n
    fine = np.empty((K, n + 1, 6))
    fine[:, 0] = x[:-1]
    for i in range(n):
        fine[:, i + 1] = _rk4_np(fine[:, i], F, h, params)
    samples = np.concatenate([fine[:, :-1].reshape(-1, 6), fine[-1:, -1]])  # (K n + 1, 6)
    times = np.append((t[:-1, None] + h[:, None] * np.arange(n)).ravel(), t[-1])
    posts = track.arrays()["posts"].reshape(-1, 2)
    lift = params.l * np.abs(np.sin(samples[:, 2]))
    y_min, y_max, z_max = track.arena
    # Let the fine samples run on past the last node, so that follow sees the last crossing.
    tail = samples[-1] + 1e-3 * np.concatenate([samples[-1, 3:5], [0.0, 0.0, 0.0, 0.0]])
    log = follow(track, np.append(times, times[-1] + 1e-3), np.vstack([samples, tail]), params.l)
    return {
        "post_gap": float(np.min(_arm_post_gaps(samples, posts, params.l)) - track.post_radius),
        "ground_gap": float(np.min(samples[:, 1] - lift)),
        "arena_gap": float(np.min(np.stack([samples[:, 0] - y_min, y_max - samples[:, 0],
                                            z_max - samples[:, 1]]))),
        "node_defect": float(np.max(np.abs(fine[:, -1] - x[1:]))),
        "passed": int(log.passed[0]),
        "crashed": bool(np.isfinite(log.crash_time[0])),
        "lap_time": float(log.lap_time[0]),
        "refine": refine,
    }


# -- initial guesses ---------------------------------------------------------------------------


def _node_fractions(G: int, N: int, durations: np.ndarray):
    """Node times (G N + 1,) and each node's segment and fraction along it."""
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    seg = np.minimum(np.arange(G * N + 1) // N, G - 1)
    frac = (np.arange(G * N + 1) - seg * N) / N
    return knots[seg] + frac * durations[seg], seg, frac


def _straight_guess(track: Track, params: Params, N: int, speed: float, rolled: bool):
    """Straight lines through the gates' centres at ``speed``; level, or rolled to point the thrust inwards."""
    g = track.arrays()
    G = track.n_gates
    points = np.vstack([np.asarray(track.start, float), g["center"]])
    T = np.maximum(np.linalg.norm(np.diff(points, axis=0), axis=1) / speed, 0.2)
    _, seg, frac = _node_fractions(G, N, T)
    pos = points[seg] + frac[:, None] * (points[seg + 1] - points[seg])
    vel = (points[seg + 1] - points[seg]) / T[seg, None]
    x = np.zeros((G * N + 1, 6))
    x[:, :2], x[:, 3:5] = pos, vel
    if rolled:
        d = g["center"].mean(axis=0) - pos
        phi = np.unwrap(np.arctan2(-d[:, 0], d[:, 1]))  # thrust direction (-sin(phi), cos(phi)) along d
        phi -= 2.0 * math.pi * np.round(phi[N] / (2.0 * math.pi))  # gate 0's angle the nearest to level
        x[:, 2] = phi
        x[:, 5] = np.gradient(phi, _node_fractions(G, N, T)[0])
    x[0] = [*track.start, 0.0, 0.0, 0.0, 0.0]
    a = np.full((G * N, 2), min(0.5 * params.m * params.g / float(params.F_max or 1.0), 1.0))
    return x, a, T


def _lap_guess(lap, N: int, G: int):
    """An :class:`~quad2d.race.optimal.OptimalLap` sampled at the nodes (its segments are the transcription's)."""
    from .optimal import flat_thrusts

    T = np.asarray(lap.path.durations, dtype=float)
    t, _, _ = _node_fractions(G, N, T)
    d = lap.path.evaluate(t)
    dt = 1e-5
    phi = flat_thrusts(d, lap.params)[0]
    phi_dot = (flat_thrusts(lap.path.evaluate(t + dt), lap.params)[0]
               - flat_thrusts(lap.path.evaluate(np.maximum(t - dt, 0.0)), lap.params)[0]) / (
        t + dt - np.maximum(t - dt, 0.0))
    x = np.column_stack([d[0, :, 0], d[0, :, 1], np.unwrap(phi), d[1, :, 0], d[1, :, 1], phi_dot])
    F = lap.thrusts(0.5 * (t[1:] + t[:-1]))
    return x, np.clip(F / lap.params.F_max, 0.0, 1.0), T


def _warm_guess(lap: "TranscribedLap", N: int, G: int):
    """A :class:`TranscribedLap` resampled to N intervals per segment (states linear within a segment)."""
    T = np.asarray(lap.durations, dtype=float)
    t, _, _ = _node_fractions(G, N, T)
    x = np.column_stack([np.interp(t, lap.t, lap.x[:, i]) for i in range(6)])
    F = lap.thrusts(0.5 * (t[1:] + t[:-1]))
    return x, np.clip(F / lap.params.F_max, 0.0, 1.0), T


# -- the solver --------------------------------------------------------------------------------


def _check_guesses(guesses, G: int):
    from .optimal import OptimalLap

    if isinstance(guesses, (str, OptimalLap, TranscribedLap)):
        guesses = (guesses,)
    try:
        guesses = tuple(guesses)
    except TypeError:
        raise ValueError(f"guesses must be a sequence of names of {GUESSES}, OptimalLap or TranscribedLap, "
                         f"got {type(guesses).__name__}") from None
    if not guesses:
        raise ValueError(f"guesses must name at least one initial guess (of {GUESSES}, an OptimalLap or a "
                         "TranscribedLap)")
    for guess in guesses:
        if isinstance(guess, str):
            if guess not in GUESSES:
                raise ValueError(f"unknown guess {guess!r}: the guesses are {GUESSES}, an OptimalLap or a "
                                 "TranscribedLap")
        elif isinstance(guess, (OptimalLap, TranscribedLap)):
            n = len(guess.path.durations) if isinstance(guess, OptimalLap) else len(guess.durations)
            if n != G:
                raise ValueError(f"a guess lap has {n} segments, the track {G} gates")
        else:
            raise ValueError(f"a guess must be a name of {GUESSES}, an OptimalLap or a TranscribedLap, "
                             f"got {type(guess).__name__}")
    return guesses


def time_optimal_transcribed(track: Track, params: Params | None = None, nodes_per_gate: int = 20,
                             guesses=("slsqp", "straight", "inward"), substeps: int = 1, samples: int = 2,
                             clearance: float = 0.03, min_speed: float = 0.1, smoothing: float = 1e-4,
                             max_iter: int = 500, tol: float = 1e-8, refine: int = 32,
                             guess_speed: float = 4.0) -> TranscribedLap:
    """The time-optimal lap of a track on the full planar model, by multiple shooting with IPOPT.

    See the module's docstring for the problem.  Each initial guess gives one
    IPOPT run (a local optimum, or a failure reported in its status); the lap
    returned is the fastest run that converged and keeps the rules between
    the nodes, else the fastest that converged, else the one that came
    closest to feasible (then ``success`` is False, and ``status`` says why).

    Parameters
    ----------
    track : Track
        The gates to pass in order, from ``track.start`` at rest and level.
    params : Params, optional
        The vehicle (default :meth:`Params.realistic`); ``F_max`` must be set
        and ``lag`` be 0 (the thrusts are instant); ``drag`` is modelled.
    nodes_per_gate : int, optional
        Control intervals per segment (>= 2); the lap has ``G * nodes_per_gate``.
    guesses : sequence, optional
        Initial guesses, solved in turn: names of :data:`GUESSES`, or laps to
        start from: an :class:`~quad2d.race.optimal.OptimalLap` (sampled at the
        nodes; ``"slsqp"`` computes one with
        :func:`~quad2d.race.optimal.time_optimal`, which takes tens of seconds)
        or a :class:`TranscribedLap` (resampled: a warm start, e.g. from a
        coarser grid).
    substeps : int, optional
        RK4 steps per control interval (>= 1), of the dynamics and of the replay.
    samples : int, optional
        Points per control interval at which the posts, the ground and the
        arena are imposed (>= 1), evenly spaced, the last at the interval's
        end; each is one RK4 step from the interval's start.  More than one
        keeps a fast arm from slipping through a post between the nodes.
    clearance : float, optional
        Distance kept from the posts' edges, the ground and the arena's walls, m (>= 0).
    min_speed : float, optional
        Least velocity along a gate's normal when crossing it, m/s (> 0).
    smoothing : float, optional
        Weight of the regulariser ``sum ||(F_{i+1} - F_i) / F_max||^2``, s
        (>= 0; it adds at most about ``smoothing`` times the number of
        switches to the objective).
    max_iter : int, optional
        Most IPOPT iterations per run.
    tol : float, optional
        IPOPT's convergence tolerance.
    refine : int, optional
        RK4 steps per control interval of the check between the nodes (>= 1).
    guess_speed : float, optional
        Speed of the straight guesses, m/s.

    Returns
    -------
    TranscribedLap

    Raises
    ------
    ValueError
        If the track or the parameters are not what is expected (no rotor
        limit, a thrust lag, per-vehicle parameters), a setting is out of
        range, a guess is unknown or has a different number of segments, or a
        gate's opening is too narrow for the posts' radius and the clearance.

    Examples
    --------
    A climb straight up through two horizontal gates: full thrust, level, all the way.

    >>> from quad2d.race import make_track
    >>> track = make_track([(0.0, 1.5, 1.0, math.pi / 2), (0.0, 3.0, 1.0, math.pi / 2)], start=(0.0, 0.5))
    >>> lap = time_optimal_transcribed(track, nodes_per_gate=4, guesses=["straight"])
    >>> p = Params.realistic()
    >>> bool(abs(lap.lap_time - math.sqrt(2 * 2.5 / (2 * p.F_max / p.m - p.g))) < 1e-5)
    True
    """
    if not isinstance(track, Track):
        raise ValueError(f"track must be a quad2d.race.Track (make_track, builtin_track), got {type(track).__name__}")
    params = Params.realistic() if params is None else params
    check_params(params)
    if params.F_max is None:
        raise ValueError("time_optimal_transcribed needs rotor limits: params.F_max must be set "
                         "(e.g. Params.realistic())")
    if params.lag != 0.0:
        raise ValueError(f"time_optimal_transcribed models instant thrust: params.lag must be 0, got {params.lag!r}")
    N = whole_number(nodes_per_gate, "nodes_per_gate", low=2)
    M = whole_number(substeps, "substeps", low=1)
    S = whole_number(samples, "samples", low=1)
    max_iter = whole_number(max_iter, "max_iter", low=1)
    refine = whole_number(refine, "refine", low=1)
    clearance = real_number(clearance, "clearance", "m", low=0.0)
    min_speed = positive_number(min_speed, "min_speed", "m/s")
    smoothing = real_number(smoothing, "smoothing", "s", low=0.0)
    tol = positive_number(tol, "tol", "dimensionless")
    guess_speed = positive_number(guess_speed, "guess_speed", "m/s")
    G = track.n_gates
    guesses = _check_guesses(guesses, G)
    g = track.arrays()
    slack = g["half_width"] - track.post_radius - clearance
    if np.any(slack <= 0.0):
        k = int(np.argmin(slack))
        raise ValueError(f"gate {k} is too narrow: its half-width {g['half_width'][k]:.3g} m leaves no room for "
                         f"the post radius + clearance = {track.post_radius + clearance:.3g} m")

    import casadi as ca

    K = G * N
    Fs = float(params.F_max)
    posts = g["posts"].reshape(-1, 2)

    # -- decision variables: node states X (6, K+1), scaled thrusts A = F / F_max (2, K), durations T (G,)
    X = ca.MX.sym("X", 6, K + 1)
    A = ca.MX.sym("A", 2, K)
    T = ca.MX.sym("T", G)
    w = ca.vertcat(ca.vec(X), ca.vec(A), T)

    # -- one control interval: M RK4 steps; the path constraints at S points of it (the last is its end),
    #    each reached from the interval's start by one RK4 step of that length
    xs, a_s, hs = ca.SX.sym("x", 6), ca.SX.sym("a", 2), ca.SX.sym("h")
    state = xs
    for _ in range(M):
        state = _rk4(ca, state, Fs * a_s, hs / M, params)
    points = [_rk4(ca, xs, Fs * a_s, hs * k / S, params) for k in range(1, S)] + [state]
    path = [_path_constraints(ca, point, posts, track, params, clearance, hs / S) for point in points]
    interval = ca.Function("interval", [xs, a_s, hs], [state, ca.vertcat(*path)])
    h = ca.repmat(ca.transpose(T / N), N, 1)  # (N, G): column j is segment j's
    ends, paths = interval.map(K)(X[:, :-1], A, ca.reshape(h, 1, K))

    # -- constraints, with their bounds
    parts, lower, upper = [], [], []

    def add(expr, lo, hi):
        parts.append(ca.vec(expr))
        n = parts[-1].shape[0]
        lower.append(np.broadcast_to(lo, (n,)).astype(float))
        upper.append(np.broadcast_to(hi, (n,)).astype(float))

    add(X[:, 1:] - ends, 0.0, 0.0)  # the dynamics (multiple shooting)
    add(paths, 0.0, np.inf)  # posts, ground, arena at every RK4 sample
    for j in range(G):  # gate j at the last node of segment j
        node = X[:, (j + 1) * N]
        rel = node[0:2] - g["center"][j]
        n_j, t_j = g["normal"][j], g["tangent"][j]
        add(n_j[0] * rel[0] + n_j[1] * rel[1], 0.0, 0.0)
        add(t_j[0] * rel[0] + t_j[1] * rel[1], -slack[j], slack[j])
        add(n_j[0] * node[3] + n_j[1] * node[4], min_speed, np.inf)
    constraints = ca.vertcat(*parts)
    lbg, ubg = np.concatenate(lower), np.concatenate(upper)

    # -- bounds: the start at rest and level, thrusts within the limits, durations positive
    x_start = np.array([track.start[0], track.start[1], 0.0, 0.0, 0.0, 0.0])
    lbX, ubX = np.full((6, K + 1), -np.inf), np.full((6, K + 1), np.inf)
    lbX[:, 0] = ubX[:, 0] = x_start
    lbw = np.concatenate([lbX.ravel(order="F"), np.zeros(2 * K), np.full(G, 0.01)])
    ubw = np.concatenate([ubX.ravel(order="F"), np.ones(2 * K), np.full(G, 60.0)])

    dA = A[:, 1:] - A[:, :-1]
    objective = ca.sum1(T) + smoothing * ca.sumsqr(dA)
    solver = ca.nlpsol("lap", "ipopt", {"x": w, "f": objective, "g": constraints}, {
        "expand": True, "print_time": False, "error_on_fail": False,
        "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.max_iter": max_iter, "ipopt.tol": tol,
        "ipopt.bound_relax_factor": 0.0, "ipopt.honor_original_bounds": "yes",
    })

    def initial(guess):
        from .optimal import OptimalLap, time_optimal

        if isinstance(guess, TranscribedLap):
            return "warm", _warm_guess(guess, N, G)
        if isinstance(guess, OptimalLap):
            return "lap", _lap_guess(guess, N, G)
        if guess == "slsqp":
            return guess, _lap_guess(time_optimal(track, params), N, G)
        return guess, _straight_guess(track, params, N, guess_speed, rolled=guess == "inward")

    results = []
    for guess in guesses:
        name, (x0, a0, T0) = initial(guess)
        x0 = x0.copy()
        x0[0] = x_start
        w0 = np.concatenate([x0.ravel(), np.clip(a0, 0.0, 1.0).ravel(), np.clip(T0, 0.01, 60.0)])
        started = time.perf_counter()
        out = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
        seconds = time.perf_counter() - started
        stats = solver.stats()
        wv = np.asarray(out["x"]).ravel()
        gv = np.asarray(out["g"]).ravel()
        violation = float(np.max(np.concatenate([[0.0], lbg - gv, gv - ubg])))
        xv = wv[:6 * (K + 1)].reshape(K + 1, 6)
        Fv = Fs * np.clip(wv[6 * (K + 1):6 * (K + 1) + 2 * K].reshape(K, 2), 0.0, 1.0)
        Tv = wv[-G:].copy()
        t_nodes, _, _ = _node_fractions(G, N, Tv)
        status = str(stats.get("return_status", "unknown"))
        converged = status in _CONVERGED and bool(np.all(np.isfinite(wv)))
        check = _between_nodes(track, params, t_nodes, xv, Fv, refine) if np.all(np.isfinite(wv)) else {}
        ok = converged and bool(check) and not check["crashed"] and check["passed"] >= G
        run = SolveRun(name, float(np.sum(Tv)), status, converged, ok, int(stats.get("iter_count", 0)), seconds,
                       violation, float(np.min(xv[:, 2])), float(np.max(xv[:, 2])), check)
        results.append((run, t_nodes, xv, Fv, Tv, check))

    def rank(item):
        run = item[0]
        return (not run.success, not run.converged, run.lap_time if run.converged else run.violation)

    best = min(results, key=rank)
    run, t_nodes, xv, Fv, Tv, check = best
    runs = tuple(r[0] for r in results)
    settings = {"samples": S, "clearance": clearance, "min_speed": min_speed, "smoothing": smoothing, "max_iter": max_iter,
                "tol": tol, "refine": refine, "guess_speed": guess_speed}
    return TranscribedLap(track, params, Tv, t_nodes, xv, Fv, N, M, run.guess, run.status, run.success,
                          run.iterations, float(sum(r.solve_seconds for r in runs)), runs, check, settings)
