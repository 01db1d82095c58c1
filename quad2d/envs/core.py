"""The batched physics under every environment: N vehicles, one action per control step.

:class:`QuadBatch` holds the states of N vehicles and advances them all at
once by one control period: the action is turned into rotor inputs (one of
the :data:`ACTION_MODES`) and the state is integrated over ``substeps`` RK4
steps of ``dt`` each with the model's own equations
(:func:`quad2d.dynamics._field`) and one-step rule
(:data:`quad2d.integrators.METHODS`), the rotor limits applied by
:func:`quad2d.dynamics._saturate`.  There is no second copy of the equations
and no Python loop over the vehicles: a single vehicle is the case N = 1.

Action modes (each component in [-1, 1]):

* ``"rotors"``: ``a = [a1, a2]`` asks each rotor for a fraction of its limit,
  ``F1 = (a1 + 1) F_max / 2``, ``F2 = (a2 + 1) F_max / 2`` (N); held over the
  control period.
* ``"rate"``: collective thrust and body rate, what racing policies command,
  ``u1 = (a1 + 1) F_max`` (N, from 0 to ``2 F_max``) and
  ``phi_dot_des = a2 RATE_MAX`` (rad/s).  An inner rate loop, run at every
  physics step, turns the rate error into a thrust difference with the rate
  gain of chapter 7's attitude loop (:class:`quad2d.control.CascadedPD`'s
  ``kd_phi``, N s/rad): ``u2 = kd_phi (phi_dot_des - phi_dot)``; then
  :func:`quad2d.control.allocate` keeps the torque first within the rotor limits.

External force and torque: :attr:`QuadBatch.d`, ``None`` (none) or an (N, 3)
array of ``[d_y, d_z, d_phi]`` per vehicle (N, N, N m), is added in the field
(:func:`quad2d.dynamics._field`) over the whole next control period; the
environments set it from their gusts (:mod:`quad2d.envs.base`) before each step.
"""

from __future__ import annotations

import numpy as np

from ..control._base import _allocate
from ..control.cascaded import CascadedPD
from ..dynamics import _field, _saturate
from ..integrators import METHODS
from ..params import Params

__all__ = ["QuadBatch", "ACTION_MODES", "RATE_MAX", "check_action"]

#: The action modes and what each component of an action means.
ACTION_MODES = {
    "rotors": ("F1 / F_max mapped from [-1, 1] to [0, 1]", "F2 / F_max mapped from [-1, 1] to [0, 1]"),
    "rate": ("u1 / (2 F_max) mapped from [-1, 1] to [0, 1]", "phi_dot_des / RATE_MAX"),
}

#: Largest body rate the ``"rate"`` mode can ask for, rad/s.
RATE_MAX = 8.0


def check_action(action, shape: tuple) -> np.ndarray:
    """Return an action as a float64 array of the given shape, or raise ValueError.

    Parameters
    ----------
    action : array_like
        The action(s): floating-point numbers in [-1, 1].
    shape : tuple of int
        Expected shape, ``(2,)`` for one environment or ``(N, 2)`` for N.

    Returns
    -------
    ndarray of float64
        The action (a copy).

    Raises
    ------
    ValueError
        If the action is not an array of floating-point numbers of that shape, holds NaN or infinity, or leaves [-1, 1].
    """
    arr = np.asarray(action)
    if arr.dtype.kind != "f":
        raise ValueError(
            f"action must be an array of floating-point numbers (float32 or float64) of shape {shape}, "
            f"got dtype {arr.dtype}"
        )
    if arr.shape != shape:
        raise ValueError(f"action must have shape {shape}, got shape {arr.shape}")
    arr = arr.astype(np.float64)
    if not (np.abs(arr) <= 1.0).all():  # one pass: NaN fails the comparison too
        if not np.all(np.isfinite(arr)):
            raise ValueError("action holds NaN or infinity; each component must be a number in [-1, 1]")
        worst = float(arr.flat[int(np.argmax(np.abs(arr)))])
        raise ValueError(f"action components must lie in [-1, 1], got {worst!r}")
    return arr


