"""The frequency-domain view of a feedback loop: loop gain, margins, sensitivity, delay margin.

Cut a feedback loop at one point and send a sinusoid ``e^{j w t}`` in: it comes
back, once round the loop, multiplied by the loop gain ``L(j w)``.  The loop
is in trouble where ``L(j w)`` comes near ``-1`` (the signal returns
inverted, as strong as it left): the closed loop ``1 / (1 + L)`` (the
sensitivity ``S``) is large there.  The classical distances from ``-1``:

* **phase margin** ``PM = pi + arg L(j w_c)`` at the gain crossover ``w_c``
  where ``|L| = 1``: the extra phase lag that would make the loop oscillate;
* **gain margin** ``GM = 1 / |L(j w_p)|`` at the phase crossover ``w_p`` where
  ``arg L = -pi``: the gain factor that would (infinite if there is none);
* **sensitivity peak** ``M_s = max |S(j w)|``: ``1 / M_s`` is the closest
  ``L`` comes to ``-1``; 1.2-2 is good practice;
* **delay margin** ``PM / w_c``, s: a pure delay ``e^{-s tau}`` lags by
  ``w tau`` rad at ``w`` and changes no gain, so it destabilises the loop once
  ``w_c tau`` eats the phase margin (the smallest over all crossovers).

With several inputs (the loop cut at both rotor commands at once, as a delay
in the whole actuator path acts) the loop gain is a 2x2 matrix ``L(s) = K
(s I_n - A)^-1 B`` for a state feedback ``du = -K dx`` (``I_n`` the identity);
a delay ``tau`` on both inputs makes ``det(I_2 + e^{-s tau} L(s)) = 0`` on the
imaginary axis when an eigenvalue ``lambda`` of ``L(j w)`` has ``|lambda| = 1``
and ``arg lambda - w tau = -pi``: :func:`delay_margin`.  Cut at one input
channel only, with the others closed, the loop is a scalar
(:func:`channel_loop`), and :func:`channel_margins` gives its phase margin and
the interval of gains it tolerates.  For LQR with a diagonal input weight
``R`` these are guaranteed (Safonov and Athans 1977): the return difference
satisfies ``(I + L)^H R (I + L) >= R`` on the imaginary axis, so each channel
has ``|1 + L_i(j w)| >= 1``: a phase margin of at least 60 degrees and a gain
margin of ``[1/2, inf)``.

Loop gains are callables ``L(s)`` on complex arrays (NumPy only);
:func:`pd_cascade_loops` gives the two loops of :class:`quad2d.control.CascadedPD`
and :func:`feedback_gain` linearises any controller to its ``K``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._checks import check_params
from .params import Params

__all__ = [
    "Margins",
    "margins",
    "pd_cascade_loops",
    "feedback_gain",
    "input_loop",
    "delay_margin",
    "channel_loop",
    "gain_interval",
    "ChannelMargins",
    "channel_margins",
    "OMEGA",
]

#: Default frequency grid, rad/s: 1e-2 to 1e4, 1000 points a decade.
OMEGA = np.logspace(-2, 4, 6001)


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain.

    Attributes
    ----------
    crossover : float
        Gain crossover frequency ``w_c`` (``|L| = 1``), rad/s (the lowest if several).
    phase_margin : float
        ``pi + arg L(j w_c)``, rad (the smallest over the crossovers).
    gain_margin : float
        ``1 / |L(j w_p)|`` at the phase crossover, a ratio (``inf`` if the
        phase never reaches ``-pi``).
    phase_crossover : float
        ``w_p``, rad/s (``nan`` if none).
    sensitivity_peak : float
        ``M_s = max |1 / (1 + L(j w))|`` over the grid.
    peak_frequency : float
        Where it is reached, rad/s.
    delay_margin : float
        Smallest ``PM_i / w_i`` over the gain crossovers, s.
    """

    crossover: float
    phase_margin: float
    gain_margin: float
    phase_crossover: float
    sensitivity_peak: float
    peak_frequency: float
    delay_margin: float


