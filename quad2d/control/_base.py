"""What every controller shares: input checks, angle wrapping and the rotor limits.

A controller is a callable ``u = policy(t, x)`` that :func:`quad2d.simulate`
accepts.  :class:`Controller` does the parts that do not depend on the control
law: it checks ``t`` and ``x``, calls the law's ``_command`` on a state of
shape (6,) or (N, 6), and passes the result through :func:`allocate` and
:func:`quad2d.saturate`, so that no rotor is ever asked for a thrust outside
``[0, params.F_max]``.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import as_float_array, as_input, as_states, check_finite, check_params, real_number
from ..params import Params

from ..dynamics import clip_thrusts

__all__ = ["Controller", "allocate", "wrap_angle", "hover_input"]


def hover_input(params: Params = Params()) -> np.ndarray:
    """The input that holds the vehicle still and level: ``[m g, 0]``.

    Parameters
    ----------
    params : Params, optional
        Physical parameters.

    Returns
    -------
    ndarray, shape (2,)
        ``[u1, u2] = [m g, 0]`` in N: total thrust equal to the weight, no
        thrust difference.

    Raises
    ------
    ValueError
        If ``params`` is not a :class:`quad2d.Params`.

    Examples
    --------
    >>> from quad2d import Params
    >>> hover_input(Params(m=1.0, g=10.0))
    array([10.,  0.])
    """
    check_params(params)
    return np.array([params.m * params.g, 0.0])


def wrap_angle(phi):
    """Angle(s) mapped to ``[-pi, pi)``, rad, the same attitude.

    Controllers act on the wrapped angle error, so a vehicle that has turned a
    full circle counts as level again instead of unwinding the turn.

    Parameters
    ----------
    phi : float or ndarray
        Angle(s), rad.

    Returns
    -------
    ndarray
        ``phi`` plus a whole number of turns, in ``[-pi, pi)``.

    Examples
    --------
    >>> float(wrap_angle(2 * np.pi + 0.25))
    0.25
    """
    return np.remainder(np.asarray(phi, dtype=float) + math.pi, 2.0 * math.pi) - math.pi


def allocate(u, params: Params = Params()) -> np.ndarray:
    """Make a command feasible for the rotors, keeping the torque first.

    With ``params.F_max = None`` the command is returned unchanged.  Otherwise
    each rotor can give ``0 <= F1, F2 <= F_max``, i.e. ``|u2| <= u1 <=
    2 F_max - |u2|``.  Clipping each rotor on its own (what
    :func:`quad2d.saturate` does) can eat the thrust difference ``u2`` that
    keeps the attitude under control.  This allocation gives the attitude
    priority instead: ``u2`` is first limited to ``|u2| <= F_max`` (the most
    any pair of thrusts in range can give), then ``u1`` is moved into
    ``[|u2|, 2 F_max - |u2|]``, so the total thrust gives way and the torque is
    kept.

    Parameters
    ----------
    u : array_like, shape (..., 2)
        Desired ``[u1, u2] = [F1 + F2, F1 - F2]``, N.
    params : Params, optional
        Supplies the per-rotor limit ``F_max``, N.

    Returns
    -------
    ndarray, shape (..., 2)
        A command whose thrusts lie in ``[0, F_max]`` (to rounding), N.

    Raises
    ------
    ValueError
        If ``u`` is not of shape (..., 2) or not finite, or ``params`` is not a
        :class:`quad2d.Params`.

    Examples
    --------
    Rotors limited to 5 N, asked for 9 N in total and a 3 N difference: the
    difference stays, the total drops to 7 N (F1 = 5 N, F2 = 2 N).

    >>> from quad2d import Params
    >>> allocate([9.0, 3.0], Params(F_max=5.0))
    array([7., 3.])
    """
    check_params(params)
    u = as_input(u)
    return _allocate(u, params.F_max)


def _allocate(u: np.ndarray, F_max) -> np.ndarray:
    """:func:`allocate` without checks."""
    if F_max is None:
        return u
    u2 = np.clip(u[..., 1], -F_max, F_max)
    reach = np.abs(u2)
    u1 = np.clip(u[..., 0], reach, 2.0 * F_max - reach)
    return np.stack([u1, u2], axis=-1)


def check_target(target, name: str = "target") -> np.ndarray:
    """Return a position ``(y, z)`` (m) as a float array of shape (2,)."""
    arr = as_float_array(target, name)
    if arr.shape != (2,):
        raise ValueError(
            f"{name} must be a position (y, z) in m, of shape (2,), got shape {arr.shape}"
        )
    check_finite(arr, name)
    return arr


def overflow_message(u, t, x) -> str:
    """What to say when a controller's command overflows at a finite state."""
    return (f"the controller's command overflowed to {np.asarray(u).tolist()} at t = {float(t):.6g} s: "
            f"the state x = {np.asarray(x).tolist()} is too large for it")


