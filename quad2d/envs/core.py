"""The batched physics under every environment: N vehicles, one action per control step.

:class:`QuadBatch` holds the states of N vehicles and advances them all at
once by one control period: the action is turned into rotor inputs (one of
the :data:`ACTION_MODES`) and the state is integrated over ``substeps`` RK4
steps of ``dt`` each with the model's own equations
(:func:`quad2d.dynamics.vector_field`) and one-step rule
(:data:`quad2d.integrators.METHODS`), the rotor limits applied by
:func:`quad2d.dynamics.clip_thrusts`.  There is no second copy of the equations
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
(:func:`quad2d.dynamics.vector_field`) over the whole next control period; the
environments set it from their gusts (:mod:`quad2d.envs.base`) before each step.

Speed: :meth:`QuadBatch.advance` evaluates the same floating-point operations,
in the same order, as :func:`quad2d.integrators.rk4_step` on
:func:`quad2d.dynamics.vector_field` (the two are compared bit for bit in the
tests), but on a (6, N) state array with in-place operations into buffers
kept from step to step, the field's coefficients (``l / I``, ``drag / m``)
cached until the parameters change, and ``sin(phi), cos(phi)`` of the present
state computed once (:meth:`QuadBatch.sin_cos`) for the observation, the
termination and the next step's first field evaluation.  One vehicle
(N = 1) is integrated on Python floats, with ``math.sin``/``math.cos`` when
they agree with NumPy's bit for bit on this machine (checked at import).
"""

from __future__ import annotations

import numpy as np

import math
from typing import Any, Callable

from ..control.cascaded import CascadedPD
from ..integrators import METHODS
from ..params import Params

__all__ = ["QuadBatch", "ACTION_MODES", "RATE_MAX", "DT_MAX", "SUBSTEPS_MAX", "FLOAT_TRIG_EXACT", "check_action", "check_dt",
           "check_whole"]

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
    if shape == (2,):  # one env: two floats are checked faster in Python (NaN fails the comparison too)
        a0, a1 = arr.tolist()
        if -1.0 <= a0 <= 1.0 and -1.0 <= a1 <= 1.0:
            return np.array([a0, a1])
    arr = arr.astype(np.float64)
    if not (np.abs(arr) <= 1.0).all():  # one pass: NaN fails the comparison too
        if not np.all(np.isfinite(arr)):
            raise ValueError("action holds NaN or infinity; each component must be a number in [-1, 1]")
        worst = float(arr.flat[int(np.argmax(np.abs(arr)))])
        raise ValueError(f"action components must lie in [-1, 1], got {worst!r}")
    return arr


def _agree_with_numpy() -> bool:
    """Whether ``math.sin``/``cos``/``exp`` give NumPy's float64 results bit for bit (on a probe set)."""
    probe = np.concatenate([np.linspace(-7.0, 7.0, 1001), np.random.default_rng(0).normal(0.0, 2.0, 1000),
                            [0.0, -0.0, 1e-300, -1e-8, 3.0e5]])
    s, c, e = np.sin(probe), np.cos(probe), np.exp(-np.abs(probe))
    return all(math.sin(v) == a and math.cos(v) == b and math.exp(-abs(v)) == x
               for v, a, b, x in zip(probe.tolist(), s.tolist(), c.tolist(), e.tolist()))


#: Whether the one-vehicle path may use ``math.sin``/``cos``/``exp`` (else it calls NumPy's on floats).
FLOAT_TRIG_EXACT = _agree_with_numpy()


def _np_sin(v: float) -> float:
    return float(np.sin(np.array([v]))[0])


def _np_cos(v: float) -> float:
    return float(np.cos(np.array([v]))[0])


def _np_exp(v: float) -> float:
    return float(np.exp(np.array([v]))[0])


# NumPy's own sin, cos and exp on floats where libm's would differ in the last bit.
_fsin: Callable[[float], float] = math.sin if FLOAT_TRIG_EXACT else _np_sin
_fcos: Callable[[float], float] = math.cos if FLOAT_TRIG_EXACT else _np_cos
_fexp: Callable[[float], float] = math.exp if FLOAT_TRIG_EXACT else _np_exp


