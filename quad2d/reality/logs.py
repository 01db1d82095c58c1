"""Flight logs for identification: an excitation design, recording, and .npz files with limits.

A log is only as informative as the flight: to identify thrust, drag, inertia,
lag and delay, the inputs must move and the vehicle must fly at some speed.
:class:`Excitation` is the book's LQR (:class:`quad2d.control.LQR`, designed on
the *nominal* model, so the flight computer knows no more than the book does)
tracking a slow figure in the arena, plus a multisine on ``u1`` and ``u2``:

    u(t, x) = u_hover - K (x - x_ref(t)) + [A1 s1(t), A2 s2(t)],

``x_ref(t) = [Y sin(w_y t), z0 + Z sin(w_z t), 0, Y w_y cos(w_y t), Z w_z cos(w_z t), 0]``
and ``s_j(t)`` a sum of sines of unit total amplitude at frequencies spread
over ``[f_low, f_high]`` with random phases (a Schroeder-like multisine: rich
in frequency, bounded in amplitude).  The feedback keeps the vehicle in the
arena however wrong the nominal model is; the multisine excites the dynamics
the feedback alone would leave quiet.

:func:`record_logs` flies a vehicle through several such flights;
:func:`save_logs` and :func:`load_logs` store them in a NumPy ``.npz`` file.
:func:`load_logs` reads no pickle and checks every array's header (dtype,
shape, size) against caps before reading it, so no file can exhaust memory.
"""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..params import Params
from .flight import MAX_SAMPLES, FlightLog, fly
from .vehicle import Vehicle

__all__ = ["Excitation", "record_logs", "save_logs", "load_logs", "MAX_FLIGHTS", "MAX_FILE_BYTES"]

#: Most flights one log file may hold.
MAX_FLIGHTS = 1000

#: Largest uncompressed content a log file may have, bytes (256 MiB).
MAX_FILE_BYTES = 256 * 2**20

_FORMAT = 1


