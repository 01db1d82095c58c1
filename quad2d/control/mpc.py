"""Linear model predictive control (MPC) about hover, with the rotor limits as hard constraints.

LQR (:mod:`~quad2d.control.lqr`) computes one gain and leaves the rotor limits
to a saturation after the fact.  MPC plans instead: at every sample it solves,
from the state it measures, a finite-horizon optimal control problem on the
hover model whose constraints are the rotor limits (and, optionally, limits on
the body angle and the height), applies the first input of the plan, and
solves again at the next sample from the new state (a receding horizon).

The model is the hover linearisation ``d/dt dx = A dx + B du``
(:func:`~quad2d.control.linearize`, ``dx = x - x_target``, ``du = u - u_hover``)
with the input held over each sample period ``dt`` (zero-order hold), which
discretises it exactly,

    dx[k+1] = A_d dx[k] + B_d du[k],    [[A_d, B_d], [0, I]] = expm([[A, B], [0, 0]] dt).

The plan over ``N`` samples minimises

    J = sum_{k=0}^{N-1} (dx[k]^T Q_d dx[k] + du[k]^T R_d du[k]) + dx[N]^T P_d dx[N],

with ``Q_d = Q dt`` and ``R_d = R dt`` (LQR's weights, the integral of its cost
taken by the rectangle rule) and the terminal weight ``P_d`` the solution of
the discrete algebraic Riccati equation (DARE) of ``(A_d, B_d, Q_d, R_d)``.
That terminal cost is the cost-to-go of discrete LQR, ``du = -K_d dx`` with
``K_d = (R_d + B_d^T P_d B_d)^-1 B_d^T P_d A_d``: when no constraint is active
the plan's first input is exactly discrete LQR's.  The constraints are

* the dynamics above, from ``dx[0]`` = the measured state error;
* each rotor ``0 <= F_i <= F_max`` at every planned input (``F1 = (u1 + u2) / 2``,
  ``F2 = (u1 - u2) / 2``), when ``params.F_max`` is set;
* optionally ``|phi[k]| <= phi_max`` and ``z[k] >= z_min`` for ``k = 1..N``.

This is a sparse quadratic program (QP) in the stacked states and inputs.  It
is built once; a solve only changes the bounds that carry the measured state
(and, on :meth:`MPC.set_target`, the height bound).  OSQP solves it, warm
started from the last solution of the same vehicle.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import check_finite, real_number
from .._checks import positive_number as positive
from ..params import Params
from ._base import check_target, hover_input, wrap_angle
from .linearization import linearize
from .lqr import _weight, default_weights
from .sampled import SampledController

__all__ = ["MPC", "discretize", "MAX_HORIZON", "MAX_VEHICLES", "DEFAULT_SOLVER_SETTINGS"]

#: Longest horizon accepted, samples (the QP has 8 N + 6 variables).
MAX_HORIZON = 1000

#: Most vehicles one controller serves: a batch is solved one vehicle at a time.
MAX_VEHICLES = 100

#: OSQP settings used unless ``solver_settings`` overrides them (see the OSQP documentation).
DEFAULT_SOLVER_SETTINGS = {
    "verbose": False,
    "eps_abs": 1e-5,
    "eps_rel": 1e-5,
    "adaptive_rho_tolerance": 2.0,
    "max_iter": 10000,
    "polishing": True,
    "warm_starting": True,
}


def discretize(A, B, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``dx/dt = A x + B u``.

    With ``u`` held constant over each step of length ``dt``,
    ``x[k+1] = A_d x[k] + B_d u[k]`` exactly, where ``A_d = e^{A dt}`` and
    ``B_d = (integral_0^dt e^{A s} ds) B``; both come out of one matrix
    exponential, ``expm([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]]``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    dt : float
        Step, s (> 0).

    Returns
    -------
    A_d : ndarray, shape (n, n)
    B_d : ndarray, shape (n, k)

    Examples
    --------
    A double integrator over 0.1 s:

    >>> A_d, B_d = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], 0.1)
    >>> A_d.round(12).tolist(), B_d.round(12).tolist()
    ([[1.0, 0.1], [0.0, 1.0]], [[0.005], [0.1]])
    """
    from scipy.linalg import expm

    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, k = B.shape
    M = np.zeros((n + k, n + k))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * positive(dt, "dt", "s"))
    return E[:n, :n], E[:n, n:]


