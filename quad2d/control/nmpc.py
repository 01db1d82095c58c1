"""Nonlinear model predictive control: tracking a path on the full planar model (CasADi and IPOPT).

The linear :class:`~quad2d.control.MPC` plans on the hover linearisation, which
is good near hover and wrong once the vehicle tilts far or moves fast.
:class:`TrackingMPC` plans on the nonlinear model of :mod:`quad2d.dynamics`
itself, to follow a reference path ``(y, z)(t)`` (the flat outputs of
:mod:`~quad2d.control.flatness`):

* the reference: at a solve at time ``t`` the path is sampled at
  ``t + k dt``, ``k = 0..N``, and the flatness map
  (:func:`~quad2d.control.flat_state_and_input`) gives the states ``x_ref[k]``
  and inputs ``u_ref[k]`` that fly it exactly;
* **multiple shooting**: the unknowns are the states ``X[0..N]`` and the rotor
  thrusts ``F[0..N-1]`` (held over each sample period ``dt``); the dynamics
  are equality constraints ``X[k+1] = Phi(X[k], F[k])``, with ``Phi``
  ``substeps`` classical RK4 steps of ``dt / substeps`` (the rule of
  :func:`quad2d.integrators.rk4_step`, drag included;
  :func:`rk4_step_function`, which :class:`quad2d.race.ContouringMPC` shares),
  and ``X[0]`` is the measured state;
* the rotor limits ``0 <= F_i <= F_max`` are bounds on the unknowns;
* the cost is linear MPC's, about the reference instead of hover:

      J = sum_{k=0}^{N-1} (e[k]^T Q_d e[k] + du[k]^T R_d du[k]) + e[N]^T P_d e[N],

  with ``e[k] = X[k] - x_ref[k]``, ``du[k] = u[k] - u_ref[k]``
  (``u = [F1 + F2, F1 - F2]``), ``Q_d = Q dt``, ``R_d = R dt`` and the terminal
  weight ``P_d`` of the hover DARE (:class:`~quad2d.control.MPC`'s): near hover
  the two controllers solve the same problem, which the tests use.

The problem is a nonlinear program (NLP), built once as a CasADi function of
the measured state and the reference samples and solved at every sample by
IPOPT (interior point, exact second derivatives from CasADi's automatic
differentiation), warm started from the last solution shifted by one
sample. Why IPOPT rather than a real-time iteration (one SQP step per sample
on a QP solver): it solves each NLP to convergence, so what the tests compare
is the optimum of the stated problem, not an approximation whose quality
depends on the sample rate; its time per sample is measured in ``make bench``
against the 20 ms of a 50 Hz loop.

When IPOPT does not return a solution (it stops at its iteration or time
limit, reports the problem infeasible, or returns a non-finite result), the
controller does not raise: it falls back to the next input of the last plan
while one is left, else to the reference's feed-forward input (which the
rotor limits clip like any other command); :attr:`TrackingMPC.stats` counts
each case.

CasADi is imported when a controller is made, so importing this module
needs NumPy only.
"""

from __future__ import annotations

import time

import numpy as np

from .._checks import check_params, positive_number, whole_number
from ..params import Params
from ._base import wrap_angle
from .flatness import _check_derivatives, _flat_map
from .linearization import linearize
from .lqr import _weight, default_weights
from .mpc import discretize
from .sampled import SampledController

__all__ = ["TrackingMPC", "SampledReference", "rk4_step_function", "merged_ipopt_options", "solve_counted",
           "MAX_HORIZON", "MAX_SUBSTEPS", "DEFAULT_IPOPT_OPTIONS"]

#: Longest horizon accepted, samples (the NLP has 8 N + 6 unknowns).
MAX_HORIZON = 200
#: Most RK4 steps per sample period in the transcription.
MAX_SUBSTEPS = 20

#: IPOPT options used unless ``ipopt_options`` overrides them (see IPOPT's documentation).
DEFAULT_IPOPT_OPTIONS = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-8,
    "acceptable_tol": 1e-6,
    "max_iter": 200,
    "warm_start_init_point": "yes",
    "mu_init": 1e-4,
}

