"""Flying a :class:`~quad2d.reality.Vehicle`: the reference implementation of its physics.

:func:`fly` integrates one vehicle (or each of a list) on a fixed physics grid of
step ``dt`` and returns a :class:`FlightLog`.  Per step ``k``, from ``t_k`` to
``t_k + dt``, with the command held over it:

1. the command law gives ``u = [u1, u2]`` (N), commanded from the observed state;
   it is limited to what the rotors can give, each rotor command
   ``F_cmd = ((u1 + u2) / 2, (u1 - u2) / 2)`` within ``[0, F_max]``
   (:func:`quad2d.saturate`, the vehicle's ``params.F_max``);
2. the delay ``vehicle.delay`` and the lag ``params.lag`` act on it exactly as in
   :class:`quad2d.actuators.Actuators` (delay rounded up to whole steps, the first
   command before any is old enough; lag solved exactly, the step flown with the
   thrust's average over it);
3. rotor ``i`` then gives ``thrust_gain[i] * (1 - battery_sag * t_k) * F_i``
   (``t_k`` the time since the start of the flight at the start of the step), and
   ``u1 = F1 + F2``, ``u2 = F1 - F2`` are formed from these real thrusts;
4. one RK4 step of the field

   ``y_ddot   = -(u1/m) sin(phi) - (drag/m) y_dot - (c_q/m) |v| y_dot + r_y``,
   ``z_ddot   =  (u1/m) cos(phi) - g - (drag/m) z_dot - (c_q/m) |v| z_dot + r_z``,
   ``phi_ddot = (l u2 - e u1) / I + r_phi``,

   with ``|v| = sqrt(y_dot^2 + z_dot^2)``, ``c_q = drag_quadratic``,
   ``e = com_offset`` and ``(r_y, r_z, r_phi) = residual(X, u)`` evaluated at each
   RK4 stage's state with the real ``u`` of step 3 (see :data:`quad2d.reality.Residual`).

Sign conventions are those of :mod:`quad2d.dynamics`: ``phi`` positive
counter-clockwise, rotor 1 on the body's +y arm, ``u2 > 0`` turning the vehicle
counter-clockwise.  With every effect off, :func:`fly` is
``quad2d.simulate(..., method="rk4", delay=vehicle.delay)`` on the same grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ..actuators import Actuators
from ..dynamics import clip_thrusts
from .vehicle import Vehicle

__all__ = ["FlightLog", "fly", "command_table", "MAX_SAMPLES"]

#: Most samples one flight may have (a 10-minute flight at 1 kHz is 600 000).
MAX_SAMPLES = 1_000_000

CommandLaw = Callable[[float, np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class FlightLog:
    """What one flight recorded, on its physics grid.

    Attributes
    ----------
    t : ndarray, shape (K,)
        Sample times from the start of the flight, s (``t[k] = k dt``).
    x : ndarray, shape (K, 6)
        True state ``[y, z, phi, y_dot, z_dot, phi_dot]`` at each sample (m, m,
        rad, m/s, m/s, rad/s).
    u : ndarray, shape (K, 2)
        Commanded input ``[u1, u2]`` (N) at each sample, after the rotor limits
        ``[0, F_max]`` and before delay, lag, gains and sag: what the flight
        computer sent.  Row ``k`` is held from ``t[k]`` to ``t[k + 1]``.
    measurements : ndarray, shape (K, 4) or None
        Sensor readings ``[y, z, phi, phi_dot + beta] + noise`` (m, m, rad,
        rad/s; :class:`quad2d.Sensors`) at each sample, or None if the vehicle
        has no sensors.
    dt : float
        Physics step, s.
    u_real : ndarray, shape (K, 2) or None
        The real ``[u1, u2]`` (N) the rotors gave over each step (after delay,
        lag, gains and sag; the last row is the thrust at the last sample).  A
        simulator's truth, which a real log does not have; None in a log loaded
        without it.

    Examples
    --------
    >>> import numpy as np
    >>> from quad2d import Params
    >>> p = Params.realistic()
    >>> log = fly(Vehicle(p), [p.m * p.g, 0.0], duration=0.1, dt=0.01)
    >>> log.x.shape, log.u.shape
    ((11, 6), (11, 2))
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    measurements: Optional[np.ndarray]
    dt: float
    u_real: Optional[np.ndarray] = None

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"FlightLog.t must be a 1-D array of at least 2 times, got shape {t.shape}")
        K = t.size
        if K > MAX_SAMPLES:
            raise ValueError(f"FlightLog holds at most {MAX_SAMPLES} samples, got {K}")
        checks = [("x", (K, 6)), ("u", (K, 2)), ("measurements", (K, 4)), ("u_real", (K, 2))]
        for name, shape in checks:
            value = getattr(self, name)
            if value is None:
                if name in ("x", "u"):
                    raise ValueError(f"FlightLog.{name} is required, of shape {shape}")
                continue
            arr = np.asarray(value, dtype=float)
            if arr.shape != shape:
                raise ValueError(f"FlightLog.{name} must have shape {shape}, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"FlightLog.{name} holds a non-finite value")
            object.__setattr__(self, name, arr)
        if not np.all(np.isfinite(t)):
            raise ValueError("FlightLog.t holds a non-finite value")
        dt = self.dt
        if not (isinstance(dt, (int, float, np.floating, np.integer)) and not isinstance(dt, bool)
                and math.isfinite(float(dt)) and float(dt) > 0):
            raise ValueError(f"FlightLog.dt must be a finite number of seconds > 0, got {dt!r}")
        if not np.allclose(np.diff(t), float(dt), rtol=1e-6, atol=1e-12):
            raise ValueError(f"FlightLog.t must be a grid of step dt = {float(dt):g} s")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "dt", float(dt))

    @property
    def thrusts(self) -> np.ndarray:
        """Commanded rotor thrusts ``[F1, F2]`` at each sample, shape (K, 2), N."""
        return np.stack([0.5 * (self.u[:, 0] + self.u[:, 1]), 0.5 * (self.u[:, 0] - self.u[:, 1])], axis=1)

    @property
    def duration(self) -> float:
        """Length of the flight, s."""
        return float(self.t[-1] - self.t[0])

    def __len__(self) -> int:
        return int(self.t.size)


