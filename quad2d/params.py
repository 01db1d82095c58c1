"""Physical parameters of the planar quadcopter.

Every parameter of the model is defined here, once, with its unit.  The
defaults are those of the source post the book starts from.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Optional

__all__ = ["Params"]


@dataclass(frozen=True)
class Params:
    """Physical parameters of the planar quadcopter.

    Parameters
    ----------
    m : float
        Mass of the vehicle, in kg.
    g : float
        Gravitational acceleration, in m/s^2 (gravity points along -z).
    l : float
        Arm length, in m: distance from the centre of mass C to each rotor.
    I : float
        Moment of inertia about the x axis through C, in kg m^2.
    F_max : float or None
        Largest thrust each rotor can give, in N. ``None`` (the default, the
        source post's idealisation) means unlimited thrust of either sign; a
        number limits each rotor to ``0 <= F1, F2 <= F_max``
        (see :func:`quad2d.saturate`).
    drag : float
        Linear drag coefficient, in N s/m: the air pushes on C with
        ``-drag * (v - w)``, where v is the velocity of C and w the wind.
        Default 0 (no drag).

    Raises
    ------
    ValueError
        If m, g, l, I or F_max is not a finite positive number, or drag is not
        a finite number >= 0.

    Examples
    --------
    >>> p = Params()
    >>> round(p.weight, 3)  # N
    7.848
    >>> Params(m=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: Params.m must be a finite positive number (kg), got -1.0
    """

    m: float = 0.8  # kg
    g: float = 9.81  # m/s^2
    l: float = 0.5  # m
    I: float = 1e-3  # kg m^2
    F_max: Optional[float] = None  # N per rotor; None = unlimited
    drag: float = 0.0  # N s/m

    #: Unit of each field, used in messages and in the notation table.
    UNITS = {"m": "kg", "g": "m/s^2", "l": "m", "I": "kg m^2", "F_max": "N", "drag": "N s/m"}

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "F_max" and value is None:
                continue
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
            if ok:
                value = float(value)
                ok = math.isfinite(value) and (value >= 0.0 if f.name == "drag" else value > 0.0)
            if not ok:
                what = {
                    "drag": "a finite number >= 0",
                    "F_max": "None (unlimited) or a finite positive number",
                }.get(f.name, "a finite positive number")
                raise ValueError(
                    f"Params.{f.name} must be {what} "
                    f"({self.UNITS[f.name]}), got {getattr(self, f.name)!r}"
                )
            object.__setattr__(self, f.name, value)

    @property
    def weight(self) -> float:
        """Weight m g of the vehicle, in N."""
        return self.m * self.g