def _fclip(x: float, low: float, high: float) -> float:
    """NumPy's ``clip`` on floats, with its choice between equal zeros: ``min(max(x, low), high)``."""
    t = x if x > low else low
    return t if t < high else high


def check_dt(dt) -> float:
    """Return a physics step as a float, or raise ValueError.

    Parameters
    ----------
    dt : float
        Physics step, s: a finite number in (0, 1].

    Returns
    -------
    float
    """
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(float(dt)) and 0.0 < float(dt) <= DT_MAX):
        raise ValueError(f"dt must be a finite number of seconds in (0, {DT_MAX}], got {dt!r}")
    return float(dt)


def check_whole(value, name: str, least: int = 1, most: int | None = None) -> int:
    """Return a whole number in ``[least, most]``, or raise ValueError.

    Parameters
    ----------
    value : int
    name : str
        What it is, for the message.
    least, most : int
        Bounds (``most=None``: none).

    Returns
    -------
    int
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least \
            or (most is not None and value > most):
        bounds = f">= {least}" if most is None else f"in [{least}, {most}]"
        raise ValueError(f"{name} must be a whole number {bounds}, got {value!r}")
    return int(value)


#: Largest physics step the environments accept, s.
DT_MAX = 1.0
#: Largest number of physics steps per control period.
SUBSTEPS_MAX = 1000


class QuadBatch:
    """N planar quadcopters advanced together, one control period per call.

    Parameters
    ----------
    n : int
        Number of vehicles N (>= 1).
    params : Params
        The nominal vehicle (one vehicle's parameters); per-vehicle values are
        set with :meth:`set_params`.
    action_mode : {"rotors", "rate"}
        Meaning of the actions (see the module docstring).
    dt : float
        Physics step, s (one RK4 step), in (0, :data:`DT_MAX`].
    substeps : int
        Physics steps per control period, in [1, :data:`SUBSTEPS_MAX`]; the
        control period is ``substeps * dt``.

    Attributes
    ----------
    x : tuple of 6 ndarrays, shape (N,)
        ``y, z, phi, y_dot, z_dot, phi_dot`` (m, m, rad, m/s, m/s, rad/s), the
        rows of a (6, N) array; :meth:`advance` and :meth:`set_state` make a
        new one (an old ``x`` is never written into).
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
        self.n = check_whole(n, "the number of vehicles")
        self.nominal = params
        self.action_mode = action_mode
        self.dt = check_dt(dt)
        self.substeps = check_whole(substeps, "substeps", 1, SUBSTEPS_MAX)
        self._step = METHODS["rk4"]
        # Chapter 7's attitude loop: its rate gain is the inner rate loop here.
        self.kd_phi = CascadedPD(params).kd_phi
        self._params: Params | None = params
        self._columns: np.ndarray | None = None
        self._coefficients()
        self._set_X(np.zeros((6, self.n)))
        self._u = (np.zeros(self.n), np.zeros(self.n))
        self.d: np.ndarray | None = None
        # Work buffers of advance: the four RK4 slopes, a stage state, a sum, two (N,) scratch rows.
        self._K = np.empty((4, 6, self.n))
        self._S = np.empty((6, self.n))
        self._T = np.empty((6, self.n))
        self._r1, self._r2 = np.empty(self.n), np.empty(self.n)

    # -- state -------------------------------------------------------------------------------

    def _set_X(self, X: np.ndarray) -> None:
        self._X = X
        self._x = tuple(X)
        self._trig: tuple | None = None
        self._x1: tuple | None = None

    @property
    def x(self) -> tuple:
        """``y, z, phi, y_dot, z_dot, phi_dot``, each shape (N,) (the rows of one (6, N) array)."""
        return self._x

    @x.setter
    def x(self, value) -> None:
        X = np.array(np.stack([np.asarray(c, dtype=float) for c in value]), dtype=float)
        if X.shape != (6, self.n):
            raise ValueError(f"x must be 6 components of shape ({self.n},)")
        self._set_X(X)

    @property
    def x1(self) -> tuple:
        """Vehicle 0's ``y, z, phi, y_dot, z_dot, phi_dot`` as 6 Python floats (the one-vehicle path's state)."""
        if self._x1 is None:
            self._x1 = tuple(self._X[:, 0].tolist())
        return self._x1

    def sin_cos(self) -> tuple:
        """``sin(phi), cos(phi)`` of the present states, each shape (N,), read-only (computed once per state)."""
        if self._trig is None:
            s, c = np.sin(self._X[2]), np.cos(self._X[2])
            s.flags.writeable = c.flags.writeable = False
            self._trig = (s, c)
        return self._trig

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
        return self._X.T.copy()

    def set_state(self, index, x) -> None:
        """Set the state of the vehicles ``index`` (int array) to ``x`` (len(index), 6)."""
        x = np.asarray(x, dtype=float)
        X = self._X.copy()
        X[:, index] = x.T
        trig = self._trig
        self._set_X(X)
        if trig is not None:  # only the new states' angles need sin and cos (elementwise: the same numbers)
            s, c = trig[0].copy(), trig[1].copy()
            s[index], c[index] = np.sin(X[2, index]), np.cos(X[2, index])
            s.flags.writeable = c.flags.writeable = False
            self._trig = (s, c)

    # -- parameters --------------------------------------------------------------------------

    @property
    def params(self) -> Params:
        """Per-vehicle parameters in use (or the nominal ones for every vehicle)."""
        if self._params is None:
            c, p = self._columns, self.nominal
            assert c is not None
            if self.n == 1:
                self._params = Params(m=c[0, 0], g=p.g, l=p.l, I=c[0, 1], F_max=c[0, 2], drag=c[0, 3])
            else:
                self._params = Params.per_vehicle(p, m=c[:, 0], I=c[:, 1], F_max=c[:, 2], drag=c[:, 3])
        return self._params

    @property
    def vehicle_params(self) -> np.ndarray:
        """Each vehicle's ``m, I, F_max, drag`` (kg, kg m^2, N, N s/m), shape (N, 4) (a copy)."""
        if self._columns is None:
            p = self.nominal
            return np.tile([p.m, p.I, p.F_max, p.drag], (self.n, 1))
        return self._columns.copy()

    def set_params(self, index, values: np.ndarray) -> None:
        """Give the vehicles ``index`` their own ``m, I, F_max, drag`` (rows of ``values``).

        Parameters
        ----------
        index : ndarray of int
            Vehicles to change.
        values : ndarray, shape (len(index), 4)
            Mass (kg), inertia (kg m^2), rotor limit (N) and drag (N s/m).

        Raises
        ------
        ValueError
            If a value is not finite, or m, I or F_max is not positive, or drag is negative.
        """
        values = np.asarray(values, dtype=float)
        if not (np.all(np.isfinite(values)) and np.all(values[..., :3] > 0.0) and np.all(values[..., 3] >= 0.0)):
            raise ValueError("set_params: m, I, F_max must be finite positive numbers and drag a finite number >= 0")
        if self._columns is None:
            p = self.nominal
            self._columns = np.tile([p.m, p.I, p.F_max, p.drag], (self.n, 1))
        self._columns[index] = values
        self._params = None
        self._coefficients()

    def _coefficients(self) -> None:
        """Cache what the field needs of the parameters (the same numbers :func:`quad2d.dynamics.vector_field` forms)."""
        p, c = self.nominal, self._columns
        m: Any
        I: Any
        F_max: Any
        drag: Any
        if c is None:
            m, I, F_max, drag = p.m, p.I, p.F_max, p.drag
        else:
            m, I, F_max, drag = c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), c[:, 3].copy()
        k = drag / m  # 1/s
        self._m, self._I, self._F_max, self._g = m, I, F_max, p.g
        self._l_over_I = p.l / I
        self._k = k
        self._has_drag = bool(k) if isinstance(k, float) else bool(np.any(k))
        self._half_F_max = 0.5 * F_max
        self._two_F_max = 2.0 * F_max
        self._neg_F_max = -F_max
        if self.n == 1:  # the floats of the one-vehicle path
            f = (lambda v: float(v)) if c is None else (lambda v: float(v[0]))
            self._floats = tuple(f(v) for v in (m, I, F_max, k, p.l / I, 0.5 * F_max, 2.0 * F_max, -F_max))

    # -- inputs ------------------------------------------------------------------------------

    def _rotor_input(self, a: np.ndarray) -> tuple:
        F1 = (a[:, 0] + 1.0) * self._half_F_max
        F2 = (a[:, 1] + 1.0) * self._half_F_max
        return F1 + F2, F1 - F2

    def _rate_input(self, u1: np.ndarray, rate_des: np.ndarray, phi_dot: np.ndarray) -> tuple:
        """The rate loop, then :func:`quad2d.control.allocate` and :func:`quad2d.saturate` on (N,) rows."""
        F_max = self._F_max
        u2 = np.clip(self.kd_phi * (rate_des - phi_dot), self._neg_F_max, F_max)
        reach = np.abs(u2)
        u1 = np.clip(u1, reach, self._two_F_max - reach)
        F1, F2 = 0.5 * (u1 + u2), 0.5 * (u1 - u2)
        G1, G2 = np.clip(F1, 0.0, F_max), np.clip(F2, 0.0, F_max)
        # An input both rotors can give is kept as it is (recombining would round it).
        inside = (G1 == F1) & (G2 == F2)
        if inside.all():
            return u1, u2
        return np.where(inside, u1, G1 + G2), np.where(inside, u2, G1 - G2)

    # -- the step ----------------------------------------------------------------------------

    def _slope(self, S: np.ndarray, K: np.ndarray, field: tuple, trig=None) -> None:
        """``K = f(S)``, the model's field (:func:`quad2d.dynamics.vector_field`) on a (6, N) state, in place."""
        neg_a, a, phi_ddot, dy, dz = field
        if trig is None:
            sin_phi, cos_phi = np.sin(S[2], out=self._r1), np.cos(S[2], out=self._r2)
        else:
            sin_phi, cos_phi = trig
        K[0:3] = S[3:6]
        np.multiply(neg_a, sin_phi, out=K[3])
        np.multiply(a, cos_phi, out=K[4])
        np.subtract(K[4], self._g, out=K[4])
        if self._has_drag:  # linear drag on the velocity (no wind here)
            r = self._r1
            np.multiply(self._k, S[3], out=r)
            np.subtract(K[3], r, out=K[3])
            np.multiply(self._k, S[4], out=r)
            np.subtract(K[4], r, out=K[4])
        if dy is not None:
            np.add(K[3], dy, out=K[3])
            np.add(K[4], dz, out=K[4])
        K[5] = phi_ddot

    def _field(self, u1, u2) -> tuple:
        a = u1 / self._m  # thrust acceleration along the body z axis, m/s^2
        phi_ddot = self._l_over_I * u2  # rad/s^2
        dy = dz = None
        if self.d is not None:
            dy, dz = self.d[:, 0] / self._m, self.d[:, 1] / self._m
            phi_ddot = phi_ddot + self.d[:, 2] / self._I
        return -a, a, phi_ddot, dy, dz

    def _rk4(self, X: np.ndarray, field: tuple, trig=None) -> np.ndarray:
        """One RK4 step (:func:`quad2d.integrators.rk4_step`'s operations) from X (6, N); a new array."""
        dt = self.dt
        h, s = 0.5 * dt, dt / 6.0
        A, B, C, E = self._K
        S, T = self._S, self._T
        self._slope(X, A, field, trig)
        np.multiply(A, h, out=T)
        np.add(X, T, out=S)
        self._slope(S, B, field)
        np.multiply(B, h, out=T)
        np.add(X, T, out=S)
        self._slope(S, C, field)
        np.multiply(C, dt, out=T)
        np.add(X, T, out=S)
        self._slope(S, E, field)
        np.add(B, C, out=T)
        np.multiply(T, 2.0, out=T)
        np.add(A, T, out=T)
        np.add(T, E, out=T)
        np.multiply(T, s, out=T)
        return X + T

    def advance(self, action: np.ndarray) -> None:
        """Apply one (checked) action per vehicle for one control period.

        Parameters
        ----------
        action : ndarray, shape (N, 2)
            Actions in [-1, 1] (see :data:`ACTION_MODES`).
        """
        if self.n == 1:
            return self._advance_one(action)
        X, trig = self._X, self._trig
        if self.action_mode == "rotors":
            u1, u2 = self._rotor_input(action)
            field = self._field(u1, u2)  # within the limits by construction: no clipping needed
            for _ in range(self.substeps):
                X, trig = self._rk4(X, field, trig), None
        else:
            u1_cmd = (action[:, 0] + 1.0) * self._F_max
            rate_des = action[:, 1] * RATE_MAX
            for _ in range(self.substeps):
                u1, u2 = self._rate_input(u1_cmd, rate_des, X[5])
                X, trig = self._rk4(X, self._field(u1, u2), trig), None
        self._u = (u1, u2)
        self._set_X(X)

    def _advance_one(self, action: np.ndarray) -> None:
        """:meth:`advance` for N = 1 on Python floats: the same operations, without array overhead."""
        m, I, F_max, k, l_over_I, half_F_max, two_F_max, neg_F_max = self._floats
        g, has_drag, dt = self._g, self._has_drag, self.dt
        h, s = 0.5 * dt, dt / 6.0
        a0, a1 = float(action[0, 0]), float(action[0, 1])
        dy = dz = None
        if self.d is not None:
            dy, dz, dp = float(self.d[0, 0]) / m, float(self.d[0, 1]) / m, float(self.d[0, 2]) / I
        y, z, p, vy, vz, vp = self.x1
        rate = self.action_mode == "rate"
        if rate:
            u1_cmd, rate_des = (a0 + 1.0) * F_max, a1 * RATE_MAX
        else:
            F1, F2 = (a0 + 1.0) * half_F_max, (a1 + 1.0) * half_F_max
            u1, u2 = F1 + F2, F1 - F2

        def f(q, w_y, w_z, neg_acc, acc):  # the field's accelerations (quad2d.dynamics.vector_field) on floats
            yd = neg_acc * _fsin(q)
            zd = acc * _fcos(q) - g
            if has_drag:
                yd = yd - k * w_y
                zd = zd - k * w_z
            if dy is not None:
                yd = yd + dy
                zd = zd + dz
            return yd, zd

        for _ in range(self.substeps):
            if rate:
                u2 = _fclip(self.kd_phi * (rate_des - vp), neg_F_max, F_max)
                reach = abs(u2)
                u1 = _fclip(u1_cmd, reach, two_F_max - reach)
                F1, F2 = 0.5 * (u1 + u2), 0.5 * (u1 - u2)
                G1, G2 = _fclip(F1, 0.0, F_max), _fclip(F2, 0.0, F_max)
                if not (G1 == F1 and G2 == F2):
                    u1, u2 = G1 + G2, G1 - G2
            acc = u1 / m
            neg_acc = -acc
            pdd = l_over_I * u2
            if dy is not None:
                pdd = pdd + dp
            # The slopes a, b, c, e of rk4_step: [0:3] the stage's velocities, [3:5] its accelerations.
            ay, az = f(p, vy, vz, neg_acc, acc)
            b0, b1, b2 = vy + h * ay, vz + h * az, vp + h * pdd
            b3, b4 = f(p + h * vp, b0, b1, neg_acc, acc)
            c0, c1, c2 = vy + h * b3, vz + h * b4, vp + h * pdd
            c3, c4 = f(p + h * b2, c0, c1, neg_acc, acc)
            e0, e1, e2 = vy + dt * c3, vz + dt * c4, vp + dt * pdd
            e3, e4 = f(p + dt * c2, e0, e1, neg_acc, acc)
            y, z, p, vy, vz, vp = (y + s * (vy + 2.0 * (b0 + c0) + e0), z + s * (vz + 2.0 * (b1 + c1) + e1),
                                   p + s * (vp + 2.0 * (b2 + c2) + e2), vy + s * (ay + 2.0 * (b3 + c3) + e3),
                                   vz + s * (az + 2.0 * (b4 + c4) + e4), vp + s * (pdd + 2.0 * (pdd + pdd) + pdd))
        self._u = (np.array([u1]), np.array([u2]))
        self._set_X(np.array([[y], [z], [p], [vy], [vz], [vp]]))
        self._x1 = (y, z, p, vy, vz, vp)
