"""A discrete-time linear Kalman filter on the hover model, a complementary filter, and control from an estimate.

Near hover the vehicle is the linear model ``x_dot = A (x - x_h) + B (u - u_h)
+ E d`` (:func:`quad2d.control.linearize`; ``d = [d_y, d_z, d_phi]`` an
external force and torque, ``E`` its map to accelerations).  A digital
controller holds its command over each sample period ``dt`` (zero-order hold),
and if the unknown force is also constant over each period, the samples obey
exactly

    x_{k+1} = Phi x_k + Gamma (u_k - u_h) + Gamma_d d_k,

with ``Phi = exp(A dt)``, ``Gamma = int_0^dt exp(A s) ds B`` (the same for
``Gamma_d`` with ``E``): :func:`discretize`.  The filter's state adds the rate
gyro's bias ``beta`` to the vehicle's six, so it has 7 components.  The bias is
modelled as a random walk, ``beta_{k+1} = beta_k + q_beta sqrt(dt) N(0, 1)``
(``q_beta`` = :attr:`quad2d.sensors.Sensors.bias_walk`, rad/s per sqrt(s)), so
its variance does not shrink to zero but settles at a steady value.  The
filter runs the two textbook steps (notation of the book: ``Sigma`` the
covariance of the estimate's error, ``Sigma_w`` and ``Sigma_v`` the process and
measurement noise covariances, ``K_f`` the filter gain, ``I_7`` the identity):

* predict: ``x- = Phi x + Gamma du``, ``Sigma- = Phi Sigma Phi^T + Sigma_w`` with
  ``Sigma_w = Gamma_d Sigma_d Gamma_d^T`` for the vehicle (``Sigma_d`` the
  covariance of the step forces, :class:`StepForces`) and ``q_beta^2 dt`` for
  the bias;
* update with a measurement ``eta`` (:class:`quad2d.sensors.Sensors`):
  innovation ``nu = eta - H x-``, its covariance ``S = H Sigma- H^T + Sigma_v``,
  gain ``K_f = Sigma- H^T S^-1``, ``x = x- + K_f nu``,
  ``Sigma = (I_7 - K_f H) Sigma- (I_7 - K_f H)^T + K_f Sigma_v K_f^T``
  (Joseph form, symmetric and positive by construction).

The covariance does not depend on the measurements, so one ``Sigma`` serves a
whole batch of vehicles, and it converges to the solution of a discrete
algebraic Riccati equation (:func:`steady_covariance`).  If the model is right,
the normalised estimation error squared (NEES) ``e^T Sigma^-1 e`` of the error
``e = x - x_hat`` is chi-square distributed with 7 degrees of freedom, and the
normalised innovation squared (NIS) ``nu^T S^-1 nu`` with 4 (Bar-Shalom, Li and
Kirubarajan 2001, section 5.4): :func:`chi2_band` gives the band an average over
independent runs must fall in.

:class:`ComplementaryFilter` is the simple alternative: fixed gains set by two
crossover time constants instead of a covariance.
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import as_float_array, check_finite, check_params, positive_number
from .params import Params
from .sensors import Sensors

__all__ = ["discretize", "KalmanFilter", "ComplementaryFilter", "StepForces", "EstimateFeedback", "chi2_band",
           "nis_band", "nees", "steady_covariance", "FILTER_LABELS"]

#: The filter's state: the vehicle's six, then the gyro bias.
FILTER_LABELS = ("y", "z", "phi", "y_dot", "z_dot", "phi_dot", "gyro bias beta")


def discretize(A, B, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x_dot = A x + B u``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    dt : float
        Sample period, s.

    Returns
    -------
    Phi : ndarray, shape (n, n)
        ``exp(A dt)``.
    Gamma : ndarray, shape (n, k)
        ``int_0^dt exp(A s) ds B``: the effect of an input held over one period.

    Examples
    --------
    A double integrator, ``y_ddot = u``, over 0.1 s:

    >>> Phi, Gamma = discretize([[0, 1], [0, 0]], [[0], [1]], 0.1)
    >>> Gamma.ravel().round(4).tolist()
    [0.005, 0.1]
    """
    from scipy.linalg import expm

    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    dt = positive_number(dt, "dt", "s")
    n, k = B.shape
    block = np.zeros((n + k, n + k))
    block[:n, :n], block[:n, n:] = A, B
    e = expm(block * dt)
    return e[:n, :n], e[:n, n:]


