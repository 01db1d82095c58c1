"""A residual model: what the identified model still gets wrong, learned from flight logs.

After :func:`quad2d.reality.identify`, the identified vehicle explains most of
a flight but not all: unequal rotors, an offset centre of mass, quadratic drag,
a sagging battery are not in the nominal model.  :func:`fit_residual` fits the
acceleration error ``r = a - a_model`` left after the identified model with a
ridge regression that is linear in fixed features of the state and the input
(numpy only).  The features, in the order of :data:`FEATURES`, are

``1, y_dot, z_dot, |v| y_dot, |v| z_dot, u1, u2, u1 sin(phi), u1 cos(phi), phi_dot``

(m/s, N, rad/s; ``|v| = sqrt(y_dot^2 + z_dot^2)``): a constant (a bias), the
velocities (a drag coefficient off), the quadratic drag terms, the inputs (a
torque ``-e u1`` from an offset centre of mass or unequal rotors, which also
give a ``u2``-proportional error), the thrust along the body axis (a thrust
scale off, e.g. the average of a sagging battery), and the angular rate
(rotational damping).  Each feature is standardised on the training data; the
ridge penalty acts on the standardised coefficients, not on the constant.
The time since take-off is *not* a feature: a :data:`~quad2d.reality.Residual`
sees only the state and the input, so a battery's sag is learned as its
average over the training flights.

The fitted :class:`ResidualModel` is a callable ``model(X, u) -> A`` (shapes
(6, N), (2, N) -> (3, N)), deterministic, usable as ``Vehicle.residual``; its
``u`` is the vehicle's *real* input (after delay, lag and gains), as the
physics of :func:`quad2d.reality.fly` gives it.

:func:`validate_residual` measures it on held-out flights: R^2 of the
accelerations per axis, and the one-step and multi-step (open-loop over a
horizon, from the true state, fed with the logged commands) prediction errors
of the identified model with and without the residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..params import Params
from .flight import FlightLog
from .identify import flown_inputs
from .vehicle import Vehicle

__all__ = ["FEATURES", "features", "ResidualModel", "fit_residual", "residual_data", "validate_residual",
           "ResidualValidation", "predict_open_loop"]

#: Names of the features, in order (see the module docstring).
FEATURES = ("1", "y_dot", "z_dot", "|v| y_dot", "|v| z_dot", "u1", "u2", "u1 sin(phi)", "u1 cos(phi)", "phi_dot")

#: Most columns a residual model may be called on at once.
MAX_COLUMNS = 10_000_000


def _check_columns(X, u) -> tuple:
    X = np.asarray(X, dtype=float)
    u = np.asarray(u, dtype=float)
    if X.ndim != 2 or X.shape[0] != 6:
        raise ValueError(f"X must have shape (6, N) (states in columns), got {X.shape}")
    if u.shape != (2, X.shape[1]):
        raise ValueError(f"u must have shape (2, {X.shape[1]}) ([u1, u2] in N in columns), got {u.shape}")
    if X.shape[1] > MAX_COLUMNS:
        raise ValueError(f"at most {MAX_COLUMNS} columns at once, got {X.shape[1]}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(u))):
        raise ValueError("X and u must be finite")
    return X, u


def features(X, u) -> np.ndarray:
    """The residual model's features of states and inputs (:data:`FEATURES`).

    Parameters
    ----------
    X : array_like, shape (6, N)
        States ``[y, z, phi, y_dot, z_dot, phi_dot]`` in columns.
    u : array_like, shape (2, N)
        Real inputs ``[u1, u2]``, N, in columns.

    Returns
    -------
    ndarray, shape (10, N)
        One row per feature.

    Raises
    ------
    ValueError
        On other shapes or a non-finite entry.

    Examples
    --------
    >>> import numpy as np
    >>> features(np.zeros((6, 3)), np.ones((2, 3))).shape
    (10, 3)
    """
    X, u = _check_columns(X, u)
    phi, vy, vz, wp = X[2], X[3], X[4], X[5]
    speed = np.hypot(vy, vz)
    return np.stack([np.ones_like(vy), vy, vz, speed * vy, speed * vz, u[0], u[1],
                     u[0] * np.sin(phi), u[0] * np.cos(phi), wp])


@dataclass(frozen=True, eq=False)
class ResidualModel:
    """A fitted linear-in-features residual ``A = b + W ((phi(X, u) - mean) / scale)``.

    Parameters
    ----------
    mean : ndarray, shape (10,)
        Feature means on the training data (0 for the constant).
    scale : ndarray, shape (10,)
        Feature standard deviations on the training data (1 for the constant).
    coef : ndarray, shape (3, 10)
        Coefficients on the standardised features, per axis (m/s^2, m/s^2,
        rad/s^2 per unit).
    ridge : float
        The ridge penalty it was fitted with (on the standardised coefficients).

    Examples
    --------
    >>> import numpy as np
    >>> model = ResidualModel(np.zeros(10), np.ones(10), np.zeros((3, 10)), 0.0)
    >>> model(np.zeros((6, 4)), np.zeros((2, 4))).shape
    (3, 4)
    """

    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    ridge: float

    def __post_init__(self):
        n = len(FEATURES)
        for name, shape in (("mean", (n,)), ("scale", (n,)), ("coef", (3, n))):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise ValueError(f"ResidualModel.{name} must be finite of shape {shape}, got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.scale <= 0):
            raise ValueError("ResidualModel.scale must be positive")

    def __call__(self, X, u) -> np.ndarray:
        """The residual accelerations at states ``X`` and real inputs ``u``.

        Parameters
        ----------
        X : array_like, shape (6, N)
            States in columns.
        u : array_like, shape (2, N)
            Real inputs ``[u1, u2]``, N, in columns.

        Returns
        -------
        ndarray, shape (3, N)
            ``[y_ddot, z_ddot, phi_ddot]`` to add to the field (m/s^2, m/s^2, rad/s^2).
        """
        Phi = (features(X, u) - self.mean[:, None]) / self.scale[:, None]
        return self.coef @ Phi


def _field(params: Params, X: np.ndarray, u: np.ndarray, residual) -> np.ndarray:
    """The nominal field (with linear drag) of a batch, states and inputs in columns, plus a residual."""
    m, g, I, l, drag = float(params.m), float(params.g), float(params.I), float(params.l), float(params.drag)
    phi, vy, vz = X[2], X[3], X[4]
    acc = np.stack([-(u[0] / m) * np.sin(phi) - (drag / m) * vy,
                    (u[0] / m) * np.cos(phi) - g - (drag / m) * vz,
                    (l / I) * u[1]])
    if residual is not None:
        acc = acc + residual(X, u)
    return np.concatenate([X[3:6], acc])


def _real_inputs(log: FlightLog, vehicle: Vehicle, nominal: Params) -> np.ndarray:
    """The identified vehicle's real input over each step of a log, (K, 2), N."""
    steps = int(math.ceil(vehicle.delay / log.dt - 1e-9))
    flown = flown_inputs(log.u, log.dt, float(vehicle.params.lag), steps)
    if vehicle.params.F_max is None or nominal.F_max is None:
        raise ValueError("the vehicle and the nominal model need a rotor limit F_max")
    ratio = float(vehicle.params.F_max) / float(nominal.F_max)
    gains = np.array(vehicle.thrust_gain)
    F = ratio * np.stack([0.5 * (flown[:, 0] + flown[:, 1]), 0.5 * (flown[:, 0] - flown[:, 1])], 1) * gains
    return np.stack([F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]], 1)