#: IPOPT's return statuses that count as a solution.
_SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def rk4_step_function(params: Params, dt: float, substeps: int = 1):
    """The planar model over one sample period, as a CasADi function of the state and the rotor thrusts.

    ``substeps`` classical RK4 steps of ``dt / substeps`` (the rule of
    :func:`quad2d.integrators.rk4_step`) of the field of :mod:`quad2d.dynamics`,
    drag included, with the thrusts held over the period (zero-order hold):

        y_ddot = -(u1 / m) sin(phi) - (drag / m) y_dot,
        z_ddot = (u1 / m) cos(phi) - g - (drag / m) z_dot,
        phi_ddot = (l / I) u2,

    where ``u1 = F1 + F2`` and ``u2 = F1 - F2``.  This is the step that the
    nonlinear MPCs (:class:`TrackingMPC`, :class:`quad2d.race.ContouringMPC`)
    take as their equality constraints; it is built from CasADi's ``SX``
    symbols, so calling it on symbols inlines the expressions (and their
    derivatives) into a larger problem.  Rotor limits are not applied: they
    are bounds of the problem, not part of the model.  CasADi is imported
    when the function is built.

    Parameters
    ----------
    params : Params
        One vehicle's physical parameters (m, g, l, I, drag are used; F_max is not).
    dt : float
        Sample period, s (> 0).
    substeps : int, optional
        RK4 steps per sample period, 1 to :data:`MAX_SUBSTEPS`; default 1.

    Returns
    -------
    casadi.Function
        ``step(x, F) -> x_next``, named ``"step"``: ``x`` the state
        ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s, rad/s;
        phi positive counter-clockwise), shape (6, 1); ``F`` the rotor thrusts
        ``[F1, F2]`` (N), shape (2, 1); ``x_next`` the state ``dt`` later,
        shape (6, 1).  Numeric arguments give a ``casadi.DM``, symbolic ones
        (``SX`` or ``MX``) an expression.

    Raises
    ------
    ValueError
        If ``params`` is not one vehicle's :class:`~quad2d.Params`, ``dt`` is
        not a finite number > 0, or ``substeps`` is not a whole number in
        ``[1, MAX_SUBSTEPS]``.

    See Also
    --------
    quad2d.integrators.rk4_step : The same rule on NumPy floats and arrays.
    quad2d.simulate : With ``method="rk4"``, one step per sample of its time grid.

    Examples
    --------
    Hovering thrusts keep a level vehicle at rest:

    >>> import numpy as np
    >>> from quad2d import Params
    >>> p = Params()
    >>> step = rk4_step_function(p, 0.02, substeps=2)
    >>> x = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    >>> bool(np.allclose(np.array(step(x, [p.weight / 2, p.weight / 2])).ravel(), x, atol=1e-12))
    True
    """
    check_params(params)
    dt = positive_number(dt, "dt", "s")
    S = whole_number(substeps, "substeps", low=1, high=MAX_SUBSTEPS, what=" (RK4 steps per sample)")
    import casadi as ca

    p = params
    h = dt / S
    x, F = ca.SX.sym("x", 6), ca.SX.sym("F", 2)

    def field(s, u1, u2):
        a, k = u1 / p.m, p.drag / p.m
        return ca.vertcat(s[3], s[4], s[5], -a * ca.sin(s[2]) - k * s[3], a * ca.cos(s[2]) - p.g - k * s[4],
                          (p.l / p.I) * u2)

    u1, u2 = F[0] + F[1], F[0] - F[1]
    s = x
    for _ in range(S):  # classical RK4, as quad2d.integrators.rk4_step
        a = field(s, u1, u2)
        b = field(s + 0.5 * h * a, u1, u2)
        c = field(s + 0.5 * h * b, u1, u2)
        e = field(s + h * c, u1, u2)
        s = s + (h / 6.0) * (a + 2.0 * (b + c) + e)
    return ca.Function("step", [x, F], [s])