def _force_map(params: Params) -> np.ndarray:
    """E, shape (6, 3): accelerations from ``[d_y, d_z, d_phi]``."""
    E = np.zeros((6, 3))
    E[3, 0] = E[4, 1] = 1.0 / params.m
    E[5, 2] = 1.0 / params.I
    return E


def _sigmas(value, name: str) -> np.ndarray:
    arr = as_float_array(value, name)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,): standard deviations of [d_y, d_z, d_phi] in N, N, N m, "
                         f"got shape {arr.shape}")
    check_finite(arr, name)
    if np.any(arr < 0.0):
        raise ValueError(f"{name} must be >= 0, got {arr.tolist()}")
    return arr


class StepForces:
    """Random forces and torques, new each sample and held over it: the process noise.

    A callable ``d(t, x)`` for :func:`quad2d.simulate`'s ``disturbance``: at
    each sample it draws ``[d_y, d_z, d_phi] ~ N(0, diag(sigma^2))`` for every
    vehicle, held over the step (as the simulator holds it).  A call at an
    earlier time than the last one starts a new run and reseeds, so every run
    sees the same forces.

    Parameters
    ----------
    sigma : array_like, shape (3,)
        Standard deviations of ``d_y, d_z, d_phi`` (N, N, N m).
    seed : int, optional
        Seed of the generator.

    Examples
    --------
    >>> d = StepForces([0.1, 0.1, 1e-3], seed=1)
    >>> d(0.0, np.zeros((5, 6))).shape
    (5, 3)
    """

    def __init__(self, sigma, seed: int = 0):
        self.sigma = _sigmas(sigma, "sigma")
        self.seed = seed
        self._t_last = None

    def __call__(self, t, x) -> np.ndarray:
        """The forces over the step starting at ``t``.

        Parameters
        ----------
        t : float
            Time, s.
        x : ndarray, shape (6,) or (N, 6)
            State(s) (only their number is used).

        Returns
        -------
        ndarray, shape (3,) or (N, 3)
            ``[d_y, d_z, d_phi]``, N, N, N m.
        """
        if self._t_last is None or t < self._t_last:
            self._rng = np.random.default_rng(self.seed)
        self._t_last = t
        return self.sigma * self._rng.standard_normal((*np.shape(x)[:-1], 3))


def chi2_band(dof: int, runs: int, probability: float = 0.95) -> tuple[float, float]:
    """Two-sided band for the average of ``runs`` independent chi-square(dof) values.

    ``runs`` times that average is chi-square with ``runs * dof`` degrees of
    freedom; the band holds it with the given probability.  It is the test of a
    filter's consistency by its NEES (``dof`` = size of the state) or its NIS
    (``dof`` = size of the measurement) averaged over Monte Carlo runs
    (Bar-Shalom, Li and Kirubarajan 2001, section 5.4).

    Parameters
    ----------
    dof : int
        Degrees of freedom of each value (7 for the NEES here, 4 for the NIS).
    runs : int
        Number of independent values averaged.
    probability : float, optional
        Probability the band holds, in (0, 1).

    Returns
    -------
    (float, float)
        Lower and upper ends of the band for the average.

    Examples
    --------
    >>> low, high = chi2_band(4, 100)
    >>> bool(low < 4 < high)
    True
    """
    from scipy.stats import chi2

    if not 0.0 < probability < 1.0:
        raise ValueError(f"probability must lie in (0, 1), got {probability!r}")
    tail = 0.5 * (1.0 - probability)
    n = dof * runs
    return float(chi2.ppf(tail, n) / runs), float(chi2.ppf(1.0 - tail, n) / runs)


