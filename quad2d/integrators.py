"""One-step integration rules for x_dot = f(x, u).

Each rule advances a state (or a batch of states) by one step ``dt`` with the
input ``u`` held constant over the step (a zero-order hold, as a digital
controller applies it).  They all share the signature
``step(x, u, dt, params) -> x_next`` and are looked up by name in
:data:`METHODS`, which :func:`quad2d.simulate` uses.
"""

from __future__ import annotations

from .dynamics import _rhs

__all__ = ["euler_step", "rk4_step", "METHODS"]


def euler_step(x, u, dt, params):
    """Explicit (forward) Euler: ``x + dt f(x, u)``; first order.

    Parameters
    ----------
    x : ndarray, shape (..., 6)
        State at the start of the step.
    u : ndarray, shape (..., 2)
        Input held over the step, N.
    dt : float
        Step, s.
    params : Params
        Physical parameters.

    Returns
    -------
    ndarray, shape (..., 6)
        State at the end of the step.
    """
    return x + dt * _rhs(x, u, params)


def rk4_step(x, u, dt, params):
    """Classical fourth-order Runge-Kutta step; arguments as :func:`euler_step`."""
    k1 = _rhs(x, u, params)
    k2 = _rhs(x + (0.5 * dt) * k1, u, params)
    k3 = _rhs(x + (0.5 * dt) * k2, u, params)
    k4 = _rhs(x + dt * k3, u, params)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


#: Integration rules by name, with their order of accuracy.
METHODS = {
    "euler": euler_step,
    "rk4": rk4_step,
}
