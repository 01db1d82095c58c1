"""System identification: the nominal model's parameters fitted to flight logs, with uncertainties.

What can be identified
----------------------
The logs hold commands (:attr:`FlightLog.u`, in the nominal model's newtons:
fractions of the rotor limit times the nominal ``F_max``) and states.  In the
nominal model the thrust enters only as ``kappa u1 / m`` and ``l kappa u2 / I``,
with ``kappa = F_max / F_max_nominal`` the thrust per commanded newton: from
motion alone only the *ratios* ``F_max / m``, ``drag / m`` and ``l F_max / I``
are identifiable.  As in practice, the mass is weighed (``mass``, known) and the
arm measured (``params.l``); then the thrust scale (reported as ``F_max``), the
linear ``drag``, the inertia ``I``, the rotor lag ``tau`` and the delay are
fitted.  A fourth, nuisance, parameter takes a torque proportional to the
thrust: ``-e u1`` from a centre of mass ``e`` off the rotors' midpoint, or
from unequal rotors (which act alike, ``e = l (g2 - g1) / (g1 + g2)``).  Left out,
it would wreck the inertia: the feedback holds the attitude against that torque
with a steady ``u2``, which the fit would read as a vehicle that ignores ``u2``.
It is reported as the equivalent ``com_offset`` but not put in the identified
vehicle (whose model is the nominal one); the residual model learns it.

The fit
-------
Per step ``k`` of each log (``t_k`` to ``t_k + dt``), the average accelerations
obey, to O(dt^2),

    a_y          = -theta_1 U1_k sin(phi) - theta_2 y_dot,
    a_z + g      =  theta_1 U1_k cos(phi) - theta_2 z_dot,
    a_phi        =  theta_3 U2_k + theta_4 U1_k,

with ``theta = [F_max / (m F_max_nominal), drag / m, l F_max / (I F_max_nominal),
-e F_max / (I F_max_nominal)]`` and ``U`` the commands passed through a whole-step delay ``d`` and a first-order
lag ``tau`` exactly as :class:`quad2d.actuators.Actuators` does.  For a given
``(tau, d)`` this is linear least squares in ``theta`` (the y, z rows and the
phi rows are two problems with their own noise variance); ``tau`` and ``d``
enter nonlinearly, so they are found by *variable projection*: a grid over
``tau`` for every whole-step delay ``0 .. max_delay_steps``, the profile cost
``n_yz log RSS_yz + n_phi log RSS_phi`` (minus twice the Gaussian
log-likelihood, variances profiled out), then, for every delay, a
golden-section search in ``tau`` around that delay's best grid point.  The
delay is the one whose *refined* cost is lowest: choosing it on the grid costs
would let the grid's spacing decide, since one step more delay with a shorter
lag fits almost as well, and the grid point nearest the valley's floor can
lie nearer for the wrong delay.

Uncertainties
-------------
* ``standard_errors``: from the residual variance of each block and
  ``(J^T J)^-1``, J the Jacobian of the weighted residuals in
  ``(theta_1, theta_2, theta_3, tau)`` at the optimum (``tau``'s column by a
  central difference), propagated to ``F_max, drag, I`` by the delta method.
  They assume white noise on the accelerations.  The delay is a whole number of
  steps: it has no standard error (``delay_margin`` says how much worse the
  neighbouring delays fit), but it trades against the lag, so the standard
  errors carry that trade-off: each other delay ``d``, with its own refined lag
  and estimates, is weighted by its likelihood relative to the chosen one's,
  ``w_d = exp(-(cost_d - cost_best) / 2)``, and the variances are
  ``(var_best + sum_d w_d (var_d + (value_d - value_best)^2)) / (1 + sum_d w_d)``.
  Where a neighbouring delay fits about as well (a small margin) the lag's
  standard error thus spans both lags; ``covariance`` stays the one at the
  chosen delay.
* ``bootstrap_sd``: the spread of the estimates over ``n_bootstrap`` refits on
  flights drawn with replacement (honest when the noise is coloured, as after
  smoothing).

Where the accelerations come from
---------------------------------
* ``source="true"``: the true states of the log, the average accelerations
  ``(v_{k+1} - v_k) / dt`` plus white Gaussian noise of standard deviation
  ``accel_noise = (s_lin, s_ang)`` (m/s^2, rad/s^2; an accelerometer's and a
  differentiated gyro's noise, drawn from ``seed``); the states in the
  regressors are the step's midpoint ``(x_k + x_{k+1}) / 2``.
* ``source="measured"``: the sensors' readings only.  ``y, z`` and ``phi`` are
  smoothed by a Savitzky-Golay filter (a least-squares cubic over a window of
  ``2 M + 1`` samples, ``M = round(window / (2 dt))``), which also gives the
  velocities (its first derivative) and ``y_ddot, z_ddot`` (its second);
  ``phi_ddot`` is the first Savitzky-Golay derivative of the gyro (its bias,
  nearly constant, drops out).  The regressors are smoothed by the kernel the
  derivative filter applies to the accelerations, so both sides see the same
  filter.  The smoothed noise is coloured, so the white-noise
  ``standard_errors`` are then off by large factors, in either direction (the
  second derivative's noise is mostly at high frequency, where the regressors
  have little): use ``bootstrap_sd`` there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..params import Params
from .flight import FlightLog
from .vehicle import Vehicle

__all__ = ["Identification", "identify", "flown_inputs", "savgol_kernels", "PARAMETERS"]

#: The fitted parameters, in the order of :attr:`Identification.estimates`.
PARAMETERS = ("F_max", "drag", "I", "lag", "com_offset")


def flown_inputs(u, dt: float, lag, delay_steps: int) -> np.ndarray:
    """Commands passed through a whole-step delay and a first-order lag, as :class:`~quad2d.actuators.Actuators`.

    Parameters
    ----------
    u : array_like, shape (K, 2)
        Commands held over each step (row ``k`` from ``t_k`` to ``t_k + dt``).
    dt : float
        Step, s.
    lag : float or array_like, shape (L,)
        Time constant(s) of the lag, s (>= 0; 0: none).  Several give several
        outputs at once.
    delay_steps : int
        Delay, whole steps (>= 0): step ``k`` gets ``u[k - d]`` (``u[0]`` before).

    Returns
    -------
    ndarray, shape (K, 2) or (L, K, 2)
        The input flown over each step: the lagged thrust's average over it.

    Raises
    ------
    ValueError
        On a bad shape, a negative lag or a negative delay.

    Examples
    --------
    >>> import numpy as np
    >>> u = np.r_[np.zeros((1, 2)), np.ones((9, 2))]
    >>> flown_inputs(u, 0.01, 0.0, 2)[:4, 0]
    array([0., 0., 0., 1.])
    """
    u = np.asarray(u, dtype=float)
    if u.ndim != 2 or u.shape[1] != 2 or u.shape[0] < 1:
        raise ValueError(f"u must have shape (K, 2), got {u.shape}")
    if not (isinstance(delay_steps, (int, np.integer)) and delay_steps >= 0):
        raise ValueError(f"delay_steps must be an integer >= 0, got {delay_steps!r}")
    lags = np.atleast_1d(np.asarray(lag, dtype=float))
    if lags.ndim != 1 or not np.all(np.isfinite(lags)) or np.any(lags < 0):
        raise ValueError(f"lag must be finite time constants >= 0 s, got {lag!r}")
    d = int(delay_steps)
    delayed = np.concatenate([np.repeat(u[:1], min(d, len(u)), axis=0), u[:max(len(u) - d, 0)]])
    K = len(u)
    out = np.empty((lags.size, K, 2))
    positive = lags > 0
    safe = np.where(positive, lags, 1.0)
    decay = np.where(positive, np.exp(-dt / safe), 0.0)[:, None]
    mean = np.where(positive, (1.0 - np.exp(-dt / safe)) * safe / dt, 0.0)[:, None]  # 0: no lag, the command
    thrust = np.repeat(delayed[:1], lags.size, axis=0)
    for k in range(K):
        target = delayed[k]
        gap = thrust - target
        out[:, k] = target + gap * mean
        thrust = target + gap * decay
    return out if np.ndim(lag) else out[0]


def savgol_kernels(half_width: int, dt: float, order: int = 3) -> np.ndarray:
    """Savitzky-Golay kernels: value, first and second derivative at the centre of a window.

    Parameters
    ----------
    half_width : int
        ``M``: the window has ``2 M + 1`` samples (``M >= 2``).
    dt : float
        Sample period, s.
    order : int, optional
        Degree of the local polynomial (``2 <= order <= 2 M``).

    Returns
    -------
    ndarray, shape (3, 2 M + 1)
        Rows ``c0, c1, c2``: ``sum_j c_r[j] x[k - M + j]`` is the fitted
        polynomial's value, slope (1/s) and curvature (1/s^2) at ``t_k``.

    Raises
    ------
    ValueError
        On a half width below 2 or an order out of range.

    Examples
    --------
    >>> import numpy as np
    >>> c = savgol_kernels(5, 0.1)
    >>> t = 0.1 * np.arange(-5, 6)
    >>> [round(float(c[r] @ (3 * t**2 + t)), 9) + 0.0 for r in range(3)]
    [0.0, 1.0, 6.0]
    """
    if not (isinstance(half_width, (int, np.integer)) and half_width >= 2):
        raise ValueError(f"half_width must be an integer >= 2, got {half_width!r}")
    if not (isinstance(order, (int, np.integer)) and 2 <= order <= 2 * half_width):
        raise ValueError(f"order must be an integer in [2, 2 half_width], got {order!r}")
    s = np.arange(-half_width, half_width + 1, dtype=float)
    V = np.vander(s, order + 1, increasing=True)  # columns 1, s, s^2, ...
    pinv = np.linalg.pinv(V)  # coefficients = pinv @ x
    return np.stack([pinv[0], pinv[1] / dt, 2.0 * pinv[2] / dt**2])


@dataclass(frozen=True)
class _Data:
    """The regression data of a set of logs: per-step targets and state parts, commands per flight."""

    a: list        # per flight, (n, 3): targets a_y, a_z + g, a_phi
    phi: list      # per flight, (n,)
    vel: list      # per flight, (n, 2)
    u: list        # per flight, (K, 2) commands
    rows: list     # per flight, the steps k the targets belong to (indices into flown inputs)
    smooth: Optional[np.ndarray]  # kernel on the per-step regressors ("measured"), or None
    dt: float


def _prepare(logs: Sequence[FlightLog], g: float, source: str, accel_noise, window: float,
             rng: np.random.Generator) -> _Data:
    dt = logs[0].dt
    out: dict = {"a": [], "phi": [], "vel": [], "u": [], "rows": []}
    smooth = None
    M = max(2, int(round(window / (2 * dt))))
    c = savgol_kernels(M, dt)
    if source == "measured":
        # c1 (on rates) is minus the first difference of W1, c2 (on positions) the second difference
        # of W2: the derivative filters average the accelerations of the steps around a sample with
        # these kernels, W1 on (omega_{j+1} - omega_j) / dt and W2 on (p_{j+1} - 2 p_j + p_{j-1}) / dt^2.
        W1 = -np.cumsum(c[1])[:-1] * dt
        W2 = np.cumsum(np.cumsum(c[2]))[:-2] * dt**2
        # the second difference of the positions is the average of two steps' accelerations
        W2_steps = 0.5 * (np.r_[W2, 0.0] + np.r_[0.0, W2])
        smooth = np.stack([W2_steps / W2_steps.sum(), W1 / W1.sum()])
    for log in logs:
        if log.dt != dt:
            raise ValueError("every log must have the same dt")
        x, K = log.x, len(log)
        if source == "true":
            a = np.diff(x[:, 3:6], axis=0) / dt
            a = a + np.asarray(accel_noise, dtype=float)[[0, 0, 1]] * rng.standard_normal(a.shape)
            mid = 0.5 * (x[1:] + x[:-1])
            out["phi"].append(mid[:, 2])
            out["vel"].append(mid[:, 3:5])
            rows = np.arange(K - 1)
        else:
            eta = log.measurements
            if eta is None:
                raise ValueError("source='measured' needs logs with sensor measurements")
            if K < 4 * M + 4:
                raise ValueError(f"a flight of {K} samples is too short for a smoothing window of {2 * M + 1}")

            def conv(signal, kernel):
                return np.convolve(signal, kernel[::-1], mode="valid")  # value at the window's centre

            # targets at samples M .. K-1-M; the phi one uses W1 on the steps k-M .. k+M-1,
            # the y, z ones W2 on the samples' triangular averages (steps k-M .. k+M-1, halved)
            pos = [conv(eta[:, j], c[0]) for j in range(3)]
            vel = [conv(eta[:, j], c[1]) for j in range(2)]
            acc = [conv(eta[:, j], c[2]) for j in range(2)]
            acc_phi = conv(eta[:, 3], c[1])
            n = K - 2 * M
            a = np.stack([acc[0][:n], acc[1][:n], acc_phi[:n]], axis=1)
            out["phi"].append(pos[2][:n])
            out["vel"].append(np.stack([vel[0][:n], vel[1][:n]], axis=1))
            rows = np.arange(M, M + n)
        a = a.copy()
        a[:, 1] += g
        out["a"].append(a)
        out["u"].append(log.u)
        out["rows"].append(rows)
    return _Data(smooth=smooth, dt=dt, **out)


def _regressors(data: _Data, flown: list) -> tuple:
    """Stacked (y, z) and phi least-squares problems for the flown inputs of each flight."""
    Ayz, byz, Aphi, bphi = [], [], [], []
    for f, U in enumerate(flown):
        phi, vel, a = data.phi[f], data.vel[f], data.a[f]
        if data.smooth is None:
            Uk = U[data.rows[f]]
            u1s, u1c, u2, u1 = -Uk[:, 0] * np.sin(phi), Uk[:, 0] * np.cos(phi), Uk[:, 1], Uk[:, 0]
        else:
            # the steps k - M .. k + M - 1 around each target sample, weighted by the filter's kernel
            Wyz, Wphi = data.smooth
            M = Wyz.size // 2
            idx = data.rows[f][:, None] + np.arange(-M, M)[None, :]
            U1, U2 = U[idx, 0], U[idx, 1]
            # the attitude varies little over a window: take it at the sample
            u1s = -(U1 @ Wyz) * np.sin(phi)
            u1c = (U1 @ Wyz) * np.cos(phi)
            u2, u1 = U2 @ Wphi, U1 @ Wphi
        Ayz.append(np.concatenate([np.stack([u1s, -vel[:, 0]], 1), np.stack([u1c, -vel[:, 1]], 1)]))
        byz.append(np.concatenate([a[:, 0], a[:, 1]]))
        Aphi.append(np.stack([u2, u1], 1))
        bphi.append(a[:, 2])
    return np.concatenate(Ayz), np.concatenate(byz), np.concatenate(Aphi), np.concatenate(bphi)


def _solve(A: np.ndarray, b: np.ndarray) -> tuple:
    theta, *_ = np.linalg.lstsq(A, b, rcond=None)
    r = b - A @ theta
    return theta, float(r @ r)


def _cost(data: _Data, flown: list) -> tuple:
    Ayz, byz, Aphi, bphi = _regressors(data, flown)
    tyz, ryz = _solve(Ayz, byz)
    tphi, rphi = _solve(Aphi, bphi)
    cost = byz.size * math.log(max(ryz, 1e-300)) + bphi.size * math.log(max(rphi, 1e-300))
    return cost, tyz, tphi, ryz, rphi


@dataclass(frozen=True)
class Identification:
    """The result of :func:`identify`.

    Attributes
    ----------
    estimates : dict
        ``F_max`` (N, the rotor limit as it acts: ``kappa`` times the nominal
        one), ``drag`` (N s/m), ``I`` (kg m^2), ``lag`` (s), ``com_offset``
        (m, the equivalent offset of the thrust-proportional torque) and
        ``delay`` (s, a whole number of steps).
    standard_errors : dict
        Standard errors of ``F_max, drag, I, lag, com_offset`` from
        ``(J^T J)^-1``, widened by the lag-delay trade-off (module docstring;
        same units); the delay has none.
    bootstrap_sd : dict or None
        Standard deviations of the same estimates over a bootstrap on
        flights, or None if none was run.
    theta : ndarray, shape (4,)
        The linear parameters ``[F_max / (m F_max_nominal), drag / m,
        l F_max / (I F_max_nominal), -e F_max / (I F_max_nominal)]`` (1/kg,
        1/s, 1/(kg m), 1/(kg m)).
    covariance : ndarray, shape (5, 5)
        Covariance of ``(theta_1, theta_2, theta_3, theta_4, lag)`` at the
        chosen delay (without the trade-off with the neighbouring delays).
    sigma : ndarray, shape (2,)
        Residual standard deviations of the (y, z) and phi rows (m/s^2, rad/s^2).
    delay_margin : float
        How much larger the profile cost (minus twice the log-likelihood),
        with the lag refined at each delay, is at the best neighbouring
        whole-step delay (inf if it has none).
    vehicle : Vehicle
        The identified vehicle: ``mass``, ``l``, ``g`` as given, ``F_max``,
        ``drag``, ``I``, ``lag`` and ``delay`` as estimated, every other effect off.
    n_samples : int
        Number of samples (per axis) the fit used.
    """

    estimates: dict
    standard_errors: dict
    bootstrap_sd: Optional[dict]
    theta: np.ndarray
    covariance: np.ndarray
    sigma: np.ndarray
    delay_margin: float
    vehicle: Vehicle
    n_samples: int

    def compare(self, truth: Vehicle, dt: Optional[float] = None, duration: float = 0.0) -> dict:
        """Compare the estimates with the true values of the vehicle that flew the logs.

        What the nominal model can recover of a vehicle outside it: ``F_max``
        as it acts on average, ``F_max * mean(thrust_gain) * (1 - battery_sag *
        duration / 2)``; ``com_offset`` as the equivalent offset
        ``e + l (g2 - g1) / (g1 + g2)`` of the thrust-proportional torque; the
        ``delay`` rounded up to whole steps ``dt``.  The linear ``drag`` is
        compared with the linear coefficient alone (quadratic drag, if any,
        biases it up).

        Parameters
        ----------
        truth : Vehicle
            The vehicle that flew the logs.
        dt : float, optional
            The logs' step, s, to round the true delay (default: not rounded).
        duration : float, optional
            The flights' length, s, for the average battery sag.

        Returns
        -------
        dict
            For each of ``F_max, drag, I, lag, com_offset, delay``: a tuple
            ``(estimate, standard error, truth, z)`` with ``z = (estimate -
            truth) / standard error`` (nan for the delay).

        Raises
        ------
        ValueError
            If ``truth`` is not a Vehicle.
        """
        if not isinstance(truth, Vehicle):
            raise ValueError(f"compare needs a Vehicle, got {type(truth).__name__}")
        p = truth.params
        g1, g2 = truth.thrust_gain
        F_max = float(p.F_max) if p.F_max is not None else float("nan")  # a Vehicle always has one
        true = {"F_max": F_max * 0.5 * (g1 + g2) * (1.0 - truth.battery_sag * float(duration) / 2),
                "drag": float(p.drag), "I": float(p.I), "lag": float(p.lag),
                "com_offset": truth.com_offset + float(p.l) * (g2 - g1) / (g1 + g2),
                "delay": truth.delay if dt is None else math.ceil(truth.delay / dt - 1e-9) * dt}
        rows = {}
        for name, value in true.items():
            est = self.estimates[name]
            sd = self.standard_errors.get(name, float("nan"))
            rows[name] = (est, sd, value, (est - value) / sd if name != "delay" and sd > 0 else float("nan"))
        return rows


def _check_logs(logs) -> list:
    if not isinstance(logs, (list, tuple)) or not logs or not all(isinstance(lg, FlightLog) for lg in logs):
        raise ValueError("identify needs a non-empty list of FlightLog")
    return list(logs)


def _fit(data: _Data, lag_grid: np.ndarray, max_delay: int) -> tuple:
    """Variable projection over (lag, delay): the best lag, delay, margin and (lag, cost) at every delay."""
    dt = data.dt
    lagged = [flown_inputs(u, dt, lag_grid, 0) for u in data.u]  # (L, K, 2) per flight

    def shifted(arr, d):
        return np.concatenate([np.repeat(arr[:1], min(d, len(arr)), axis=0), arr[:max(len(arr) - d, 0)]])

    costs = np.full((max_delay + 1, lag_grid.size), np.inf)
    for d in range(max_delay + 1):
        for i in range(lag_grid.size):
            costs[d, i] = _cost(data, [shifted(lagged[f][i], d) for f in range(len(data.u))])[0]
    # The delay is chosen on the costs with the lag refined for every delay, not on the grid: with a
    # grid coarser than the lag's cost valley, the grid point nearest the valley's floor can lie
    # nearer for a wrong delay (whose best lag trades a step of delay against a shorter lag) and win.
    refined = [_refine_lag(data, lag_grid, costs[d], d, 12) for d in range(max_delay + 1)]
    best_by_delay = np.array([c for _, c in refined])
    d_best = int(np.argmin(best_by_delay))
    neighbours = [best_by_delay[j] for j in (d_best - 1, d_best + 1) if 0 <= j <= max_delay]
    margin = float(min(neighbours) - best_by_delay[d_best]) if neighbours else float("inf")
    lag, _ = _refine_lag(data, lag_grid, costs[d_best], d_best, 30)
    return lag, d_best, margin, refined


def _refine_lag(data: _Data, lag_grid: np.ndarray, grid_costs: np.ndarray, delay: int,
                iterations: int) -> tuple:
    """Golden-section search of the lag around the best grid point at one delay: (lag, its cost)."""
    dt = data.dt
    i_best = int(np.argmin(grid_costs))

    def cost_at(lag):
        return _cost(data, [flown_inputs(u, dt, lag, delay) for u in data.u])[0]

    lo = lag_grid[max(i_best - 1, 0)]
    hi = lag_grid[min(i_best + 1, lag_grid.size - 1)]
    golden = (math.sqrt(5) - 1) / 2
    a, b = lo, hi
    c1, c2 = b - golden * (b - a), a + golden * (b - a)
    f1, f2 = cost_at(c1), cost_at(c2)
    for _ in range(iterations):
        if f1 < f2:
            b, c2, f2 = c2, c1, f1
            c1 = b - golden * (b - a)
            f1 = cost_at(c1)
        else:
            a, c1, f1 = c1, c2, f2
            c2 = a + golden * (b - a)
            f2 = cost_at(c2)
    lag = 0.5 * (a + b)
    cost = cost_at(lag)
    if lag_grid[i_best] == 0.0 and grid_costs[i_best] <= cost:
        return 0.0, float(grid_costs[i_best])
    if grid_costs[i_best] < cost:  # the refinement never does worse than the grid
        return float(lag_grid[i_best]), float(grid_costs[i_best])
    return float(lag), float(cost)


def _estimate(data: _Data, lag: float, delay: int) -> tuple:
    """Estimates of theta, their covariance with the lag's, the residual sds and the count at (lag, delay)."""
    dt = data.dt
    flown = [flown_inputs(u, dt, lag, delay) for u in data.u]
    Ayz, byz, Aphi, bphi = _regressors(data, flown)
    tyz, ryz = _solve(Ayz, byz)
    tphi, rphi = _solve(Aphi, bphi)
    s_yz = math.sqrt(ryz / max(byz.size - 3, 1))
    s_phi = math.sqrt(rphi / max(bphi.size - 3, 1))
    # Jacobian of the weighted model in (theta1, theta2, theta3, lag); lag's column by a central difference
    h = max(1e-4, 0.01 * lag)
    lo, hi = max(lag - h, 0.0), lag + h

    def model(lag_):
        A1, _, A2, _ = _regressors(data, [flown_inputs(u, dt, lag_, delay) for u in data.u])
        return A1 @ tyz, A2 @ tphi

    (m1_hi, m2_hi), (m1_lo, m2_lo) = model(hi), model(lo)
    d_yz, d_phi = (m1_hi - m1_lo) / (hi - lo), (m2_hi - m2_lo) / (hi - lo)
    J = np.zeros((byz.size + bphi.size, 5))
    J[:byz.size, :2] = Ayz / s_yz
    J[byz.size:, 2:4] = Aphi / s_phi
    J[:byz.size, 4] = d_yz / s_yz
    J[byz.size:, 4] = d_phi / s_phi
    cov = np.linalg.inv(J.T @ J)
    theta = np.array([tyz[0], tyz[1], tphi[0], tphi[1]])
    return theta, cov, np.array([s_yz, s_phi]), int(bphi.size)


