"""Adaptive reference integrators through :func:`scipy.integrate.solve_ivp`.

``simulate(..., method="rk45")`` or ``method="dop853"`` lands here.  SciPy is
imported only when one of these methods runs.  The results are reported on the
requested time grid; with inputs that change from sample to sample (a table or a
policy) each interval between samples is solved on its own, with the input held
constant over it, exactly the zero-order hold of the fixed-step methods.
"""

from __future__ import annotations

import numpy as np

from .dynamics import _rhs

__all__ = [
    "ADAPTIVE", "DEFAULT_RTOL", "DEFAULT_ATOL", "MIN_RTOL", "NonFiniteRate", "solve_interval", "solve_grid",
]

#: simulate's method name -> solve_ivp's.
ADAPTIVE = {"rk45": "RK45", "dop853": "DOP853"}
#: Default tolerances: tight, since these methods serve as references.
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12
#: Smallest rtol accepted: SciPy raises anything below 100 machine epsilons to it (with a warning).
MIN_RTOL = 100 * np.finfo(float).eps


class NonFiniteRate(ArithmeticError):
    """f(x, u) became infinite or NaN at solver time ``t`` (s): the run blew up.

    :func:`quad2d.simulate` turns it into a
    :class:`~quad2d.NonFiniteStateError` naming the step, as for the fixed-step
    methods; without it the solver would shrink its step until it gave up.

    Parameters
    ----------
    t : float
        Solver time at which the derivative was not finite, s.
    """

    def __init__(self, t: float):
        self.t = t
        super().__init__(f"f(x, u) is not finite at t = {t:.6g} s")


def _fun(shape, u, params, d, w):
    def f(t, flat):
        xdot = _rhs(flat.reshape(shape), u, params, d, w).ravel()
        if not np.isfinite(xdot).all():
            raise NonFiniteRate(float(t))
        return xdot

    return f


def _solve(x, u, params, d, w, t_span, t_eval, method, rtol, atol):
    from scipy.integrate import solve_ivp

    sol = solve_ivp(
        _fun(x.shape, u, params, d, w),
        t_span,
        np.ravel(x),
        method=ADAPTIVE[method],
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
    )
    if sol.status != 0:
        raise ValueError(
            f"solve_ivp ({method}) failed between t = {t_span[0]:.6g} s and "
            f"{t_span[1]:.6g} s: {sol.message}"
        )
    return sol.y.T.reshape((-1, *x.shape))


def solve_interval(x, u, params, d, w, t0, t1, method, rtol, atol):
    """State at ``t1`` from ``x`` at ``t0`` with the input held.

    Parameters
    ----------
    x : ndarray, shape (6,) or (N, 6)
    u : ndarray, shape (2,) or (N, 2)
        Applied input, N.
    params : Params
    d, w : ndarray or None
        Disturbance (..., 3) and wind (..., 2), held over the interval.
    t0, t1 : float
        Interval, s.
    method : {"rk45", "dop853"}
    rtol, atol : float
        Tolerances of solve_ivp.

    Returns
    -------
    ndarray, the shape of x

    Raises
    ------
    NonFiniteRate
        If f(x, u) becomes infinite or NaN on the way.
    """
    return _solve(x, u, params, d, w, (t0, t1), [t1], method, rtol, atol)[-1]


def solve_grid(x0, u, params, d, w, t0, t_eval, method, rtol, atol):
    """States at the times ``t_eval`` from ``x0`` at ``t0``, for a constant input: one solve.

    ``t_eval`` may skip samples (``simulate``'s ``record``); the solve still
    starts at ``t0``.

    Parameters
    ----------
    x0 : ndarray, shape (6,) or (N, 6)
        State at ``t0``.
    u : ndarray, shape (2,) or (N, 2)
        Applied input, N, constant over the whole solve.
    params : Params
    d, w : ndarray or None
        Constant disturbance (..., 3) and wind (..., 2).
    t0 : float
        Start time, s.
    t_eval : ndarray, shape (k,)
        Increasing times >= t0 at which to report the state, s.
    method : {"rk45", "dop853"}
    rtol, atol : float
        Tolerances of solve_ivp.

    Returns
    -------
    ndarray, shape (k, *x0.shape)
    """
    return _solve(x0, u, params, d, w, (t0, t_eval[-1]), t_eval, method, rtol, atol)
