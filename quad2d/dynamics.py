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

plus, when present, linear drag ``-drag (v - w) / m`` on the velocity v of C
relative to the wind w, and an external force and torque ``d = [d_y, d_z, d_phi]``
(N, N, N m): ``+d_y / m``, ``+d_z / m`` and ``+d_phi / I``.

The equations are written once, in :func:`_field`, on the six state
components; the array function :func:`dynamics` and the integrators all use it.
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import as_input, as_float_array, check_batch_params, check_finite, check_last_axis, check_params
from .params import Params

__all__ = ["dynamics", "inputs_from_thrusts", "thrusts_from_inputs", "saturate", "vector_field", "rhs", "clip_thrusts"]

_DEFAULT = Params()


def vector_field(u, params, d=None, w=None, sin=np.sin, cos=np.cos):
    """The vector field ``x -> f(x, u)`` for an input held fixed: the model's physics.

    This is the one place where the equations of motion are written; every
    other function (:func:`dynamics`, the integrators of :func:`quad2d.simulate`,
    the environments, the learners' differentiable model) evaluates them
    through it.  It checks nothing (a kernel for inner loops): give it what
    :func:`dynamics` would accept.  The terms that only depend on the input are
    computed once, so a step that evaluates the field several times (RK4: four)
    pays for them once.

    Parameters
    ----------
    u : sequence of 2 floats or arrays
        ``u1, u2``, N (as applied).
    params : Params
    d : sequence of 3, optional
        External force and torque ``d_y, d_z, d_phi`` (N, N, N m).
    w : sequence of 2, optional
        Wind ``w_y, w_z`` (m/s); matters only with ``params.drag > 0``.
    sin, cos : callables
        ``math.sin``/``math.cos`` for floats (fast), ``np.sin``/``np.cos`` for arrays.

    Returns
    -------
    callable
        ``f(x)``: from the 6 state components ``y, z, phi, y_dot, z_dot,
        phi_dot`` (floats or arrays that broadcast together) to the tuple of
        their derivatives ``y_dot, z_dot, phi_dot, y_ddot, z_ddot, phi_ddot``.
    """
    u1, u2 = u
    m, g = params.m, params.g
    a = u1 / m  # thrust acceleration along the body z axis, m/s^2
    phi_ddot = (params.l / params.I) * u2  # rad/s^2
    k = params.drag / m  # 1/s (an (N,) array for per-vehicle parameters)
    has_drag = bool(k) if isinstance(k, float) else bool(np.any(k))
    wy, wz = (0.0, 0.0) if w is None else w
    if d is not None:
        dy, dz = d[0] / m, d[1] / m
        phi_ddot = phi_ddot + d[2] / params.I

    def f(x):
        phi, y_dot, z_dot = x[2], x[3], x[4]
        y_ddot = -a * sin(phi)
        z_ddot = a * cos(phi) - g
        if has_drag:  # linear drag on the velocity relative to the air
            y_ddot = y_ddot - k * (y_dot - wy)
            z_ddot = z_ddot - k * (z_dot - wz)
        if d is not None:
            y_ddot = y_ddot + dy
            z_ddot = z_ddot + dz
        return (y_dot, z_dot, x[5], y_ddot, z_ddot, phi_ddot)

    return f


_field = vector_field  # the name the package's core modules use


def _scalar_field(u, params, d=None, w=None):
    """:func:`vector_field` for one vehicle whose components are Python floats."""
    return vector_field(u, params, d, w, math.sin, math.cos)


def rhs(x: np.ndarray, u: np.ndarray, params: Params, d=None, w=None) -> np.ndarray:
    """``f(x, u)`` on arrays, without input checks: :func:`dynamics`'s kernel.

    Parameters
    ----------
    x : ndarray, shape (..., 6)
        States ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s, rad/s).
    u : ndarray, shape (..., 2)
        Inputs ``[u1, u2]``, N (broadcasting with ``x``).
    params : Params
    d : ndarray, shape (..., 3), optional
        External force and torque ``[d_y, d_z, d_phi]`` (N, N, N m).
    w : ndarray, shape (..., 2), optional
        Wind ``[w_y, w_z]``, m/s.

    Returns
    -------
    ndarray, shape (..., 6)
        The time derivative of the state.
    """
    comps = vector_field(
        tuple(np.moveaxis(u, -1, 0)),
        params,
        None if d is None else tuple(np.moveaxis(d, -1, 0)),
        None if w is None else tuple(np.moveaxis(w, -1, 0)),
    )(tuple(np.moveaxis(x, -1, 0)))
    shape = np.broadcast_shapes(*(np.shape(c) for c in comps))
    return np.stack([np.broadcast_to(c, shape) for c in comps], axis=-1)