def _crossings(omega: np.ndarray, f: Callable, values: np.ndarray) -> list[float]:
    """Frequencies where ``values`` (= f(omega)) changes sign, refined by bisection on f."""
    from scipy.optimize import brentq

    idx = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)
    return [brentq(f, omega[i], omega[i + 1], xtol=1e-14, rtol=1e-13) for i in idx]


def margins(L: Callable, omega=None) -> Margins:
    """Gain, phase and delay margins and the sensitivity peak of a loop gain.

    Parameters
    ----------
    L : callable
        ``L(s)`` for complex ``s`` (a NumPy array), the loop gain of a single
        loop (stable when closed, with no open-loop poles in the right half
        plane, as here).
    omega : array_like, optional
        Increasing frequency grid, rad/s, wide enough to hold the crossovers
        (default :data:`OMEGA`); crossings are refined between grid points.

    Returns
    -------
    Margins

    Raises
    ------
    ValueError
        If ``|L|`` never crosses 1 on the grid.

    Examples
    --------
    An integrator with a lag, ``L = 100 / (s (s + 10))``: it crosses over near
    7.9 rad/s with a phase margin of about 52 degrees.

    >>> m = margins(lambda s: 100 / (s * (s + 10)))
    >>> round(m.crossover, 2), round(math.degrees(m.phase_margin), 1)
    (7.86, 51.8)
    """
    omega = OMEGA if omega is None else np.asarray(omega, dtype=float)
    Lw = L(1j * omega)
    log_gain = np.log(np.abs(Lw))
    crossovers = _crossings(omega, lambda w: math.log(abs(L(1j * w))), log_gain)
    if not crossovers:
        raise ValueError("the loop gain never crosses |L| = 1 on the frequency grid: widen omega")
    # phase unwrapped along the grid, so the phase crossover is where it passes -pi
    phase = np.unwrap(np.angle(Lw))

    def phase_at(w):
        i = min(int(np.searchsorted(omega, w)), omega.size - 1)
        p = np.angle(L(1j * w))
        return p + 2 * math.pi * round((phase[i] - p) / (2 * math.pi))

    pms = [math.pi + phase_at(w) for w in crossovers]
    phase_cross = _crossings(omega, lambda w: phase_at(w) + math.pi, phase + math.pi)
    if phase_cross:
        w_p = min(phase_cross, key=lambda w: 1.0 / abs(L(1j * w)))
        gm = 1.0 / abs(L(1j * w_p))
    else:
        w_p, gm = math.nan, math.inf
    S = np.abs(1.0 / (1.0 + Lw))
    k = int(np.argmax(S))
    delays = [pm / w for pm, w in zip(pms, crossovers) if pm > 0]
    return Margins(
        crossover=float(crossovers[0]),
        phase_margin=float(min(pms)),
        gain_margin=float(gm),
        phase_crossover=float(w_p),
        sensitivity_peak=float(S[k]),
        peak_frequency=float(omega[k]),
        delay_margin=float(min(delays)) if delays else 0.0,
    )


