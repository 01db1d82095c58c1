"""Crossing the reality gap: a vehicle with what the nominal model leaves out, and tools to close the gap.

* :class:`Vehicle` describes a planar quadcopter with unequal rotors, an offset
  centre of mass, quadratic drag, a sagging battery, a delay, rotor lag, a
  residual model and noisy sensors; the environments fly one with ``reality=``.
* :func:`fly` is the reference implementation of its physics, returning a
  :class:`FlightLog` (:mod:`quad2d.reality.flight`).
* :func:`real_vehicle` is the book's hidden "real" vehicle, :func:`nominal_vehicle`
  the model used so far (:mod:`quad2d.reality.hidden`).
* :func:`record_logs`, :func:`save_logs`, :func:`load_logs` and :class:`Excitation`
  make and store identification flights (:mod:`quad2d.reality.logs`).
* :func:`identify` fits the nominal model's parameters with uncertainties
  (:mod:`quad2d.reality.identify`).
* :func:`fit_residual` and :func:`validate_residual` learn and check what is
  left (:mod:`quad2d.reality.residual`).
"""

from .vehicle import Residual, Vehicle
from .flight import FlightLog, fly
from .hidden import nominal_vehicle, real_vehicle
from .logs import Excitation, load_logs, record_logs, save_logs
from .identify import Identification, identify
from .residual import ResidualModel, ResidualValidation, fit_residual, validate_residual

__all__ = ["Vehicle", "Residual", "FlightLog", "fly", "real_vehicle", "nominal_vehicle", "Excitation",
           "record_logs", "save_logs", "load_logs", "Identification", "identify", "ResidualModel",
           "ResidualValidation", "fit_residual", "validate_residual"]