def residual_data(logs: Sequence[FlightLog], identified: Vehicle, nominal: Optional[Params] = None,
                  accel_noise=None, seed: int = 0) -> tuple:
    """The residual's training data: states, real inputs and acceleration errors over every step.

    Per step ``k`` of each log the target is ``(v_{k+1} - v_k) / dt`` (the true
    states' average acceleration, plus optional white noise) minus the
    identified model's acceleration at the step's midpoint state with its real
    input (the logged commands through its lag, delay and thrust scale).

    Parameters
    ----------
    logs : sequence of FlightLog
        Flights with commands in nominal newtons (:func:`quad2d.reality.record_logs`).
    identified : Vehicle
        The identified vehicle (``Identification.vehicle``); its own residual, if
        any, is ignored.
    nominal : Params, optional
        The nominal model whose ``F_max`` the commands are in (default
        :meth:`quad2d.Params.realistic`).
    accel_noise : (float, float), optional
        Standard deviations of noise added to the linear (m/s^2) and angular
        (rad/s^2) accelerations (None: none).
    seed : int, optional
        Seed of that noise.

    Returns
    -------
    X : ndarray, shape (6, n)
        Midpoint states.
    u : ndarray, shape (2, n)
        Real inputs of the identified vehicle, N.
    r : ndarray, shape (3, n)
        Acceleration errors ``a - a_model`` (m/s^2, m/s^2, rad/s^2).

    Raises
    ------
    ValueError
        On no logs, a vehicle that is not a Vehicle, or bad noise.
    """
    if not isinstance(logs, (list, tuple)) or not logs or not all(isinstance(lg, FlightLog) for lg in logs):
        raise ValueError("residual_data needs a non-empty list of FlightLog")
    if not isinstance(identified, Vehicle):
        raise ValueError(f"identified must be a Vehicle, got {type(identified).__name__}")
    nominal = Params.realistic() if nominal is None else nominal
    rng = np.random.default_rng(seed)
    noise = None
    if accel_noise is not None:
        noise = np.asarray(accel_noise, dtype=float)
        if noise.shape != (2,) or not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ValueError(f"accel_noise must be None or two numbers >= 0, got {accel_noise!r}")
    Xs, us, rs = [], [], []
    for log in logs:
        x = log.x
        mid = 0.5 * (x[1:] + x[:-1]).T
        u = _real_inputs(log, identified, nominal)[:-1].T
        a = (np.diff(x[:, 3:6], axis=0) / log.dt).T
        if noise is not None:
            a = a + noise[[0, 0, 1], None] * rng.standard_normal(a.shape)
        model = _field(identified.params, mid, u, None)[3:]
        Xs.append(mid)
        us.append(u)
        rs.append(a - model)
    return np.concatenate(Xs, 1), np.concatenate(us, 1), np.concatenate(rs, 1)


