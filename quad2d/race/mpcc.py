"""Model predictive contouring control (MPCC): race along a path by maximising progress on it.

A tracking controller follows a *timed* reference: it is told where to be at
every instant, and a lap flown at the limit of the rotors leaves it no margin.
MPCC (Liniger et al. 2015; for quadrotors Romero et al. 2022) is told only
*where* the race goes, a path through the gates, and chooses itself how fast:
at every sample it plans, on the full planar model, the rotor thrusts that
carry the vehicle farthest along the path over the horizon while keeping it
close to the path.

The path is a curve ``p(s)`` parameterised by its arc length ``s`` (m):
:class:`ContouringPath`, through the gates' centres along their normals
(:meth:`ContouringPath.through_gates`) or along any sampled curve such as a
time-optimal lap (:meth:`ContouringPath.from_points`).  The plan has a
*progress* variable ``theta[k]`` (m along the path) beside the state, advanced
by a virtual speed ``v[k]`` (m/s), a decision variable of its own:

    theta[k+1] = theta[k] + v[k] dt,     0 <= v[k] <= v_max.

With ``e[k] = C[k] - p(theta[k])`` (C the centre of the vehicle) split along the
path's unit tangent ``t`` and normal ``n``, the lag error ``e_l = t . e``
(how far theta runs ahead of or behind the vehicle's projection) and the
contouring error ``e_c = n . e`` (how far the vehicle is off the path), the
plan minimises

    J = sum_{k=1}^{N} (q_c e_c[k]^2 + q_l e_l[k]^2) - rho sum_{k=0}^{N-1} v[k] dt
        + r sum_{k=0}^{N-1} |(F[k] - F[k-1]) / F_max|^2 + q_w sum_{k=1}^{N} phi_dot[k]^2 dt,

subject to the model (multiple shooting, ``substeps`` RK4 steps per sample,
:func:`quad2d.control.nmpc.rk4_step_function`, as :class:`~quad2d.control.TrackingMPC`),
the rotor limits ``0 <= F_i <= F_max``, optionally ``|e_c[k]| <= corridor`` (a tube about the path) and
``theta[k] <= length``.  The progress weight ``rho`` trades speed against
accuracy: the larger, the faster and the wider.  At every sample ``theta[0]``
is the measured vehicle's projection on the path (searched near the last one,
and near the path's beginning at the start of a run, so a path that crosses
itself is followed in order), and the plan is solved by
IPOPT warm started from the last one shifted.

When IPOPT does not return a solution the controller falls back to the next
input of its last plan while one is left, else to hovering thrust, and counts
it (:attr:`ContouringMPC.stats`).

CasADi is imported when a controller is made, so importing this module needs
NumPy only.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import as_float_array, check_finite, real_number, whole_number
from .._checks import positive_number as positive
from ..control import SampledController
from ..control.nmpc import MAX_SUBSTEPS, merged_ipopt_options, rk4_step_function, solve_counted
from ..params import Params
from .tracks import Track

__all__ = ["ContouringPath", "ContouringMPC", "MAX_HORIZON", "MAX_VEHICLES", "DEFAULT_IPOPT_OPTIONS",
           "MAX_PATH_POINTS"]

#: Longest horizon accepted, samples.
MAX_HORIZON = 100
#: Most vehicles one controller serves (one NLP per vehicle and sample).
MAX_VEHICLES = 10_000
#: Most points a path is built from.
MAX_PATH_POINTS = 100_000
#: IPOPT options used unless ``ipopt_options`` overrides them.
DEFAULT_IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "tol": 1e-6, "acceptable_tol": 1e-4, "max_iter": 150,
                         "warm_start_init_point": "yes", "mu_init": 1e-3}


class ContouringPath:
    """A planar curve ``p(s)`` parameterised by arc length, sampled on a uniform grid.

    Parameters
    ----------
    points : array_like, shape (K, 2)
        Points ``(y, z)`` along the curve, m, in order (K >= 2; consecutive
        duplicates are dropped).
    spacing : float, optional
        Arc-length step of the uniform resampling, m (> 0); default 0.02.

    Attributes
    ----------
    s : ndarray, shape (M,)
        Arc lengths of the samples, m, from 0 to :attr:`length`.
    p : ndarray, shape (M, 2)
        The curve at ``s``, m.
    length : float
        Total arc length, m.
    gate_s : ndarray, shape (G,) or None
        Arc length at which the path crosses each gate's centre (paths made by
        :meth:`through_gates`), m.

    Raises
    ------
    ValueError
        If the points are not a finite (K, 2) array with K in [2, MAX_PATH_POINTS] of
        positive length, or the spacing is not positive.
    """

    def __init__(self, points, spacing: float = 0.02):
        pts = as_float_array(points, "points")
        if pts.ndim != 2 or pts.shape[1] != 2 or not 2 <= len(pts) <= MAX_PATH_POINTS:
            raise ValueError(f"points must have shape (K, 2) with 2 <= K <= {MAX_PATH_POINTS}, got {pts.shape}")
        check_finite(pts, "points")
        spacing = positive(spacing, "spacing", "m")
        steps = np.hypot(*np.diff(pts, axis=0).T)
        keep = np.concatenate([[True], steps > 0.0])
        pts, steps = pts[keep], steps[steps > 0.0]
        if len(pts) < 2:
            raise ValueError("points must not all coincide: the path needs a positive length")
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(arc[-1])
        count = max(2, int(math.ceil(self.length / spacing)) + 1)
        self.s = np.linspace(0.0, self.length, count)
        self.p = np.stack([np.interp(self.s, arc, pts[:, 0]), np.interp(self.s, arc, pts[:, 1])], axis=1)
        self.gate_s: np.ndarray | None = None

    @classmethod
    def through_gates(cls, track: Track, runout: float = 6.0, spacing: float = 0.02) -> "ContouringPath":
        """A smooth path from the start through every gate's centre along its normal, then ``runout`` m straight on.

        Cubic Hermite segments join the start and the gates' centres; at a gate
        the path's direction is the gate's normal, at the start the direction
        to the first gate; each end's tangent has the length of the segment's chord.

        Parameters
        ----------
        track : Track
        runout : float, optional
            Length of the straight past the last gate, m (> 0), so that a
            horizon near the end still has path ahead (the default, 6 m, is
            what 0.4 s at 15 m/s needs).
        spacing : float, optional
            Arc-length step, m.

        Returns
        -------
        ContouringPath
        """
        if not isinstance(track, Track):
            raise ValueError(f"track must be a quad2d.race.Track, got {type(track).__name__}")
        runout = positive(runout, "runout", "m")
        start = np.asarray(track.start, dtype=float)
        centres = [np.asarray(g.center, dtype=float) for g in track.gates]
        normals = [g.normal for g in track.gates]
        first = centres[0] - start
        nodes = [start] + centres
        tangents = [first / np.linalg.norm(first)] + normals
        u = np.linspace(0.0, 1.0, 200)[:, None]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        pieces, gate_index = [start[None]], []
        for a, b, ta, tb in zip(nodes[:-1], nodes[1:], tangents[:-1], tangents[1:]):
            chord = float(np.linalg.norm(b - a))
            pieces.append((h00 * a + h10 * chord * ta + h01 * b + h11 * chord * tb)[1:])
            gate_index.append(sum(len(q) for q in pieces) - 1)
        end = centres[-1] + runout * normals[-1]
        pieces.append(np.linspace(centres[-1], end, 50)[1:])
        points = np.concatenate(pieces)
        path = cls(points, spacing)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
        path.gate_s = arc[gate_index]
        return path

    @classmethod
    def from_points(cls, points, runout: float = 6.0, spacing: float = 0.02) -> "ContouringPath":
        """A path along sampled points (e.g. a lap's positions), extended ``runout`` m along its last direction.

        Parameters
        ----------
        points : array_like, shape (K, 2)
            m.
        runout : float, optional
            m (> 0).
        spacing : float, optional
            m.

        Returns
        -------
        ContouringPath
        """
        pts = as_float_array(points, "points")
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ValueError(f"points must have shape (K, 2) with K >= 2, got {pts.shape}")
        runout = positive(runout, "runout", "m")
        last = pts[-1] - pts[-2]
        norm = float(np.hypot(*last))
        if not norm > 0.0:
            raise ValueError("the last two points coincide: the path's final direction is not determined")
        end = pts[-1] + runout * last / norm
        return cls(np.concatenate([pts, np.linspace(pts[-1], end, 50)[1:]]), spacing)

    def point(self, s) -> np.ndarray:
        """The path at arc length(s) ``s`` (clipped to [0, length]), m, shape ``s.shape + (2,)``."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        return np.stack([np.interp(s, self.s, self.p[:, 0]), np.interp(s, self.s, self.p[:, 1])], axis=-1)

    def project(self, position, near: float | None = None, window: tuple = (-0.5, 2.0)) -> float:
        """Arc length of the path's sample nearest to ``position``, m.

        Parameters
        ----------
        position : array_like, shape (2,)
            m.
        near : float, optional
            Search only ``near + window[0] <= s <= near + window[1]`` (m), so that
            a path passing close to itself is followed in order; None: the whole path.
        window : (float, float), optional
            m.

        Returns
        -------
        float
        """
        c = np.asarray(position, dtype=float)
        if near is None:
            lo, hi = 0, len(self.s)
        else:
            lo = int(np.searchsorted(self.s, near + window[0]))
            hi = max(lo + 1, int(np.searchsorted(self.s, near + window[1], side="right")))
        d2 = np.sum((self.p[lo:hi] - c) ** 2, axis=1)
        return float(self.s[lo + int(np.argmin(d2))])


class _Run:
    """One vehicle's memory between samples beyond its plan (which the base keeps): its progress and last thrusts."""

    __slots__ = ("theta", "progress_plan", "F_last")

    def __init__(self):
        self.theta: float | None = None
        self.progress_plan: np.ndarray | None = None
        self.F_last: np.ndarray | None = None


class ContouringMPC(SampledController):
    """MPCC racer: the thrusts that carry the vehicle farthest along a path over the horizon.

    A stateful policy for :func:`quad2d.simulate`, held between its samples
    (:class:`quad2d.control.SampledController`):
    a call at time ``t`` re-solves from the state it is given when ``t`` is at
    least one period ``dt`` after the last solve; a call at an earlier time
    starts a new run (progress, plan and warm start forgotten), as does
    :meth:`reset`.  A batch of states (shape (n, 6), n <= :data:`MAX_VEHICLES`)
    is solved one vehicle at a time, each with its own progress and warm
    start, so that it can fly the laps of a vector env through
    :class:`quad2d.learn.ControllerPolicy`.

    Parameters
    ----------
    params : Params
        The model (one vehicle; ``F_max`` must be a number, N).
    path : ContouringPath
        Where the race goes (e.g. ``ContouringPath.through_gates(track)``).
    horizon : int, optional
        Planned samples N, 1 to :data:`MAX_HORIZON`; default 20.
    dt : float, optional
        Sample period, s; default 0.02.
    substeps : int, optional
        RK4 steps per sample in the model, 1 to 20; default 2.
    progress : float, optional
        Progress weight ``rho``, 1/m (the cost is dimensionless: ``rho`` per
        metre of progress over the horizon), > 0; default 5.
    contour, lag : float, optional
        Weights ``q_c``, ``q_l`` on the squared contouring and lag errors, 1/m^2 (> 0); defaults 40, 40.
    smooth : float, optional
        Weight ``r`` on the squared change of each thrust (as a fraction of F_max) between samples (>= 0); default 0.05.
    rate : float, optional
        Weight ``q_w`` on the squared body rate, s/rad^2 (>= 0); default 0.002.
    corridor : float or None, optional
        Largest contouring error allowed in the plan, m (> 0), a hard
        constraint; None (default): none, the weight ``contour`` alone keeps
        the plan near the path (a hard corridor makes the problem infeasible
        whenever the vehicle is already outside it).
    v_max : float, optional
        Largest progress speed, m/s (> 0); default 15.
    ipopt_options : dict, optional
        Overrides of :data:`DEFAULT_IPOPT_OPTIONS`.

    Attributes
    ----------
    theta : float, ndarray of shape (n,), or None
        Progress of the last solve, m along the path.
    plan : ndarray, shape (N, 2) or (n, N, 2), or None
        Planned inputs ``[u1, u2]``, N.
    predicted : ndarray, shape (N + 1, 6) or (n, N + 1, 6), or None
        Planned states.
    progress_plan : ndarray, shape (N + 1,) or (n, N + 1), or None
        Planned progress ``theta[k]``, m.
    stats : dict
        ``"solves"``, ``"solved"``, ``"fallbacks"`` (``"shifted"`` plus
        ``"hover"``), ``"iterations"``, ``"status"`` (counts) and ``"seconds"``
        (the wall time of each solve; for benchmarks, never for a test).

    Raises
    ------
    ValueError
        On malformed parameters (or no rotor limit), a path that is not a
        ContouringPath, a weight or bound out of its range, or IPOPT options
        that are not a dict.
    """

    MAX_VEHICLES = MAX_VEHICLES
    MAX_HORIZON = MAX_HORIZON
    problem = "NLP"

    def __init__(self, params: Params, path: ContouringPath, horizon: int = 20, dt: float = 0.02,
                 substeps: int = 2, progress: float = 5.0, contour: float = 40.0, lag: float = 40.0,
                 smooth: float = 0.05, rate: float = 0.002, corridor: float | None = None, v_max: float = 15.0,
                 ipopt_options: dict | None = None):
        super().__init__(params, horizon, dt, last_resort="hover", timed=True)
        if params.F_max is None:
            raise ValueError("ContouringMPC needs rotor limits: params.F_max must be a number (N)")
        if not isinstance(path, ContouringPath):
            raise ValueError(f"path must be a quad2d.race.ContouringPath, got {type(path).__name__}")
        self.path = path
        self.substeps = whole_number(substeps, "substeps", low=1, high=MAX_SUBSTEPS, what=" (RK4 steps per sample)")
        self.progress = positive(progress, "progress", "per m")
        self.contour = positive(contour, "contour", "1/m^2")
        self.lag = positive(lag, "lag", "1/m^2")
        self.smooth = real_number(smooth, "smooth", "dimensionless", low=0.0)
        self.rate = real_number(rate, "rate", "s/rad^2", low=0.0)
        self.corridor = None if corridor is None else positive(corridor, "corridor", "m")
        self.v_max = positive(v_max, "v_max", "m/s")
        self.ipopt_options = merged_ipopt_options(DEFAULT_IPOPT_OPTIONS, ipopt_options)
        self._build()

    def _build(self) -> None:
        import casadi as ca

        p, N, path = self.params, self.horizon, self.path
        assert p.F_max is not None
        py = ca.interpolant("path_y", "bspline", [path.s], path.p[:, 0])
        pz = ca.interpolant("path_z", "bspline", [path.s], path.p[:, 1])
        step = rk4_step_function(p, self.dt, self.substeps)
        th = ca.SX.sym("theta")
        ref = ca.vertcat(py(th), pz(th))
        tangent = ca.jacobian(ref, th)
        tangent = tangent / ca.sqrt(ca.sumsqr(tangent) + 1e-12)
        pos = ca.SX.sym("C", 2)
        err = pos - ref
        errors = ca.Function("errors", [pos, th], [ca.dot(tangent, err), tangent[0] * err[1] - tangent[1] * err[0]])

        X = ca.SX.sym("X", 6, N + 1)
        T = ca.SX.sym("theta", N + 1)
        U = ca.SX.sym("F", 2, N)
        V = ca.SX.sym("v", N)
        x0, th0, F_prev = ca.SX.sym("x0", 6), ca.SX.sym("th0"), ca.SX.sym("F_prev", 2)
        cost = ca.SX(0.0)
        g = [X[:, 0] - x0, T[0] - th0]
        contour_rows = []
        last = F_prev
        for k in range(N):
            g.append(step(X[:, k], U[:, k]) - X[:, k + 1])
            g.append(T[k] + V[k] * self.dt - T[k + 1])
            dF = (U[:, k] - last) / p.F_max
            cost += -self.progress * V[k] * self.dt + self.smooth * ca.sumsqr(dF)
            last = U[:, k]
            e_l, e_c = errors(X[0:2, k + 1], T[k + 1])
            cost += self.contour * e_c**2 + self.lag * e_l**2 + self.rate * X[5, k + 1] ** 2 * self.dt
            contour_rows.append(e_c)
        w = ca.vertcat(ca.vec(X), T, ca.vec(U), V)
        nlp = {"x": w, "p": ca.vertcat(x0, th0, F_prev), "f": cost, "g": ca.vertcat(*g, *contour_rows)}
        solver_options: dict = {"ipopt": self.ipopt_options, "print_time": False}
        self._solver = ca.nlpsol("contouring_mpc", "ipopt", nlp, solver_options)
        nX, nT, nU = 6 * (N + 1), N + 1, 2 * N
        self._slices = (nX, nX + nT, nX + nT + nU)
        inf = np.inf
        self._lbx = np.concatenate([np.full(nX, -inf), np.full(nT, 0.0), np.zeros(nU), np.zeros(N)])
        self._ubx = np.concatenate([np.full(nX, inf), np.full(nT, path.length), np.full(nU, float(p.F_max)),
                                    np.full(N, self.v_max)])
        n_eq = 6 * (N + 1) + (N + 1)
        wide = np.inf if self.corridor is None else self.corridor
        self._lbg = np.concatenate([np.zeros(n_eq), np.full(N, -wide)])
        self._ubg = np.concatenate([np.zeros(n_eq), np.full(N, wide)])

    # -- running -----------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget progress, plans and warm starts: the next call starts a new run."""
        super().reset()
        self._runs: list[_Run] = []

    def _start_run(self, X: np.ndarray) -> None:
        self._runs = [_Run() for _ in X]

    def _each(self, values: list, shape: tuple):
        """A per-vehicle value: the one vehicle's (or None), or every vehicle's stacked (NaN where none)."""
        if self._shape is None:
            return None
        if self._shape == (6,):
            return values[0]
        return np.stack([np.full(shape, np.nan) if v is None else np.asarray(v, dtype=float) for v in values])

    def _solved(self, stored: np.ndarray) -> list:
        """Each vehicle's copy of ``stored`` (the base's plans or predictions), None where it has solved none."""
        return [stored[i].copy() if done else None for i, done in enumerate(self._planned)]

    @property
    def theta(self):
        """Progress at the last solve, m along the path: a float (one vehicle), shape (n,) for n, or None."""
        return self._each([r.theta for r in self._runs], ())

    @property
    def plan(self):
        """Planned inputs ``[u1, u2]`` (N) of the last solve, shape (N, 2) or (n, N, 2), or None."""
        return self._each(self._solved(self._plans), (self.horizon, 2))

    @property
    def predicted(self):
        """Planned states, shape (N + 1, 6) or (n, N + 1, 6), or None."""
        return self._each(self._solved(self._states), (self.horizon + 1, 6))

    @property
    def progress_plan(self):
        """Planned progress ``theta[k]`` (m), shape (N + 1,) or (n, N + 1), or None."""
        return self._each([r.progress_plan for r in self._runs], (self.horizon + 1,))

    def _guess(self, warm, x: np.ndarray, theta: float) -> np.ndarray:
        N = self.horizon
        i0, i1, i2 = self._slices
        if warm is not None:
            w = warm[0]
            X = w[:i0].reshape(N + 1, 6)
            Th = w[i0:i1]
            Fs = w[i1:i2].reshape(N, 2)
            Vs = w[i2:]
            X = np.vstack([X[1:], X[-1:]])
            Th = np.concatenate([Th[1:], Th[-1:]])
            Fs = np.vstack([Fs[1:], Fs[-1:]])
            Vs = np.concatenate([Vs[1:], Vs[-1:]])
            X[0], Th[0] = x, theta
            Th = np.maximum.accumulate(np.clip(Th, theta, self.path.length))
            return np.concatenate([X.ravel(), Th, Fs.ravel(), Vs])
        p = self.params
        hover = 0.5 * p.m * p.g
        X = np.repeat(x[None], N + 1, axis=0)
        Th = np.full(N + 1, theta)
        F_max = p.F_max
        assert F_max is not None  # checked in __init__
        Fs = np.full((N, 2), min(hover, float(F_max)))
        return np.concatenate([X.ravel(), Th, Fs.ravel(), np.zeros(N)])

    def _solve_vehicle(self, i: int, x: np.ndarray, context=None) -> np.ndarray:
        """Solve vehicle ``i``'s NLP from state ``x``; its first input, or the fallback's."""
        run = self._runs[i]
        # a new run starts at the path's beginning: a lap whose run-out passes by the start must not
        # be taken for its end
        theta = self.path.project(x[:2], near=0.0 if run.theta is None else run.theta)
        x = x.copy()
        N = self.horizon
        i0, i1, i2 = self._slices
        p = self.params
        F_prev = run.F_last if run.F_last is not None else np.full(2, 0.5 * p.m * p.g)
        warm = self._warm[i]
        args = {"x0": self._guess(warm, x, theta), "p": np.concatenate([x, [theta], F_prev]), "lbx": self._lbx,
                "ubx": self._ubx, "lbg": self._lbg, "ubg": self._ubg}
        if warm is not None:
            args["lam_x0"], args["lam_g0"] = warm[1], warm[2]
        solved, w, lam_x, lam_g = solve_counted(self._solver, args, self.stats)
        run.theta = theta
        if solved:
            Fs = w[i1:i2].reshape(N, 2)
            run.progress_plan = w[i0:i1].copy()
            run.F_last = Fs[0].copy()
            return self._store(i, np.stack([Fs[:, 0] + Fs[:, 1], Fs[:, 0] - Fs[:, 1]], axis=1),
                               w[:i0].reshape(N + 1, 6), (w, lam_x, lam_g))
        self._warm[i] = None
        return self._fall_back(i, [p.m * p.g, 0.0])  # the last plan one sample on, else hovering thrust

    def __repr__(self) -> str:
        return (f"ContouringMPC(horizon={self.horizon}, dt={self.dt:g}, progress={self.progress:g}, "
                f"contour={self.contour:g}, lag={self.lag:g}, path length {self.path.length:.2f} m)")