class MPC(SampledController):
    """Linear MPC about hover: rotor limits (and optional state limits) as hard constraints.

    A stateful policy for :func:`quad2d.simulate` with a sample period of its
    own: at a call at time ``t`` it re-solves its QP (see the module docstring)
    from the state it is given when ``t`` is at least one period ``dt`` after
    its last solve, and otherwise returns the input of that solve again, so the
    input is held between its samples (zero-order hold) whatever the step of
    the simulation.  Give :func:`quad2d.simulate` a grid whose step divides
    ``dt`` (e.g. ``dt = 0.02`` s and a step of 0.002 s or 0.02 s): on another
    grid it re-solves at the first sample at or after each period.  A call at
    a time before its last solve, or with a different batch shape, starts a new
    run (plans and warm starts forgotten); so does :meth:`reset`.

    The sample and hold is :class:`~quad2d.control.SampledController`'s.
    :meth:`command` solves and holds as a call does (it is the same law before
    the rotor limits; the plan keeps the thrusts within them to OSQP's
    tolerance, and a call clips what is left).

    A batch of states (shape (n, 6), n <= :data:`MAX_VEHICLES`) is solved one
    vehicle at a time with the same QP, each vehicle warm started from its own
    last solution and keeping its own plan.

    When a solve does not give a solution (OSQP reports the QP infeasible,
    stops at its iteration limit, reports its answer inaccurate, or returns a
    non-finite result), the controller does not raise: it falls back to the next input of that
    vehicle's last plan (the plan shifted by one sample) while one is left,
    else to discrete LQR ``u_hover - K_d dx``, which the rotor limits then clip
    like any other command.  :attr:`fallbacks` and :attr:`stats` count them.

    Parameters
    ----------
    params : Params, optional
        Physical parameters (one vehicle); ``params.F_max`` gives the rotor
        limits ``0 <= F_i <= F_max``, N (None: no input constraint).  Drag
        enters the model; the rotors' lag does not.
    target : (float, float), optional
        Hover position ``(y, z)``, m.
    Q : array_like, shape (6, 6) or (6,), optional
        State weight (symmetric positive semi-definite), or its diagonal;
        LQR's :func:`default_weights` by default.
    R : array_like, shape (2, 2) or (2,), optional
        Input weight (symmetric positive definite), or its diagonal.
    horizon : int, optional
        Number ``N`` of planned inputs (samples), 1 to :data:`MAX_HORIZON`;
        default 20 (0.4 s at the default ``dt``).
    dt : float, optional
        Sample period, s (> 0): the discretisation step and the period at
        which the controller re-solves; default 0.02 s (50 Hz).
    phi_max : float, optional
        Largest body angle allowed on the planned states ``k = 1..N``, rad, in
        ``(0, pi)``; None (default): no limit.
    z_min : float, optional
        Lowest height allowed on the planned states ``k = 1..N``, m; must not
        lie above the target's height.  None (default): no limit.
    solver_settings : dict, optional
        OSQP settings overriding :data:`DEFAULT_SOLVER_SETTINGS` (e.g.
        ``{"max_iter": 50}``).

    Attributes
    ----------
    A_d, B_d : ndarray, shapes (6, 6), (6, 2)
        The hover model discretised at ``dt`` (:func:`discretize`).
    Q, R : ndarray, shapes (6, 6), (2, 2)
        The continuous-time weights used (``Q_d = Q dt``, ``R_d = R dt``).
    P_d : ndarray, shape (6, 6)
        Solution of the DARE: the terminal weight.
    K_d : ndarray, shape (2, 6)
        Discrete LQR gain, N per unit of each state error.
    horizon : int
    dt : float
        s.
    phi_max, z_min : float or None
        The state limits (rad, m).
    target : ndarray, shape (2,)
        Hover position, m.
    x_target : ndarray, shape (6,)
        ``[y, z, 0, 0, 0, 0]`` of the target.
    u_hover : ndarray, shape (2,)
        ``[m g, 0]``, N.
    plan : ndarray, shape (N, 2) or (n, N, 2), or None
        The inputs ``[u1, u2]`` (N) of each vehicle's last solved plan.
    predicted : ndarray, shape (N + 1, 6) or (n, N + 1, 6), or None
        The states that plan predicts, from the measured one (units of the state).
    stats : dict
        Counts over the controller's life: ``"solves"`` (QPs solved or
        attempted), ``"solved"``, ``"fallbacks"`` (``"shifted"`` plans plus
        ``"lqr"``), ``"iterations"`` (OSQP's, summed), and ``"status"``, a
        count of each status OSQP reported.

    Raises
    ------
    ValueError
        On malformed parameters, target, weights (not symmetric, not
        positive (semi-)definite), a horizon outside ``[1, MAX_HORIZON]``, a
        non-positive ``dt``, ``phi_max`` outside ``(0, pi)``, a target below
        ``z_min``, weights whose DARE has no stabilising solution, or OSQP
        settings it does not know.  A call raises a ValueError if a run starts
        from a state that already violates the state limits, or if a batch
        holds more than :data:`MAX_VEHICLES` states.

    Notes
    -----
    The state limits are hard: the nonlinear vehicle can leave the set the
    linear model predicts, and the QP is then infeasible; that sample falls
    back as described above.  Nothing here makes the QP feasible for ever
    (recursive feasibility) by construction: a long enough horizon, with the
    terminal cost, does so in practice near hover (the tests check it on a set
    of starts).

    Examples
    --------
    Rotors of at most m g each, a start 1 m off: LQR would ask for more than
    the rotors give; MPC plans within them.

    >>> import numpy as np
    >>> from quad2d import Params, simulate, thrusts_from_inputs
    >>> p = Params(F_max=Params().weight)
    >>> mpc = MPC(p, target=(0.0, 2.0), horizon=20, dt=0.02)
    >>> F = np.array(thrusts_from_inputs(mpc.command(0.0, [-1.0, 1.5, 0.0, 0.0, 0.0, 0.0])))
    >>> bool(np.all(F >= -1e-4) and np.all(F <= p.F_max + 1e-4))
    True
    >>> traj = simulate([-1.0, 1.5, 0.0, 0, 0, 0], mpc, np.linspace(0, 4, 401), p, method="rk4")
    >>> bool(np.hypot(traj.y[-1], traj.z[-1] - 2.0) < 0.01), mpc.fallbacks
    (True, 0)
    """

    MAX_VEHICLES = MAX_VEHICLES
    MAX_HORIZON = MAX_HORIZON
    problem = "QP"

    def __init__(self, params: Params = Params(), target=(0.0, 0.0), Q=None, R=None, horizon: int = 20,
                 dt: float = 0.02, phi_max: float | None = None, z_min: float | None = None,
                 solver_settings: dict | None = None):
        from scipy.linalg import solve_discrete_are

        super().__init__(params, horizon, dt, last_resort="lqr")
        self.target = check_target(target)
        Q0, R0 = default_weights(params)
        self.Q = Q0 if Q is None else _weight(Q, 6, "Q", definite=False)
        self.R = R0 if R is None else _weight(R, 2, "R", definite=True)
        self.phi_max = None if phi_max is None else real_number(phi_max, "phi_max", "rad", low=0.0,
                                                                inclusive=False)
        if self.phi_max is not None and not self.phi_max < math.pi:
            raise ValueError(f"phi_max must lie in (0, pi) rad, got {self.phi_max!r}")
        self.z_min = None if z_min is None else real_number(z_min, "z_min", "m")
        self._check_target_height(self.target)
        settings = dict(DEFAULT_SOLVER_SETTINGS)
        if solver_settings is not None:
            if not isinstance(solver_settings, dict):
                raise ValueError(f"solver_settings must be a dict of OSQP settings, got "
                                 f"{type(solver_settings).__name__}")
            settings.update(solver_settings)
        self.solver_settings = settings

        A, B = linearize(params)
        self.A_d, self.B_d = discretize(A, B, self.dt)
        self._Q_d, self._R_d = self.Q * self.dt, self.R * self.dt
        try:
            self.P_d = solve_discrete_are(self.A_d, self.B_d, self._Q_d, self._R_d)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(
                "the discrete Riccati equation has no stabilising solution for these weights: Q must "
                f"penalise every unstable (drifting) direction of the hover model ({exc})"
            ) from exc
        BtP = self.B_d.T @ self.P_d
        self.K_d = np.linalg.solve(self._R_d + BtP @ self.B_d, BtP @ self.A_d)
        radius = float(np.max(np.abs(np.linalg.eigvals(self.A_d - self.B_d @ self.K_d))))
        if not radius < 1.0:
            raise ValueError(
                f"these weights give no stabilising gain (closed-loop spectral radius {radius:.6g} >= 1): "
                "Q must penalise every drifting direction of the hover model, the position included"
            )
        self.x_target = np.concatenate([self.target, np.zeros(4)])
        self.u_hover = hover_input(params)
        self._build_qp()

    # -- the QP ----------------------------------------------------------------------------

    def _check_target_height(self, target: np.ndarray) -> None:
        if self.z_min is not None and target[1] < self.z_min:
            raise ValueError(f"the target height {target[1]:g} m lies below z_min = {self.z_min:g} m: "
                             "hovering there would violate the height limit")

    def qp_matrices(self, x) -> dict:
        """The QP solved for state ``x``: ``min 1/2 w^T P w + q^T w`` s.t. ``l <= A w <= u``.

        The unknown is ``w = [dx[0], ..., dx[N], du[0], ..., du[N-1]]`` (state
        errors, then input deviations from hover; length ``8 N + 6``).  The
        objective is ``J / (2 dt)`` (``J`` as in the module docstring; the
        same minimiser, with weights of order one).  The rows
        of ``A`` are: the initial state and the dynamics (``6 (N + 1)`` rows,
        equalities), then the rotor thrusts ``F1 - m g / 2`` and ``F2 - m g / 2``
        at each input (``2 N`` rows, when ``F_max`` is set), then the body
        angle and/or the height at ``k = 1..N`` (when limited).  For a
        second solver to check against.

        Parameters
        ----------
        x : array_like, shape (6,)
            Measured state ``[y, z, phi, y_dot, z_dot, phi_dot]``.

        Returns
        -------
        dict
            ``"P"`` (scipy.sparse CSC, upper triangle, shape (n, n)), ``"q"``
            (n,), ``"A"`` (CSC, (m, n)), ``"l"``, ``"u"`` (m,; infinite where
            a side is free).
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (6,):
            raise ValueError(f"x must be one state of shape (6,), got shape {x.shape}")
        check_finite(x, "x")
        l, u = self._l.copy(), self._u.copy()
        l[:6] = u[:6] = -self._error(x)
        return {"P": self._P.copy(), "q": self._q.copy(), "A": self._A.copy(), "l": l, "u": u}

    def _build_qp(self) -> None:
        """Build the QP's matrices and bounds once, and set OSQP up on them."""
        import osqp  # type: ignore[import-untyped]
        from scipy import sparse

        N, nx, nu = self.horizon, 6, 2
        self._nX = nx * (N + 1)
        # J / dt (the same minimiser; weights of order one help OSQP's convergence)
        P = sparse.block_diag([sparse.kron(sparse.eye(N), self.Q), self.P_d / self.dt,
                               sparse.kron(sparse.eye(N), self.R)], format="csc")
        self._P = sparse.csc_matrix(sparse.triu(P, format="csc"))
        self._q = np.zeros(self._nX + nu * N)
        # -dx[0] = -x0 and A_d dx[k] + B_d du[k] - dx[k+1] = 0
        Ax = sparse.kron(sparse.eye(N + 1), -np.eye(nx)) + sparse.kron(sparse.eye(N + 1, k=-1), self.A_d)
        Bu = sparse.kron(sparse.vstack([sparse.csc_matrix((1, N)), sparse.eye(N)]), self.B_d)
        rows = [sparse.hstack([Ax, Bu])]
        lows, highs = [np.zeros(self._nX)], [np.zeros(self._nX)]
        F_max = self.params.F_max
        if F_max is not None:  # F1, F2 minus their hover value m g / 2
            T = 0.5 * np.array([[1.0, 1.0], [1.0, -1.0]])
            rows.append(sparse.hstack([sparse.csc_matrix((nu * N, self._nX)), sparse.kron(sparse.eye(N), T)]))
            half = 0.5 * self.u_hover[0]
            lows.append(np.full(nu * N, -half))
            highs.append(np.full(nu * N, F_max - half))
        limited = [2] if self.phi_max is not None else []  # rows of S: phi, then z
        if self.z_min is not None:
            limited.append(1)
        self._z_rows = None
        if limited:
            S = np.zeros((len(limited), nx))
            for r, i in enumerate(limited):
                S[r, i] = 1.0
            shift = sparse.hstack([sparse.csc_matrix((N, 1)), sparse.eye(N)])  # picks k = 1..N
            rows.append(sparse.hstack([sparse.kron(shift, S), sparse.csc_matrix((len(limited) * N, nu * N))]))
            lo = np.full((N, len(limited)), -np.inf)  # the height's lower bound: _set_height_bound fills it
            hi = np.full((N, len(limited)), np.inf)
            if self.phi_max is not None:
                lo[:, 0], hi[:, 0] = -self.phi_max, self.phi_max
            start = sum(len(b) for b in lows)
            if self.z_min is not None:
                r = len(limited) - 1
                self._z_rows = start + r + len(limited) * np.arange(N)
            lows.append(lo.ravel())
            highs.append(hi.ravel())
        self._A = sparse.csc_matrix(sparse.vstack(rows, format="csc"))
        self._l, self._u = np.concatenate(lows), np.concatenate(highs)
        self._set_height_bound()
        self._solver = osqp.OSQP()
        try:
            self._solver.setup(self._P, self._q, self._A, self._l, self._u, **self.solver_settings)
        except (ValueError, TypeError, AssertionError) as exc:
            raise ValueError(f"OSQP refused the settings {self.solver_settings}: {exc}") from exc
        self._solved_status = osqp.SolverStatus.OSQP_SOLVED

    def _set_height_bound(self) -> None:
        if self._z_rows is not None:
            self._l[self._z_rows] = self.z_min - self.target[1]

    def set_target(self, target) -> None:
        """Move the hover target; only the QP's bounds change (the plans are kept).

        Parameters
        ----------
        target : (float, float)
            New hover position ``(y, z)``, m (not below ``z_min``).

        Raises
        ------
        ValueError
            If the target is malformed or lies below ``z_min``.
        """
        target = check_target(target)
        self._check_target_height(target)
        self.target = target
        self.x_target = np.concatenate([target, np.zeros(4)])
        self._set_height_bound()

    # -- running ---------------------------------------------------------------------------

    def _error(self, x: np.ndarray) -> np.ndarray:
        dx = x - self.x_target
        dx[..., 2] = wrap_angle(dx[..., 2])
        return dx

    def _start_run(self, X: np.ndarray) -> None:
        """Raise unless every state of a run's start satisfies the state limits."""
        tol = 1e-9
        for i, x in enumerate(X):
            where = "" if len(X) == 1 else f" (vehicle {i})"
            phi = float(wrap_angle(x[2]))
            if self.phi_max is not None and abs(phi) > self.phi_max + tol:
                raise ValueError(f"the start{where} violates the angle limit: |phi| = {abs(phi):.6g} rad > "
                                 f"phi_max = {self.phi_max:g} rad")
            if self.z_min is not None and x[1] < self.z_min - tol:
                raise ValueError(f"the start{where} violates the height limit: z = {x[1]:.6g} m < "
                                 f"z_min = {self.z_min:g} m")

    def _solve_vehicle(self, i: int, x: np.ndarray, context=None) -> np.ndarray:
        """Solve vehicle ``i``'s QP from state ``x``; its input, or the fallback's."""
        dx = self._error(x)
        self._l[:6] = self._u[:6] = -dx
        solver = self._solver
        solver.update(l=self._l, u=self._u)
        warm = self._warm[i]
        if warm is not None:
            solver.warm_start(x=warm[0], y=warm[1])
        else:
            solver.warm_start(x=np.zeros(self._q.size), y=np.zeros(self._l.size))
        res = solver.solve(raise_error=False)
        stats = self.stats
        stats["solves"] += 1
        stats["iterations"] += int(res.info.iter)
        status = str(res.info.status)
        stats["status"][status] = stats["status"].get(status, 0) + 1
        w = np.array(res.x, dtype=float)
        if res.info.status_val == self._solved_status and w.shape == self._q.shape and np.all(np.isfinite(w)):
            U = w[self._nX:].reshape(self.horizon, 2)
            return self._store(i, self.u_hover + U, self.x_target + w[:self._nX].reshape(self.horizon + 1, 6),
                               (w, np.array(res.y, dtype=float)))
        return self._fall_back(i, self.u_hover - self.K_d @ dx)  # the last plan one sample on, else discrete LQR

    def __repr__(self) -> str:
        return (f"MPC(target=({self.target[0]:g}, {self.target[1]:g}), horizon={self.horizon}, dt={self.dt:g}, "
                f"F_max={self.params.F_max}, phi_max={self.phi_max}, z_min={self.z_min})")