def fit_residual(logs: Sequence[FlightLog], identified: Vehicle, ridge: float = 1e-3,
                 nominal: Optional[Params] = None, accel_noise=(0.2, 2.0), seed: int = 0) -> ResidualModel:
    """Fit a ridge regression of the acceleration errors on :data:`FEATURES`.

    Parameters
    ----------
    logs : sequence of FlightLog
        Training flights.
    identified : Vehicle
        The identified vehicle the residual corrects.
    ridge : float, optional
        Penalty ``lambda >= 0`` on the standardised coefficients, per sample:
        the fit minimises ``|r - Phi w|^2 / n + lambda |w|^2``.
    nominal : Params, optional
        The nominal model whose ``F_max`` the commands are in.
    accel_noise : (float, float) or None, optional
        Noise on the accelerations (see :func:`residual_data`); by default the
        same as :func:`quad2d.reality.identify`'s.
    seed : int, optional
        Seed of that noise.

    Returns
    -------
    ResidualModel

    Raises
    ------
    ValueError
        On bad logs, vehicle, noise or a negative or non-finite ridge.

    Examples
    --------
    >>> import dataclasses
    >>> from quad2d import Params
    >>> from quad2d.reality import Vehicle, record_logs
    >>> truth = Vehicle(Params.realistic(), drag_quadratic=0.05)
    >>> logs = record_logs(truth, 1, duration=2.0, dt=0.01)
    >>> model = fit_residual(logs, Vehicle(Params.realistic()), accel_noise=None)
    >>> model.coef.shape
    (3, 10)
    """
    if not (isinstance(ridge, (int, float)) and math.isfinite(ridge) and ridge >= 0):
        raise ValueError(f"ridge must be a finite number >= 0, got {ridge!r}")
    X, u, r = residual_data(logs, identified, nominal, accel_noise, seed)
    Phi = features(X, u)
    n = Phi.shape[1]
    mean = Phi.mean(axis=1)
    scale = Phi.std(axis=1)
    mean[0], scale[0] = 0.0, 1.0
    scale = np.where(scale > 1e-12, scale, 1.0)
    Z = (Phi - mean[:, None]) / scale[:, None]
    penalty = n * float(ridge) * np.eye(Z.shape[0])
    penalty[0, 0] = 0.0
    coef = np.linalg.solve(Z @ Z.T + penalty, Z @ r.T).T
    return ResidualModel(mean=mean, scale=scale, coef=coef, ridge=float(ridge))


def predict_open_loop(vehicle: Vehicle, x0, u_real, dt: float) -> np.ndarray:
    """Integrate a batch open loop with RK4, fed with the real inputs: the vehicle's field without its actuators.

    Parameters
    ----------
    vehicle : Vehicle
        Its ``params`` and ``residual`` give the field (nominal terms with linear
        drag; thrust gains, offset, quadratic drag and sag must be off: use the
        identified vehicle).
    x0 : array_like, shape (6, W)
        Initial states of W runs, in columns.
    u_real : array_like, shape (H, 2, W)
        Real input of each run over each of H steps, N.
    dt : float
        Step, s.

    Returns
    -------
    ndarray, shape (H + 1, 6, W)
        The states at each step.

    Raises
    ------
    ValueError
        On a vehicle with effects this field leaves out, or bad shapes.
    """
    if not isinstance(vehicle, Vehicle):
        raise ValueError(f"vehicle must be a Vehicle, got {type(vehicle).__name__}")
    if vehicle.thrust_gain != (1.0, 1.0) or vehicle.com_offset or vehicle.drag_quadratic or vehicle.battery_sag:
        raise ValueError("predict_open_loop flies the identified model: thrust gains, offset, quadratic drag "
                         "and sag must be off (use quad2d.reality.fly for a full vehicle)")
    X = np.array(x0, dtype=float)
    U = np.asarray(u_real, dtype=float)
    if X.ndim != 2 or X.shape[0] != 6 or U.ndim != 3 or U.shape[1:] != (2, X.shape[1]):
        raise ValueError(f"x0 must be (6, W) and u_real (H, 2, W), got {X.shape} and {U.shape}")
    out = np.empty((U.shape[0] + 1, *X.shape))
    out[0] = X
    p, res = vehicle.params, vehicle.residual
    for k in range(U.shape[0]):
        u = U[k]
        a = _field(p, X, u, res)
        b = _field(p, X + 0.5 * dt * a, u, res)
        c = _field(p, X + 0.5 * dt * b, u, res)
        e = _field(p, X + dt * c, u, res)
        X = X + (dt / 6.0) * (a + 2.0 * (b + c) + e)
        out[k + 1] = X
    return out