def merged_ipopt_options(defaults: dict, overrides: dict | None = None) -> dict:
    """A controller's IPOPT options: a copy of its defaults, updated with the caller's overrides.

    Parameters
    ----------
    defaults : dict
        The controller's default options (e.g. :data:`DEFAULT_IPOPT_OPTIONS`); not modified.
    overrides : dict or None, optional
        IPOPT options (name -> value, see IPOPT's documentation) that replace or add to the defaults.

    Returns
    -------
    dict
        A new dict: ``defaults`` with ``overrides`` applied.

    Raises
    ------
    ValueError
        If ``overrides`` is neither None nor a dict.

    Examples
    --------
    >>> merged_ipopt_options({"tol": 1e-8, "max_iter": 200}, {"max_iter": 5})
    {'tol': 1e-08, 'max_iter': 5}
    """
    options = dict(defaults)
    if overrides is not None:
        if not isinstance(overrides, dict):
            raise ValueError(f"ipopt_options must be a dict of IPOPT options, got {type(overrides).__name__}")
        options.update(overrides)
    return options


def solve_counted(solver, args: dict, stats: dict) -> tuple:
    """Run a CasADi IPOPT solver once and count the solve in an MPC's ``stats``.

    Parameters
    ----------
    solver : casadi.Function
        An ``nlpsol`` with the IPOPT plugin.
    args : dict
        Its arguments (``x0``, ``p``, bounds, optional ``lam_x0`` and ``lam_g0``).
    stats : dict
        Counts to update: ``"solves"``, ``"iterations"``, ``"status"`` (a count per IPOPT
        return status) and ``"seconds"`` (a list: the wall time of each solve, s).

    Returns
    -------
    solved : bool
        IPOPT reported a solution (converged or acceptable) and it is finite.
    w, lam_x, lam_g : ndarray
        The primal solution and the multipliers of the bounds and constraints (a warm start for the next solve).
    """
    start = time.perf_counter()
    result = solver(**args)
    stats["seconds"].append(time.perf_counter() - start)
    info = solver.stats()
    status = str(info.get("return_status", "unknown"))
    stats["solves"] += 1
    stats["iterations"] += int(info.get("iter_count", 0))
    stats["status"][status] = stats["status"].get(status, 0) + 1
    w = np.array(result["x"], dtype=float).ravel()
    solved = status in _SOLVED and bool(np.all(np.isfinite(w)))
    return solved, w, np.array(result["lam_x"], dtype=float).ravel(), np.array(result["lam_g"], dtype=float).ravel()


class SampledReference:
    """A timed reference given by samples of the state and the input (e.g. an optimised lap).

    Parameters
    ----------
    t : array_like, shape (K,)
        Sample times, s, strictly increasing (K >= 2).
    x : array_like, shape (K, 6)
        States at the samples (the body angle continuous, not wrapped).
    u : array_like, shape (K - 1, 2) or (K, 2)
        Inputs ``[u1, u2]`` (N), each held from its sample to the next.

    Notes
    -----
    Between samples the state is interpolated linearly and the input held;
    before the first sample and after the last both are those of the end.
    A lap of :func:`quad2d.race.time_optimal_transcribed` gives one with
    ``SampledReference(lap.t, lap.x, inputs_from_thrusts(lap.F))``.

    Raises
    ------
    ValueError
        If the arrays are malformed, not finite, or the times do not increase.
    """

    def __init__(self, t, x, u):
        from .._checks import as_float_array, check_finite

        self.t = as_float_array(t, "t")
        self.x = as_float_array(x, "x")
        u = as_float_array(u, "u")
        K = self.t.size
        if self.t.ndim != 1 or K < 2 or self.x.shape != (K, 6) or u.ndim != 2 or u.shape[1] != 2 \
                or len(u) not in (K - 1, K):
            raise ValueError(f"t must be (K,), x (K, 6) and u (K - 1, 2) or (K, 2) with K >= 2; got {self.t.shape}, "
                             f"{self.x.shape} and {u.shape}")
        for name, arr in (("t", self.t), ("x", self.x), ("u", u)):
            check_finite(arr, name)
        if not np.all(np.diff(self.t) > 0.0):
            raise ValueError("the sample times t must increase strictly")
        self.u = u if len(u) == K else np.vstack([u, u[-1:]])

    def states_inputs(self, times) -> tuple[np.ndarray, np.ndarray]:
        """States (M, 6) and inputs (M, 2) at the times (M,), s."""
        times = np.clip(np.asarray(times, dtype=float), self.t[0], self.t[-1])
        x = np.stack([np.interp(times, self.t, self.x[:, j]) for j in range(6)], axis=-1)
        k = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, len(self.t) - 1)
        return x, self.u[k]