#: The band of :func:`chi2_band` under the name the NIS test has always used.
nis_band = chi2_band


def nees(error, Sigma) -> np.ndarray:
    """Normalised estimation error squared ``e^T Sigma^-1 e``.

    Parameters
    ----------
    error : array_like, shape (n,) or (N, n)
        Estimation error(s) ``x - x_hat``, taken about zero (no mean removed),
        in the units of :data:`FILTER_LABELS`.
    Sigma : array_like, shape (n, n)
        The covariance the filter claims for that error.

    Returns
    -------
    float or ndarray, shape (N,)
        Chi-square with ``n`` degrees of freedom if the claim is right.

    Examples
    --------
    >>> float(nees([1.0, 2.0], np.diag([1.0, 4.0])))
    2.0
    """
    e = np.asarray(error, dtype=float)
    Sigma = np.asarray(Sigma, dtype=float)
    if Sigma.ndim != 2 or Sigma.shape != (e.shape[-1], e.shape[-1]):
        raise ValueError(f"Sigma must have shape ({e.shape[-1]}, {e.shape[-1]}) for errors of shape {e.shape}, "
                         f"got {Sigma.shape}")
    return np.einsum("...i,...i->...", e, np.linalg.solve(Sigma, np.moveaxis(e, -1, 0)).T)


def steady_covariance(Phi, H, Sigma_w, Sigma_v) -> tuple[np.ndarray, np.ndarray]:
    """The covariance a Kalman filter converges to, from the discrete algebraic Riccati equation.

    Parameters
    ----------
    Phi : array_like, shape (n, n)
        Discrete state matrix.
    H : array_like, shape (p, n)
        Measurement matrix (``(Phi, H)`` detectable).
    Sigma_w : array_like, shape (n, n)
        Process-noise covariance (every mode of ``Phi`` on the unit circle
        driven by it, e.g. the bias by its random walk).
    Sigma_v : array_like, shape (p, p)
        Measurement-noise covariance.

    Returns
    -------
    Sigma_minus : ndarray, shape (n, n)
        Steady covariance before an update (after a prediction).
    Sigma_plus : ndarray, shape (n, n)
        Steady covariance after an update.

    Examples
    --------
    A random walk ``x_{k+1} = x_k + w``, ``Var w = 1``, measured with variance 1:
    the prior variance solves ``s = s - s^2 / (s + 1) + 1``, ``s = (1 + sqrt 5) / 2``.

    >>> minus, plus = steady_covariance([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    >>> round(float(minus[0, 0]), 6), round(float(plus[0, 0]), 6)
    (1.618034, 0.618034)
    """
    from scipy.linalg import solve_discrete_are

    Phi, H, Sigma_w, Sigma_v = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (Phi, H, Sigma_w, Sigma_v))
    try:
        minus = solve_discrete_are(Phi.T, H.T, Sigma_w, Sigma_v)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise ValueError(f"no steady covariance: the filter's model has a mode that neither the measurements "
                         f"nor the process noise reach ({err})") from None
    minus = 0.5 * (minus + minus.T)
    S = H @ minus @ H.T + Sigma_v
    gain = np.linalg.solve(S, H @ minus).T
    J = np.eye(Phi.shape[0]) - gain @ H
    plus = J @ minus @ J.T + gain @ Sigma_v @ gain.T
    return minus, 0.5 * (plus + plus.T)


