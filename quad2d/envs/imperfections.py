"""The real world's imperfections in the environments: the options, their per-episode draws, and what is sensed.

The environments (:class:`quad2d.envs.base.QuadEnv`, :class:`~quad2d.envs.base.QuadVectorEnv`) fly a perfect
model with perfect state unless told otherwise.  These options add what chapters 11-12 built:

``lag``
    Rotor time constant ``tau`` (s): 0 or a number in [0, :data:`LAG_MAX`], or a range ``(low, high)`` drawn
    uniformly per episode.  Per physics step each rotor's thrust follows its (delayed) command through
    ``dF/dt = (F_cmd - F) / tau``, discretised exactly with the command held over the step, and the step is
    flown with the thrust's exact average over it (the semantics of :class:`quad2d.actuators.Actuators`); the
    rotors start at the first command after ``reset``.
``delay``
    Transport delay (s) in [0, :data:`DELAY_MAX`] (number or range): the action chosen at ``t`` reaches the
    rotors at ``t + delay``, rounded up to whole physics steps (as :class:`~quad2d.actuators.Actuators`);
    before the first action is that old, the rotors get the first action of the episode.  In the ``"rate"``
    action mode the delay applies to the action (collective thrust and rate set-point); the onboard inner rate
    loop runs every physics step on the true rate now, and the lag then acts on the rotor thrusts it asks for.
``sensor_noise``
    None, a :class:`quad2d.sensors.Sensors`, or a scale ``s`` in [0, :data:`NOISE_SCALE_MAX`] (number or
    range): ``Sensors()`` with every standard deviation (``sigma_position``, ``sigma_angle``, ``sigma_rate``,
    ``bias_sigma``) and the bias walk ``bias_walk`` multiplied by ``s``; the gyro's mean bias ``gyro_bias``
    is kept at Sensors' default (0.02 rad/s) whatever ``s``.  The observation is then computed by the task from
    an *observed* state: ``y, z, phi`` from the measurement, ``phi_dot`` from the gyro (its bias not
    compensated), ``y_dot, z_dot`` by finite differences of successive measured positions over the control
    period (zero at the first observation after ``reset``).  One measurement per control step (and one at
    ``reset``), drawn from the env's own generator after every other draw of the episode.  Reward and
    termination use the true state.
``observation``
    ``"state"`` (default: the observed state above) or ``"estimate"`` (needs sensor noise with a scale > 0):
    the observed state is the estimate of chapter 12's :class:`quad2d.kalman.KalmanFilter`, one per
    sub-environment (:class:`KalmanFilters`: its equations on stacks of matrices), reset per episode
    (initialised from the first measurement, velocities 0), run at the control period: predict with the
    input the policy commanded over the period (``[u1, u2]``, N: in the ``"rotors"`` mode the action's, in
    the ``"rate"`` mode its collective thrust and the inner rate loop's mean ``u2``;
    :attr:`quad2d.envs.realphysics.RealBatch.command`), then update with the measurement.  The filter knows
    only the nominal vehicle (the env's ``params``: neither the delay, the lag nor a real vehicle's effects)
    and the sensors' noise levels; it expects step forces of :data:`FILTER_FORCE_SIGMA` times the nominal
    weight (and ``m g l`` for the torque).
``reality``
    A :class:`quad2d.reality.Vehicle`: the env flies that vehicle (:mod:`quad2d.envs.realphysics`): its
    ``params`` (m, I, l, g, F_max, linear drag, lag) for the physics, the termination and the action's map
    (through its ``F_max``), its effects per physics step, its ``delay`` and its ``sensors`` (as
    ``sensor_noise``, scale 1).  Not together with ``lag=``, ``delay=`` or ``sensor_noise=`` (a ValueError:
    the vehicle carries its own).  With ``domain_randomisation=`` the episodes' vehicles are drawn around the
    vehicle's params (its m, I, F_max times the factors; the linear drag drawn from its range, as always);
    every effect stays the vehicle's.  The env's ``params`` remain the nominal model, what the Kalman filter
    knows.  A vehicle with no effect, no lag, no delay and no sensors flies the default fast path: the env
    is then that of ``params=vehicle.params``, bit for bit.

Draws, per episode and per generator, after the start, the vehicle and the gust: ``rng.random()`` for each of
``lag``, ``delay``, ``sensor_noise`` given as a range (in that order), then ``rng.standard_normal()`` for the
gyro's initial bias when ``bias_sigma > 0``; then per measurement ``rng.standard_normal(5)`` (four noises, then
the step of the bias's random walk, applied after the measurement).  So a vector env's sub-environment i draws
what a single env seeded ``s + i`` draws, and an env with every option off draws what it always did.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..params import Params
from ..sensors import Sensors

if TYPE_CHECKING:  # quad2d.reality is imported when reality= is given, not with the environments
    from ..reality import Vehicle

__all__ = ["Draw", "Imperfections", "Sensing", "KalmanFilters", "check_range", "LAG_MAX", "DELAY_MAX",
           "NOISE_SCALE_MAX", "OBSERVATIONS", "FILTER_FORCE_SIGMA", "delay_steps"]

#: Largest rotor time constant the ``lag=`` option accepts, s.
LAG_MAX = 0.2
#: Largest transport delay the ``delay=`` option accepts, s.
DELAY_MAX = 0.06
#: Largest scale of the sensor noise the ``sensor_noise=`` option accepts.
NOISE_SCALE_MAX = 10.0
#: What the observation is computed from when the sensors are noisy.
OBSERVATIONS = ("state", "estimate")
#: Standard deviations of the step forces the Kalman filter expects, as fractions of the nominal weight m g
#: (``d_y``, ``d_z``) and of ``m g l`` (``d_phi``).
FILTER_FORCE_SIGMA = (0.05, 0.05, 0.01)


class Draw(NamedTuple):
    """A per-episode value: a number (``low == high``, nothing drawn) or a range (one ``rng.random()``).

    Attributes
    ----------
    low, high : float
        The ends of the range (equal for a number).
    ranged : bool
        Whether the value is drawn (given as a ``(low, high)`` pair).
    """

    low: float
    high: float
    ranged: bool

    def draw(self, rng) -> float:
        """The episode's value: ``low + (high - low) * rng.random()`` for a range, else ``low``."""
        return self.low + (self.high - self.low) * rng.random() if self.ranged else self.low


