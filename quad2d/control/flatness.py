"""Trajectory tracking through differential flatness.

The planar quadcopter is *differentially flat* with the position of C,
``(y, z)``, as flat output: the whole state and the input follow from the path
and its first four derivatives, with no equation left to integrate.  Newton's
law for C, ``m a = u1 b - m g e_z - c v`` (body z axis ``b = [-sin(phi),
cos(phi)]``, drag coefficient ``c``, still air), says the thrust per unit mass
must be

    f = a + g e_z + (c / m) v,      so   u1 = m |f|,   phi = atan2(-f_y, f_z).

Differentiating the angle of ``f`` once and twice (``f' = jerk + (c/m) a``,
``f'' = snap + (c/m) jerk``):

    phi_dot  = (f_y f_z' - f_z f_y') / |f|^2
    phi_ddot = (f_y f_z'' - f_z f_y'') / |f|^2 - 2 phi_dot (f . f') / |f|^2

and the torque gives ``u2 = (I / l) phi_ddot``.  With ``c = 0`` these are
``u1 = m sqrt(y_ddot^2 + (z_ddot + g)^2)`` and ``phi = atan2(-y_ddot, z_ddot + g)``.

:class:`FlatnessTracker` uses these as feed-forward and adds feedback: a PD
correction of the acceleration from the position and velocity errors, which
sets the commanded thrust direction, and a PD attitude loop around the
reference angle, rate and angular acceleration.

A reference is any callable ``t -> (position, velocity, acceleration, jerk,
snap)`` of the flat output, each of shape (2,) (``[y, z]`` and its time
derivatives, m, m/s, ..., m/s^4); :func:`figure_eight` makes one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import as_float_array, check_finite, check_params
from ..params import Params
from .._checks import check_bool, finite_result
from .._checks import positive_number as positive
from ._base import Controller, check_target, wrap_angle
from .cascaded import MIN_LIFT

__all__ = ["FigureEight", "figure_eight", "flat_state_and_input", "FlatnessTracker", "flat_terms", "angle_terms"]

_DERIVATIVES = ("position", "velocity", "acceleration", "jerk", "snap")


@dataclass(frozen=True)
class FigureEight:
    """A figure-eight path (a lemniscate of Gerono) with exact derivatives.

    ``y(t) = y_c + A sin(w t)``, ``z(t) = z_c + (A / 2) sin(2 w t)`` with
    ``w = 2 pi / period``: the vehicle sweeps ``A`` to each side of the centre
    and ``A / 2`` up and down, crossing the centre twice per period.  Make one
    with :func:`figure_eight`.

    Attributes
    ----------
    amplitude : float
        Horizontal half-width ``A``, m.
    period : float
        Time for the whole eight, s.
    center : tuple of float
        Centre ``(y_c, z_c)``, m.
    """

    amplitude: float
    period: float
    center: tuple

    @property
    def omega(self) -> float:
        """Angular frequency ``2 pi / period`` of the horizontal motion, rad/s."""
        return 2.0 * math.pi / self.period

    def __call__(self, t):
        """Position and its first four time derivatives at time(s) ``t``.

        Parameters
        ----------
        t : float or array_like, shape (n,)
            Time(s), s.

        Returns
        -------
        position, velocity, acceleration, jerk, snap : ndarray, shape (2,) or (n, 2)
            ``[y, z]`` (m) and its derivatives (m/s, m/s^2, m/s^3, m/s^4).
        """
        t = as_float_array(t, "t")
        if t.ndim > 1:
            raise ValueError(f"t must be a time (s) or a 1-D array of times, got shape {t.shape}")
        check_finite(t, "t")
        A, w = self.amplitude, self.omega
        out = []
        for k in range(5):
            shift = 0.5 * math.pi * k  # d/dt sin(w t) = w sin(w t + pi/2)
            y = A * w**k * np.sin(w * t + shift)
            z = 0.5 * A * (2.0 * w) ** k * np.sin(2.0 * w * t + shift)
            if k == 0:
                y, z = y + self.center[0], z + self.center[1]
            out.append(np.stack([y, z], axis=-1))
        return tuple(out)


def figure_eight(amplitude: float = 2.0, period: float = 8.0, center=(0.0, 2.0)) -> FigureEight:
    """A figure-eight reference for :class:`FlatnessTracker`.

    Parameters
    ----------
    amplitude : float, optional
        Horizontal half-width, m; the vertical half-height is half of it.
    period : float, optional
        Duration of one eight, s.
    center : (float, float), optional
        Centre ``(y, z)`` of the eight, m.

    Returns
    -------
    FigureEight
        A callable ``t -> (position, velocity, acceleration, jerk, snap)``.

    Raises
    ------
    ValueError
        If amplitude or period is not a finite positive number, or center is
        not a finite (y, z) pair.

    Examples
    --------
    >>> ref = figure_eight(amplitude=2.0, period=8.0, center=(0.0, 2.0))
    >>> position, velocity, acceleration, jerk, snap = ref(2.0)  # a quarter period
    >>> position.round(12)  # far right, back at mid-height
    array([2., 2.])
    >>> velocity.round(12)  # moving straight down
    array([ 0.        , -1.57079633])
    """
    amplitude = positive(amplitude, "amplitude", "m")
    period = positive(period, "period", "s")
    omega = finite_result(2.0 * math.pi / period, "period", period, "the frequency 2 pi / period")
    finite_result(8.0 * amplitude * omega**4 if omega < 1e77 else math.inf, "period", period,
                  "the snap (A / 2) (2 w)**4 of the path")
    c = check_target(center, "center")
    return FigureEight(amplitude, period, (float(c[0]), float(c[1])))


def flat_terms(vel, acc, jerk, snap, params):
    """The thrust per unit mass ``f = a + g e_z + (c / m) v`` a path needs, and its first two time derivatives.

    No input checks (a kernel of :func:`flat_state_and_input` and of the racing planner).

    Parameters
    ----------
    vel, acc, jerk, snap : ndarray, shape (..., 2)
        The path's velocity, acceleration, jerk and snap, m/s, m/s^2, m/s^3, m/s^4.
    params : Params
        ``m``, ``g`` and ``drag`` (still air).

    Returns
    -------
    f, f_dot, f_ddot : ndarray, shape (..., 2)
        m/s^2, m/s^3, m/s^4.
    """
    k = params.drag / params.m
    f = acc + k * vel
    f = np.stack([f[..., 0], f[..., 1] + params.g], axis=-1)
    return f, jerk + k * acc, snap + k * jerk


def angle_terms(f, f_dot, f_ddot):
    """The body angle that points the thrust along ``f``, and its first two time derivatives.

    No input checks; ``f`` must not vanish.

    Parameters
    ----------
    f, f_dot, f_ddot : ndarray, shape (..., 2)
        Thrust per unit mass and its derivatives (:func:`flat_terms`), m/s^2, m/s^3, m/s^4.

    Returns
    -------
    phi, phi_dot, phi_ddot : ndarray, shape (...)
        rad (``atan2(-f_y, f_z)``, in ``(-pi, pi]``), rad/s, rad/s^2.
    """
    fy, fz = f[..., 0], f[..., 1]
    n2 = fy * fy + fz * fz
    phi = np.arctan2(-fy, fz)
    phi_dot = (fy * f_dot[..., 1] - fz * f_dot[..., 0]) / n2
    phi_ddot = (fy * f_ddot[..., 1] - fz * f_ddot[..., 0]) / n2 - 2.0 * phi_dot * np.sum(
        f * f_dot, axis=-1
    ) / n2
    return phi, phi_dot, phi_ddot


def _check_derivatives(values, where: str) -> list:
    if not isinstance(values, (tuple, list)) or len(values) != 5:
        raise ValueError(
            f"{where} must give 5 arrays (position, velocity, acceleration, jerk, snap), "
            f"got {type(values).__name__}"
        )
    arrays = [as_float_array(v, name) for v, name in zip(values, _DERIVATIVES)]
    for a, name in zip(arrays, _DERIVATIVES):
        if a.ndim == 0 or a.shape[-1] != 2:
            raise ValueError(
                f"the {name} of {where} must have shape (..., 2) ([y, z]), got shape {a.shape}"
            )
        check_finite(a, name)
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        raise ValueError(f"the five arrays of {where} have shapes that do not broadcast") from None
    return [np.broadcast_to(a, shape) for a in arrays]


def flat_state_and_input(position, velocity, acceleration, jerk, snap, params: Params = Params()):
    """State and input that fly a path exactly: the flatness map.

    Parameters
    ----------
    position, velocity, acceleration, jerk, snap : array_like, shape (..., 2)
        The path ``[y, z]`` of C and its first four time derivatives, in m,
        m/s, m/s^2, m/s^3, m/s^4 (they broadcast together).
    params : Params, optional
        Physical parameters (``drag`` is included; the air is still).

    Returns
    -------
    x : ndarray, shape (..., 6)
        ``[y, z, phi, y_dot, z_dot, phi_dot]`` along the path, with
        ``phi = atan2(-f_y, f_z)`` in ``(-pi, pi]``.
    u : ndarray, shape (..., 2)
        ``[u1, u2]`` (N), with ``u1 >= 0``: the input for which the model's
        motion is exactly this path.

    Raises
    ------
    ValueError
        If an array is malformed, or the path needs zero thrust somewhere
        (``a = -g e_z``, free fall), where the angle is not determined.

    Examples
    --------
    Standing still needs the hover input, and accelerating to the right at
    ``g`` needs a 45 degree tilt (negative: clockwise) and ``sqrt(2) m g``:

    >>> from quad2d import Params
    >>> p = Params()
    >>> zero = [0.0, 0.0]
    >>> x, u = flat_state_and_input(zero, zero, [p.g, 0.0], zero, zero, p)
    >>> round(float(x[2]), 6), round(float(u[0] / p.weight), 6)
    (-0.785398, 1.414214)
    """
    check_params(params)
    pos, vel, acc, jerk, snap = _check_derivatives((position, velocity, acceleration, jerk, snap), "the flat outputs")
    return _flat_map(pos, vel, acc, jerk, snap, params)


def _flat_map(pos, vel, acc, jerk, snap, params):
    """:func:`flat_state_and_input` without the input checks."""
    f, f_dot, f_ddot = flat_terms(vel, acc, jerk, snap, params)
    norm = np.hypot(f[..., 0], f[..., 1])
    if np.any(norm <= 1e-9 * params.g):
        raise ValueError(
            "the path needs zero thrust (free fall, acceleration -g e_z) somewhere, "
            "where the body angle is not determined"
        )
    phi, phi_dot, phi_ddot = angle_terms(f, f_dot, f_ddot)
    x = np.concatenate([pos, phi[..., None], vel, phi_dot[..., None]], axis=-1)
    u = np.stack([params.m * norm, (params.I / params.l) * phi_ddot], axis=-1)
    return x, u


class FlatnessTracker(Controller):
    """Follow a path with flatness feed-forward plus PD feedback.

    At time ``t`` with reference ``(p_r, v_r, a_r, j_r, s_r) = reference(t)``:

    1. corrected acceleration ``a = a_r + kp (p_r - p) + kd (v_r - v)``;
    2. thrust per unit mass ``f = a + g e_z + (c / m) v`` (``f_z`` kept at
       least :data:`~quad2d.control.cascaded.MIN_LIFT` g), commanded angle
       ``phi_c = atan2(-f_y, f_z)`` and ``u1 = m f . b`` along the present body
       axis ``b``;
    3. attitude loop around the feed-forward angle rate and acceleration of
       the reference (:func:`flat_state_and_input`):
       ``u2 = (I / l) phi_ddot_r + kp_phi (phi_c - phi) + kd_phi (phi_dot_r - phi_dot)``.

    With ``feedback=False`` it applies the feed-forward input alone.

    Parameters
    ----------
    params : Params, optional
        Physical parameters; ``params.F_max`` limits the rotors.
    reference : callable
        ``t -> (position, velocity, acceleration, jerk, snap)``, each of
        shape (2,); e.g. :func:`figure_eight`.
    omega_pos, zeta_pos : float, optional
        Natural frequency (rad/s) and damping ratio of the position error.
    omega_att, zeta_att : float, optional
        Natural frequency (rad/s) and damping ratio of the attitude error;
        several times ``omega_pos``.
    feedback : bool, optional
        False: feed-forward only (no correction of any error).

    Attributes
    ----------
    kp, kd : float
        Position (1/s^2) and velocity (1/s) gains.
    kp_phi, kd_phi : float
        Attitude gains of ``u2``: N/rad and N s/rad.
    reference : callable

    Raises
    ------
    ValueError
        If ``reference`` is not callable or ``reference(0.0)`` does not give
        five finite arrays of shape (2,), or a gain setting is not a finite
        positive number.

    Examples
    --------
    Starting on the path, the tracker stays within a millimetre of it:

    >>> import numpy as np
    >>> from quad2d import Params, simulate
    >>> p = Params()
    >>> tracker = FlatnessTracker(p, figure_eight())
    >>> t = np.linspace(0.0, 2.0, 1001)
    >>> traj = simulate(tracker.reference_state(0.0), tracker, t, p, method="rk4")
    >>> error = np.hypot(*(traj.x[:, :2] - figure_eight()(t)[0]).T)
    >>> bool(error.max() < 1e-3)
    True
    """

    def __init__(
        self,
        params: Params = Params(),
        reference=None,
        omega_pos: float = 3.0,
        zeta_pos: float = 1.0,
        omega_att: float = 30.0,
        zeta_att: float = 1.0,
        feedback: bool = True,
    ):
        super().__init__(params)
        if not callable(reference):
            raise ValueError(
                "reference must be a callable t -> (position, velocity, acceleration, jerk, snap), "
                f"e.g. figure_eight(); got {type(reference).__name__}"
            )
        self.reference = reference
        self._reference_at(0.0)  # fail early on a malformed reference
        self.omega_pos = positive(omega_pos, "omega_pos", "rad/s")
        self.zeta_pos = positive(zeta_pos, "zeta_pos", "dimensionless")
        self.omega_att = positive(omega_att, "omega_att", "rad/s")
        self.zeta_att = positive(zeta_att, "zeta_att", "dimensionless")
        self.feedback = check_bool(feedback, "feedback")
        self.kp = self.omega_pos**2
        self.kd = 2.0 * self.zeta_pos * self.omega_pos
        inertia_per_arm = params.I / params.l  # kg m: u2 = (I / l) phi_ddot
        self.kp_phi = inertia_per_arm * self.omega_att**2
        self.kd_phi = inertia_per_arm * 2.0 * self.zeta_att * self.omega_att

    def _reference_at(self, t: float) -> list:
        values = _check_derivatives(self.reference(t), f"reference({t:g})")
        if values[0].shape != (2,):
            raise ValueError(
                "reference(t) must give arrays of shape (2,) for a single time t, "
                f"got shape {values[0].shape}"
            )
        return values

    def reference_state(self, t):
        """State ``[y, z, phi, y_dot, z_dot, phi_dot]`` of the reference at time ``t`` (s), (6,)."""
        return _flat_map(*self._reference_at(float(t)), self.params)[0]

    def feedforward(self, t):
        """Feed-forward input ``[u1, u2]`` (N) of the reference at time ``t`` (s), shape (2,)."""
        return _flat_map(*self._reference_at(float(t)), self.params)[1]

    def _command(self, t, x):
        p = self.params
        pos_r, vel_r, acc_r, jerk_r, snap_r = self._reference_at(t)
        x_r, u_ff = _flat_map(pos_r, vel_r, acc_r, jerk_r, snap_r, p)
        if not self.feedback:
            return np.broadcast_to(u_ff, x.shape[:-1] + (2,)).copy()
        pos, vel = x[..., 0:2], x[..., 3:5]
        phi, phi_dot = x[..., 2], x[..., 5]
        acc = acc_r + self.kp * (pos_r - pos) + self.kd * (vel_r - vel)
        f_y = acc[..., 0] + (p.drag / p.m) * vel[..., 0]
        f_z = np.maximum(acc[..., 1] + (p.drag / p.m) * vel[..., 1] + p.g, MIN_LIFT * p.g)
        phi_c = np.arctan2(-f_y, f_z)
        u1 = p.m * np.maximum(f_z * np.cos(phi) - f_y * np.sin(phi), 0.0)
        u2 = u_ff[1] + self.kp_phi * wrap_angle(phi_c - phi) + self.kd_phi * (x_r[5] - phi_dot)
        return np.stack([u1, u2], axis=-1)

    def __repr__(self) -> str:
        return (
            f"FlatnessTracker(reference={self.reference!r}, omega_pos={self.omega_pos:g}, "
            f"omega_att={self.omega_att:g}, feedback={self.feedback}, F_max={self.params.F_max})"
        )