def command_table(u, n_samples: int) -> np.ndarray:
    """Check a table of commands ``[u1, u2]`` and return it as an (n_samples, 2) float array.

    Parameters
    ----------
    u : array_like, shape (2,) or (n_samples, 2)
        A constant command or one row per sample, N.
    n_samples : int
        Samples of the flight.

    Returns
    -------
    ndarray, shape (n_samples, 2)

    Raises
    ------
    ValueError
        On another shape or a non-finite entry.

    Examples
    --------
    >>> command_table([4.0, 0.0], 3).shape
    (3, 2)
    """
    arr = np.asarray(u, dtype=float)
    if arr.shape == (2,):
        arr = np.broadcast_to(arr, (n_samples, 2))
    if arr.shape != (n_samples, 2):
        raise ValueError(f"a command table must have shape (2,) or ({n_samples}, 2) ([u1, u2] in N per sample), "
                         f"got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("a command table must be finite")
    return np.array(arr)


def _grid(duration, dt) -> np.ndarray:
    for name, value in (("duration", duration), ("dt", dt)):
        if not (isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
                and math.isfinite(float(value)) and float(value) > 0):
            raise ValueError(f"{name} must be a finite number of seconds > 0, got {value!r}")
    steps = int(round(float(duration) / float(dt)))
    if steps < 1 or abs(steps * float(dt) - float(duration)) > 1e-9 * max(1.0, float(duration)):
        raise ValueError(f"duration ({duration!r} s) must be a whole number >= 1 of steps dt ({dt!r} s)")
    if steps + 1 > MAX_SAMPLES:
        raise ValueError(f"a flight has at most {MAX_SAMPLES} samples; duration / dt = {steps} steps")
    return np.arange(steps + 1) * float(dt)


def _field(vehicle: Vehicle, u1: float, u2: float) -> Callable[[np.ndarray], np.ndarray]:
    """The vehicle's vector field for the real input ``(u1, u2)`` held over a step."""
    p = vehicle.params
    m, g, I, l = float(p.m), float(p.g), float(p.I), float(p.l)
    k_lin = float(p.drag) / m
    k_q = vehicle.drag_quadratic / m
    a = u1 / m
    phi_ddot = (l * u2 - vehicle.com_offset * u1) / I
    residual = vehicle.residual
    u_col = np.array([[u1], [u2]])

    def f(x: np.ndarray) -> np.ndarray:
        phi, y_dot, z_dot = x[2], x[3], x[4]
        y_ddot = -a * math.sin(phi)
        z_ddot = a * math.cos(phi) - g
        if k_lin:
            y_ddot = y_ddot - k_lin * y_dot
            z_ddot = z_ddot - k_lin * z_dot
        if k_q:
            speed = math.hypot(y_dot, z_dot)
            y_ddot = y_ddot - k_q * speed * y_dot
            z_ddot = z_ddot - k_q * speed * z_dot
        p_ddot = phi_ddot
        if residual is not None:
            r = np.asarray(residual(x.reshape(6, 1), u_col), dtype=float)
            if r.shape != (3, 1) or not np.all(np.isfinite(r)):
                raise ValueError(f"the vehicle's residual must return finite accelerations of shape (3, 1), "
                                 f"got {r.shape}")
            y_ddot, z_ddot, p_ddot = y_ddot + r[0, 0], z_ddot + r[1, 0], p_ddot + r[2, 0]
        return np.array([y_dot, z_dot, x[5], y_ddot, z_ddot, p_ddot])

    return f


def _rk4(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float) -> np.ndarray:
    # the same operations, in the same order, as quad2d.integrators.rk4_step
    h = 0.5 * dt
    a = f(x)
    b = f(x + h * a)
    c = f(x + h * b)
    e = f(x + dt * c)
    return x + (dt / 6.0) * (a + 2.0 * (b + c) + e)


def _observe(mode: str, x: np.ndarray, eta: Optional[np.ndarray], last: Optional[np.ndarray], period: float):
    if mode == "true" or eta is None:
        return x.copy()
    rates = np.zeros(2) if last is None else (eta[:2] - last[:2]) / period
    return np.array([eta[0], eta[1], eta[2], rates[0], rates[1], eta[3]])


def _fly_one(vehicle: Vehicle, command, t: np.ndarray, x0: np.ndarray, rng: np.random.Generator,
             observe: str) -> FlightLog:
    if not isinstance(vehicle, Vehicle):
        raise ValueError(f"fly needs a quad2d.reality.Vehicle (or a list of them), got {type(vehicle).__name__}")
    p = vehicle.params
    K = t.size
    dt = float(t[1] - t[0])
    table = None if callable(command) else command_table(command, K)
    actuated = vehicle.delay > 0.0 or float(p.lag) > 0.0
    actuators = Actuators(vehicle.delay, float(p.lag), 0.0) if actuated else None
    gain1, gain2 = vehicle.thrust_gain
    plain_thrust = gain1 == 1.0 and gain2 == 1.0 and vehicle.battery_sag == 0.0
    sensors = vehicle.sensors
    bias = sensors.initial_bias((), rng) if sensors is not None else None
    xs = np.empty((K, 6))
    us = np.empty((K, 2))
    real = np.empty((K, 2))
    etas = np.empty((K, 4)) if sensors is not None else None
    x = np.array(x0, dtype=float)
    last_eta = None
    for k in range(K):
        tk = float(t[k])
        xs[k] = x
        eta = None
        if sensors is not None:
            eta = sensors.measure(x, rng, bias)
            etas[k] = eta  # type: ignore[index]
            bias = sensors.walk(bias, dt, rng)
        if table is None:
            seen = _observe(observe, x, eta, last_eta, dt)
            value = np.asarray(command(tk, seen), dtype=float)
            if value.shape != (2,) or not np.all(np.isfinite(value)):
                raise ValueError(f"the command law must return a finite [u1, u2] of shape (2,), got "
                                 f"{value.shape} at t = {tk:.6g} s")
        else:
            value = table[k]
        last_eta = eta
        u_cmd = clip_thrusts(value, p.F_max)
        us[k] = u_cmd
        last = k == K - 1
        flown = actuators.applied(tk, tk if last else float(t[k + 1]), u_cmd) if actuators else u_cmd
        if plain_thrust:
            u1, u2 = float(flown[0]), float(flown[1])
        else:
            scale = 1.0 - vehicle.battery_sag * tk
            F1 = gain1 * scale * 0.5 * (flown[0] + flown[1])
            F2 = gain2 * scale * 0.5 * (flown[0] - flown[1])
            u1, u2 = float(F1 + F2), float(F1 - F2)
        real[k] = (u1, u2)
        if last:
            break
        x = _rk4(_field(vehicle, u1, u2), x, dt)
        if not np.all(np.isfinite(x)):
            raise ValueError(f"the state became non-finite at step {k} (t = {tk:.6g} s)")
    return FlightLog(t=t.copy(), x=xs, u=us, measurements=etas, dt=dt, u_real=real)


def fly(vehicle: Union[Vehicle, Sequence[Vehicle]], command: Union[CommandLaw, np.ndarray, Sequence[float]],
        duration: float, dt: float = 0.005, x0=None, *, seed: Optional[int] = None,
        observe: str = "true") -> Union[FlightLog, list]:
    """Fly a vehicle under a command law on a physics grid of step ``dt``: the reference physics.

    Parameters
    ----------
    vehicle : Vehicle or sequence of Vehicle
        The vehicle flown, or several (each flown in turn, with its own
        generator ``seed + i``, and a list of logs returned).
    command : callable or array_like
        The command law ``u = command(t, x_observed)`` (``t`` in s, the observed
        state of shape (6,); returns ``[u1, u2]`` in N, shape (2,)), or a table of
        commands, shape (2,) or (K, 2) with ``K = duration / dt + 1``.  Commands
        are limited to the rotors (each of ``F1, F2`` within ``[0, F_max]``).
    duration : float
        Length of the flight, s: a whole number of steps ``dt``.
    dt : float, optional
        Physics step, s (0.005 s: the environments' 0.01 s control period in
        two physics steps).
    x0 : array_like, shape (6,), optional
        Initial state ``[y, z, phi, y_dot, z_dot, phi_dot]``; at rest at the
        origin by default.
    seed : int, optional
        Seed of the sensors' generator (noise and gyro bias).
    observe : {"true", "sensed"}, optional
        What the command law sees: the true state (default), or, with sensors,
        the sensed state: ``y, z, phi`` measured, ``phi_dot`` from the gyro (bias
        uncompensated), ``y_dot, z_dot`` by finite differences of successive
        measured positions (zero at the first sample).

    Returns
    -------
    FlightLog or list of FlightLog
        One log per vehicle (a list if ``vehicle`` was a sequence).

    Raises
    ------
    ValueError
        On a vehicle that is not a :class:`Vehicle`, a duration that is not a
        whole number of steps, a malformed command or initial state, an unknown
        ``observe``, or a state that becomes non-finite.

    Examples
    --------
    Hover with every effect off: the vehicle stays where it is.

    >>> from quad2d import Params
    >>> p = Params.realistic()
    >>> log = fly(Vehicle(p), [p.m * p.g, 0.0], duration=1.0, x0=[0, 1, 0, 0, 0, 0])
    >>> float(abs(log.x[-1, 1] - 1.0)) < 1e-12
    True
    """
    if observe not in ("true", "sensed"):
        raise ValueError(f"observe must be 'true' or 'sensed', got {observe!r}")
    if seed is not None and not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
    t = _grid(duration, dt)
    x0 = np.zeros(6) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (6,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be a finite state of shape (6,), got shape {x0.shape}")
    if isinstance(vehicle, Vehicle):
        return _fly_one(vehicle, command, t, x0, np.random.default_rng(seed), observe)
    if not isinstance(vehicle, (list, tuple)) or not vehicle:
        raise ValueError(f"fly needs a quad2d.reality.Vehicle or a non-empty list of them, got {vehicle!r}")
    base = 0 if seed is None else int(seed)
    return [_fly_one(v, command, t, x0, np.random.default_rng(None if seed is None else base + i), observe)
            for i, v in enumerate(vehicle)]