def _number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_)) \
        and math.isfinite(float(value))


def check_range(value, name: str, high: float, unit: str) -> Draw:
    """A number in ``[0, high]`` or a ``(low, high)`` pair within it, as a :class:`Draw`, or raise ValueError.

    Parameters
    ----------
    value : float or (float, float)
        The option.
    name : str
        Its name, for the message.
    high : float
        Largest value allowed.
    unit : str
        Its unit, for the message.

    Returns
    -------
    Draw

    Examples
    --------
    >>> check_range((0.01, 0.03), "lag", 0.2, "s")
    Draw(low=0.01, high=0.03, ranged=True)
    """
    expected = (f"{name} must be a finite number in [0, {high}] {unit} or a (low, high) pair of such numbers "
                f"with low <= high")
    if _number(value):
        v = float(value)
        if not 0.0 <= v <= high:
            raise ValueError(f"{expected}, got {value!r}")
        return Draw(v, v, False)
    if isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2 and all(_number(v) for v in value):
        low, top = float(value[0]), float(value[1])
        if 0.0 <= low <= top <= high:
            return Draw(low, top, True)
    raise ValueError(f"{expected}, got {value!r}")


def delay_steps(delay: float, dt: float) -> int:
    """A delay in whole physics steps, rounded up (as :class:`quad2d.actuators.Actuators` does on a grid).

    Parameters
    ----------
    delay : float
        Transport delay, s (>= 0).
    dt : float
        Physics step, s.

    Returns
    -------
    int
        ``ceil(delay / dt)``, with a delay within 1e-9 steps of a whole number taken as that number.

    Examples
    --------
    >>> delay_steps(0.03, 0.01), delay_steps(0.031, 0.01), delay_steps(0.0, 0.01)
    (3, 4, 0)
    """
    return max(0, math.ceil(delay / dt - 1e-9))


