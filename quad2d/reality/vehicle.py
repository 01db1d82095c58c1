"""A vehicle with what the nominal model leaves out: the description every environment can fly.

:class:`Vehicle` gathers, beside a rigid body's :class:`quad2d.Params` (mass,
inertia, arm, rotor limit, linear drag, rotor lag), the effects a real planar
quadcopter adds to the model of chapters 1-9:

* unequal rotors: rotor i gives ``thrust_gain[i]`` times the thrust it is
  asked for (a few per cent apart on a real vehicle);
* a centre of mass ``com_offset`` metres off the rotors' midpoint, toward
  rotor 1 along the body's y axis: rotor 1's arm is ``l - e`` and rotor 2's
  ``l + e``, so the torque is ``l u2 - e u1`` (N m, ``u1 = F1 + F2``,
  ``u2 = F1 - F2``, positive about the body x axis as in the book);
* drag growing with airspeed: beside the linear ``params.drag``, a force
  ``-drag_quadratic |v| v`` on the centre of mass (N; ``drag_quadratic`` in
  N s^2/m^2, v the velocity, no wind);
* a battery that sags: every rotor's thrust is scaled by
  ``1 - battery_sag * t`` over a flight (``t`` in s from the start of the
  episode, ``battery_sag`` in 1/s);
* a transport ``delay`` (s) between a command and the rotors, and the rotors'
  first-order lag ``params.lag`` (s), as in :func:`quad2d.simulate`;
* a ``residual``: extra accelerations as a function of state and input, the
  form a model *learned* from flight logs takes (None: none);
* ``sensors``: the noise model of what the vehicle measures
  (:class:`quad2d.Sensors`; None: the state is seen exactly).

With every effect at its default the vehicle is the nominal model of
``params``.  The environments fly one with ``reality=`` (see
:mod:`quad2d.envs`), so a policy or a controller flies it unchanged;
:func:`quad2d.reality.fly` is the reference implementation of the physics
(the order of the effects within a step, and the RK4 stages at which the
quadratic drag and the residual are evaluated, are written out there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Callable, Optional

import numpy as np

from ..params import Params
from ..sensors import Sensors

__all__ = ["Vehicle", "Residual"]

#: A residual model: ``residual(X, u) -> A``, with the states ``X`` of shape (6, N)
#: (``y, z, phi, y_dot, z_dot, phi_dot`` in rows), the inputs ``u`` of shape (2, N)
#: (``u1, u2`` in N: the real ones, from the thrusts after delay, lag, gains and sag)
#: and the extra accelerations ``A`` of shape (3, N)
#: (``y_ddot`` and ``z_ddot`` in m/s^2, ``phi_ddot`` in rad/s^2), added to the field.
Residual = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: Largest magnitude of each effect a Vehicle accepts (beyond it the description is not a quadcopter).
LIMITS = {"thrust_gain": (0.5, 1.5), "com_offset": 0.5, "drag_quadratic": 10.0, "battery_sag": 0.1, "delay": 0.5}


@dataclass(frozen=True)
class Vehicle:
    """One planar quadcopter with the effects the nominal model leaves out.

    Parameters
    ----------
    params : Params
        The rigid body: ``m`` (kg), ``I`` (kg m^2), ``l`` (m), ``g`` (m/s^2),
        ``F_max`` (N per rotor at full battery and gain 1; must be a number),
        linear ``drag`` (N s/m) and rotor ``lag`` (s).
    thrust_gain : tuple of 2 floats, optional
        Factor on each rotor's thrust, in [0.5, 1.5] (1, 1: equal rotors).
    com_offset : float, optional
        Offset ``e`` of the centre of mass toward rotor 1 along the body y axis,
        m, with ``|e| < min(0.5, l)``; the torque is ``l u2 - e u1``.
    drag_quadratic : float, optional
        Quadratic drag coefficient, N s^2/m^2, in [0, 10]: force ``-c |v| v``.
    battery_sag : float, optional
        Thrust lost per second of flight, 1/s, in [0, 0.1]: thrust factor ``1 - battery_sag * t``.
    delay : float, optional
        Transport delay from command to rotors, s, in [0, 0.5].
    residual : callable or None, optional
        Extra accelerations, ``residual(X, u) -> A`` (see :data:`Residual`).
    sensors : Sensors or None, optional
        What the vehicle measures (None: the exact state).

    Raises
    ------
    ValueError
        If ``params`` is not one vehicle's Params with a rotor limit, or an
        effect is not a finite number within its range.

    See Also
    --------
    quad2d.reality.fly : the reference physics of a Vehicle.
    quad2d.reality.real_vehicle : the book's "real" vehicle.

    Examples
    --------
    >>> from quad2d import Params
    >>> v = Vehicle(Params.realistic(), thrust_gain=(1.02, 0.98), com_offset=0.003)
    >>> v.is_nominal
    False
    >>> Vehicle(Params.realistic()).is_nominal
    True
    """

    params: Params
    thrust_gain: tuple = (1.0, 1.0)
    com_offset: float = 0.0
    drag_quadratic: float = 0.0
    battery_sag: float = 0.0
    delay: float = 0.0
    residual: Optional[Residual] = field(default=None, compare=False)
    sensors: Optional[Sensors] = field(default=None, compare=False)

    def __post_init__(self):
        p = self.params
        if not isinstance(p, Params) or p.n_vehicles is not None:
            raise ValueError(f"Vehicle.params must be one vehicle's quad2d.Params, got {type(p).__name__}")
        if p.F_max is None:
            raise ValueError("Vehicle.params.F_max must be a number (N): a real rotor has a limit")
        gain = self.thrust_gain
        low, high = LIMITS["thrust_gain"]
        if not (isinstance(gain, (tuple, list, np.ndarray)) and len(gain) == 2
                and all(_finite(g) and low <= float(g) <= high for g in gain)):
            raise ValueError(f"Vehicle.thrust_gain must be two numbers in [{low}, {high}], got {gain!r}")
        object.__setattr__(self, "thrust_gain", (float(gain[0]), float(gain[1])))
        bound = min(LIMITS["com_offset"], float(p.l))
        _check(self, "com_offset", -bound, bound, "m", open_ends=True)
        _check(self, "drag_quadratic", 0.0, LIMITS["drag_quadratic"], "N s^2/m^2")
        _check(self, "battery_sag", 0.0, LIMITS["battery_sag"], "1/s")
        _check(self, "delay", 0.0, LIMITS["delay"], "s")
        if self.residual is not None and not callable(self.residual):
            raise ValueError(f"Vehicle.residual must be None or a callable residual(X, u) -> A, got {self.residual!r}")
        if self.sensors is not None and not isinstance(self.sensors, Sensors):
            raise ValueError(f"Vehicle.sensors must be None or a quad2d.Sensors, got {type(self.sensors).__name__}")

    @property
    def is_nominal(self) -> bool:
        """Whether every effect is off: the vehicle is the model of ``params`` (with its lag, if any)."""
        return (self.thrust_gain == (1.0, 1.0) and self.com_offset == 0.0 and self.drag_quadratic == 0.0
                and self.battery_sag == 0.0 and self.delay == 0.0 and self.residual is None and self.sensors is None)

    def effects(self) -> dict:
        """The effects (every field but ``params``) as a dict of name to value."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "params"}


def _finite(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) \
        and math.isfinite(float(value))


def _check(vehicle: Vehicle, name: str, low: float, high: float, unit: str, open_ends: bool = False) -> None:
    value = getattr(vehicle, name)
    inside = _finite(value) and ((low < float(value) < high) if open_ends else (low <= float(value) <= high))
    if not inside:
        ends = f"({low}, {high})" if open_ends else f"[{low}, {high}]"
        raise ValueError(f"Vehicle.{name} must be a finite number in {ends} {unit}, got {value!r}")
    object.__setattr__(vehicle, name, float(value))