class TrackingMPC(SampledController):
    """Nonlinear MPC that tracks a reference path, with the rotor limits as hard bounds.

    A stateful policy for :func:`quad2d.simulate`, held between its samples as
    :class:`~quad2d.control.MPC` is (both are
    :class:`~quad2d.control.SampledController`): a call at time ``t``
    re-solves from the state it is given when ``t`` is at least one period
    ``dt`` after the last solve, and otherwise returns that solve's input
    again (zero-order hold); a call at an earlier time, or with another batch
    shape, starts a new run; so does :meth:`reset`.  A batch of states (shape (n, 6), n <= 20) is
    solved one vehicle at a time, each warm started from its own last plan.

    Parameters
    ----------
    params : Params, optional
        Physical parameters of the model (one vehicle); ``params.F_max`` gives
        the rotor limits, N (None: none). Drag enters the model; the rotors'
        lag does not.
    reference : callable or SampledReference
        The path: ``reference(t) -> (position, velocity, acceleration, jerk,
        snap)``, each of shape (2,) (m, m/s, ..., m/s^4), as for
        :class:`~quad2d.control.FlatnessTracker` (e.g.
        :func:`~quad2d.control.figure_eight`), whose states and inputs the
        flatness map gives; or a :class:`SampledReference` of states and
        inputs (e.g. an optimised lap).
    Q : array_like, shape (6, 6) or (6,), optional
        State weight (symmetric positive semi-definite), or its diagonal;
        LQR's :func:`~quad2d.control.default_weights` by default.
    R : array_like, shape (2, 2) or (2,), optional
        Input weight (symmetric positive definite), or its diagonal.
    horizon : int, optional
        Number ``N`` of planned inputs, 1 to :data:`MAX_HORIZON`; default 20.
    dt : float, optional
        Sample period, s (> 0); default 0.02 s (50 Hz).
    substeps : int, optional
        RK4 steps per sample period in the model, 1 to :data:`MAX_SUBSTEPS`; default 2.
    ipopt_options : dict, optional
        IPOPT options overriding :data:`DEFAULT_IPOPT_OPTIONS` (e.g. ``{"max_iter": 20}``).

    Attributes
    ----------
    horizon, substeps : int
    dt : float
        s.
    Q, R : ndarray, shapes (6, 6), (2, 2)
        The continuous-time weights (``Q_d = Q dt``, ``R_d = R dt``).
    P_d : ndarray, shape (6, 6)
        Terminal weight: the hover DARE's solution.
    plan : ndarray, shape (N, 2) or (n, N, 2), or None
        The inputs ``[u1, u2]`` (N) of each vehicle's last solved plan.
    predicted : ndarray, shape (N + 1, 6) or (n, N + 1, 6), or None
        The states that plan predicts.
    stats : dict
        Counts over the controller's life: ``"solves"``, ``"solved"``,
        ``"fallbacks"`` (``"shifted"`` plus ``"feedforward"``), ``"iterations"``
        (IPOPT's, summed), ``"status"`` (a count of each status IPOPT
        returned) and ``"seconds"`` (a list: the wall time of each solve, s;
        for benchmarks, never for a test).

    Raises
    ------
    ValueError
        On malformed parameters, a reference that is not a callable of the
        flat outputs, weights that are not symmetric positive (semi-)definite,
        a horizon or substeps out of range, a non-positive ``dt``, weights
        whose DARE has no stabilising solution, or IPOPT options that are
        not a dict.

    Examples
    --------
    Following the figure eight from a start 10 cm off it:

    >>> import numpy as np
    >>> from quad2d import Params, simulate
    >>> from quad2d.control import figure_eight
    >>> p = Params(F_max=Params().weight)
    >>> path = figure_eight(amplitude=1.0, period=6.0)
    >>> mpc = TrackingMPC(p, reference=path, horizon=15)
    >>> x0 = mpc.reference_state(0.0) + np.array([0.1, 0.0, 0, 0, 0, 0])
    >>> traj = simulate(x0, mpc, np.linspace(0.0, 3.0, 151), p, method="rk4")
    >>> bool(np.hypot(*(traj.x[-1, :2] - path(3.0)[0])) < 0.01), mpc.fallbacks
    (True, 0)
    """

    #: Most vehicles one controller serves (one NLP per vehicle and sample).
    MAX_VEHICLES = 20
    MAX_HORIZON = MAX_HORIZON
    problem = "NLP"

    def __init__(self, params: Params = Params(), reference=None, Q=None, R=None, horizon: int = 20,
                 dt: float = 0.02, substeps: int = 2, ipopt_options: dict | None = None):
        from scipy.linalg import solve_discrete_are

        super().__init__(params, horizon, dt, last_resort="feedforward", timed=True)
        if not (callable(reference) or isinstance(reference, SampledReference)):
            raise ValueError("reference must be a callable t -> (position, velocity, acceleration, jerk, snap), "
                             f"e.g. figure_eight(), or a SampledReference; got {type(reference).__name__}")
        self.reference = reference
        self.substeps = whole_number(substeps, "substeps", low=1, high=MAX_SUBSTEPS, what=" (RK4 steps per sample)")
        Q0, R0 = default_weights(params)
        self.Q = Q0 if Q is None else _weight(Q, 6, "Q", definite=False)
        self.R = R0 if R is None else _weight(R, 2, "R", definite=True)
        self.ipopt_options = merged_ipopt_options(DEFAULT_IPOPT_OPTIONS, ipopt_options)
        A, B = linearize(params)
        A_d, B_d = discretize(A, B, self.dt)
        try:
            self.P_d = solve_discrete_are(A_d, B_d, self.Q * self.dt, self.R * self.dt)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError("the discrete Riccati equation has no stabilising solution for these weights: Q must "
                             f"penalise every drifting direction of the hover model ({exc})") from exc
        self.reference_state(0.0)  # fail early on a malformed reference
        self._build()

    # -- the reference -----------------------------------------------------------------------

    def _samples(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The reference's states (N + 1, 6) and inputs (N + 1, 2) at ``t + k dt``, ``k = 0..N``."""
        if isinstance(self.reference, SampledReference):
            return self.reference.states_inputs(t + self.dt * np.arange(self.horizon + 1))
        values = []
        for k in range(self.horizon + 1):
            tk = t + k * self.dt
            v = _check_derivatives(self.reference(tk), f"reference({tk:g})")
            if v[0].shape != (2,):
                raise ValueError(f"reference(t) must give arrays of shape (2,) for one time t, got {v[0].shape}")
            values.append(v)
        stacked = [np.stack([v[j] for v in values]) for j in range(5)]
        pos, vel, acc, jerk, snap = stacked
        x, u = _flat_map(pos, vel, acc, jerk, snap, self.params)
        x[:, 2] = np.unwrap(x[:, 2])  # one continuous angle along the horizon
        return x, u

    def reference_state(self, t) -> np.ndarray:
        """The state that flies the reference exactly at time ``t``, shape (6,)."""
        x, _ = self._samples_at(float(t))
        return x

    def feedforward(self, t) -> np.ndarray:
        """The input ``[u1, u2]`` (N) that flies the reference exactly at time ``t``, shape (2,)."""
        _, u = self._samples_at(float(t))
        return u

    def _samples_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(self.reference, SampledReference):
            x, u = self.reference.states_inputs(np.array([t]))
            return x[0], u[0]
        v = _check_derivatives(self.reference(t), f"reference({t:g})")
        if v[0].shape != (2,):
            raise ValueError(f"reference(t) must give arrays of shape (2,) for one time t, got {v[0].shape}")
        return _flat_map(v[0], v[1], v[2], v[3], v[4], self.params)

    # -- the NLP -----------------------------------------------------------------------------

    def _build(self) -> None:
        """The NLP as a CasADi function of (x0, x_ref, u_ref), and IPOPT on it."""
        import casadi as ca

        p, N = self.params, self.horizon
        step = rk4_step_function(p, self.dt, self.substeps)

        X = ca.SX.sym("X", 6, N + 1)
        U = ca.SX.sym("F", 2, N)
        x0 = ca.SX.sym("x0", 6)
        Xr = ca.SX.sym("Xr", 6, N + 1)
        Ur = ca.SX.sym("Ur", 2, N)
        Qd, Rd = ca.DM(self.Q), ca.DM(self.R)  # J / dt: the same minimiser, weights of order one
        Pd = ca.DM(self.P_d / self.dt)
        T = ca.DM([[1.0, 1.0], [1.0, -1.0]])
        cost = ca.SX(0.0)
        constraints = [X[:, 0] - x0]
        for k in range(N):
            e_k, du = X[:, k] - Xr[:, k], T @ U[:, k] - Ur[:, k]
            cost += ca.dot(e_k, Qd @ e_k) + ca.dot(du, Rd @ du)
            constraints.append(step(X[:, k], U[:, k]) - X[:, k + 1])
        e_N = X[:, N] - Xr[:, N]
        cost += ca.dot(e_N, Pd @ e_N)
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        params = ca.vertcat(x0, ca.vec(Xr), ca.vec(Ur))
        nlp = {"x": w, "p": params, "f": cost, "g": ca.vertcat(*constraints)}
        solver_options: dict = {"ipopt": self.ipopt_options, "print_time": False}
        self._solver = ca.nlpsol("tracking_mpc", "ipopt", nlp, solver_options)
        self._nX = 6 * (N + 1)
        F_max = p.F_max
        low = np.concatenate([np.full(self._nX, -np.inf), np.zeros(2 * N) if F_max is not None
                              else np.full(2 * N, -np.inf)])
        high = np.concatenate([np.full(self._nX, np.inf), np.full(2 * N, np.inf if F_max is None else float(F_max))])
        self._lbx, self._ubx = low, high
        self._ng = 6 * (N + 1)

    # -- running -----------------------------------------------------------------------------

    def _prepare(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The reference's samples over the horizon from ``t``, shared by the vehicles."""
        return self._samples(float(t))

    def _guess(self, i: int, x: np.ndarray, x_ref: np.ndarray, u_ref: np.ndarray) -> tuple:
        """The initial point: the last solution one sample on, else the reference from the measured state."""
        N = self.horizon
        warm = self._warm[i]
        if warm is not None:
            w, lam_x, lam_g = warm
            Xs = w[:self._nX].reshape(N + 1, 6)
            Fs = w[self._nX:].reshape(N, 2)
            Xs = np.vstack([Xs[1:], Xs[-1:]])
            Fs = np.vstack([Fs[1:], Fs[-1:]])
            Xs[0] = x
            return np.concatenate([Xs.ravel(), Fs.ravel()]), lam_x, lam_g
        Xs = x_ref.copy()
        Xs[0] = x
        Fs = 0.5 * np.stack([u_ref[:N, 0] + u_ref[:N, 1], u_ref[:N, 0] - u_ref[:N, 1]], axis=1)
        if self.params.F_max is not None:
            Fs = np.clip(Fs, 0.0, float(self.params.F_max))
        return np.concatenate([Xs.ravel(), Fs.ravel()]), None, None

    def _solve_vehicle(self, i: int, x: np.ndarray, context: tuple) -> np.ndarray:
        """Solve vehicle ``i``'s NLP from state ``x``; its first input, or the fallback's."""
        N = self.horizon
        x_ref, u_ref = context
        x = x.copy()
        x[2] = x_ref[0, 2] + float(wrap_angle(x[2] - x_ref[0, 2]))  # the turn nearest the reference's
        w0, lam_x, lam_g = self._guess(i, x, x_ref, u_ref)
        # column-major, as CasADi's vec of a 6 x (N + 1) and a 2 x N matrix
        par = np.concatenate([x, x_ref.ravel(), u_ref[:N].ravel()])
        args = {"x0": w0, "p": par, "lbx": self._lbx, "ubx": self._ubx, "lbg": 0.0, "ubg": 0.0}
        if lam_x is not None:
            args["lam_x0"], args["lam_g0"] = lam_x, lam_g
        solved, w, lam_x, lam_g = solve_counted(self._solver, args, self.stats)
        if solved:
            F = w[self._nX:].reshape(N, 2)
            return self._store(i, np.stack([F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]], axis=1),
                               w[:self._nX].reshape(N + 1, 6), (w, lam_x, lam_g))
        self._warm[i] = None
        return self._fall_back(i, u_ref[0])  # the last plan one sample on, else the feed-forward

    def __repr__(self) -> str:
        return (f"TrackingMPC(horizon={self.horizon}, dt={self.dt:g}, substeps={self.substeps}, "
                f"F_max={self.params.F_max})")

