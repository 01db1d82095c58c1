"""Noisy sensors: what a flight controller sees of the state.

A real vehicle does not know its state ``[y, z, phi, y_dot, z_dot, phi_dot]``;
it measures some of it, with noise.  :class:`Sensors` models an IMU-like set:

* a position fix ``(y, z)`` (motion capture, UWB or GNSS), noise ``sigma_position``;
* an attitude angle ``phi``, noise ``sigma_angle``.  This is an *idealised*
  attitude reference (from a motion-capture system, or the output of a separate
  attitude estimator), not an accelerometer: a multirotor's accelerometer
  measures the specific force, thrust and drag over mass, which in flight points
  roughly along the thrust axis whatever the tilt, so it does not see the
  direction of gravity (Leishman et al. 2014);
* a rate gyro reading ``phi_dot + beta``, noise ``sigma_rate``, with a bias
  ``beta`` (an uncalibrated MEMS gyro is off by a fraction of a degree per
  second).  At the start of a run each vehicle's bias is
  ``gyro_bias + bias_sigma * N(0, 1)``, and it then drifts as a random walk:
  over a sample period ``dt`` it changes by ``bias_walk * sqrt(dt) * N(0, 1)``
  (``bias_walk`` is the square root of the spectral density of the white noise
  that drives the bias, rad/s per sqrt(s), i.e. rad/s^2/sqrt(Hz)).

Each sample's noise is independent Gaussian (white, zero mean); the velocities
``y_dot, z_dot`` are not measured.  In the book's notation the measurement
vector at sample ``k`` is

    eta_k = H x_k + [0, 0, 0, beta_k] + v_k,   v_k ~ N(0, Sigma_v),   Sigma_v = diag(sigma^2),

with ``H`` picking ``y, z, phi, phi_dot`` out of the state.
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import as_float_array, check_finite, positive_number, real_number

__all__ = ["Sensors", "MEASUREMENT_LABELS"]

#: What each component of a measurement is, and its unit.
MEASUREMENT_LABELS = ("y (m)", "z (m)", "phi (rad)", "gyro phi_dot + beta (rad/s)")


class Sensors:
    """A position fix, an angle and a biased rate gyro, each with white Gaussian noise.

    Parameters
    ----------
    sigma_position : float, optional
        Standard deviation of the position fix, m (each of y and z).
    sigma_angle : float, optional
        Standard deviation of the measured angle, rad.
    sigma_rate : float, optional
        Standard deviation of the rate gyro, rad/s.
    gyro_bias : float, optional
        Mean bias ``beta`` of the rate gyro at the start of a run, rad/s (any
        sign; 0 for none).
    bias_sigma : float, optional
        Standard deviation of the bias at the start of a run around
        ``gyro_bias``, rad/s (0, the default: every vehicle starts with
        ``gyro_bias``).
    bias_walk : float, optional
        Random-walk intensity ``q_beta`` of the bias, rad/s per sqrt(s): its
        change over ``dt`` has standard deviation ``q_beta sqrt(dt)`` (0: a
        constant bias).

    Attributes
    ----------
    H : ndarray, shape (4, 6)
        Measured part of the state: rows ``y, z, phi, phi_dot``.
    Sigma_v : ndarray, shape (4, 4)
        Covariance of the measurement noise, ``diag(sigma^2)`` in the units of
        :data:`MEASUREMENT_LABELS` squared (also as ``R``, its older name).
    sigma : ndarray, shape (4,)
        The four standard deviations.

    Raises
    ------
    ValueError
        If a standard deviation is not a finite positive number, the bias
        is not finite, or ``bias_sigma`` or ``bias_walk`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> s = Sensors(sigma_position=0.01, gyro_bias=0.02, bias_walk=1e-3)
    >>> eta = s.measure(np.zeros(6), np.random.default_rng(0))
    >>> eta.shape
    (4,)
    >>> s.walk(np.array([0.02]), 0.01, np.random.default_rng(1)).shape
    (1,)
    """

    def __init__(self, sigma_position: float = 0.02, sigma_angle: float = 0.02, sigma_rate: float = 0.01,
                 gyro_bias: float = 0.02, bias_sigma: float = 0.0, bias_walk: float = 1e-3):
        self.sigma = np.array([
            positive_number(sigma_position, "sigma_position", "m"),
            positive_number(sigma_position, "sigma_position", "m"),
            positive_number(sigma_angle, "sigma_angle", "rad"),
            positive_number(sigma_rate, "sigma_rate", "rad/s"),
        ])
        bias = as_float_array(gyro_bias, "gyro_bias")
        if bias.shape != ():
            raise ValueError(f"gyro_bias must be one number in rad/s, got shape {bias.shape}")
        check_finite(bias, "gyro_bias")
        self.gyro_bias = float(bias)
        self.bias_sigma = real_number(bias_sigma, "bias_sigma", "rad/s", low=0.0)
        self.bias_walk = real_number(bias_walk, "bias_walk", "rad/s per sqrt(s)", low=0.0)
        self.H = np.zeros((4, 6))
        self.H[0, 0] = self.H[1, 1] = self.H[2, 2] = self.H[3, 5] = 1.0
        self.Sigma_v = np.diag(self.sigma**2)

    @property
    def R(self) -> np.ndarray:
        """The measurement-noise covariance under its older name (the book writes ``Sigma_v``)."""
        return self.Sigma_v

    def initial_bias(self, batch: tuple, rng: np.random.Generator) -> np.ndarray:
        """Each vehicle's gyro bias at the start of a run, rad/s.

        Parameters
        ----------
        batch : tuple
            ``()`` for one vehicle, ``(N,)`` for N.
        rng : numpy.random.Generator
            Source of the draw (not used when ``bias_sigma`` is 0).

        Returns
        -------
        ndarray, shape ``batch``
            ``gyro_bias + bias_sigma * N(0, 1)``.
        """
        if self.bias_sigma == 0.0:
            return np.full(batch, self.gyro_bias)
        return self.gyro_bias + self.bias_sigma * rng.standard_normal(batch)

    def walk(self, bias, dt: float, rng: np.random.Generator) -> np.ndarray:
        """The bias one sample period later: a step of its random walk.

        Parameters
        ----------
        bias : array_like, shape () or (N,)
            The biases now, rad/s.
        dt : float
            Sample period, s.
        rng : numpy.random.Generator
            Source of the step (not used when ``bias_walk`` is 0).

        Returns
        -------
        ndarray, same shape as ``bias``
            ``bias + bias_walk * sqrt(dt) * N(0, 1)``, rad/s.
        """
        bias = np.asarray(bias, dtype=float)
        dt = positive_number(dt, "dt", "s")
        if self.bias_walk == 0.0:
            return bias.copy()
        return bias + self.bias_walk * math.sqrt(dt) * rng.standard_normal(bias.shape)

    def exact(self, x, bias=None) -> np.ndarray:
        """The noise-free measurement ``H x + [0, 0, 0, beta]``.

        Parameters
        ----------
        x : array_like, shape (..., 6)
            State(s) ``[y, z, phi, y_dot, z_dot, phi_dot]``.
        bias : array_like, shape () or (...), optional
            Gyro bias of each vehicle, rad/s (default ``gyro_bias``).

        Returns
        -------
        ndarray, shape (..., 4)
            ``[y, z, phi, phi_dot + beta]`` (m, m, rad, rad/s).
        """
        x = as_float_array(x, "x")
        if x.shape[-1:] != (6,):
            raise ValueError(f"x must have shape (..., 6), a state [y, z, phi, y_dot, z_dot, phi_dot], got {x.shape}")
        out = x @ self.H.T
        out[..., 3] += self.gyro_bias if bias is None else np.asarray(bias, dtype=float)
        return out

    def measure(self, x, rng: np.random.Generator, bias=None) -> np.ndarray:
        """One noisy measurement ``eta`` of each state.

        Parameters
        ----------
        x : array_like, shape (6,) or (N, 6)
            True state(s).
        rng : numpy.random.Generator
            Source of the noise (seed it for repeatable runs).
        bias : array_like, shape () or (N,), optional
            Gyro bias of each vehicle, rad/s (default ``gyro_bias``).

        Returns
        -------
        ndarray, shape (4,) or (N, 4)
            ``[y, z, phi, phi_dot + beta] + v`` with ``v ~ N(0, Sigma_v)``.
        """
        exact = self.exact(x, bias)
        return exact + self.sigma * rng.standard_normal(exact.shape)

    def __repr__(self) -> str:
        s = self.sigma
        return (f"Sensors(sigma_position={s[0]:g} m, sigma_angle={s[2]:g} rad, sigma_rate={s[3]:g} rad/s, "
                f"gyro_bias={self.gyro_bias:g} rad/s, bias_sigma={self.bias_sigma:g} rad/s, "
                f"bias_walk={self.bias_walk:g} rad/s/sqrt(s))")
