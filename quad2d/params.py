"""Physical parameters of the planar quadcopter.

Every parameter of the model is defined here, once, with its unit.  The
defaults are those of the source post the book starts from.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields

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

    Raises
    ------
    ValueError
        If a value is not a finite, positive real number.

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

    #: Unit of each field, used in messages and in the notation table.
    UNITS = {"m": "kg", "g": "m/s^2", "l": "m", "I": "kg m^2"}

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
            if ok:
                value = float(value)
                ok = math.isfinite(value) and value > 0.0
            if not ok:
                raise ValueError(
                    f"Params.{f.name} must be a finite positive number "
                    f"({self.UNITS[f.name]}), got {getattr(self, f.name)!r}"
                )
            object.__setattr__(self, f.name, value)

    @property
    def weight(self) -> float:
        """Weight m g of the vehicle, in N."""
        return self.m * self.g
