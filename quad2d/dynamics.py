"""The planar quadcopter's equations of motion in state-space form.

State and input (the book's notation):

* ``x = [y, z, phi, y_dot, z_dot, phi_dot]``: horizontal and vertical position
  of the centre of mass C (m), the body angle (rad, positive counter-clockwise,
  i.e. rotating the y axis towards the z axis) and their rates (m/s, rad/s).
* ``u = [u1, u2] = [F1 + F2, F1 - F2]``: total thrust and thrust difference (N).
  ``F1`` acts at the end of the arm on the body's +y side, ``F2`` at the -y side,
  so ``u2 > 0`` turns the vehicle counter-clockwise.

Then ``x_dot = f(x, u)`` with

    y_ddot   = -(u1 / m) sin(phi)
    z_ddot   =  (u1 / m) cos(phi) - g
    phi_ddot =  (l / I) u2
"""

from __future__ import annotations

import numpy as np

from ._checks import as_float_array, check_finite, check_last_axis, check_params
from .params import Params

__all__ = ["dynamics", "inputs_from_thrusts", "thrusts_from_inputs"]

_DEFAULT = Params()


def _rhs(x: np.ndarray, u: np.ndarray, params: Params) -> np.ndarray:
    """f(x, u) without input checks; x (..., 6), u (..., 2), broadcasting."""
    phi = x[..., 2]
    u1 = u[..., 0]
    a = u1 / params.m
    shape = np.broadcast_shapes(x.shape, u.shape[:-1] + (6,))
    xdot = np.empty(shape)
    xdot[..., 0:3] = x[..., 3:6]
    xdot[..., 3] = -a * np.sin(phi)
    xdot[..., 4] = a * np.cos(phi) - params.g
    xdot[..., 5] = (params.l / params.I) * u[..., 1]
    return xdot


def dynamics(x, u, params: Params = _DEFAULT) -> np.ndarray:
    """Right-hand side f(x, u) of the state-space model x_dot = f(x, u).

    Parameters
    ----------
    x : array_like, shape (..., 6)
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` in m, m, rad, m/s, m/s,
        rad/s.  Leading dimensions index a batch of vehicles.
    u : array_like, shape (..., 2)
        Input ``[u1, u2] = [F1 + F2, F1 - F2]`` in N.  Broadcasts against the
        batch dimensions of ``x`` (e.g. x of shape (N, 6) with u of shape (2,)
        or (N, 2)).
    params : Params, optional
        Physical parameters; the post's values by default.

    Returns
    -------
    xdot : ndarray, shape (..., 6)
        ``[y_dot, z_dot, phi_dot, y_ddot, z_ddot, phi_ddot]`` in m/s, m/s,
        rad/s, m/s^2, m/s^2, rad/s^2.

    Raises
    ------
    ValueError
        If the shapes are not (..., 6) and (..., 2), do not broadcast, an
        entry is not finite, or the result overflows.

    Examples
    --------
    Hover: thrust equal to the weight, no torque, level body.

    >>> p = Params()
    >>> xdot = dynamics([0, 0, 0, 0, 0, 0], [p.m * p.g, 0.0], p)
    >>> xdot.shape, bool(np.all(xdot == 0.0))
    ((6,), True)
    """
    check_params(params)
    x = as_float_array(x, "x")
    u = as_float_array(u, "u")
    check_last_axis(x, 6, "x", "[y, z, phi, y_dot, z_dot, phi_dot]")
    check_last_axis(u, 2, "u", "[u1, u2] = [F1 + F2, F1 - F2]")
    try:
        np.broadcast_shapes(x.shape[:-1], u.shape[:-1])
    except ValueError:
        raise ValueError(
            f"the batch shapes of x {x.shape} and u {u.shape} do not broadcast"
        ) from None
    check_finite(x, "x")
    check_finite(u, "u")
    with np.errstate(over="ignore", invalid="ignore"):
        xdot = _rhs(x, u, params)
    if not np.all(np.isfinite(xdot)):
        raise ValueError(
            "f(x, u) overflowed to a non-finite value: x or u is too large for float64"
        )
    return xdot


def inputs_from_thrusts(F1, F2) -> np.ndarray:
    """Inputs ``u = [u1, u2] = [F1 + F2, F1 - F2]`` from the rotor thrusts.

    Parameters
    ----------
    F1, F2 : array_like
        Thrust of the rotor on the body's +y arm and on its -y arm, in N.
        They broadcast against each other.

    Returns
    -------
    u : ndarray, shape (..., 2)
        ``[u1, u2]`` in N.

    Examples
    --------
    >>> inputs_from_thrusts(3.0, 1.0)
    array([4., 2.])
    """
    F1 = as_float_array(F1, "F1")
    F2 = as_float_array(F2, "F2")
    try:
        F1, F2 = np.broadcast_arrays(F1, F2)
    except ValueError:
        raise ValueError(f"F1 of shape {F1.shape} and F2 of shape {F2.shape} do not broadcast") from None
    return np.stack([F1 + F2, F1 - F2], axis=-1)


def thrusts_from_inputs(u) -> tuple[np.ndarray, np.ndarray]:
    """Rotor thrusts ``(F1, F2) = ((u1 + u2) / 2, (u1 - u2) / 2)``, the inverse map.

    Parameters
    ----------
    u : array_like, shape (..., 2)
        ``[u1, u2]`` in N.

    Returns
    -------
    F1, F2 : ndarray, shape (...)
        Thrusts of the +y and -y rotors, in N.

    Examples
    --------
    >>> F1, F2 = thrusts_from_inputs([4.0, 2.0])
    >>> float(F1), float(F2)
    (3.0, 1.0)
    """
    u = as_float_array(u, "u")
    check_last_axis(u, 2, "u", "[u1, u2] = [F1 + F2, F1 - F2]")
    return 0.5 * (u[..., 0] + u[..., 1]), 0.5 * (u[..., 0] - u[..., 1])