class Imperfections:
    """The parsed, validated imperfection options of one environment.

    Parameters
    ----------
    lag, delay, sensor_noise, observation, reality
        The options (see the module docstring); None: off.
    params : Params
        The nominal vehicle (what the Kalman filter knows).

    Attributes
    ----------
    lag, delay, noise : Draw or None
        Rotor time constant (s), transport delay (s) and noise scale per episode; None: off.
    sensors : Sensors or None
        The sensors whose standard deviations the noise scale multiplies (None: exact state).
    observation : {"state", "estimate"}
    vehicle : Vehicle or None
        The vehicle flown (``reality=``).
    physics : bool
        Whether the physics needs the array path of :class:`quad2d.envs.realphysics.RealBatch`.
    active : bool
        Whether any option is on.

    Raises
    ------
    ValueError
        On an option out of its range or of the wrong type, ``reality=`` together with ``lag=``, ``delay=``
        or ``sensor_noise=``, or ``observation="estimate"`` without sensor noise of a scale > 0.
    """

    def __init__(self, lag=None, delay=None, sensor_noise=None, observation="state", reality=None,
                 params: Params | None = None):
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {list(OBSERVATIONS)}, got {observation!r}")
        self.observation = observation
        self.vehicle: Vehicle | None = None
        self.sensors: Sensors | None = None
        self.noise: Draw | None = None
        self.lag: Draw | None = None
        self.delay: Draw | None = None
        if reality is not None:
            from ..reality import Vehicle

            if not isinstance(reality, Vehicle):
                raise ValueError(f"reality must be None or a quad2d.reality.Vehicle, got {type(reality).__name__}")
            given = [k for k, v in (("lag", lag), ("delay", delay), ("sensor_noise", sensor_noise)) if v is not None]
            if given:
                raise ValueError(f"reality= carries its own lag, delay and sensors: do not give {', '.join(given)}= "
                                 "with it (set them in the Vehicle)")
            self.vehicle = reality
            tau = float(reality.params.lag)
            self.lag = Draw(tau, tau, False) if tau > 0.0 else None
            self.delay = Draw(reality.delay, reality.delay, False) if reality.delay > 0.0 else None
            if reality.sensors is not None:
                self.sensors, self.noise = reality.sensors, Draw(1.0, 1.0, False)
        else:
            if lag is not None:
                self.lag = check_range(lag, "lag", LAG_MAX, "s")
            if delay is not None:
                self.delay = check_range(delay, "delay", DELAY_MAX, "s")
            if sensor_noise is not None:
                if isinstance(sensor_noise, Sensors):
                    self.sensors, self.noise = sensor_noise, Draw(1.0, 1.0, False)
                else:
                    try:
                        self.noise = check_range(sensor_noise, "sensor_noise", NOISE_SCALE_MAX, "(a scale)")
                    except ValueError:
                        raise ValueError(f"sensor_noise must be None, a quad2d.sensors.Sensors, or a scale: a "
                                         f"finite number in [0, {NOISE_SCALE_MAX}] or a (low, high) pair of such "
                                         f"numbers with low <= high, got {sensor_noise!r}") from None
                    self.sensors = Sensors()
        if observation == "estimate" and (self.noise is None or self.noise.low <= 0.0):
            raise ValueError("observation='estimate' needs sensor noise with a scale > 0 (sensor_noise=, or "
                             "reality= with sensors): with exact sensors there is nothing to estimate")
        if self.lag is not None and self.lag.high == 0.0:
            self.lag = None  # lag=0: instant rotors, the default
        if self.delay is not None and self.delay.high == 0.0:
            self.delay = None
        self.params = params
        self.physics = (self.lag is not None or self.delay is not None
                        or (self.vehicle is not None and not _nominal_effects(self.vehicle)))
        self.active = self.physics or self.noise is not None

    def draw(self, rngs) -> tuple:
        """Each episode's lag (s), delay (s) and noise scale, shape (k,) each; then the gyros' initial biases.

        Parameters
        ----------
        rngs : list of numpy.random.Generator
            One per episode, each drawn in the order of the module docstring.

        Returns
        -------
        lag, delay, scale, bias : ndarray, shape (k,)
            Zeros for what is off (the bias: rad/s).
        """
        k = len(rngs)
        lag, delay, scale, bias = np.zeros(k), np.zeros(k), np.zeros(k), np.zeros(k)
        s = self.sensors
        for j, rng in enumerate(rngs):
            if self.lag is not None:
                lag[j] = self.lag.draw(rng)
            if self.delay is not None:
                delay[j] = self.delay.draw(rng)
            if self.noise is not None:
                scale[j] = self.noise.draw(rng)
            if s is not None:
                bias[j] = s.gyro_bias
                if s.bias_sigma > 0.0:
                    bias[j] += scale[j] * s.bias_sigma * rng.standard_normal()
        return lag, delay, scale, bias