def pd_cascade_loops(controller) -> dict:
    """The loops of the PD cascade about hover, each cut on its own.

    From chapter 7's laws linearised at hover (``phi_ddot = (l / I) u2``,
    ``y_ddot = -g phi``, ``z_ddot = du1 / m``):

    * ``"attitude"``: cut at ``u2``, ``L = (l / I)(kd_phi s + kp_phi) / s^2``;
    * ``"position"``: the sideways loop cut at ``phi_des``, with the attitude
      loop closed, ``L = (kd_y s + kp_y) / s^2 * T_att(s)``, where
      ``T_att = w_a^2 / (s^2 + 2 zeta_a w_a s + w_a^2)`` is how the attitude
      follows its demand (the rate damping acts on the measured rate);
    * ``"height"``: cut at ``u1``, ``L = (kd_z s + kp_z) / s^2``.

    Parameters
    ----------
    controller : quad2d.control.CascadedPD
        Gives the gains and the vehicle.

    Returns
    -------
    dict of str to callable
        ``L(s)`` for each loop.

    Examples
    --------
    >>> from quad2d.control import CascadedPD
    >>> loops = pd_cascade_loops(CascadedPD())
    >>> sorted(loops)
    ['attitude', 'height', 'position']
    """
    from .control import CascadedPD

    if not isinstance(controller, CascadedPD):
        raise ValueError(f"controller must be a quad2d.control.CascadedPD, got {type(controller).__name__}")
    c, p = controller, controller.params
    l_over_I = p.l / p.I  # rad/s^2 per N of u2
    wa, za = c.omega_att, c.zeta_att

    def attitude(s):
        return l_over_I * (c.kd_phi * s + c.kp_phi) / s**2

    def follow(s):
        return wa**2 / (s**2 + 2 * za * wa * s + wa**2)

    def position(s):
        return (c.kd_y * s + c.kp_y) / s**2 * follow(s)

    def height(s):
        return (c.kd_z * s + c.kp_z) / s**2

    return {"attitude": attitude, "position": position, "height": height}


def feedback_gain(controller, params: Params, x_eq=None, step: float = 1e-6) -> np.ndarray:
    """The linear state feedback ``du = -K dx`` a controller applies near a hover point.

    Central differences of ``controller(0, x)`` about ``x_eq`` (exact, to
    rounding, for a linear law such as :class:`quad2d.control.LQR`).

    Parameters
    ----------
    controller : callable
        A policy ``u = controller(t, x)``; it must not limit its command near
        ``x_eq`` (rotor limits well away from hover).
    params : Params
        The vehicle (one vehicle's parameters).
    x_eq : array_like, shape (6,), optional
        The hover state (the controller's target), default the origin.
    step : float, optional
        Difference step, in the state's units.

    Returns
    -------
    ndarray, shape (2, 6)
        ``K = -du/dx``, N per unit of each state component.

    Examples
    --------
    >>> from quad2d.control import LQR
    >>> lqr = LQR(Params.realistic())
    >>> bool(np.allclose(feedback_gain(lqr, Params.realistic()), lqr.K))
    True
    """
    check_params(params)
    x_eq = np.zeros(6) if x_eq is None else np.asarray(x_eq, dtype=float)
    K = np.empty((2, 6))
    for j in range(6):
        dx = np.zeros(6)
        dx[j] = step
        K[:, j] = -(np.asarray(controller(0.0, x_eq + dx)) - np.asarray(controller(0.0, x_eq - dx))) / (2 * step)
    return K


def input_loop(A, B, K) -> Callable:
    """The loop gain cut at the plant input: ``L(s) = K (s I_n - A)^-1 B``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    K : array_like, shape (k, n)
        The feedback ``du = -K dx``.

    Returns
    -------
    callable
        ``L(s)`` for a complex array ``s`` of shape (m,): shape (m, k, k).

    Examples
    --------
    >>> L = input_loop([[0.0]], [[1.0]], [[2.0]])  # x_dot = u, u = -2 x: L = 2 / s
    >>> complex(L(np.array([2j]))[0, 0, 0])
    -1j
    """
    A, B, K = (np.asarray(a, dtype=float) for a in (A, B, K))
    n = A.shape[0]

    def L(s):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        M = s[:, None, None] * np.eye(n) - A
        return K @ np.linalg.solve(M, np.broadcast_to(B, (s.size, *B.shape)))

    return L