class KalmanFilter:
    """The linear Kalman filter of the hover model, with the gyro bias as a random-walk state.

    Parameters
    ----------
    params : Params
        The vehicle (one vehicle's parameters).
    sensors : Sensors
        Gives ``H``, ``Sigma_v`` and the bias walk ``q_beta``; the bias itself
        is not told to the filter.
    dt : float
        Sample period, s (the time step of the simulation it runs in).
    force_sigma : array_like, shape (3,)
        Standard deviations of the step forces ``[d_y, d_z, d_phi]`` (N, N,
        N m) the filter expects (:class:`StepForces`).
    x0 : array_like, shape (6,), optional
        Initial estimate of the state (default: hover at the origin); the
        bias starts at 0.
    sigma0 : array_like, shape (7,), optional
        Initial standard deviations of the estimate's error (state and bias);
        default 0.1 m, 0.1 m, 0.05 rad, 0.1 m/s, 0.1 m/s, 0.1 rad/s, 0.05 rad/s.
    bias_walk : float, optional
        The random-walk intensity of the bias the filter assumes, rad/s per
        sqrt(s) (default ``sensors.bias_walk``).

    Attributes
    ----------
    Phi, Gamma : ndarray, shapes (7, 7), (7, 2)
        The discrete model (the bias a random walk: ``Phi[6, 6] = 1``).
    Sigma_w : ndarray, shape (7, 7)
        Process-noise covariance: ``Gamma_d Sigma_d Gamma_d^T`` for the
        vehicle, ``bias_walk^2 dt`` for the bias (older name ``Q``).
    H : ndarray, shape (4, 7)
        Measurement matrix (the gyro reads ``phi_dot + beta``).
    Sigma_v : ndarray, shape (4, 4)
        Measurement-noise covariance (older name ``R``).
    x : ndarray, shape (7,) or (N, 7)
        Current estimate (after :meth:`reset`, the initial one).
    Sigma : ndarray, shape (7, 7)
        Covariance of its error (older name ``P``); ``Sigma0`` (``P0``) the initial one.
    K_f : ndarray, shape (7, 4) or None
        The gain of the last update.

    Examples
    --------
    >>> kf = KalmanFilter(Params.realistic(), Sensors(), dt=0.004, force_sigma=[0.05, 0.05, 1e-3])
    >>> kf.predict(np.zeros(2)); nu, S = kf.update([0.0, 0.0, 0.0, 0.02])
    >>> S.shape, kf.K_f.shape
    ((4, 4), (7, 4))
    """

    def __init__(self, params: Params, sensors: Sensors, dt: float, force_sigma, x0=None, sigma0=None,
                 bias_walk: float | None = None):
        from .control import hover_input, linearize

        check_params(params)
        if not isinstance(sensors, Sensors):
            raise ValueError(f"sensors must be a quad2d.sensors.Sensors, got {type(sensors).__name__}")
        self.params, self.sensors = params, sensors
        self.dt = positive_number(dt, "dt", "s")
        self.force_sigma = _sigmas(force_sigma, "force_sigma")
        if bias_walk is None:
            bias_walk = sensors.bias_walk
        elif not (isinstance(bias_walk, (int, float)) and math.isfinite(bias_walk) and bias_walk >= 0):
            raise ValueError(f"bias_walk must be a finite number >= 0 in rad/s per sqrt(s), got {bias_walk!r}")
        self.bias_walk = float(bias_walk)
        A, B = linearize(params)
        Phi6, Gamma6 = discretize(A, B, self.dt)
        _, Gamma_d = discretize(A, _force_map(params), self.dt)
        self.Phi = np.eye(7)
        self.Phi[:6, :6] = Phi6
        self.Gamma = np.vstack([Gamma6, np.zeros((1, 2))])
        self.Sigma_w = np.zeros((7, 7))
        self.Sigma_w[:6, :6] = Gamma_d @ np.diag(self.force_sigma**2) @ Gamma_d.T
        self.Sigma_w[6, 6] = self.bias_walk**2 * self.dt
        self.H = np.hstack([sensors.H, [[0.0], [0.0], [0.0], [1.0]]])
        self.Sigma_v = sensors.Sigma_v.copy()
        self.u_hover = hover_input(params)
        x0 = np.zeros(6) if x0 is None else as_float_array(x0, "x0")
        if x0.shape != (6,):
            raise ValueError(f"x0 must have shape (6,), got {x0.shape}")
        check_finite(x0, "x0")
        s0 = np.array([0.1, 0.1, 0.05, 0.1, 0.1, 0.1, 0.05]) if sigma0 is None else as_float_array(sigma0, "sigma0")
        if s0.shape != (7,) or not np.all(np.isfinite(s0) & (s0 > 0)):
            raise ValueError(f"sigma0 must be 7 finite positive standard deviations, got {np.asarray(s0).tolist()}")
        self.x0, self.Sigma0 = np.append(x0, 0.0), np.diag(s0**2)
        self.reset()

    # The names of the first edition of this module (Q, R, P for the covariances).
    @property
    def Q(self) -> np.ndarray:
        """``Sigma_w`` under its older name."""
        return self.Sigma_w

    @property
    def R(self) -> np.ndarray:
        """``Sigma_v`` under its older name."""
        return self.Sigma_v

    @property
    def P(self) -> np.ndarray:
        """``Sigma`` under its older name."""
        return self.Sigma

    @property
    def P0(self) -> np.ndarray:
        """``Sigma0`` under its older name."""
        return self.Sigma0

    def reset(self, batch: tuple = ()) -> None:
        """Back to the initial estimate, for one vehicle or a batch of shape ``batch``.

        Parameters
        ----------
        batch : tuple, optional
            ``()`` for one vehicle, ``(N,)`` for N.
        """
        self.x = np.broadcast_to(self.x0, (*batch, 7)).copy()
        self.Sigma = self.Sigma0.copy()
        self.K_f = None

    def predict(self, u) -> None:
        """Advance the estimate over one period with the command held over it.

        Parameters
        ----------
        u : array_like, shape (2,) or (N, 2)
            ``[u1, u2]`` applied over the period, N.
        """
        du = np.asarray(u, dtype=float) - self.u_hover
        self.x = self.x @ self.Phi.T + du @ self.Gamma.T
        self.Sigma = self.Phi @ self.Sigma @ self.Phi.T + self.Sigma_w

    def update(self, eta) -> tuple[np.ndarray, np.ndarray]:
        """Correct the estimate with a measurement.

        Parameters
        ----------
        eta : array_like, shape (4,) or (N, 4)
            ``[y, z, phi, gyro]`` as :meth:`Sensors.measure` gives it.

        Returns
        -------
        nu : ndarray, shape (4,) or (N, 4)
            Innovation ``eta - H x-``.
        S : ndarray, shape (4, 4)
            Its covariance ``H Sigma- H^T + Sigma_v``.
        """
        nu = np.asarray(eta, dtype=float) - self.x @ self.H.T
        S = self.H @ self.Sigma @ self.H.T + self.Sigma_v
        K_f = np.linalg.solve(S, self.H @ self.Sigma).T  # Sigma- H^T S^-1 (S and Sigma symmetric)
        self.x = self.x + nu @ K_f.T
        J = np.eye(7) - K_f @ self.H
        self.Sigma = J @ self.Sigma @ J.T + K_f @ self.Sigma_v @ K_f.T
        self.K_f = K_f
        return nu, S

    def nis(self, nu, S) -> np.ndarray:
        """Normalised innovation squared ``nu^T S^-1 nu``.

        Parameters
        ----------
        nu : ndarray, shape (4,) or (N, 4)
        S : ndarray, shape (4, 4)

        Returns
        -------
        float or ndarray, shape (N,)
        """
        return nees(nu, S)

    def steady_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The covariance this filter converges to (:func:`steady_covariance`).

        Returns
        -------
        Sigma_minus, Sigma_plus : ndarray, shape (7, 7)
            Before and after an update.

        Raises
        ------
        ValueError
            If the bias does not walk (``bias_walk`` 0): its variance then keeps
            shrinking and there is no steady value.
        """
        return steady_covariance(self.Phi, self.H, self.Sigma_w, self.Sigma_v)

    @property
    def state(self) -> np.ndarray:
        """The estimate of the vehicle's state ``[y, z, phi, y_dot, z_dot, phi_dot]``, shape (6,) or (N, 6)."""
        return self.x[..., :6]

    @property
    def bias(self) -> np.ndarray:
        """The estimate of the gyro bias ``beta``, rad/s, shape () or (N,)."""
        return self.x[..., 6]