def _nominal_effects(vehicle: "Vehicle") -> bool:
    """Whether a vehicle's physics is its params' nominal model (lag and delay aside; sensors aside)."""
    return (vehicle.thrust_gain == (1.0, 1.0) and vehicle.com_offset == 0.0 and vehicle.drag_quadratic == 0.0
            and vehicle.battery_sag == 0.0 and vehicle.residual is None)


class KalmanFilters:
    """N copies of chapter 12's :class:`quad2d.kalman.KalmanFilter`, each with its own covariance, stepped at once.

    The model (``Phi``, ``Gamma``, ``H``, the step forces' ``Sigma_w``, the hover input) is that of one
    ``KalmanFilter(params, sensors, period, force_sigma)``; each sub-environment has its own estimate ``x``,
    covariance ``Sigma`` (they start at different times) and noise levels (its episode's scale on
    ``Sigma_v`` and on the bias walk).  :meth:`predict` and :meth:`update` are the filter's own equations
    (Joseph form), on stacks of matrices: each sub-environment's numbers are computed alone, so they do not
    depend on how many are stepped together.

    Parameters
    ----------
    n : int
        Number of filters N.
    params : Params
        The nominal vehicle the filters know.
    sensors : Sensors
        The sensors at scale 1.
    period : float
        Sample period, s.

    Attributes
    ----------
    x : ndarray, shape (N, 7)
        The estimates ``[y, z, phi, y_dot, z_dot, phi_dot, beta]``.
    Sigma : ndarray, shape (N, 7, 7)
        Their error covariances.
    model : KalmanFilter
        The filter whose model they share (force standard deviations :data:`FILTER_FORCE_SIGMA` times
        ``m g``, ``m g``, ``m g l``).

    Raises
    ------
    ModuleNotFoundError
        Without SciPy (the filter's discretisation needs it; the ``envs`` extra does not install it).
    """

    def __init__(self, n: int, params: Params, sensors: Sensors, period: float):
        from ..kalman import KalmanFilter

        try:  # the filter's exact discretisation (quad2d.kalman.discretize) is SciPy's expm
            import scipy.linalg  # noqa: F401
        except ImportError:
            raise ModuleNotFoundError("observation='estimate' needs SciPy for the Kalman filter's discretisation "
                                      "(pip install scipy, or the quad2d[book] extra)") from None

        force = np.array(FILTER_FORCE_SIGMA) * params.m * params.g * np.array([1.0, 1.0, params.l])
        self.model = KalmanFilter(params, sensors, period, force)
        self.sensors, self.period = sensors, float(period)
        self.x = np.zeros((n, 7))
        self.Sigma = np.tile(self.model.Sigma0, (n, 1, 1))
        self._Sigma_v = np.tile(self.model.Sigma_v, (n, 1, 1))
        self._Sigma_w = np.tile(self.model.Sigma_w, (n, 1, 1))

    def restart(self, index, scale) -> None:
        """Back to the initial covariance, with the noise levels of the episodes' scales (shape (len(index),))."""
        s = self.sensors
        c = np.asarray(scale, dtype=float)
        self.Sigma[index] = self.model.Sigma0
        v = np.zeros((len(c), 4, 4))
        v[:, range(4), range(4)] = (c[:, None] * s.sigma) ** 2
        self._Sigma_v[index] = v
        self._Sigma_w[index, 6, 6] = (c * s.bias_walk) ** 2 * self.period

    def predict(self, index, u) -> None:
        """:meth:`KalmanFilter.predict` of the filters ``index`` with their inputs ``u`` (len(index), 2), N."""
        m = self.model
        du = np.asarray(u, dtype=float) - m.u_hover
        x = self.x[index][:, None, :]
        self.x[index] = (x @ m.Phi.T)[:, 0] + (du[:, None, :] @ m.Gamma.T)[:, 0]
        self.Sigma[index] = m.Phi @ self.Sigma[index] @ m.Phi.T + self._Sigma_w[index]

    def update(self, index, eta) -> None:
        """:meth:`KalmanFilter.update` of the filters ``index`` with their measurements (len(index), 4)."""
        m = self.model
        H = m.H
        x, Sigma, Sigma_v = self.x[index], self.Sigma[index], self._Sigma_v[index]
        nu = np.asarray(eta, dtype=float) - (x[:, None, :] @ H.T)[:, 0]
        S = H @ Sigma @ H.T + Sigma_v
        K = np.swapaxes(np.linalg.solve(S, H @ Sigma), 1, 2)  # Sigma- H^T S^-1, (k, 7, 4)
        self.x[index] = x + (nu[:, None, :] @ np.swapaxes(K, 1, 2))[:, 0]
        J = np.eye(7) - K @ H
        self.Sigma[index] = J @ Sigma @ np.swapaxes(J, 1, 2) + K @ Sigma_v @ np.swapaxes(K, 1, 2)


