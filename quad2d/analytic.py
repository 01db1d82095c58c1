"""Closed-form solutions of the planar quadcopter for constant inputs.

With the inputs held constant the equations of motion can be integrated by
hand in two cases, and these exact solutions are the yardstick the numerical
integrators are measured against.

* Any constant ``u2``: the angle obeys ``phi_ddot = (l / I) u2`` on its own
  (it does not depend on ``y`` or ``z``), so ``phi`` is a quadratic in ``t``
  (:func:`angle_solution`).
* Constant ``u1`` and ``u2 = 0``: the angle turns at the constant rate
  ``w = phi_dot(0)``, ``phi = phi0 + w t``, and the accelerations
  ``y_ddot = -(u1 / m) sin(phi)`` and ``z_ddot = (u1 / m) cos(phi) - g`` are
  known functions of time that integrate twice in closed form
  (:func:`zero_torque_solution`).

Times are measured from the initial state: ``x0`` is the state at ``t = 0``.

The zero-torque solution is written with the two "kernel" integrals, for
``theta = w t``,

    int_0^1 exp(i theta s) ds         = exp(i theta / 2) sinc(theta / 2)
    int_0^1 (1 - s) exp(i theta s) ds = sinc(theta / 2)^2 / 2
                                        + i (theta - sin theta) / theta^2

with ``sinc(a) = sin(a) / a``.  Written this way nothing divides by ``w``, so
``w = 0`` (a constant tilt, where ``y`` and ``z`` are quadratics in ``t``) is
an ordinary case, and the one quantity that suffers from cancellation for small
``theta``, ``(theta - sin theta) / theta^2``, is summed from its Taylor series
when ``|theta| < 1``.
"""

from __future__ import annotations

import numpy as np

from ._checks import STATE_LABELS, as_float_array, as_vector, check_finite, check_params
from .params import Params

__all__ = ["angle_solution", "zero_torque_solution"]

_DEFAULT = Params()

# Taylor coefficients of (theta - sin theta) / theta^2 = sum_k c_k theta^(2k+1),
# c_k = (-1)^k / (2k + 3)!, k = 0..9.  For |theta| < 1 the first omitted term
# is about 2e-22 times the leading one, far below a rounding error.
_SERIES_TERMS = 10
_SERIES_COEFFS = []
_fact = 6.0  # 3!
for _k in range(_SERIES_TERMS):
    _SERIES_COEFFS.append((-1.0) ** _k / _fact)
    _fact *= (2 * _k + 4) * (2 * _k + 5)
del _k, _fact


def _sinc(a: np.ndarray) -> np.ndarray:
    """sin(a) / a, equal to 1 at a = 0 (NumPy's sinc is sin(pi a) / (pi a))."""
    return np.sinc(a / np.pi)


def _theta_minus_sin_over_theta2(theta: np.ndarray) -> np.ndarray:
    """(theta - sin theta) / theta^2, accurate to rounding for every theta."""
    theta = np.asarray(theta, dtype=float)
    out = np.empty_like(theta)
    small = np.abs(theta) < 1.0
    ts = theta[small]
    t2 = ts * ts
    acc = np.zeros_like(ts)
    for c in reversed(_SERIES_COEFFS):  # Horner in theta^2
        acc = acc * t2 + c
    out[small] = acc * ts
    tb = theta[~small]
    out[~small] = (tb - np.sin(tb)) / (tb * tb)
    return out


def _check_times(t) -> np.ndarray:
    t = as_float_array(t, "t")
    if t.ndim > 1:
        raise ValueError(
            f"t must be a time (s) or a 1-D array of times, got shape {t.shape}"
        )
    check_finite(t, "t")
    return t


def _check_state(x0) -> np.ndarray:
    return as_vector(x0, 6, "x0", STATE_LABELS)


def _check_scalar(value, name: str) -> float:
    arr = as_float_array(value, name)
    if arr.shape != ():
        raise ValueError(f"{name} must be a single number (N), got shape {arr.shape}")
    check_finite(arr, name)
    return float(arr)


def angle_solution(t, x0, u2, params: Params = _DEFAULT):
    """Exact body angle and rate for a constant thrust difference ``u2``.

    The angle obeys ``phi_ddot = (l / I) u2`` whatever ``y`` and ``z`` do, so

        phi(t)     = phi0 + phi_dot0 t + (l u2 / (2 I)) t^2
        phi_dot(t) = phi_dot0 + (l u2 / I) t

    Parameters
    ----------
    t : float or array_like, shape (n,)
        Times since the initial state, s.
    x0 : array_like, shape (6,)
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` at ``t = 0``; only
        ``phi`` (rad) and ``phi_dot`` (rad/s) are used.
    u2 : float
        Constant thrust difference ``F1 - F2``, N (positive turns the body
        counter-clockwise).
    params : Params, optional
        Physical parameters; the post's values by default.

    Returns
    -------
    phi : ndarray, shape of ``t``
        Body angle, rad, positive counter-clockwise.
    phi_dot : ndarray, shape of ``t``
        Angular rate, rad/s.

    Raises
    ------
    ValueError
        If ``t`` is not a number or a 1-D array, ``x0`` is not of shape (6,),
        ``u2`` is not a single number, a value is not finite, or ``params`` is
        not a :class:`~quad2d.Params`.

    See Also
    --------
    zero_torque_solution : the full state when ``u2 = 0``.

    Examples
    --------
    The post's second scenario, ``u2 = 5e-5 N`` from rest, gives an angular
    acceleration ``l u2 / I = 0.025 rad/s^2``:

    >>> import numpy as np
    >>> phi, phi_dot = angle_solution([0.0, 2.0, 10.0], np.zeros(6), 5e-5)
    >>> phi
    array([0.  , 0.05, 1.25])
    >>> phi_dot
    array([0.  , 0.05, 0.25])
    """
    check_params(params)
    t = _check_times(t)
    x0 = _check_state(x0)
    u2 = _check_scalar(u2, "u2")
    alpha = (params.l / params.I) * u2  # rad/s^2
    phi0, phi_dot0 = x0[2], x0[5]
    phi = phi0 + phi_dot0 * t + (0.5 * alpha) * t * t
    phi_dot = phi_dot0 + alpha * t
    return phi, phi_dot


