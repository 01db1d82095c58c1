"""What lies between a command and the thrust: a transport delay and the rotors' lag.

:func:`quad2d.simulate` passes every command through :class:`Actuators` when
``delay > 0`` or ``params.lag > 0`` (and not at all otherwise, so runs without
them are unchanged bit for bit):

1. **Delay** ``tau_d`` (s): the command computed at ``t`` reaches the rotors at
   ``t + tau_d`` (sensing, computing and communication latency).  Over the
   step that starts at ``t_i`` the rotors get the latest command computed at
   or before ``t_i - tau_d``; before any command is that old they get the
   first one (the vehicle is taken to have been commanded so before the run).
   On a grid whose step divides ``tau_d`` the delay is exact; otherwise a
   command waits for the first sample after it arrives, i.e. the delay is
   rounded up to whole steps.
2. **Lag** ``tau_F = params.lag`` (s): each rotor's thrust follows its
   (delayed) command through ``dF/dt = (F_cmd - F) / tau_F``.  With the
   command held over a step of length ``h`` this is solved exactly,

       F(t_i + h) = F_cmd + (F(t_i) - F_cmd) e^{-h / tau_F},

   and the step is flown with the thrust's average over it,
   ``F_cmd + (F(t_i) - F_cmd) (tau_F / h) (1 - e^{-h / tau_F})``, which gives the
   exact impulse of the lagging thrust over the step.  The rotors start at the
   first command (spinning as asked at ``t0``).  Because ``u1 = F1 + F2`` and
   ``u2 = F1 - F2`` are linear in the thrusts, lagging both rotors by the same
   ``tau_F`` lags ``u1`` and ``u2`` alike.

Both keep the thrusts within the rotor limits: a delayed command is one that
was within them, and a lagging thrust is an average of such commands.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

__all__ = ["Actuators", "check_delay"]


def check_delay(delay) -> float:
    """Return an input delay as a float, s, or raise unless it is a finite number >= 0.

    Parameters
    ----------
    delay : float
        Input delay, s.

    Returns
    -------
    float

    Examples
    --------
    >>> check_delay(0.02)
    0.02
    """
    ok = isinstance(delay, (int, float, np.integer, np.floating)) and not isinstance(delay, (bool, np.bool_))
    if ok:
        delay = float(delay)
        ok = math.isfinite(delay) and delay >= 0.0
    if not ok:
        raise ValueError(f"delay must be a finite number of seconds >= 0, got {delay!r}")
    return delay


class Actuators:
    """The delay line and the rotors' lag of one run.

    Parameters
    ----------
    delay : float
        Input delay, s (>= 0).
    lag : float or ndarray, shape (N,)
        Thrust time constant(s), s (>= 0; 0: instant thrust).
    t0 : float
        Start of the run, s.

    Examples
    --------
    A 0.1 s lag and a step command: after one time constant the thrust has
    made 63 % of the step.

    >>> a = Actuators(delay=0.0, lag=0.1, t0=0.0)
    >>> _ = a.applied(0.0, 0.01, [0.0, 0.0])  # the rotors start at the first command
    >>> for k in range(1, 11):
    ...     _ = a.applied(0.01 * k, 0.01 * (k + 1), [1.0, 0.0])
    >>> round(float(a.thrust[0]), 3)
    0.632
    """

    def __init__(self, delay: float, lag, t0: float):
        self.delay = check_delay(delay)
        self.lag = np.asarray(lag, dtype=float)
        self.t0 = float(t0)
        self._queue: deque = deque()
        self.thrust: np.ndarray | None = None  # the lagged input [u1, u2] now, N

    def _delayed(self, t: float, command: np.ndarray) -> np.ndarray:
        self._queue.append((t, command))
        if self.delay == 0.0:
            return self._queue.popleft()[1]
        due = t - self.delay
        slack = 1e-9 * max(abs(t), 1.0)  # times on a grid carry rounding
        while len(self._queue) > 1 and self._queue[1][0] <= due + slack:
            self._queue.popleft()
        return self._queue[0][1]

    def applied(self, t: float, t_next: float, command) -> np.ndarray:
        """The input the rotors give over the step from ``t`` to ``t_next``.

        Call once per sample, in time order.

        Parameters
        ----------
        t : float
            Start of the step, s.
        t_next : float
            Its end, s (equal to ``t`` at the last sample: the thrust at ``t``).
        command : array_like, shape (2,) or (N, 2)
            The command computed at ``t`` (within the rotor limits), N.

        Returns
        -------
        ndarray, shape (2,) or (N, 2)
            ``[u1, u2]`` flown over the step, N.
        """
        target = self._delayed(t, np.array(command, dtype=float))
        if not np.any(self.lag > 0.0):
            return target
        if self.thrust is None:
            self.thrust = target.copy()
        lag = self.lag[..., None] if self.lag.ndim else self.lag
        h = t_next - t
        with np.errstate(divide="ignore", invalid="ignore"):
            decay = np.where(lag > 0.0, np.exp(-h / np.where(lag > 0.0, lag, 1.0)), 0.0)
            # a rotor without lag flies its command: the gap to it counts for nothing
            mean = np.where(lag > 0.0, (1.0 - decay) * np.where(lag > 0.0, lag, 1.0) / h, 0.0) if h > 0 else 0.0
        gap = self.thrust - target
        flown = target + gap * mean if h > 0 else np.where(lag > 0.0, self.thrust, target)
        self.thrust = target + gap * decay
        return flown
