"""The batched physics with the real world's imperfections: delay line, rotor lag and a real vehicle's effects.

:class:`RealBatch` is a :class:`quad2d.envs.core.QuadBatch` whose :meth:`~RealBatch.advance` flies, per
physics step of ``dt`` (RK4), for each vehicle:

1. the transport delay, on the action: physics step ``n`` flies the action of physics step ``n - d``
   (``d`` = the delay in physics steps, rounded up; before step ``d``, the episode's first action);
2. the rotor commands ``F1_cmd, F2_cmd`` (N) of that delayed action: in the ``"rotors"`` mode its rotor
   fractions; in the ``"rate"`` mode the onboard inner rate loop of :mod:`quad2d.envs.core`, run every
   physics step on the *true* body rate now (then ``F1, F2 = (u1 +- u2) / 2``);
3. the rotor lag ``tau`` (:class:`quad2d.actuators.Actuators`'s exact discretisation): the step is flown with
   ``F_cmd + (F - F_cmd) (tau / dt) (1 - e^{-dt/tau})`` and the thrust ends the step at
   ``F_cmd + (F - F_cmd) e^{-dt/tau}``; the rotors start at the first command of the episode;
4. a real vehicle's effects (:class:`quad2d.reality.Vehicle`): rotor i's thrust is
   ``thrust_gain[i] (1 - battery_sag t)`` times the lagged, delayed thrust (``t`` the time since the
   episode's start at the start of the physics step, s); ``u1 = F1 + F2``, ``u2 = F1 - F2`` of these real
   thrusts; the torque is ``l u2 - com_offset u1`` (N m); the field adds, at every RK4 stage, the quadratic
   drag ``-drag_quadratic |v| v / m`` and the residual's accelerations ``residual(X, u)`` (X the stage's
   (6, N) state, u the (2, N) real inputs), beside the linear drag and the gusts of the nominal model.

The operations are NumPy's elementwise ones on (N,) rows (a user's residual aside), so vehicle i of a batch
of N gives the numbers of a batch of one fed the same commands.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..params import Params
from .core import RATE_MAX, QuadBatch

if TYPE_CHECKING:
    from ..reality import Vehicle

__all__ = ["RealBatch"]


class RealBatch(QuadBatch):
    """N vehicles with delay, rotor lag and a real vehicle's effects (see the module docstring).

    Parameters
    ----------
    n, params, action_mode, dt, substeps
        As for :class:`quad2d.envs.core.QuadBatch` (``params``: the vehicle flown).
    max_delay_steps : int
        Largest delay any episode will have, in physics steps (the length of the delay line).
    vehicle : Vehicle, optional
        The effects to fly (None: none).

    Attributes
    ----------
    lag : ndarray, shape (N,)
        Each vehicle's rotor time constant this episode, s.
    delay_steps : ndarray of int, shape (N,)
        Each vehicle's delay this episode, physics steps.
    thrust : ndarray, shape (N, 2)
        The rotors' lagged thrusts ``F1, F2`` at the end of the last physics step, before gain and sag, N.
    rotor_thrust : ndarray, shape (N, 2)
        The real thrusts ``F1, F2`` flown over the last physics step (after delay, lag, gain and sag), N.
    command : ndarray, shape (N, 2)
        The input ``[u1, u2]`` (N) the last action commanded: in the ``"rotors"`` mode its rotor fractions'
        thrusts; in the ``"rate"`` mode its collective thrust and the mean over the control period of the
        inner loop's ``u2`` (before lag, gain and sag).
    """

    def __init__(self, n: int, params: Params, action_mode: str = "rotors", dt: float = 0.01, substeps: int = 2,
                 max_delay_steps: int = 0, vehicle: "Vehicle | None" = None):
        super().__init__(n, params, action_mode, dt, substeps)
        self.vehicle = vehicle
        self.lag = np.zeros(self.n)
        self.delay_steps = np.zeros(self.n, dtype=np.int64)
        self._line = np.zeros((int(max_delay_steps) + 1, self.n, 2))
        self._steps = np.zeros(self.n, dtype=np.int64)  # physics steps since each episode's start
        self.thrust = np.zeros((self.n, 2))
        self.rotor_thrust = np.zeros((self.n, 2))
        self.command = np.zeros((self.n, 2))
        self._decay, self._mean = np.zeros(self.n), np.zeros(self.n)
        v = vehicle
        self._gain = np.array(v.thrust_gain if v is not None else (1.0, 1.0))
        self._sag = 0.0 if v is None else v.battery_sag
        self._e = 0.0 if v is None else v.com_offset
        self._cq = 0.0 if v is None else v.drag_quadratic
        self._residual = None if v is None else v.residual

    def restart(self, index, lag, delay_steps) -> None:
        """New episodes for the vehicles ``index``: their lag (s) and delay (physics steps); the line emptied.

        Parameters
        ----------
        index : ndarray of int
        lag : ndarray, shape (len(index),)
            Rotor time constants, s (>= 0).
        delay_steps : ndarray of int, shape (len(index),)
            Delays, physics steps, at most the line's length minus one.
        """
        lag = np.asarray(lag, dtype=float)
        self.lag[index] = lag
        self.delay_steps[index] = delay_steps
        self._steps[index] = 0
        on = lag > 0.0
        safe = np.where(on, lag, 1.0)
        decay = np.where(on, np.exp(-self.dt / safe), 0.0)
        self._decay[index] = decay
        self._mean[index] = np.where(on, (1.0 - decay) * safe / self.dt, 0.0)  # tau -> 0: the thrust is the command

    def _commands(self, delayed: np.ndarray, X: np.ndarray) -> tuple:
        """The rotor commands ``F1_cmd, F2_cmd`` (N,) of this physics step from its delayed action (N, 2)."""
        if self.action_mode == "rotors":
            return (delayed[:, 0] + 1.0) * self._half_F_max, (delayed[:, 1] + 1.0) * self._half_F_max
        u1_cmd = (delayed[:, 0] + 1.0) * self._F_max
        u1, u2 = self._rate_input(u1_cmd, delayed[:, 1] * RATE_MAX, X[5])
        return 0.5 * (u1 + u2), 0.5 * (u1 - u2)

    def _accelerations(self, S: np.ndarray, u1, u2, torque) -> np.ndarray:
        """The field ``f(S)`` (6, N) with the vehicle's effects, at one RK4 stage."""
        K = np.empty_like(S)
        K[0:3] = S[3:6]
        a = u1 / self._m
        K[3] = -a * np.sin(S[2])
        K[4] = a * np.cos(S[2]) - self._g
        K[5] = torque / self._I
        if self._has_drag:
            K[3] -= self._k * S[3]
            K[4] -= self._k * S[4]
        if self._cq:
            c = self._cq * np.hypot(S[3], S[4]) / self._m
            K[3] -= c * S[3]
            K[4] -= c * S[4]
        if self.d is not None:
            K[3] += self.d[:, 0] / self._m
            K[4] += self.d[:, 1] / self._m
            K[5] += self.d[:, 2] / self._I
        if self._residual is not None:
            r = np.asarray(self._residual(S.copy(), np.stack([u1, u2])), dtype=float)
            if r.shape != (3, self.n) or not np.all(np.isfinite(r)):
                raise ValueError(f"the vehicle's residual(X, u) must return finite accelerations of shape "
                                 f"(3, {self.n}), got shape {r.shape}")
            K[3:6] += r
        return K

    def advance(self, action: np.ndarray) -> None:
        """Apply one (checked) action per vehicle for one control period, through delay, lag and the vehicle.

        Parameters
        ----------
        action : ndarray, shape (N, 2)
            Actions in [-1, 1] (see :data:`quad2d.envs.core.ACTION_MODES`).
        """
        X = self._X
        dt = self.dt
        h, s = 0.5 * dt, dt / 6.0
        columns = np.arange(self.n)
        length = self._line.shape[0]
        rate = self.action_mode == "rate"
        loop_u2 = np.zeros(self.n)
        l = self.nominal.l
        for _ in range(self.substeps):
            n = self._steps
            self._line[n % length, columns] = action
            delayed = self._line[np.maximum(n - self.delay_steps, 0) % length, columns]
            F1c, F2c = self._commands(delayed, X)
            if rate:
                loop_u2 += F1c - F2c
            target = np.stack([F1c, F2c], axis=-1)
            first = n == 0
            self.thrust[first] = target[first]
            gap = self.thrust - target
            flown = target + gap * self._mean[:, None]
            self.thrust = target + gap * self._decay[:, None]
            if self._sag:
                flown = flown * (1.0 - self._sag * (n * dt))[:, None]
            F = self._gain * flown
            self.rotor_thrust = F
            u1, u2 = F[:, 0] + F[:, 1], F[:, 0] - F[:, 1]
            torque = l * u2 - self._e * u1 if self._e else l * u2
            k1 = self._accelerations(X, u1, u2, torque)
            k2 = self._accelerations(X + h * k1, u1, u2, torque)
            k3 = self._accelerations(X + h * k2, u1, u2, torque)
            k4 = self._accelerations(X + dt * k3, u1, u2, torque)
            X = X + s * (k1 + 2.0 * (k2 + k3) + k4)
            self._steps = n + 1
        if rate:
            self.command = np.stack([(action[:, 0] + 1.0) * self._F_max, loop_u2 / self.substeps], axis=-1)
        else:
            F1c, F2c = (action[:, 0] + 1.0) * self._half_F_max, (action[:, 1] + 1.0) * self._half_F_max
            self.command = np.stack([F1c + F2c, F1c - F2c], axis=-1)
        self._u = (u1, u2)
        self._set_X(X)