def zero_torque_solution(t, x0, u1, params: Params = _DEFAULT) -> np.ndarray:
    """Exact state for a constant total thrust ``u1`` and no torque (``u2 = 0``).

    The body turns at its initial rate ``w = phi_dot0``, ``phi = phi0 + w t``,
    and with ``a = u1 / m`` the thrust acceleration,

        y_dot(t) = y_dot0 - a int_0^t sin(phi(s)) ds
        z_dot(t) = z_dot0 - g t + a int_0^t cos(phi(s)) ds

    integrated once more for ``y`` and ``z``.  For ``w = 0`` (a constant tilt)
    this is uniform acceleration: ``y = y0 + y_dot0 t - a sin(phi0) t^2 / 2``
    and ``z = z0 + z_dot0 t + (a cos(phi0) - g) t^2 / 2``.  The evaluation is
    accurate to rounding for every ``w``, including tiny nonzero ones (see the
    module notes).

    Parameters
    ----------
    t : float or array_like, shape (n,)
        Times since the initial state, s.
    x0 : array_like, shape (6,)
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` at ``t = 0``, in m, m,
        rad, m/s, m/s, rad/s.
    u1 : float
        Constant total thrust ``F1 + F2``, N.
    params : Params, optional
        Physical parameters; the post's values by default.

    Returns
    -------
    x : ndarray, shape (n, 6), or (6,) for a single time
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` at each time.

    Raises
    ------
    ValueError
        If ``t`` is not a number or a 1-D array, ``x0`` is not of shape (6,),
        ``u1`` is not a single number, a value is not finite, or ``params`` is
        not a :class:`~quad2d.Params`.

    See Also
    --------
    angle_solution : the angle for any constant ``u2``.

    Examples
    --------
    The post's first scenario, 0.01 N more thrust than the weight, level and
    at rest: a uniform climb at ``0.01 / m = 0.0125 m/s^2``.

    >>> import numpy as np
    >>> p = Params()
    >>> x = zero_torque_solution([0.0, 15.0], np.zeros(6), p.m * p.g + 0.01)
    >>> x.shape
    (2, 6)
    >>> x[-1].round(6)  # y, z, phi, y_dot, z_dot, phi_dot at t = 15 s
    array([0.     , 1.40625, 0.     , 0.     , 0.1875 , 0.     ])

    Hovering thrust while spinning at 2*pi rad/s: after one full turn the
    thrust has pushed equally in every direction, so the net horizontal
    velocity change is zero and the vertical one is just gravity's.

    >>> x = zero_torque_solution(1.0, [0, 0, 0, 0, 0, 2 * np.pi], p.m * p.g)
    >>> bool(abs(x[3]) < 1e-12), bool(abs(x[4] + p.g) < 1e-12)
    (True, True)
    """
    check_params(params)
    t = _check_times(t)
    x0 = _check_state(x0)
    u1 = _check_scalar(u1, "u1")
    y0, z0, phi0, y_dot0, z_dot0, w = x0
    a = u1 / params.m  # m/s^2
    g = params.g

    theta = w * t
    half = 0.5 * theta
    sinc_half = _sinc(half)
    # First integral: int_0^t exp(i phi(s)) ds = t sinc(theta/2) exp(i (phi0 + theta/2)).
    int_cos = t * sinc_half * np.cos(phi0 + half)
    int_sin = t * sinc_half * np.sin(phi0 + half)
    # Second integral: int_0^t int_0^s exp(i phi(r)) dr ds = t^2 exp(i phi0) (c + i s).
    c = 0.5 * sinc_half * sinc_half
    s = _theta_minus_sin_over_theta2(theta)
    cos0, sin0 = np.cos(phi0), np.sin(phi0)
    int2_cos = t * t * (cos0 * c - sin0 * s)
    int2_sin = t * t * (sin0 * c + cos0 * s)

    x = np.empty(t.shape + (6,))
    x[..., 0] = y0 + y_dot0 * t - a * int2_sin
    x[..., 1] = z0 + z_dot0 * t - (0.5 * g) * t * t + a * int2_cos
    x[..., 2] = phi0 + theta
    x[..., 3] = y_dot0 - a * int_sin
    x[..., 4] = z_dot0 - g * t + a * int_cos
    x[..., 5] = w
    return x