class ComplementaryFilter:
    """Fixed-gain complementary filters: the simple alternative to the Kalman filter.

    Each filter trusts one source at low frequencies and another at high
    frequencies, with the crossover set by a time constant:

    * the angle: the gyro integrated (high frequencies) and the measured angle
      (low), ``phi_hat <- a (phi_hat + dt gyro) + (1 - a) phi_meas`` with
      ``a = tau / (tau + dt)``; a constant gyro bias ``beta`` leaves a steady
      error of exactly ``tau beta``, since this filter does not estimate it;
    * the rate: the gyro reading as it is;
    * each position and its velocity (a second-order filter): the model's
      acceleration (``y_ddot = -g phi_hat``, ``z_ddot = (u1 - m g)/m`` with the
      command held over the period) integrated at high frequencies, the
      position fix at low: after the prediction, the fix's error ``e``
      corrects ``p += (2 dt / tau_position) e`` and ``v += (dt / tau_position^2) e``,
      the discrete form of the critically damped
      ``e_ddot + (2/tau_position) e_dot + e / tau_position^2 = 0``.

    It has the interface of :class:`KalmanFilter` that :class:`EstimateFeedback`
    uses (``reset``, ``predict``, ``update``, ``state``).

    Parameters
    ----------
    params : Params
        The vehicle (for ``g``, ``m`` and the hover thrust).
    dt : float
        Sample period, s.
    tau : float, optional
        Crossover time constant of the angle filter, s (above ``1 / tau``
        rad/s the gyro is trusted).
    tau_position : float, optional
        Crossover time constant of the position-velocity filters, s.

    Examples
    --------
    >>> cf = ComplementaryFilter(Params.realistic(), dt=0.01, tau=0.5)
    >>> cf.reset()
    >>> for _ in range(3000):  # level and still, a gyro biased by 0.02 rad/s
    ...     cf.predict(cf.u_hover); cf.update([0.0, 1.0, 0.0, 0.02])
    >>> round(float(cf.state[2]), 6)  # tau beta
    0.01
    """

    def __init__(self, params: Params, dt: float, tau: float = 0.02, tau_position: float = 0.05):
        from .control import hover_input

        check_params(params)
        self.params = params
        self.dt = positive_number(dt, "dt", "s")
        self.tau = positive_number(tau, "tau", "s")
        self.tau_position = positive_number(tau_position, "tau_position", "s")
        if self.tau_position < 2 * self.dt:
            raise ValueError(f"tau_position must be at least two sample periods ({2 * self.dt:g} s) for the "
                             f"discrete filter to be stable, got {self.tau_position:g} s")
        self.u_hover = hover_input(params)
        self.reset()

    def reset(self, batch: tuple = ()) -> None:
        """Forget everything: the next measurement is taken as it is (velocities 0).

        Parameters
        ----------
        batch : tuple, optional
            ``()`` for one vehicle, ``(N,)`` for N.
        """
        self._x = np.zeros((*batch, 6))
        self._started = False
        self._du = np.zeros((*batch, 2))

    def predict(self, u) -> None:
        """Remember the command held over the coming period.

        Parameters
        ----------
        u : array_like, shape (2,) or (N, 2)
            ``[u1, u2]``, N.
        """
        self._du = np.asarray(u, dtype=float) - self.u_hover

    def update(self, eta) -> None:
        """Advance over one period and blend in a measurement.

        Parameters
        ----------
        eta : array_like, shape (4,) or (N, 4)
            ``[y, z, phi, gyro]`` as :meth:`Sensors.measure` gives it.
        """
        eta = np.asarray(eta, dtype=float)
        x, dt = self._x, self.dt
        if not self._started:
            x[..., [0, 1, 2, 5]] = eta
            x[..., 3:5] = 0.0
            self._started = True
            return
        a = self.tau / (self.tau + dt)
        x[..., 2] = a * (x[..., 2] + dt * eta[..., 3]) + (1.0 - a) * eta[..., 2]
        x[..., 5] = eta[..., 3]
        accel = np.stack([-self.params.g * x[..., 2], self._du[..., 0] / self.params.m], axis=-1)
        x[..., 0:2] += dt * x[..., 3:5] + 0.5 * dt**2 * accel
        x[..., 3:5] += dt * accel
        e = eta[..., 0:2] - x[..., 0:2]
        x[..., 0:2] += (2.0 * dt / self.tau_position) * e
        x[..., 3:5] += (dt / self.tau_position**2) * e

    @property
    def state(self) -> np.ndarray:
        """The estimate ``[y, z, phi, y_dot, z_dot, phi_dot]``, shape (6,) or (N, 6)."""
        return self._x


