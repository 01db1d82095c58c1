"""The model-based baseline: a near time-optimal lap through the gates.

A flatness-based parametrisation with time scaling.  The lap is a
:class:`~quad2d.race.path.GatePath`: the position of C, one polynomial of
degree 9 per segment (start to gate 0, gate 0 to gate 1, ...), fixed by its
position and first four derivatives at both ends.  The decision variables are
where each gate is crossed (the offset along its opening), the velocity,
acceleration, jerk and snap there, the start's vertical acceleration, jerk
and snap (it starts at rest and level), and each segment's duration.  The
flatness map of chapter 9 (:mod:`quad2d.control.flatness`) gives the state and
the rotor thrusts along it, with no equation integrated.

SciPy's SLSQP minimises the lap time ``sum_j T_j`` subject to, at
``samples`` points of every segment:

* the rotor limits ``0 <= F1, F2 <= F_max`` of the full model;
* the vertical thrust stays above ``min_lift`` g (upright flight, as the
  flatness tracker flies);
* the centre keeps ``l + post_radius + clearance`` from every post (the arm,
  whatever its angle, cannot touch one), both rotor tips stay above
  ``clearance``, the centre inside the arena;

and, at each gate, the crossing point inside the opening by that same
distance from the posts, a speed of at least ``min_speed`` along its normal
and a velocity at most ``max_angle`` off it.  The durations shrink until a
rotor limit binds.  The optimum lies within this family of smooth paths, so
its lap time is an upper bound on the model's true minimum and a lower bound
for racers that fly these paths: the open-loop bound the closed-loop racers
are compared with.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .._checks import check_params, positive_number
from ..control.flatness import angle_terms, flat_terms
from ..params import Params
from .path import GatePath, _basis, hermite9
from .tracks import Track

__all__ = ["OptimalLap", "time_optimal", "flat_thrusts"]


def flat_thrusts(derivatives, params: Params):
    """Body angle and rotor thrusts along a flat path (the flatness map, without its checks).

    Parameters
    ----------
    derivatives : ndarray, shape (5, ..., 2)
        Position of C and its first four time derivatives (m, ..., m/s^4).
    params : Params
        The vehicle.

    Returns
    -------
    phi : ndarray, shape (...)
        Body angle, rad.
    F1, F2 : ndarray, shape (...)
        Thrusts of the two rotors, N (not limited).
    thrust : ndarray, shape (...)
        Thrust per unit mass ``|f|``, m/s^2 (near 0: free fall, where the angle is undetermined).
    """
    pos, vel, acc, jerk, snap = derivatives
    f, f_dot, f_ddot = flat_terms(vel, acc, jerk, snap, params)
    norm = np.hypot(f[..., 0], f[..., 1])
    safe = np.where(norm > 1e-6, 1.0, 0.0)[..., None] * f + np.where(norm > 1e-6, 0.0, 1e-6)[..., None] * [0.0, 1.0]
    with np.errstate(divide="ignore", invalid="ignore"):
        phi, _, phi_ddot = angle_terms(safe, f_dot, f_ddot)
    u1 = params.m * norm
    u2 = (params.I / params.l) * phi_ddot
    return phi, 0.5 * (u1 + u2), 0.5 * (u1 - u2), norm


@dataclass(frozen=True)
class OptimalLap:
    """A time-optimised lap: its path, how it was found, and how to replay it.

    Attributes
    ----------
    path : GatePath
        The path of C; ``path.knots[k + 1]`` is the time of gate k.
    params : Params
        The vehicle.
    solve_time : float
        Wall-clock time of the optimisation, s.
    success : bool
        Whether the lap keeps the rotor limits, clears the posts and the
        ground and stays in the arena everywhere (checked on a grid 8 times
        finer than the optimiser's samples, without its margins).
    message : str
        SLSQP's message of the last round.
    iterations : int
        SLSQP iterations, over all rounds.
    """

    path: GatePath
    params: Params
    solve_time: float
    success: bool
    message: str
    iterations: int

    @property
    def lap_time(self) -> float:
        """Time from the start to the crossing of the last gate, s."""
        return self.path.duration

    def thrusts(self, t):
        """Rotor thrusts the lap needs at times ``t``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        ndarray, shape (n, 2)
            ``F1, F2`` in N.
        """
        _, F1, F2, _ = flat_thrusts(self.path.evaluate(t), self.params)
        return np.stack([F1, F2], axis=-1)

    def replay_grid(self, dt: float = 0.002, extra_time: float = 0.1):
        """Initial state, time grid and input table that fly the lap open loop in :func:`quad2d.simulate`.

        Each input is the lap's flatness input at the middle of its step (held
        over the step, a second-order accurate hold), clipped to the rotor
        limits; after the lap time the last input is held for ``extra_time``,
        so a vehicle a little late still reaches the last gate.

        Parameters
        ----------
        dt : float, optional
            Step, s.
        extra_time : float, optional
            Time flown after the lap time, s.

        Returns
        -------
        x0 : ndarray, shape (6,)
            The start state (at rest).
        t : ndarray, shape (n,)
            Sample times from 0 to the lap time plus ``extra_time``, s.
        u : ndarray, shape (n, 2)
            ``[u1, u2]`` held from each sample to the next, N (the last row is never applied).
        """
        dt = positive_number(dt, "dt", "s")
        extra_time = positive_number(extra_time, "extra_time", "s")
        n = max(int(math.ceil(self.lap_time / dt)), 1)
        t = np.linspace(0.0, self.lap_time, n + 1)
        t = np.concatenate([t, t[-1] + dt * np.arange(1, int(math.ceil(extra_time / dt)) + 1)])
        mid = np.minimum(np.append(0.5 * (t[1:] + t[:-1]), t[-1]), self.lap_time)
        F = np.clip(self.thrusts(mid), 0.0, self.params.F_max)
        u = np.stack([F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]], axis=-1)
        d = self.path.evaluate(np.array([0.0]))
        x0 = np.array([d[0, 0, 0], d[0, 0, 1], 0.0, 0.0, 0.0, 0.0])
        return x0, t, u


#: Typical size of the decision variables (offset m, velocity m/s, acceleration m/s^2, jerk m/s^3,
#: snap m/s^4, duration s): the optimiser works on the variables divided by these.
_SCALES = (0.1, 5.0, 10.0, 50.0, 300.0, 1.0)


def _unpack(z, track: Track, free: int):
    """Scaled decision vector -> per-segment end derivatives (G, 5, 2) x2 and durations (G,).

    Per gate: the offset along the opening and the first ``free`` derivatives
    (the higher ones, up to snap, are 0 there); then the G durations.  The
    start is at rest and level, with zero jerk and snap.
    """
    G = track.n_gates
    g = track.arrays()
    nodes = np.zeros((G + 1, 5, 2))
    nodes[0, 0] = track.start
    per = z[:(1 + 2 * free) * G].reshape(G, 1 + 2 * free)
    nodes[1:, 0] = g["center"] + (_SCALES[0] * per[:, :1]) * g["tangent"]
    for k in range(1, free + 1):
        nodes[1:, k] = _SCALES[k] * per[:, 2 * k - 1: 2 * k + 1]
    T = _SCALES[5] * z[(1 + 2 * free) * G:]
    return nodes[:-1], nodes[1:], T


def time_optimal(track: Track, params: Params | None = None, samples: int = 40, clearance: float = 0.03,
                 min_speed: float = 0.5, max_angle: float = math.pi / 4, rotor_margin: float = 0.01,
                 min_lift: float = 0.3, maxiter: int = 200, guess_speed: float = 2.0,
                 free: int = 2) -> OptimalLap:
    """Optimise a near time-optimal lap of a track under the rotor limits.

    Parameters
    ----------
    track : Track
        The gates to pass in order, from ``track.start`` at rest and level.
    params : Params, optional
        The vehicle (default :meth:`Params.realistic`); ``F_max`` must be set.
    samples : int, optional
        Points per segment at which the constraints are imposed.
    clearance : float, optional
        Extra distance kept from the posts and the ground, m.
    min_speed : float, optional
        Least speed along a gate's normal when crossing it, m/s.
    max_angle : float, optional
        Largest angle between the velocity and a gate's normal when crossing
        it, rad (a gate skimmed at a grazing angle is missed by the smallest error).
    rotor_margin : float, optional
        Fraction of ``F_max`` kept free at both ends of the thrust range at the
        sample points, so that the polynomial between them stays within the limits.
    min_lift : float, optional
        Least vertical thrust per unit mass ``f_z``, as a fraction of g: the
        vehicle stays upright (``|phi| < 90 deg``), as the flatness tracker
        flies (it asks for at least ``MIN_LIFT = 0.2`` g), and away from zero
        thrust, where the body angle turns arbitrarily fast for a small change of path.
    maxiter : int, optional
        Most SLSQP rounds (of at most 50 iterations each) per sample grid.  If
        the lap breaks a constraint between the samples (checked on a grid 8
        times finer, without the margins), it is solved again from there with
        twice the samples (at most twice).
    guess_speed : float, optional
        Speed of the initial guess, which crosses the gates' centres along
        their normals, m/s.
    free : int, optional
        How many derivatives of the position at each gate are free (1:
        velocity, 2: and acceleration, 3: and jerk, 4: and snap); the higher
        ones are zero there.

    Returns
    -------
    OptimalLap

    Raises
    ------
    ValueError
        If the track or the parameters are not what is expected, ``F_max`` is
        unlimited, a setting is out of range, or a gate's opening is too
        narrow for the vehicle to keep its clearance from both posts.
    """
    from scipy.optimize import minimize  # SciPy only for the baseline

    if not isinstance(track, Track):
        raise ValueError(f"track must be a quad2d.race.Track, got {type(track).__name__}")
    params = Params.realistic() if params is None else params
    check_params(params)
    if params.F_max is None:
        raise ValueError("time_optimal needs rotor limits: params.F_max must be set (e.g. Params.realistic())")
    for name, value, least in (("samples", samples, 2), ("maxiter", maxiter, 1)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < least:
            raise ValueError(f"{name} must be a whole number >= {least}, got {value!r}")
    if free not in (1, 2, 3, 4):
        raise ValueError(f"free must be 1, 2, 3 or 4 (derivatives free at each gate), got {free!r}")
    clearance = positive_number(clearance, "clearance", "m")
    max_angle = positive_number(max_angle, "max_angle", "rad")
    if max_angle >= 0.5 * math.pi:
        raise ValueError(f"max_angle must be less than pi / 2 rad, got {max_angle!r}")
    min_lift = positive_number(min_lift, "min_lift", "dimensionless")
    rotor_margin = float(rotor_margin)
    if not 0.0 <= rotor_margin < 0.25:
        raise ValueError(f"rotor_margin must be in [0, 0.25), a fraction of F_max, got {rotor_margin!r}")
    min_speed = positive_number(min_speed, "min_speed", "m/s")
    guess_speed = positive_number(guess_speed, "guess_speed", "m/s")

    G = track.n_gates
    g = track.arrays()
    keep = params.l + track.post_radius + clearance  # distance from C to any post
    slack = g["half_width"] - keep
    if np.any(slack <= 0.0):
        k = int(np.argmin(slack))
        raise ValueError(
            f"gate {k} is too narrow for this vehicle: its half-width {g['half_width'][k]:.3g} m "
            f"leaves no room for arm + post radius + clearance = {keep:.3g} m"
        )
    # Each segment keeps clear of the posts of the gates at its two ends.
    near = np.stack([np.maximum(np.arange(G) - 1, 0), np.arange(G)], axis=1)  # (G, 2) gates
    posts = g["posts"][near].reshape(G, 4, 2)  # (G, 4, 2)
    y_min, y_max, z_max = track.arena
    Fs = params.F_max

    def grid(n):
        """Derivative basis at n points of each segment (its start is the last one's end)."""
        return _basis(np.linspace(0.0, 1.0, n + 1)[1:])  # (5, n, 10)

    def derivatives(z, B):
        start, end, T = _unpack(z, track, free)
        C = hermite9(start, end, T)  # (G, 10, 2)
        D = np.einsum("ksi,gid->kgsd", B, C)  # (5, G, n, 2) in tau
        return D / T[None, :, None, None] ** np.arange(5)[:, None, None, None]

    def constraints(z, B, strict=True):
        """Constraint values (>= 0 when met); ``strict=False``: the bare limits, without the margins."""
        rotor_m, clear = (rotor_margin, clearance) if strict else (0.0, 0.0)
        D = derivatives(z, B)
        phi, F1, F2, norm = flat_thrusts(D, params)
        C = D[0]
        lift = params.l * np.sin(phi)
        reach = params.l + track.post_radius + clear
        d2 = np.sum((C[:, :, None, :] - posts[:, None]) ** 2, axis=-1) - reach**2
        parts = [
            F1.ravel() / Fs - rotor_m, (1.0 - rotor_m) - F1.ravel() / Fs,
            F2.ravel() / Fs - rotor_m, (1.0 - rotor_m) - F2.ravel() / Fs,
            d2.ravel(),
            (C[..., 1] + lift - clear).ravel(), (C[..., 1] - lift - clear).ravel(),
            (C[..., 0] - y_min - params.l).ravel(), (y_max - params.l - C[..., 0]).ravel(),
            (z_max - params.l - C[..., 1]).ravel(),
            ((np.cos(phi) * norm / params.g - min_lift) if strict else norm).ravel(),
        ]
        _, end, _ = _unpack(z, track, free)
        along = np.sum(end[:, 1] * g["normal"], axis=1)
        parts.append(along - min_speed)
        parts.append(along - math.cos(max_angle) * np.hypot(end[:, 1, 0], end[:, 1, 1]))
        return np.concatenate(parts)

    # Initial guess: through the gates' centres along their normals at guess_speed.
    nvar = 1 + 2 * free
    points = np.vstack([np.asarray(track.start, float), g["center"]])
    T0 = np.maximum(np.linalg.norm(np.diff(points, axis=0), axis=1) / guess_speed * 1.5, 0.5)
    per = np.zeros((G, nvar))
    per[:, 1:3] = guess_speed * g["normal"] / _SCALES[1]
    z0 = np.concatenate([per.ravel(), T0 / _SCALES[5]])
    limits = {1: 15.0, 2: 40.0, 3: 300.0, 4: 3000.0}  # bound of each derivative order
    bounds = []
    for k in range(G):
        bounds += [(-slack[k] / _SCALES[0], slack[k] / _SCALES[0])]
        for order in range(1, free + 1):
            bounds += [(-limits[order] / _SCALES[order], limits[order] / _SCALES[order])] * 2
    bounds += [(0.05 / _SCALES[5], 30.0 / _SCALES[5])] * G
    objective_grad = np.concatenate([np.zeros(nvar * G), np.full(G, _SCALES[5])])
    t0 = time.perf_counter()
    lo, hi = np.array(bounds).T
    z = np.clip(z0, lo, hi)
    iterations, message = 0, ""
    n = int(samples)
    for refinement in range(3):  # refine the sample grid until the lap holds between the samples too
        B = grid(n)
        found, its, message = _rounds(lambda v: constraints(v, B), objective_grad, z, lo, hi, int(maxiter), minimize)
        iterations += its
        if refinement > 0 and np.min(constraints(found, B)) < -1e-6:
            break  # no feasible lap on the finer grid: keep the last one
        z, checked = found, grid(8 * n)
        if np.min(constraints(z, checked, strict=False)) >= 0.0:
            break
        n *= 2
    solve_time = time.perf_counter() - t0
    start, end, T = _unpack(z, track, free)
    path = GatePath(hermite9(start, end, T), T.copy())
    feasible = bool(np.min(constraints(z, checked, strict=False)) >= 0.0)
    return OptimalLap(path, params, solve_time, feasible, message, iterations)


def _rounds(constraints, objective_grad, z, lo, hi, rounds: int, minimize):
    """SLSQP in rounds inside a box around the best feasible point so far (a trust region).

    SLSQP on a linear objective takes long first steps, far outside where
    its linearised constraints hold; the box keeps each round near the last
    solution.  It grows after a round that improves and shrinks after one that
    does not, until it is too small to matter.
    """
    def violation(v):
        return max(0.0, -float(np.min(constraints(v))))

    radius, iterations, message = 0.5, 0, ""
    worst = violation(z)
    best = float(objective_grad @ z) if worst <= 1e-6 else np.inf
    for _ in range(rounds):
        res = minimize(lambda v: float(objective_grad @ v), z, jac=lambda v: objective_grad,
                       bounds=list(zip(np.maximum(lo, z - radius), np.minimum(hi, z + radius))),
                       constraints=[{"type": "ineq", "fun": constraints}],
                       method="SLSQP", options={"maxiter": 50, "ftol": 1e-10})
        iterations += int(res.nit)
        message = str(res.message)
        x = np.clip(res.x, lo, hi)
        value, miss = float(objective_grad @ x), violation(x)
        if miss <= 1e-6 and value < best - 1e-5:
            z, best, worst = x, value, miss
            radius = min(2.0 * radius, 2.0)
        elif not np.isfinite(best) and miss < worst:  # not yet feasible, but closer
            z, worst = x, miss
        else:
            radius *= 0.25
            if radius < 0.01:
                break
    return z, iterations, message