def dynamics(x, u, params: Params = _DEFAULT, disturbance=None, wind=None) -> np.ndarray:
    """Right-hand side f(x, u) of the state-space model x_dot = f(x, u).

    Parameters
    ----------
    x : array_like, shape (..., 6)
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` in m, m, rad, m/s, m/s,
        rad/s.  Leading dimensions index a batch of vehicles.
    u : array_like, shape (..., 2)
        Input ``[u1, u2] = [F1 + F2, F1 - F2]`` in N, as applied (no
        saturation here: see :func:`saturate`).  Broadcasts against the batch
        dimensions of ``x`` (e.g. x of shape (N, 6) with u of shape (2,) or (N, 2)).
    params : Params, optional
        Physical parameters; the post's values by default.  Per-vehicle
        parameters (:meth:`Params.per_vehicle`, N vehicles) need x of shape
        (..., N, 6).
    disturbance : array_like, shape (..., 3), optional
        External force and torque ``[d_y, d_z, d_phi]`` in N, N, N m.
    wind : array_like, shape (..., 2), optional
        Air velocity ``[w_y, w_z]`` in m/s; acts through ``params.drag``.

    Returns
    -------
    xdot : ndarray, shape (..., 6)
        ``[y_dot, z_dot, phi_dot, y_ddot, z_ddot, phi_ddot]`` in m/s, m/s,
        rad/s, m/s^2, m/s^2, rad/s^2.

    Raises
    ------
    ValueError
        If the shapes are not (..., 6), (..., 2), (..., 3) and (..., 2), do not
        broadcast, an entry is not finite, or the result overflows.

    Examples
    --------
    Hover: thrust equal to the weight, no torque, level body.

    >>> p = Params()
    >>> xdot = dynamics([0, 0, 0, 0, 0, 0], [p.m * p.g, 0.0], p)
    >>> xdot.shape, bool(np.all(xdot == 0.0))
    ((6,), True)
    """
    check_params(params, per_vehicle=True)
    x = as_float_array(x, "x")
    u = as_float_array(u, "u")
    check_last_axis(x, 6, "x", "[y, z, phi, y_dot, z_dot, phi_dot]")
    check_batch_params(params, x.shape[:-1])
    check_last_axis(u, 2, "u", "[u1, u2] = [F1 + F2, F1 - F2]")
    arrays = [("x", x), ("u", u)]
    if disturbance is not None:
        disturbance = as_float_array(disturbance, "disturbance")
        check_last_axis(disturbance, 3, "disturbance", "[d_y, d_z, d_phi] in N, N, N m")
        arrays.append(("disturbance", disturbance))
    if wind is not None:
        wind = as_float_array(wind, "wind")
        check_last_axis(wind, 2, "wind", "[w_y, w_z] in m/s")
        arrays.append(("wind", wind))
    try:
        np.broadcast_shapes(*(a.shape[:-1] for _, a in arrays))
    except ValueError:
        shapes = " and ".join(f"{n} {a.shape}" for n, a in arrays)
        raise ValueError(f"the batch shapes of {shapes} do not broadcast") from None
    for name, a in arrays:
        check_finite(a, name)
    with np.errstate(over="ignore", invalid="ignore"):
        xdot = _rhs(x, u, params, disturbance, wind)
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


_rhs = rhs  # the name the package's core modules use


def clip_thrusts(u: np.ndarray, F_max) -> np.ndarray:
    """:func:`saturate` without checks, for (..., 2) float arrays: each rotor's thrust clipped to ``[0, F_max]``.

    Parameters
    ----------
    u : ndarray, shape (..., 2)
        Inputs ``[u1, u2]``, N.
    F_max : float, ndarray or None
        Rotor limit, N (per vehicle: shape broadcasting with ``u[..., 0]``); None: no limit.

    Returns
    -------
    ndarray, shape (..., 2)
        The inputs the rotors give, N (``u`` itself where both rotors can give it).
    """
    if F_max is None:
        return u
    F1 = 0.5 * (u[..., 0] + u[..., 1])
    F2 = 0.5 * (u[..., 0] - u[..., 1])
    G1, G2 = np.clip(F1, 0.0, F_max), np.clip(F2, 0.0, F_max)
    # An input both rotors can give is returned as it is: recombining
    # G1 + G2, G1 - G2 would round it in the last bit.
    inside = (G1 == F1) & (G2 == F2)
    return np.where(inside[..., None], u, np.stack([G1 + G2, G1 - G2], axis=-1))


_saturate = clip_thrusts  # the name the package's core modules use


def saturate(u, params: Params = _DEFAULT) -> np.ndarray:
    """The input the rotors can actually give: each thrust clipped to [0, F_max].

    The limits act on each rotor, not on u: the commanded thrusts
    ``F1 = (u1 + u2) / 2`` and ``F2 = (u1 - u2) / 2`` are each clipped to
    ``[0, params.F_max]`` and recombined.  With ``params.F_max = None`` (unlimited,
    the default) u is returned unchanged, negative thrusts included; so is, bit
    for bit, a u whose two thrusts are both within the limits already.

    Parameters
    ----------
    u : array_like, shape (..., 2)
        Commanded ``[u1, u2]``, N.
    params : Params, optional
        Supplies ``F_max``, N (per-vehicle limits, shape (N,), broadcast
        against u's batch dimensions).

    Returns
    -------
    ndarray, shape (..., 2)
        Applied ``[u1, u2]``, N.

    Examples
    --------
    A command of F1 = 6 N, F2 = -1 N on rotors limited to 5 N:

    >>> saturate([5.0, 7.0], Params(F_max=5.0))
    array([5., 5.])
    """
    check_params(params, per_vehicle=True)
    u = as_input(u)
    return _saturate(u, params.F_max)