@dataclass(frozen=True)
class Excitation:
    """The identification flight's command law: nominal LQR on a moving reference plus a multisine.

    Parameters
    ----------
    params : Params
        The model the flight computer knows (the nominal one): the LQR is
        designed on it, and the hover input is its ``m g``.
    seed : int
        Seed of the multisine phases (one flight's draw).
    amplitude : (float, float), optional
        Amplitudes ``A1, A2`` of the multisines on ``u1`` and ``u2``, as
        fractions of the weight ``m g`` (default 0.15 and 0.01).
    band : (float, float), optional
        Frequencies ``f_low, f_high`` of the multisine, Hz.
    n_sines : int, optional
        Number of sines in each multisine.
    reference : (float, float, float, float, float), optional
        ``Y`` (m), ``w_y`` (rad/s), ``z0`` (m), ``Z`` (m), ``w_z`` (rad/s) of the
        reference figure (default a 1.5 m by 0.5 m figure around 2 m height).

    Attributes
    ----------
    K : ndarray, shape (2, 6)
        The LQR gain on the nominal model, N per unit of state error.
    u_hover : ndarray, shape (2,)
        ``[m g, 0]`` of the nominal model, N.

    Examples
    --------
    >>> from quad2d import Params
    >>> law = Excitation(Params.realistic(), seed=0)
    >>> law(0.0, law.reference_state(0.0)).shape
    (2,)
    """

    params: Params
    seed: int
    amplitude: tuple = (0.15, 0.01)
    band: tuple = (0.2, 4.0)
    n_sines: int = 8
    reference: tuple = (1.5, 0.9, 2.0, 0.5, 1.3)

    def __post_init__(self):
        from ..control import LQR

        if not isinstance(self.params, Params) or self.params.n_vehicles is not None:
            raise ValueError(f"Excitation.params must be one vehicle's Params, got {type(self.params).__name__}")
        if not (isinstance(self.seed, (int, np.integer)) and not isinstance(self.seed, bool) and self.seed >= 0):
            raise ValueError(f"Excitation.seed must be an integer >= 0, got {self.seed!r}")
        amp = np.asarray(self.amplitude, dtype=float)
        if amp.shape != (2,) or not np.all(np.isfinite(amp)) or np.any(amp < 0) or np.any(amp > 1):
            raise ValueError(f"Excitation.amplitude must be two fractions of m g in [0, 1], got {self.amplitude!r}")
        band = np.asarray(self.band, dtype=float)
        if band.shape != (2,) or not np.all(np.isfinite(band)) or not 0 < band[0] < band[1]:
            raise ValueError(f"Excitation.band must be two frequencies 0 < f_low < f_high in Hz, got {self.band!r}")
        if not (isinstance(self.n_sines, (int, np.integer)) and 1 <= self.n_sines <= 100):
            raise ValueError(f"Excitation.n_sines must be an integer in [1, 100], got {self.n_sines!r}")
        ref = np.asarray(self.reference, dtype=float)
        if ref.shape != (5,) or not np.all(np.isfinite(ref)):
            raise ValueError(f"Excitation.reference must be five finite numbers (Y, w_y, z0, Z, w_z), "
                             f"got {self.reference!r}")
        lqr = LQR(self.params)
        rng = np.random.default_rng(int(self.seed))
        freqs = 2 * np.pi * np.geomspace(band[0], band[1], int(self.n_sines))
        phases = rng.uniform(0.0, 2 * np.pi, (2, int(self.n_sines)))
        weight = float(self.params.m * self.params.g)
        object.__setattr__(self, "K", lqr.K.copy())
        object.__setattr__(self, "u_hover", lqr.u_hover.copy())
        object.__setattr__(self, "_freqs", freqs)
        object.__setattr__(self, "_phases", phases)
        object.__setattr__(self, "_amp", amp * weight / int(self.n_sines))

    def signals(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The law's two signals of time: the reference state the LQR tracks and the multisine added to it.

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        x_ref : ndarray, shape (6,)
            ``[y, z, 0, y_dot, z_dot, 0]`` of the reference figure at ``t`` (m, m/s).
        excitation : ndarray, shape (2,)
            ``[A1 s1(t), A2 s2(t)]``, N.
        """
        Y, wy, z0, Z, wz = self.reference
        x_ref = np.array([Y * math.sin(wy * t), z0 + Z * math.sin(wz * t), 0.0,
                          Y * wy * math.cos(wy * t), Z * wz * math.cos(wz * t), 0.0])
        return x_ref, self._amp * np.sin(self._freqs * t + self._phases).sum(axis=1)  # type: ignore[attr-defined]

    def reference_state(self, t: float) -> np.ndarray:
        """The reference state ``x_ref(t)`` (shape (6,)) the LQR tracks at time ``t`` (s): :meth:`signals`' first."""
        return self.signals(t)[0]

    def multisine(self, t: float) -> np.ndarray:
        """The excitation ``[A1 s1(t), A2 s2(t)]`` (N, shape (2,)) added at time ``t`` (s): :meth:`signals`' second."""
        return self.signals(t)[1]

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        """The command ``u = u_hover - K (x - x_ref(t)) + multisine(t)``.

        Parameters
        ----------
        t : float
            Time, s.
        x : ndarray, shape (6,)
            Observed state.

        Returns
        -------
        ndarray, shape (2,)
            ``[u1, u2]``, N (the rotor limits are applied by the vehicle).
        """
        x_ref, excitation = self.signals(t)
        error = np.asarray(x, dtype=float) - x_ref
        error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
        return self.u_hover - self.K @ error + excitation  # type: ignore[attr-defined]


def record_logs(vehicle: Vehicle, n_flights: int, duration: float = 10.0, seed: int = 0, *,
                dt: float = 0.005, nominal: Optional[Params] = None) -> list:
    """Fly a vehicle through ``n_flights`` identification flights and return their logs.

    Flight ``i`` starts at the reference's start ``x_ref(0)`` and is flown by
    ``Excitation(nominal, seed=seed * 1000 + i)``, its sensors drawn from the
    same seed; the law sees the true state (as in a motion-capture lab), the
    log keeps the sensors' readings beside it.

    Commands are what a flight computer sends: fractions of the rotor limit,
    computed in the nominal model's newtons.  The vehicle's rotors give that
    fraction of *their* ``F_max``, so a rotor limit off nominal scales every
    thrust.  The logs' ``u`` are these commands in nominal newtons
    (``fraction * nominal.F_max``, within ``[0, nominal.F_max]`` per rotor),
    which is all an identification may know.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle flown (e.g. :func:`quad2d.reality.real_vehicle`).
    n_flights : int
        Number of flights, 1 to :data:`MAX_FLIGHTS`.
    duration : float, optional
        Length of each flight, s.
    seed : int, optional
        Seed of the flights (multisine phases, sensor noise).
    dt : float, optional
        Physics step, s.
    nominal : Params, optional
        The model the flight computer knows (default
        :meth:`quad2d.Params.realistic`).

    Returns
    -------
    list of FlightLog

    Raises
    ------
    ValueError
        On a bad vehicle, count, duration or seed.

    Examples
    --------
    >>> from quad2d.reality import real_vehicle
    >>> logs = record_logs(real_vehicle(), n_flights=1, duration=0.5)
    >>> len(logs), logs[0].x.shape
    (1, (101, 6))
    """
    if not isinstance(vehicle, Vehicle):
        raise ValueError(f"record_logs needs a quad2d.reality.Vehicle, got {type(vehicle).__name__}")
    if not (isinstance(n_flights, (int, np.integer)) and not isinstance(n_flights, bool)
            and 1 <= n_flights <= MAX_FLIGHTS):
        raise ValueError(f"n_flights must be an integer in [1, {MAX_FLIGHTS}], got {n_flights!r}")
    if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and 0 <= seed < 2**31):
        raise ValueError(f"seed must be an integer in [0, 2**31), got {seed!r}")
    nominal = Params.realistic() if nominal is None else nominal
    if not isinstance(nominal, Params) or nominal.n_vehicles is not None or nominal.F_max is None:
        raise ValueError("nominal must be one vehicle's Params with a rotor limit F_max")
    # The flight computer commands fractions of the rotor limit, computed in the nominal model's
    # newtons; the vehicle's rotors give that fraction of their own F_max.
    ratio = _limit(vehicle.params) / _limit(nominal)
    logs = []
    for i in range(int(n_flights)):
        law = Excitation(nominal, seed=int(seed) * 1000 + i)
        x0 = law.reference_state(0.0)

        def scaled(t: float, x: np.ndarray, law: Excitation = law) -> np.ndarray:
            return ratio * law(t, x)

        log = fly(vehicle, scaled, duration, dt, x0, seed=int(seed) * 1000 + i)
        assert isinstance(log, FlightLog)
        logs.append(FlightLog(t=log.t, x=log.x, u=log.u / ratio, measurements=log.measurements, dt=log.dt,
                              u_real=log.u_real))
    return logs


