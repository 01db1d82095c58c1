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

__all__ = ["ADAPTIVE", "DEFAULT_RTOL", "DEFAULT_ATOL", "MIN_RTOL", "solve_interval", "solve_grid"]

#: simulate's method name -> solve_ivp's.
ADAPTIVE = {"rk45": "RK45", "dop853": "DOP853"}
#: Default tolerances: tight, since these methods serve as references.
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12
#: Smallest rtol accepted: SciPy raises anything below 100 machine epsilons to it (with a warning).
MIN_RTOL = 100 * np.finfo(float).eps


def _fun(shape, u, params, d, w):
    def f(_t, flat):
        return _rhs(flat.reshape(shape), u, params, d, w).ravel()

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
    """
    return _solve(x, u, params, d, w, (t0, t1), [t1], method, rtol, atol)[-1]


def solve_grid(x0, u, params, d, w, t, method, rtol, atol):
    """States at all times ``t`` (shape (n,)) for a constant input: one solve."""
    return _solve(x0, u, params, d, w, (t[0], t[-1]), t, method, rtol, atol)