def delay_margin(A, B, K, omega=None) -> tuple[float, float]:
    """The smallest delay on all inputs at once that destabilises ``du = -K dx``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    K : array_like, shape (k, n)
        A stabilising feedback (``A - B K`` stable).
    omega : array_like, optional
        Frequency grid, rad/s (default :data:`OMEGA`).

    Returns
    -------
    tau : float
        The delay margin, s.
    omega : float
        The frequency the loop then oscillates at, rad/s.

    Raises
    ------
    ValueError
        If no eigenvalue of ``L(j w)`` crosses the unit circle on the grid.

    Examples
    --------
    ``x_dot = u, u = -2 x``: ``L = 2 / s`` crosses at 2 rad/s with 90 degrees
    of margin, so ``tau = (pi / 2) / 2``.

    >>> tau, w = delay_margin([[0.0]], [[1.0]], [[2.0]])
    >>> round(tau, 6), round(w, 6)
    (0.785398, 2.0)
    """
    from scipy.optimize import brentq

    omega = OMEGA if omega is None else np.asarray(omega, dtype=float)
    L = input_loop(A, B, K)
    k = np.asarray(B).shape[1]
    best = (math.inf, math.nan)

    def gains(w):
        return np.sort(np.abs(np.linalg.eigvals(L(np.array([1j * w]))[0])))

    g = np.array([gains(w) for w in omega])  # (m, k), sorted magnitudes
    for i in range(k):
        f = g[:, i] - 1.0
        for j in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            w = brentq(lambda v: gains(v)[i] - 1.0, omega[j], omega[j + 1], xtol=1e-14, rtol=1e-13)
            lam = np.linalg.eigvals(L(np.array([1j * w]))[0])
            lam = lam[np.argmin(np.abs(np.abs(lam) - 1.0))]
            tau = np.remainder(np.angle(lam) + math.pi, 2 * math.pi) / w  # arg(lam) - w tau = -pi (mod 2 pi)
            if tau < best[0]:
                best = (float(tau), float(w))
    if not math.isfinite(best[0]):
        raise ValueError("no eigenvalue of the loop gain crosses |lambda| = 1 on the frequency grid: widen omega")
    return best


def channel_loop(A, B, K, channel: int) -> Callable:
    """The scalar loop gain cut at one input channel, the other channels closed.

    ``L_i(s) = k_i (s I_n - A + sum_{j != i} b_j k_j)^-1 b_i``, with ``b_j`` the
    columns of ``B`` and ``k_j`` the rows of ``K`` (``du = -K dx``).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    K : array_like, shape (k, n)
    channel : int
        Which input is cut, 0 to k - 1 (here 0 for ``u1``, 1 for ``u2``).

    Returns
    -------
    callable
        ``L_i(s)`` for a complex array ``s`` of shape (m,): shape (m,).

    Examples
    --------
    With one input the channel loop is the loop gain: ``x_dot = u, u = -2 x``.

    >>> complex(channel_loop([[0.0]], [[1.0]], [[2.0]], 0)(np.array([2j]))[0])
    -1j
    """
    A, B, K = (np.asarray(a, dtype=float) for a in (A, B, K))
    k = B.shape[1]
    if not (isinstance(channel, (int, np.integer)) and 0 <= channel < k):
        raise ValueError(f"channel must be an input index from 0 to {k - 1}, got {channel!r}")
    others = [j for j in range(k) if j != channel]
    A_i = A - B[:, others] @ K[others, :]
    L = input_loop(A_i, B[:, [channel]], K[[channel], :])

    def L_i(s):
        return L(s)[:, 0, 0]

    return L_i