class Controller:
    """Base class of the controllers: a policy ``u = policy(t, x)``.

    Subclasses implement ``_command(t, x)`` for a float state array of shape
    (..., 6), vectorised over the leading dimensions, returning the desired
    ``[u1, u2]`` of shape (..., 2).  Calling the controller checks its
    arguments, then limits the command with :func:`allocate` (attitude first)
    and :func:`quad2d.saturate`.

    Parameters
    ----------
    params : Params
        Physical parameters the controller is designed for (and the rotor
        limit ``F_max`` it respects).
    """

    def __init__(self, params: Params):
        check_params(params)
        self.params = params

    def _command(self, t: float, x: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, t, x) -> np.ndarray:
        """The input for state ``x`` at time ``t``.

        Parameters
        ----------
        t : float
            Time, s.
        x : array_like, shape (6,) or (N, 6)
            State ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s,
            rad/s), or one per vehicle.

        Returns
        -------
        ndarray, shape (2,) or (N, 2)
            ``[u1, u2]`` in N, with both rotor thrusts in ``[0, F_max]`` when
            ``params.F_max`` is set.
        """
        return self._checked(self._limited, t, x)

    def command(self, t, x) -> np.ndarray:
        """What the law asks for, ``[u1, u2]``, before the rotor limits.

        Calling the controller gives this command made feasible
        (:func:`allocate`, then :func:`quad2d.saturate`); this method gives the
        law's own request, to see how far beyond the rotors' range it reaches.
        A controller with a state of its own (:class:`~quad2d.control.LQI`'s
        integral) advances it as a call does.

        Parameters
        ----------
        t : float
            Time, s.
        x : array_like, shape (6,) or (N, 6)
            State(s) ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s, m/s, rad/s).

        Returns
        -------
        ndarray, shape (2,) or (N, 2)
            ``[u1, u2]`` in N, not limited: its thrusts may lie outside ``[0, F_max]``.

        Raises
        ------
        ValueError
            If ``t`` or ``x`` is malformed, or the request overflows (as for a call).

        Examples
        --------
        >>> from quad2d import Params, thrusts_from_inputs
        >>> from quad2d.control import CascadedPD, LQR
        >>> CascadedPD(Params(F_max=1.0), target=(0.0, 5.0)).command(0.0, [0, 0, 0, 0, 0, 0])
        array([23.848,  0.   ])
        >>> lqr = LQR(Params(F_max=Params().weight), target=(0.0, 2.0))
        >>> x = [-1.0, 1.5, 0.5, 0.0, 0.0, 0.0]
        >>> F_asked = thrusts_from_inputs(lqr.command(0.0, x))
        >>> bool(max(F_asked) > lqr.params.F_max >= max(thrusts_from_inputs(lqr(0.0, x))))
        True
        """
        return self._checked(self._command, t, x)

    @staticmethod
    def _checked(law, t, x) -> np.ndarray:
        """``law(t, x)`` for a checked time and state, refusing a result that overflows."""
        t = real_number(t, "t", what="a single time in s, a finite number")
        x = as_states(x, "x")
        with np.errstate(over="ignore", invalid="ignore"):
            u = law(float(t), x)
        if not np.all(np.isfinite(u)):
            raise ValueError(overflow_message(u, t, x))
        return u

    def _limited(self, t: float, x: np.ndarray) -> np.ndarray:
        """The law's command limited to the rotors, for a checked float t and x."""
        F_max = self.params.F_max
        return clip_thrusts(_allocate(self._command(t, x), F_max), F_max)

    @property
    def _unchecked(self):
        """The controller without its argument checks, for :func:`quad2d.simulate`, or None.

        The package's own controllers are trusted to return an input of the
        right shape for the float states simulate passes them (simulate still
        checks that it is finite); a subclass defined outside the package is
        checked like any other callable.
        """
        if type(self).__module__.startswith("quad2d."):
            return self._limited
        return None