def _limit(params: Params) -> float:
    """A Params' rotor limit as a float, N (checked to be there)."""
    if params.F_max is None:
        raise ValueError("the vehicle needs a rotor limit F_max")
    return float(params.F_max)


_FIELDS = ("t", "x", "u", "measurements", "u_real")


def save_logs(path, logs: Sequence[FlightLog]) -> None:
    """Write flight logs to a NumPy ``.npz`` file (compressed, no pickles).

    Parameters
    ----------
    path : str or os.PathLike
        File to write (NumPy adds ``.npz`` if it is missing).
    logs : sequence of FlightLog
        The logs, 1 to :data:`MAX_FLIGHTS`.

    Returns
    -------
    None

    Raises
    ------
    ValueError
        If ``logs`` is not a non-empty sequence of FlightLog.
    """
    if not isinstance(logs, (list, tuple)) or not logs or len(logs) > MAX_FLIGHTS \
            or not all(isinstance(log, FlightLog) for log in logs):
        raise ValueError(f"save_logs needs a list of 1 to {MAX_FLIGHTS} FlightLog")
    arrays: dict = {"format": np.array(_FORMAT), "n_flights": np.array(len(logs))}
    for i, log in enumerate(logs):
        arrays[f"dt_{i}"] = np.array(log.dt)
        for name in _FIELDS:
            value = getattr(log, name)
            if value is not None:
                arrays[f"{name}_{i}"] = np.asarray(value, dtype=np.float64)
    np.savez_compressed(path, **arrays)