class EstimateFeedback:
    """Control from measurements: sensors, an estimator and a controller as one policy.

    At each sample ``t`` the policy walks each vehicle's gyro bias one step
    (:meth:`Sensors.walk`; at the first sample it draws it,
    :meth:`Sensors.initial_bias`), measures the true state with ``sensors``
    (noise from its own seeded generator), forms an estimate, and returns
    ``controller(t, estimate)``.  The estimate is

    * a filter's (``estimator`` a :class:`KalmanFilter` or a
      :class:`ComplementaryFilter`): predict with the command it gave at the
      last sample, then update with the measurement; or
    * the raw one (``estimator=None``): the measured ``y, z, phi`` and gyro
      reading as they are, and ``y_dot, z_dot`` from differences of successive
      position fixes (zero at the first sample).

    A call at an earlier time than the last starts a new run: the filter, the
    generator, the biases and the history are reset.  So is a call with a new
    batch shape.

    Parameters
    ----------
    controller : callable
        A policy ``u = controller(t, x)`` (e.g. :class:`quad2d.control.LQR`).
    sensors : Sensors
        The measurement model.
    estimator : KalmanFilter or ComplementaryFilter, optional
        The estimator; None for the raw estimate.
    seed : int, optional
        Seed of the measurement noise and of the biases.
    kalman : KalmanFilter or ComplementaryFilter, optional
        The same as ``estimator``, under its older name (keyword only).

    Attributes
    ----------
    history : dict of lists
        Per sample of the current run: ``"t"`` (s), ``"estimate"`` (shape (6,)
        or (N, 6)), ``"measurement"`` (4 or (N, 4)), ``"bias"`` (the true gyro
        biases, () or (N,), rad/s); with a Kalman filter also ``"nis"``,
        ``"bias_estimate"`` and ``"Sigma"`` (the covariance after the update,
        (7, 7); the same list also as ``"P"``).

    Examples
    --------
    >>> from quad2d import Params, simulate
    >>> from quad2d.control import LQR
    >>> p = Params.realistic()
    >>> kf = KalmanFilter(p, Sensors(), dt=0.01, force_sigma=[0.02, 0.02, 1e-4], x0=[0, 1, 0, 0, 0, 0])
    >>> policy = EstimateFeedback(LQR(p, target=(0, 1)), Sensors(), kf, seed=3)
    >>> run = simulate([0, 1, 0, 0, 0, 0], policy, np.linspace(0, 2, 201), p, method="rk4")
    >>> bool(np.abs(run.z - 1).max() < 0.05)
    True
    """

    def __init__(self, controller, sensors: Sensors, estimator=None, seed: int = 0, *, kalman=None):
        if not callable(controller):
            raise ValueError("controller must be a policy u = controller(t, x)")
        if not isinstance(sensors, Sensors):
            raise ValueError(f"sensors must be a quad2d.sensors.Sensors, got {type(sensors).__name__}")
        if estimator is not None and kalman is not None:
            raise ValueError("give the estimator once: estimator= or its older name kalman=, not both")
        estimator = kalman if estimator is None else estimator
        if estimator is not None and not isinstance(estimator, (KalmanFilter, ComplementaryFilter)):
            raise ValueError(f"estimator must be a quad2d.kalman.KalmanFilter, a ComplementaryFilter or None, "
                             f"got {type(estimator).__name__}")
        self.controller, self.sensors, self.estimator, self.seed = controller, sensors, estimator, seed
        self._t_last = None
        self._batch = None

    @property
    def kalman(self):
        """The estimator under its older name."""
        return self.estimator

    def _start(self, t, batch):
        self._rng = np.random.default_rng(self.seed)
        self._batch, self._t_last, self._u_last, self._eta_last = batch, None, None, None
        self._bias = self.sensors.initial_bias(batch, self._rng)
        if self.estimator is not None:
            self.estimator.reset(batch)
        self.history = {"t": [], "estimate": [], "measurement": [], "bias": []}
        if isinstance(self.estimator, KalmanFilter):
            self.history.update(nis=[], Sigma=[], bias_estimate=[])
            self.history["P"] = self.history["Sigma"]

    def __call__(self, t, x) -> np.ndarray:
        """The command at time ``t`` for true state(s) ``x``.

        Parameters
        ----------
        t : float
            Time, s.
        x : ndarray, shape (6,) or (N, 6)
            True state(s): only the sensors see them.

        Returns
        -------
        ndarray, shape (2,) or (N, 2)
            ``[u1, u2]``, N.
        """
        x = np.asarray(x, dtype=float)
        batch = x.shape[:-1]
        if self._t_last is None or t < self._t_last or batch != self._batch:
            self._start(t, batch)
        else:
            if self.estimator is not None and not math.isclose(t - self._t_last, self.estimator.dt, rel_tol=1e-6):
                raise ValueError(f"the filter runs at dt = {self.estimator.dt:g} s, "
                                 f"but this step is {t - self._t_last:g} s: simulate on a grid with that step")
            if t > self._t_last:
                self._bias = self.sensors.walk(self._bias, t - self._t_last, self._rng)
        eta = self.sensors.measure(x, self._rng, bias=self._bias)
        if self.estimator is not None:
            if self._u_last is not None:
                self.estimator.predict(self._u_last)
            if isinstance(self.estimator, KalmanFilter):
                nu, S = self.estimator.update(eta)
                estimate = self.estimator.state.copy()
                self.history["nis"].append(self.estimator.nis(nu, S))
                self.history["Sigma"].append(self.estimator.Sigma.copy())
                self.history["bias_estimate"].append(self.estimator.bias.copy())
            else:
                self.estimator.update(eta)
                estimate = self.estimator.state.copy()
        else:
            estimate = np.zeros((*batch, 6))
            estimate[..., [0, 1, 2, 5]] = eta
            if self._eta_last is not None:
                estimate[..., 3:5] = (eta[..., :2] - self._eta_last[..., :2]) / (t - self._t_last)
        u = np.asarray(self.controller(t, estimate), dtype=float)
        self._t_last, self._u_last, self._eta_last = t, u, eta
        for key, value in (("t", t), ("estimate", estimate), ("measurement", eta), ("bias", self._bias.copy())):
            self.history[key].append(value)
        return u
