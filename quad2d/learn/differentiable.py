"""The simulator's derivatives, in closed form: what backpropagation through time needs.

For the model ``x_dot = f(x, u)`` of :func:`quad2d.dynamics.vector_field` (no wind or
disturbance; linear drag ``k = drag / m``; ``a = u1 / m``),

    f = (y_dot, z_dot, phi_dot, -a sin(phi) - k y_dot, a cos(phi) - g - k z_dot, (l / I) u2),

the only non-constant entries of the Jacobians are

    d y_ddot / d phi = -a cos(phi),   d z_ddot / d phi = -a sin(phi),
    d y_ddot / d u1  = -sin(phi) / m, d z_ddot / d u1 = cos(phi) / m,
    d phi_ddot / d u2 = l / I,        d y_ddot / d y_dot = d z_ddot / d z_dot = -k.

Reverse mode needs vector-Jacobian products (a row vector ``g`` times the
Jacobian), :func:`field_vjp`; :func:`rk4_vjp` chains them through the four
stages of one RK4 step (the stages are recomputed with the model's own
``vector_field`` and ``rk4_step``, nothing is written twice).  States are tuples of
six (N,) arrays, as in :mod:`quad2d.integrators`.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import vector_field

__all__ = ["field_vjp", "rk4_vjp", "field_jacobians"]


def field_vjp(x, u, params, g) -> tuple:
    """``g^T df/dx`` and ``g^T df/du`` at state x and input u.

    Parameters
    ----------
    x : tuple of 6 arrays (N,)
        State components.
    u : tuple of 2 arrays (N,)
        ``u1, u2``, N.
    params : Params
        Physical parameters (one vehicle's or per vehicle).
    g : tuple of 6 arrays (N,)
        The row vector, one entry per component of f.

    Returns
    -------
    g_x : tuple of 6 arrays (N,)
    g_u : tuple of 2 arrays (N,)
    """
    a = u[0] / params.m
    k = params.drag / params.m
    s, c = np.sin(x[2]), np.cos(x[2])
    g_x = (0.0 * g[0], 0.0 * g[1], -a * (c * g[3] + s * g[4]), g[0] - k * g[3], g[1] - k * g[4], g[2])
    g_u = ((c * g[4] - s * g[3]) / params.m, (params.l / params.I) * g[5])
    return g_x, g_u


def field_jacobians(x, u, params) -> tuple:
    """The full Jacobians ``df/dx`` (N, 6, 6) and ``df/du`` (N, 6, 2), built from :func:`field_vjp`.

    Parameters
    ----------
    x : ndarray, shape (N, 6)
    u : ndarray, shape (N, 2)
    params : Params

    Returns
    -------
    A : ndarray, shape (N, 6, 6)
    B : ndarray, shape (N, 6, 2)
    """
    x, u = np.atleast_2d(x), np.atleast_2d(u)
    n = x.shape[0]
    A, B = np.zeros((n, 6, 6)), np.zeros((n, 6, 2))
    xs, us = tuple(x.T), tuple(u.T)
    for i in range(6):
        g = tuple(np.full(n, float(i == j)) for j in range(6))
        gx, gu = field_vjp(xs, us, params, g)
        A[:, i, :] = np.stack(np.broadcast_arrays(*gx), axis=-1)
        B[:, i, :] = np.stack(gu, axis=-1)
    return A, B


def _zero(x):
    return tuple(0.0 * xi for xi in x)


def _axpy(x, h, k):
    return tuple(xi + h * ki for xi, ki in zip(x, k))


def rk4_vjp(x, u, params, dt: float, lam) -> tuple:
    """Pull the adjoint ``lam`` of the state after one RK4 step back to its start.

    Parameters
    ----------
    x : tuple of 6 arrays (N,)
        State at the start of the step.
    u : tuple of 2 arrays (N,)
        Input held over the step, N.
    params : Params
    dt : float
        Step, s.
    lam : tuple of 6 arrays (N,)
        Gradient of a scalar with respect to the state at the end of the step.

    Returns
    -------
    g_x : tuple of 6 arrays (N,)
        Gradient with respect to the state at the start.
    g_u : tuple of 2 arrays (N,)
        Gradient with respect to the input.
    """
    f = vector_field(u, params)
    h = 0.5 * dt
    k1 = f(x)
    s2 = _axpy(x, h, k1)
    k2 = f(s2)
    s3 = _axpy(x, h, k2)
    k3 = f(s3)
    s4 = _axpy(x, dt, k3)
    # x' = x + dt/6 (k1 + 2 k2 + 2 k3 + k4): the adjoints of the stage slopes
    g4 = _axpy(_zero(lam), dt / 6.0, lam)
    g3 = _axpy(_zero(lam), dt / 3.0, lam)
    g2 = _axpy(_zero(lam), dt / 3.0, lam)
    g1 = _axpy(_zero(lam), dt / 6.0, lam)
    a4, u4 = field_vjp(s4, u, params, g4)  # k4 = f(x + dt k3)
    g3 = _axpy(g3, dt, a4)
    a3, u3 = field_vjp(s3, u, params, g3)  # k3 = f(x + h k2)
    g2 = _axpy(g2, h, a3)
    a2, u2 = field_vjp(s2, u, params, g2)  # k2 = f(x + h k1)
    g1 = _axpy(g1, h, a2)
    a1, u1 = field_vjp(x, u, params, g1)  # k1 = f(x)
    gx = tuple(l + p + q + r + t for l, p, q, r, t in zip(lam, a1, a2, a3, a4))
    gu = (u1[0] + u2[0] + u3[0] + u4[0], u1[1] + u2[1] + u3[1] + u4[1])
    return gx, gu