def _header(archive: zipfile.ZipFile, info: zipfile.ZipInfo, max_bytes: int):
    """Shape and dtype of one .npy member, from its header, without reading its data."""
    with archive.open(info) as f:
        try:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
            else:
                raise ValueError(f"unsupported .npy version {version}")
        except ValueError as exc:
            raise ValueError(f"log file member {info.filename!r} is not a NumPy array: {exc}") from None
    if dtype.hasobject or dtype != np.float64 and dtype.kind not in "iu":
        raise ValueError(f"log file member {info.filename!r} has dtype {dtype}, expected float64 (no objects)")
    size = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if size > max_bytes:
        raise ValueError(f"log file member {info.filename!r} is too large ({size} bytes, more than max_samples allow)")
    return shape


def load_logs(path, max_samples: int = MAX_SAMPLES, max_flights: int = MAX_FLIGHTS) -> list:
    """Read flight logs written by :func:`save_logs`, refusing anything too large or not plain numbers.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.npz`` file.
    max_samples : int, optional
        Most samples a flight may have.
    max_flights : int, optional
        Most flights the file may hold.

    Returns
    -------
    list of FlightLog

    Raises
    ------
    ValueError
        If the file is not a log file of this format, holds a pickle or an
        object array, an array of the wrong shape, more flights or samples
        than the caps, or more than :data:`MAX_FILE_BYTES` of content.

    Examples
    --------
    >>> import os, tempfile
    >>> from quad2d import Params
    >>> from quad2d.reality import Vehicle, fly
    >>> p = Params.realistic()
    >>> log = fly(Vehicle(p), [p.m * p.g, 0.0], duration=0.1, dt=0.01)
    >>> path = os.path.join(tempfile.mkdtemp(), "logs.npz")
    >>> save_logs(path, [log])
    >>> bool(np.array_equal(load_logs(path)[0].x, log.x))
    True
    """
    for name, value, low, top in (("max_samples", max_samples, 2, MAX_SAMPLES),
                                  ("max_flights", max_flights, 1, MAX_FLIGHTS)):
        if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and low <= value <= top):
            raise ValueError(f"{name} must be an integer in [{low}, {top}], got {value!r}")
    path = os.fspath(path)
    try:
        archive = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path!r} is not a readable .npz log file: {exc}") from None
    with archive:
        infos = archive.infolist()
        if len(infos) > 2 + 6 * max_flights:
            raise ValueError(f"{path!r} has {len(infos)} members, more than {max_flights} flights can have")
        if sum(info.file_size for info in infos) > MAX_FILE_BYTES:
            raise ValueError(f"{path!r} holds more than {MAX_FILE_BYTES} bytes of content")
        max_bytes = max_samples * 6 * 8
        members = {}
        for info in infos:
            if not info.filename.endswith(".npy"):
                raise ValueError(f"{path!r} has a member {info.filename!r} that is not a .npy array")
            members[info.filename[:-4]] = (info, _header(archive, info, max_bytes))

        def read(key: str, shape=None) -> np.ndarray:
            if key not in members:
                raise ValueError(f"{path!r} is not a log file of this format: no {key!r}")
            info, found = members[key]
            if shape is not None and tuple(found) != shape:
                raise ValueError(f"{path!r}: {key!r} has shape {found}, expected {shape}")
            with archive.open(info) as f:
                return np.lib.format.read_array(f, allow_pickle=False)

        if int(read("format", ())) != _FORMAT:
            raise ValueError(f"{path!r} is a log file of another format version")
        n = int(read("n_flights", ()))
        if not 1 <= n <= max_flights:
            raise ValueError(f"{path!r} holds {n} flights, expected 1 to {max_flights}")
        logs = []
        for i in range(n):
            t_shape = members.get(f"t_{i}", (None, None))[1]
            if t_shape is None or len(t_shape) != 1 or not 2 <= t_shape[0] <= max_samples:
                raise ValueError(f"{path!r}: flight {i} must have 2 to {max_samples} samples, got shape {t_shape}")
            K = int(t_shape[0])
            data: dict = {"t": read(f"t_{i}"), "x": read(f"x_{i}", (K, 6)), "u": read(f"u_{i}", (K, 2))}
            for name, width in (("measurements", 4), ("u_real", 2)):
                data[name] = read(f"{name}_{i}", (K, width)) if f"{name}_{i}" in members else None
            logs.append(FlightLog(dt=float(read(f"dt_{i}", ())), **data))
    return logs
