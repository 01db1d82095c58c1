"""Controllers for the planar quadcopter (imported on use; LQR also needs SciPy).

Every controller is a policy ``u = policy(t, x)`` that :func:`quad2d.simulate`
accepts: it takes a time (s) and a state of shape (6,) or a batch of shape
(N, 6) and returns ``[u1, u2]`` (N) of shape (2,) or (N, 2), computed without a
loop over the batch.  Its command is always one the rotors can give: when
``params.F_max`` is set it is made feasible by :func:`allocate` (the thrust
difference, which steers the attitude, comes first) and then passed through
:func:`quad2d.saturate`, so both rotor thrusts lie in ``[0, F_max]``.

Modules, one job each:

* :mod:`~quad2d.control.linearization` - :func:`linearize` (closed-form
  Jacobians) and :func:`controllability_matrix`;
* :mod:`~quad2d.control.cascaded` - :class:`CascadedPD`, a PD position loop
  around a PD attitude loop;
* :mod:`~quad2d.control.lqr` - :class:`LQR` on the hover linearisation and
  :func:`riccati_residual`;
* :mod:`~quad2d.control.lqi` - :class:`LQI`, LQR with integral action on
  the position error (and anti-windup under rotor limits);
* :mod:`~quad2d.control.flatness` - the flatness map
  :func:`flat_state_and_input`, :func:`figure_eight` and
  :class:`FlatnessTracker`;
* :mod:`~quad2d.control.metrics` - :func:`settling_time`,
  :func:`position_error`, :func:`rms`.

Examples
--------
>>> import numpy as np
>>> from quad2d import Params, simulate
>>> from quad2d.control import LQR, settling_time
>>> p = Params(F_max=Params().weight)  # each rotor at most m g: thrust-to-weight 2
>>> lqr = LQR(p, target=(0.0, 2.0))
>>> traj = simulate([-1.0, 1.5, 0.5, 0, 0, 0], lqr, np.linspace(0, 4, 2001), p, method="rk4")
>>> bool(settling_time(traj, (0.0, 2.0)) < 4.0)
True
"""

from ._base import Controller, allocate, hover_input, wrap_angle
from .cascaded import CascadedPD
from .flatness import FigureEight, FlatnessTracker, figure_eight, flat_state_and_input
from .linearization import controllability_matrix, linearize
from .lqi import LQI
from .lqr import LQR, default_weights, riccati_residual
from .metrics import position_error, rms, settling_time
from .mpc import MPC
from .nmpc import SampledReference, TrackingMPC
from .sampled import SampledController

__all__ = [
    "Controller",
    "allocate",
    "hover_input",
    "wrap_angle",
    "linearize",
    "controllability_matrix",
    "CascadedPD",
    "LQR",
    "default_weights",
    "riccati_residual",
    "LQI",
    "SampledController",
    "MPC",
    "TrackingMPC",
    "SampledReference",
    "FigureEight",
    "figure_eight",
    "flat_state_and_input",
    "FlatnessTracker",
    "position_error",
    "settling_time",
    "rms",
]
