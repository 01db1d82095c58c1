"""Crossing the reality gap: a vehicle with what the nominal model leaves out.

:class:`Vehicle` describes a planar quadcopter with unequal rotors, an offset
centre of mass, quadratic drag, a sagging battery, a delay, rotor lag, a
residual model and noisy sensors; the environments fly one with ``reality=``.
"""

from .vehicle import Residual, Vehicle

__all__ = ["Vehicle", "Residual"]