class Sensing:
    """What N sub-environments observe of their states: noisy measurements, and a state observed or estimated.

    Parameters
    ----------
    n : int
        Number of sub-environments N.
    sensors : Sensors
        The noise model at scale 1.
    observation : {"state", "estimate"}
        Observed state by finite differences, or the Kalman filter's estimate.
    period : float
        Control period, s (the measurements' and the filter's sample period).
    params : Params
        The nominal vehicle (what the filter knows).

    Attributes
    ----------
    scale : ndarray, shape (N,)
        Each sub-environment's noise scale this episode.
    bias : ndarray, shape (N,)
        Each gyro's bias now, rad/s.
    measurement : ndarray, shape (N, 4)
        The latest measurement ``[y, z, phi, gyro]`` (m, m, rad, rad/s).
    observed : ndarray, shape (N, 6)
        The latest observed (or estimated) state ``[y, z, phi, y_dot, z_dot, phi_dot]``.
    """

    def __init__(self, n: int, sensors: Sensors, observation: str, period: float, params: Params):
        self.n, self.sensors, self.observation, self.period = n, sensors, observation, float(period)
        self.scale, self.bias = np.zeros(n), np.full(n, sensors.gyro_bias)
        self.measurement = np.zeros((n, 4))
        self.observed = np.zeros((n, 6))
        self._fresh = np.ones(n, dtype=bool)
        self._walk = sensors.bias_walk * math.sqrt(self.period)
        self.filter: KalmanFilters | None = None
        if observation == "estimate":
            self.filter = KalmanFilters(n, params, sensors, self.period)

    def restart(self, index, scale, bias) -> None:
        """New episodes for the sub-environments ``index``, with their noise scales and initial gyro biases.

        Parameters
        ----------
        index : ndarray of int
        scale, bias : ndarray, shape (len(index),)
        """
        self.scale[index] = scale
        self.bias[index] = bias
        self._fresh[index] = True
        if self.filter is not None:
            self.filter.restart(index, scale)

    def sense(self, X: np.ndarray, rngs: list, index, command=None) -> None:
        """Measure the true states of the sub-environments ``index`` and update what they observe.

        Parameters
        ----------
        X : ndarray, shape (6, N)
            The true states.
        rngs : list of numpy.random.Generator
            Every sub-environment's generator (those of ``index`` draw).
        index : ndarray of int
            Sub-environments that measure now.
        command : ndarray, shape (N, 2), optional
            The input ``[u1, u2]`` (N) the policy commanded over the last control period (the filter's
            prediction; :attr:`quad2d.envs.realphysics.RealBatch.command`).
        """
        s = self.sensors
        index = np.asarray(index)
        # One draw of five per generator (its own numbers whatever the others); the rest elementwise on rows.
        w = np.array([rngs[i].standard_normal(5) for i in index.tolist()]).reshape(len(index), 5)
        c = self.scale[index][:, None]
        exact = np.stack([X[0, index], X[1, index], X[2, index], X[5, index] + self.bias[index]], axis=-1)
        eta = exact + c * s.sigma * w[:, :4]
        self.bias[index] += c[:, 0] * self._walk * w[:, 4]
        fresh = self._fresh[index]
        if self.filter is not None:
            f = self.filter
            start, go = index[fresh], index[~fresh]
            f.x[start] = 0.0
            f.x[start, :3], f.x[start, 5] = eta[fresh, :3], eta[fresh, 3]
            if go.size:
                assert command is not None
                f.predict(go, command[go])
                f.update(go, eta[~fresh])
            self.observed[index] = f.x[index, :6]
        else:
            T = self.period
            velocity = (eta[:, :2] - self.measurement[index, :2]) / T
            velocity[fresh] = 0.0
            self.observed[index] = np.concatenate([eta[:, :3], velocity, eta[:, 3:]], axis=1)
        self.measurement[index] = eta
        self._fresh[index] = False