@dataclass(frozen=True)
class ResidualValidation:
    """How well the identified model predicts held-out flights, with and without the residual.

    Attributes
    ----------
    r2 : ndarray, shape (3,)
        R^2 of the residual model on the acceleration errors, per axis (y, z,
        phi): ``1 - SS_res / SS_tot`` (1: all explained, 0: no better than their mean).
    one_step : tuple of float
        RMS one-step prediction error of the velocities (m/s), without and with
        the residual.
    multi_step : tuple of float
        RMS position error (m) at the end of open-loop predictions over
        ``horizon``, without and with the residual.
    horizon : float
        The multi-step horizon, s.
    n_windows : int
        Number of open-loop windows.
    """

    r2: np.ndarray
    one_step: tuple
    multi_step: tuple
    horizon: float
    n_windows: int


def validate_residual(model: ResidualModel, logs: Sequence[FlightLog], identified: Vehicle,
                      horizon: float = 0.5, nominal: Optional[Params] = None) -> ResidualValidation:
    """Measure a residual model on held-out flights: R^2, one-step and multi-step prediction errors.

    The accelerations are the true states' (no noise added).  The multi-step
    predictions start from the true state at every ``horizon`` of each flight
    and are fed the identified vehicle's real input (the logged commands
    through its lag, delay and thrust scale), open loop.

    Parameters
    ----------
    model : ResidualModel
        The fitted residual.
    logs : sequence of FlightLog
        Held-out flights (not used to fit it).
    identified : Vehicle
        The identified vehicle (without a residual).
    horizon : float, optional
        Open-loop horizon, s (a whole number >= 1 of the logs' steps).
    nominal : Params, optional
        The nominal model whose ``F_max`` the commands are in.

    Returns
    -------
    ResidualValidation

    Raises
    ------
    ValueError
        On a model that is not a ResidualModel, bad logs or a bad horizon.
    """
    if not isinstance(model, ResidualModel):
        raise ValueError(f"model must be a ResidualModel, got {type(model).__name__}")
    X, u, r = residual_data(logs, identified, nominal)
    pred = model(X, u)
    r2 = 1.0 - ((r - pred) ** 2).sum(axis=1) / ((r - r.mean(axis=1, keepdims=True)) ** 2).sum(axis=1)
    dt = logs[0].dt
    one_without = float(np.sqrt(np.mean(np.sum(r[:2] ** 2, axis=0))) * dt)
    one_with = float(np.sqrt(np.mean(np.sum((r[:2] - pred[:2]) ** 2, axis=0))) * dt)
    if not (isinstance(horizon, (int, float)) and math.isfinite(horizon) and horizon > 0):
        raise ValueError(f"horizon must be a positive number of seconds, got {horizon!r}")
    H = int(round(horizon / dt))
    if H < 1:
        raise ValueError(f"horizon must be at least one step ({dt} s)")
    nominal = Params.realistic() if nominal is None else nominal
    starts_x, inputs, ends = [], [], []
    for log in logs:
        if log.dt != dt:
            raise ValueError("every log must have the same dt")
        U = _real_inputs(log, identified, nominal)
        for s in range(0, len(log) - H, H):
            starts_x.append(log.x[s])
            inputs.append(U[s:s + H])
            ends.append(log.x[s + H])
    if not starts_x:
        raise ValueError(f"the flights are shorter than the horizon ({horizon} s)")
    x0 = np.array(starts_x).T
    Uw = np.transpose(np.array(inputs), (1, 2, 0))
    end = np.array(ends).T
    errors = []
    for residual in (None, model):
        v = Vehicle(identified.params, delay=identified.delay, residual=residual)
        final = predict_open_loop(v, x0, Uw, dt)[-1]
        errors.append(float(np.sqrt(np.mean(np.sum((final[:2] - end[:2]) ** 2, axis=0)))))
    return ResidualValidation(r2=r2, one_step=(one_without, one_with), multi_step=(errors[0], errors[1]),
                              horizon=H * dt, n_windows=x0.shape[1])