class QuadBatch:
    """N planar quadcopters advanced together, one control period per call.

    Parameters
    ----------
    n : int
        Number of vehicles N.
    params : Params
        The nominal vehicle (one vehicle's parameters); per-vehicle values are
        set with :meth:`set_params`.
    action_mode : {"rotors", "rate"}
        Meaning of the actions (see the module docstring).
    dt : float
        Physics step, s (one RK4 step).
    substeps : int
        Physics steps per control period; the control period is ``substeps * dt``.

    Attributes
    ----------
    x : tuple of 6 ndarrays, shape (N,)
        ``y, z, phi, y_dot, z_dot, phi_dot`` (m, m, rad, m/s, m/s, rad/s).
    params : Params
        Per-vehicle parameters in use (or the nominal ones for every vehicle).
    d : ndarray, shape (N, 3), or None
        External force and torque ``[d_y, d_z, d_phi]`` on each vehicle (N, N,
        N m), held over the next :meth:`advance`; None: none.
    """

    def __init__(self, n: int, params: Params, action_mode: str = "rotors", dt: float = 0.01, substeps: int = 2):
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {sorted(ACTION_MODES)}, got {action_mode!r}")
        if not isinstance(params, Params) or params.n_vehicles is not None:
            raise ValueError("params must be one vehicle's quad2d.Params")
        if params.F_max is None:
            raise ValueError("the environments need rotor limits: params.F_max must be a number (N)")
        self.n = int(n)
        self.nominal = params
        self.action_mode = action_mode
        self.dt = float(dt)
        self.substeps = int(substeps)
        self._step = METHODS["rk4"]
        # Chapter 7's attitude loop: its rate gain is the inner rate loop here.
        self.kd_phi = CascadedPD(params).kd_phi
        self.params = params
        self._columns: np.ndarray | None = None
        self.x = tuple(np.zeros(self.n) for _ in range(6))
        self._u = (np.zeros(self.n), np.zeros(self.n))
        self.d: np.ndarray | None = None

    @property
    def control_period(self) -> float:
        """Time between actions, s (``substeps * dt``)."""
        return self.substeps * self.dt

    @property
    def u(self) -> np.ndarray:
        """The input ``[u1, u2]`` (N) applied in the last physics step, shape (N, 2)."""
        return np.stack(self._u, axis=-1)

    @u.setter
    def u(self, value) -> None:
        value = np.asarray(value, dtype=float)
        self._u = (value[:, 0].copy(), value[:, 1].copy())

    @property
    def hover_action(self) -> np.ndarray:
        """The action that holds the nominal vehicle still and level, shape (2,).

        Rotors: each gives half the weight, ``a_i = m g / F_max - 1``; rate:
        collective thrust equal to the weight (the same number) and no body rate.
        """
        p = self.nominal
        assert p.F_max is not None  # checked in __init__
        a = p.m * p.g / p.F_max - 1.0  # rotors: F_i = m g / 2; rate: u1 = (a + 1) F_max = m g
        return np.array([a, a]) if self.action_mode == "rotors" else np.array([a, 0.0])

    @property
    def state(self) -> np.ndarray:
        """The states as an (N, 6) array (a copy)."""
        return np.stack(self.x, axis=-1)

    def set_state(self, index, x) -> None:
        """Set the state of the vehicles ``index`` (int array) to ``x`` (len(index), 6)."""
        x = np.asarray(x, dtype=float)
        comps = [c.copy() for c in self.x]
        for k in range(6):
            comps[k][index] = x[:, k]
        self.x = tuple(comps)

    def set_params(self, index, values: np.ndarray) -> None:
        """Give the vehicles ``index`` their own ``m, I, F_max, drag`` (rows of ``values``).

        Parameters
        ----------
        index : ndarray of int
            Vehicles to change.
        values : ndarray, shape (len(index), 4)
            Mass (kg), inertia (kg m^2), rotor limit (N) and drag (N s/m).
        """
        if self._columns is None:
            p = self.nominal
            self._columns = np.tile([p.m, p.I, p.F_max, p.drag], (self.n, 1))
        self._columns[index] = values
        c = self._columns
        if self.n == 1:
            self.params = Params(m=c[0, 0], g=self.nominal.g, l=self.nominal.l, I=c[0, 1], F_max=c[0, 2], drag=c[0, 3])
        else:
            self.params = Params.per_vehicle(self.nominal, m=c[:, 0], I=c[:, 1], F_max=c[:, 2], drag=c[:, 3])

    def _rotor_input(self, a: np.ndarray) -> tuple:
        F_max = self.params.F_max
        assert F_max is not None  # checked in __init__; set_params keeps the limits numbers
        F1 = (a[:, 0] + 1.0) * (0.5 * F_max)
        F2 = (a[:, 1] + 1.0) * (0.5 * F_max)
        return F1 + F2, F1 - F2

    def advance(self, action: np.ndarray) -> None:
        """Apply one (checked) action per vehicle for one control period.

        Parameters
        ----------
        action : ndarray, shape (N, 2)
            Actions in [-1, 1] (see :data:`ACTION_MODES`).
        """
        p = self.params
        assert p.F_max is not None  # checked in __init__; set_params keeps the limits numbers
        step, dt, x = self._step, self.dt, self.x
        d = None if self.d is None else (self.d[:, 0], self.d[:, 1], self.d[:, 2])
        if self.action_mode == "rotors":
            u1, u2 = self._rotor_input(action)
            f = _field((u1, u2), p, d)  # within the limits by construction: no clipping needed
            for _ in range(self.substeps):
                x = step(f, x, dt)
            self._u = (u1, u2)
        else:
            u1 = (action[:, 0] + 1.0) * p.F_max
            rate_des = action[:, 1] * RATE_MAX
            for _ in range(self.substeps):
                u2 = self.kd_phi * (rate_des - x[5])
                u = _saturate(_allocate(np.stack([u1, u2], axis=-1), p.F_max), p.F_max)
                x = step(_field((u[:, 0], u[:, 1]), p, d), x, dt)
            self._u = (u[:, 0], u[:, 1])
        self.x = x