def gain_interval(L: Callable, omega=None) -> tuple[float, float]:
    """The factors ``g`` by which a stable loop's gain can be scaled, ``L -> g L``, and stay stable.

    The closed loop ``1 + g L(s) = 0`` can only lose stability where a root
    crosses the imaginary axis, at ``L(j w) = -1/g``: where ``L`` crosses the
    negative real axis.  The interval around ``g = 1`` is bounded by the
    nearest such ``1 / |L(j w)|`` below and above 1.

    Parameters
    ----------
    L : callable
        ``L(s)`` for a complex array ``s``, shape (m,); stable when closed with ``g = 1``.
    omega : array_like, optional
        Frequency grid, rad/s (default :data:`OMEGA`); crossings are refined between points.

    Returns
    -------
    low, high : float
        The loop is stable for every ``g`` in ``(low, high)`` (``low`` 0 or
        ``high`` inf if nothing bounds it on the grid).

    Examples
    --------
    ``L = 8 / (s + 1)^3`` crosses the negative real axis at ``-1``, at
    ``sqrt 3`` rad/s: any gain below 1 is stable, none above.

    >>> low, high = gain_interval(lambda s: 8 / (s + 1) ** 3)
    >>> low, round(high, 9)
    (0.0, 1.0)
    """
    omega = OMEGA if omega is None else np.asarray(omega, dtype=float)
    values = L(1j * omega)
    crossings = _crossings(omega, lambda w: float(np.imag(L(np.array([1j * w]))[0])), np.imag(values))
    found = [complex(L(np.array([1j * w]))[0]) for w in crossings]
    try:  # the crossing at w = 0 of a loop without integrators, where L(0) is real
        with np.errstate(all="ignore"):
            at_zero = complex(np.asarray(L(np.array([0j]))).ravel()[0])
        if np.isfinite(at_zero) and at_zero != 0:
            found.append(complex(at_zero.real, 0.0))
    except (np.linalg.LinAlgError, ZeroDivisionError):
        pass  # a pole at s = 0: |L| is infinite there, no finite gain to cross
    low, high = 0.0, math.inf
    for value in found:
        if value.real < 0.0:
            g = 1.0 / abs(value)
            if g < 1.0:
                low = max(low, g)
            else:
                high = min(high, g)
    return low, high


@dataclass(frozen=True)
class ChannelMargins:
    """Margins of the loop cut at one input channel (:func:`channel_margins`).

    Attributes
    ----------
    channel : int
        The input cut.
    crossover : float
        The gain crossover (``|L_i| = 1``) where the phase margin is smallest, rad/s.
    phase_margin : float
        Smallest ``|arg(-L_i(j w_c))|`` over the gain crossovers, rad: the
        phase, lead or lag, the channel tolerates.
    gain_low, gain_high : float
        The channel is stable for gain factors in ``(gain_low, gain_high)``
        (:func:`gain_interval`): ``gain_low`` is the downward gain margin.
    return_difference : float
        ``min |1 + L_i(j w)|`` over the grid: the closest ``L_i`` comes to ``-1``.
    """

    channel: int
    crossover: float
    phase_margin: float
    gain_low: float
    gain_high: float
    return_difference: float


def channel_margins(A, B, K, omega=None) -> list[ChannelMargins]:
    """Phase margin and gain interval of a state feedback, loop cut at each input channel in turn.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    K : array_like, shape (k, n)
        A stabilising feedback ``du = -K dx``.
    omega : array_like, optional
        Frequency grid, rad/s (default :data:`OMEGA`).

    Returns
    -------
    list of ChannelMargins
        One per input channel, in order.

    Raises
    ------
    ValueError
        If a channel's ``|L_i|`` never crosses 1 on the grid.

    Examples
    --------
    LQR on ``x_dot = u`` with ``Q = 4``, ``R = 1``: ``K = 2``, ``L = 2 / s``, a
    phase margin of 90 degrees and every gain factor above 0 stable.

    >>> m, = channel_margins([[0.0]], [[1.0]], [[2.0]])
    >>> round(math.degrees(m.phase_margin), 6), m.gain_low, m.gain_high
    (90.0, 0.0, inf)
    """
    omega = OMEGA if omega is None else np.asarray(omega, dtype=float)
    out = []
    for i in range(np.asarray(B).shape[1]):
        L = channel_loop(A, B, K, i)
        values = L(1j * omega)
        crossovers = _crossings(omega, lambda w: math.log(abs(complex(L(np.array([1j * w]))[0]))),
                                np.log(np.abs(values)))
        if not crossovers:
            raise ValueError(f"the loop cut at channel {i} never crosses |L| = 1 on the frequency grid: widen omega")
        pms = [abs(float(np.angle(-complex(L(np.array([1j * w]))[0])))) for w in crossovers]
        j = int(np.argmin(pms))
        low, high = gain_interval(L, omega)
        out.append(ChannelMargins(channel=i, crossover=float(crossovers[j]), phase_margin=pms[j],
                                  gain_low=low, gain_high=high,
                                  return_difference=float(np.abs(1.0 + values).min())))
    return out