def _physical(theta: np.ndarray, cov: np.ndarray, lag: float, mass: float, l: float, F_nom: float) -> tuple:
    t1, t2, t3, t4 = theta
    values = np.array([mass * F_nom * t1, mass * t2, l * mass * t1 / t3, lag, -l * t4 / t3])
    # delta method: gradient of each physical value in (theta1, theta2, theta3, theta4, lag)
    G = np.array([
        [mass * F_nom, 0, 0, 0, 0],
        [0, mass, 0, 0, 0],
        [l * mass / t3, 0, -l * mass * t1 / t3**2, 0, 0],
        [0, 0, 0, 0, 1],
        [0, 0, l * t4 / t3**2, -l / t3, 0],
    ])
    sd = np.sqrt(np.diag(G @ cov @ G.T))
    return values, sd


def identify(logs: Sequence[FlightLog], mass: float, nominal: Optional[Params] = None, *,
             source: str = "true", accel_noise=(0.2, 2.0), window: float = 0.1,
             lag_grid=None, max_delay: float = 0.06, n_bootstrap: int = 0, seed: int = 0) -> Identification:
    """Fit the nominal model's ``F_max, drag, I``, lag and delay to flight logs, with uncertainties.

    Parameters
    ----------
    logs : sequence of FlightLog
        Flights with commands in the nominal model's newtons (as
        :func:`quad2d.reality.record_logs` gives them), all of one ``dt``.
    mass : float
        The weighed mass, kg (known: see the module docstring on identifiability).
    nominal : Params, optional
        The nominal model, for ``l``, ``g`` and the nominal ``F_max`` the
        commands are in (default :meth:`quad2d.Params.realistic`).
    source : {"true", "measured"}, optional
        Accelerations from the true states plus noise, or from the sensors
        smoothed (module docstring).
    accel_noise : (float, float), optional
        ``source="true"``: standard deviation of the noise added to the linear
        (m/s^2) and angular (rad/s^2) accelerations.
    window : float, optional
        ``source="measured"``: length of the Savitzky-Golay window, s.
    lag_grid : array_like, optional
        Lag values searched, s (default 0 to 0.1 s in 5 ms steps).
    max_delay : float, optional
        Largest delay searched, s (whole steps from 0).
    n_bootstrap : int, optional
        Bootstrap refits on flights drawn with replacement (0: none).
    seed : int, optional
        Seed of the acceleration noise and of the bootstrap draws.

    Returns
    -------
    Identification
        Estimates, standard errors, bootstrap spread and the identified vehicle.

    Raises
    ------
    ValueError
        On no logs, logs of different steps, a mass that is not a positive
        number, an unknown ``source``, ``"measured"`` without measurements, or
        a bad grid, noise, window or count.

    Examples
    --------
    >>> from quad2d import Params
    >>> from quad2d.reality import Vehicle, record_logs
    >>> import dataclasses
    >>> truth = Vehicle(dataclasses.replace(Params.realistic(), drag=0.05, lag=0.03), delay=0.01)
    >>> fit = identify(record_logs(truth, 2, duration=4.0, dt=0.01), mass=truth.params.m)
    >>> abs(fit.estimates["lag"] - 0.03) < 4 * fit.standard_errors["lag"]
    True
    """
    logs = _check_logs(logs)
    nominal = Params.realistic() if nominal is None else nominal
    if not isinstance(nominal, Params) or nominal.n_vehicles is not None or nominal.F_max is None:
        raise ValueError("nominal must be one vehicle's Params with a rotor limit F_max")
    if not (isinstance(mass, (int, float, np.floating, np.integer)) and not isinstance(mass, bool)
            and math.isfinite(float(mass)) and float(mass) > 0):
        raise ValueError(f"mass must be a finite positive number of kg, got {mass!r}")
    if source not in ("true", "measured"):
        raise ValueError(f"source must be 'true' or 'measured', got {source!r}")
    noise = np.asarray(accel_noise, dtype=float)
    if noise.shape != (2,) or not np.all(np.isfinite(noise)) or np.any(noise <= 0):
        raise ValueError(f"accel_noise must be two positive numbers (m/s^2, rad/s^2), got {accel_noise!r}")
    if not (isinstance(window, (int, float)) and math.isfinite(window) and window > 0):
        raise ValueError(f"window must be a positive number of seconds, got {window!r}")
    dt = logs[0].dt
    grid = np.arange(0.0, 0.1 + 1e-12, 0.005) if lag_grid is None else np.asarray(lag_grid, dtype=float)
    if grid.ndim != 1 or grid.size < 3 or not np.all(np.isfinite(grid)) or np.any(grid < 0) \
            or np.any(np.diff(grid) <= 0):
        raise ValueError("lag_grid must be at least 3 increasing lags >= 0 s")
    if not (isinstance(max_delay, (int, float)) and math.isfinite(max_delay) and 0 <= max_delay <= 0.5):
        raise ValueError(f"max_delay must be a number of seconds in [0, 0.5], got {max_delay!r}")
    if not (isinstance(n_bootstrap, (int, np.integer)) and 0 <= n_bootstrap <= 1000):
        raise ValueError(f"n_bootstrap must be an integer in [0, 1000], got {n_bootstrap!r}")
    rng = np.random.default_rng(seed)
    assert nominal.F_max is not None
    mass, l, g, F_nom = float(mass), float(nominal.l), float(nominal.g), float(nominal.F_max)
    max_steps = int(math.floor(max_delay / dt + 1e-9))

    def run(subset: list) -> tuple:
        data = _prepare(subset, g, source, noise, window, rng)
        lag, delay, margin, by_delay = _fit(data, grid, max_steps)
        theta, cov, sigma, n = _estimate(data, lag, delay)
        values, sd = _physical(theta, cov, lag, mass, l, F_nom)
        # the lag-delay trade-off: the other whole-step delays, weighted by their likelihood relative to
        # the best one's, add their estimates' spread about the chosen ones to the variances
        costs = np.array([c for _, c in by_delay])
        weights = np.exp(-0.5 * (costs - costs[delay]))
        var, total = sd**2, 1.0
        for d, (lag_d, _) in enumerate(by_delay):
            if d == delay or weights[d] < 1e-12:
                continue
            theta_d, cov_d, *_ = _estimate(data, lag_d, d)
            values_d, sd_d = _physical(theta_d, cov_d, lag_d, mass, l, F_nom)
            var = var + weights[d] * (sd_d**2 + (values_d - values) ** 2)
            total += weights[d]
        sd = np.sqrt(var / total)
        return values, sd, theta, cov, sigma, n, delay, margin

    values, sd, theta, cov, sigma, n, delay, margin = run(logs)
    boot = None
    if n_bootstrap:
        draws = []
        for _ in range(int(n_bootstrap)):
            pick = rng.integers(0, len(logs), len(logs))
            v, *_rest, d, _m = run([logs[i] for i in pick])
            draws.append(np.r_[v, d * dt])
        spread = np.std(np.array(draws), axis=0, ddof=1)
        boot = dict(zip((*PARAMETERS, "delay"), map(float, spread)))
    estimates = dict(zip(PARAMETERS, map(float, values)))
    estimates["delay"] = delay * dt
    errors = dict(zip(PARAMETERS, map(float, sd)))
    body = dataclasses.replace(nominal, m=mass, F_max=estimates["F_max"], drag=max(estimates["drag"], 0.0),
                               I=estimates["I"], lag=max(estimates["lag"], 0.0))
    vehicle = Vehicle(body, delay=estimates["delay"])
    return Identification(estimates=estimates, standard_errors=errors, bootstrap_sd=boot, theta=theta,
                          covariance=cov, sigma=sigma, delay_margin=margin, vehicle=vehicle, n_samples=n)
