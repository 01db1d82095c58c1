"""The book's "real" vehicle: the nominal model with every effect drawn from documented ranges.

The environments fly :meth:`quad2d.Params.realistic` (a 0.486 kg planar
quadrotor, thrust-to-weight 3).  A real airframe built to that design is not
that model: :func:`real_vehicle` draws one from the ranges of :data:`RANGES`
(uniform in each, independently), with a fixed default seed :data:`DEFAULT_SEED`,
so the chapter can show the ranges and keep the draw hidden until it compares.
:func:`nominal_vehicle` is the model the book has used so far, as a
:class:`~quad2d.reality.Vehicle` with everything off.

The ranges, and why:

* ``m``, ``I``, ``F_max``: within 3 %, 8 % and 5 % of nominal (a battery of
  another make, wiring, props of another batch);
* linear ``drag``: 0.02-0.08 N s/m, and ``drag_quadratic``: 0.005-0.02
  N s^2/m^2 (a small racer: ``0.5 rho C_d A`` with ``A`` of about 0.01-0.03
  m^2 and ``C_d`` about 1; at 5 m/s the quadratic part is 0.1-0.5 N);
* ``thrust_gain``: each rotor 1 +- 3 %;
* ``com_offset``: up to 1 cm either way (a battery strapped off centre);
* ``lag``: 20-50 ms (small brushless rotors' spin-up);
* ``delay``: 10-30 ms (estimation, radio and ESC latency);
* ``battery_sag``: 0.5-2 % of thrust per second at a constant command (a
  flight of a few tens of seconds; the book's flights are 10-20 s);
* sensors: :class:`quad2d.Sensors` with motion-capture-like noise (5 mm,
  0.01 rad, 0.02 rad/s) and a gyro bias of 0.01-0.05 rad/s of either sign.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from ..params import Params
from ..sensors import Sensors
from .vehicle import Vehicle

__all__ = ["real_vehicle", "nominal_vehicle", "RANGES", "DEFAULT_SEED"]

#: Seed of the book's real vehicle (the draw the chapter reveals at the end).
DEFAULT_SEED = 20231

#: Range of each drawn quantity: relative ranges ("rel") are factors on the
#: nominal value, absolute ones are in the field's unit (see the module docstring).
RANGES = {
    "m": ("rel", 0.97, 1.03),
    "I": ("rel", 0.92, 1.08),
    "F_max": ("rel", 0.95, 1.05),
    "drag": ("abs", 0.02, 0.08),              # N s/m
    "drag_quadratic": ("abs", 0.005, 0.02),   # N s^2/m^2
    "thrust_gain": ("abs", 0.97, 1.03),       # each rotor, dimensionless
    "com_offset": ("abs", -0.01, 0.01),       # m
    "lag": ("abs", 0.02, 0.05),               # s
    "delay": ("abs", 0.01, 0.03),             # s
    "battery_sag": ("abs", 0.005, 0.02),      # 1/s
    "gyro_bias_magnitude": ("abs", 0.01, 0.05),  # rad/s, sign drawn +-1
}

#: The noise of the real vehicle's sensors (m, rad, rad/s) and its gyro bias walk (rad/s per sqrt(s)).
SENSOR_NOISE = {"sigma_position": 0.005, "sigma_angle": 0.01, "sigma_rate": 0.02, "bias_walk": 1e-4}


def nominal_vehicle(params: Optional[Params] = None) -> Vehicle:
    """The model the book has flown so far, as a Vehicle with every effect off.

    Parameters
    ----------
    params : Params, optional
        The rigid body (default :meth:`quad2d.Params.realistic`, the
        environments' vehicle).

    Returns
    -------
    Vehicle
        ``Vehicle(params)``: equal rotors, no offset, no quadratic drag, no sag,
        no delay, no residual, exact state.

    Examples
    --------
    >>> nominal_vehicle().is_nominal
    True
    """
    return Vehicle(Params.realistic() if params is None else params)


def real_vehicle(seed: Optional[int] = None) -> Vehicle:
    """The book's "real" vehicle: the nominal one with every effect drawn from :data:`RANGES`.

    Parameters
    ----------
    seed : int, optional
        Seed of the draw (``numpy.random.default_rng``); :data:`DEFAULT_SEED` by
        default, the book's vehicle.  Other seeds give other airframes of the
        same design.

    Returns
    -------
    Vehicle
        ``m``, ``I``, ``F_max`` off nominal, linear and quadratic drag, unequal
        rotors, an offset centre of mass, rotor lag, a delay, battery sag and
        :class:`quad2d.Sensors` with a gyro bias; no residual.

    Raises
    ------
    ValueError
        If ``seed`` is not None or an integer >= 0.

    Examples
    --------
    >>> v = real_vehicle()
    >>> 0.02 <= v.params.lag <= 0.05 and 0.01 <= v.delay <= 0.03
    True
    >>> real_vehicle() == real_vehicle()  # the same draw every time
    True
    """
    if seed is None:
        seed = DEFAULT_SEED
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    nominal = Params.realistic()

    def draw(name: str, size=None):
        _, low, high = RANGES[name]
        return rng.uniform(low, high, size)

    params = dataclasses.replace(
        nominal,
        m=float(nominal.m * draw("m")),
        I=float(nominal.I * draw("I")),
        F_max=float(nominal.F_max * draw("F_max")),
        drag=float(draw("drag")),
        lag=float(draw("lag")),
    )
    gains = draw("thrust_gain", 2)
    drag_quadratic = float(draw("drag_quadratic"))
    com_offset = float(draw("com_offset"))
    delay = float(draw("delay"))
    sag = float(draw("battery_sag"))
    bias = float(draw("gyro_bias_magnitude")) * (1.0 if rng.random() < 0.5 else -1.0)
    sensors = Sensors(gyro_bias=bias, **SENSOR_NOISE)
    return Vehicle(params, thrust_gain=(float(gains[0]), float(gains[1])), com_offset=com_offset,
                   drag_quadratic=drag_quadratic, battery_sag=sag, delay=delay, sensors=sensors)
