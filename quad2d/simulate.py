"""Time integration of the planar quadcopter: :func:`simulate` and :class:`Trajectory`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Union

import numpy as np

from ._checks import as_float_array, check_finite, check_last_axis, check_params
from .dynamics import thrusts_from_inputs
from .integrators import METHODS
from .params import Params

__all__ = ["simulate", "Trajectory", "NonFiniteStateError", "GROUND_EPS"]

#: Depth below z = 0, in m, past which ``stop_below_ground`` ends a run (the post's ``eps``).
GROUND_EPS = 1e-8

_DEFAULT = Params()


class NonFiniteStateError(ValueError):
    """The state became infinite or NaN during integration.

    Attributes
    ----------
    step : int
        Index of the step whose result is not finite.
    time : float
        Time at the start of that step, s.
    """

    def __init__(self, step: int, time: float, method: str):
        self.step = step
        self.time = time
        super().__init__(
            f"the state became non-finite in step {step} (t = {time:.6g} s) of "
            f"method {method!r}: the inputs are too large for this model or the "
            "step is too long for the method"
        )


@dataclass(frozen=True)
class Trajectory:
    """A simulated run.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, s.
    x : ndarray, shape (n, 6) or (n, N, 6)
        State ``[y, z, phi, y_dot, z_dot, phi_dot]`` at each time (and vehicle).
    u : ndarray, shape (n, 2) or (n, N, 2)
        Input ``[u1, u2]`` applied from each sample to the next, N.
    event : str or None
        ``"ground"`` if the run stopped because the vehicle went below ground,
        else ``None``.
    params : Params
        The parameters it was simulated with.
    method : str
        Name of the integration rule.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    event: Optional[str]
    params: Params = _DEFAULT
    method: str = "euler"

    # Named views of the columns, so code reads like the math.
    y = property(lambda self: self.x[..., 0], doc="Horizontal position, m.")
    z = property(lambda self: self.x[..., 1], doc="Height, m.")
    phi = property(lambda self: self.x[..., 2], doc="Body angle, rad (counter-clockwise).")
    y_dot = property(lambda self: self.x[..., 3], doc="Horizontal velocity, m/s.")
    z_dot = property(lambda self: self.x[..., 4], doc="Vertical velocity, m/s.")
    phi_dot = property(lambda self: self.x[..., 5], doc="Angular rate, rad/s.")
    u1 = property(lambda self: self.u[..., 0], doc="Total thrust F1 + F2, N.")
    u2 = property(lambda self: self.u[..., 1], doc="Thrust difference F1 - F2, N.")

    @property
    def thrusts(self) -> tuple[np.ndarray, np.ndarray]:
        """Rotor thrusts ``(F1, F2)`` at each sample, N."""
        return thrusts_from_inputs(self.u)

    def __len__(self) -> int:
        return len(self.t)


Policy = Callable[[float, np.ndarray], np.ndarray]


def _check_time_grid(t) -> np.ndarray:
    t = as_float_array(t, "t")
    if t.ndim != 1 or t.size < 2:
        raise ValueError(
            f"t must be a 1-D time grid of at least 2 times (s), got shape {t.shape}"
        )
    check_finite(t, "t")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ValueError(
            f"t must be strictly increasing, but t[{i + 1}] = {float(t[i + 1])!r} "
            f"follows t[{i}] = {float(t[i])!r}"
        )
    return t


def _input_table(u, n: int, batch: tuple) -> np.ndarray:
    """Validate a non-callable u and return it as an (n, *batch, 2) view."""
    u = as_float_array(u, "u")
    shapes = [(2,), (n, 2)] + ([(n, *batch, 2)] if batch else [])
    if u.shape not in shapes:
        raise ValueError(
            "u must be a constant input of shape (2,), a per-step table of shape "
            f"(len(t), 2) = {(n, 2)}"
            + (f" or {(n, *batch, 2)} for this batch" if batch else "")
            + f", or a callable policy(t, x); got shape {u.shape}"
        )
    check_finite(u, "u")
    if u.shape == (2,):
        u = u[None]
    if u.shape[0] != n:  # constant input: repeat it along time
        pass
    if batch and u.ndim == 2:
        u = u[:, None, :]
    return np.broadcast_to(u, (n, *batch, 2))


def _policy_input(policy: Policy, t: float, x: np.ndarray, batch: tuple) -> np.ndarray:
    ui = as_float_array(policy(t, x), "the input returned by the policy")
    try:
        if ui.shape[-1:] != (2,):  # a scalar or (N, 1) is not an input pair
            raise ValueError
        ui = np.broadcast_to(ui, (*batch, 2))
    except ValueError:
        raise ValueError(
            f"the policy must return an input of shape {(*batch, 2)} "
            f"([u1, u2] in N), got shape {ui.shape} at t = {t:.6g} s"
        ) from None
    if not np.all(np.isfinite(ui)):
        raise ValueError(f"the policy returned a non-finite input {ui.tolist()} at t = {t:.6g} s")
    return ui


def simulate(
    x0,
    u: Union[np.ndarray, Policy],
    t,
    params: Params = _DEFAULT,
    method: str = "euler",
    stop_below_ground: bool = False,
) -> Trajectory:
    """Integrate the planar quadcopter over a time grid.

    Parameters
    ----------
    x0 : array_like, shape (6,) or (N, 6)
        Initial state ``[y, z, phi, y_dot, z_dot, phi_dot]`` (m, m, rad, m/s,
        m/s, rad/s), or one per vehicle of a batch.
    u : array_like or callable
        Input ``[u1, u2] = [F1 + F2, F1 - F2]`` in N, as

        * a constant, shape (2,);
        * a per-step table, shape (len(t), 2), or (len(t), N, 2) for a batch;
          row i is held from ``t[i]`` to ``t[i + 1]`` (so with a batch of
          N = len(t) vehicles an (N, 2) array is read as a table over time;
          give one input per vehicle as a (len(t), N, 2) table or a policy);
        * a policy ``u = policy(t, x)`` called at every sample with the time (s)
          and the state (shape (6,) or (N, 6)), returning shape (2,) or (N, 2).
    t : array_like, shape (n,)
        Strictly increasing sample times, s, e.g. ``np.linspace(0, 15, 1000)``.
    params : Params, optional
        Physical parameters; the post's values by default.
    method : {"euler", "rk4"}, optional
        Integration rule (see :mod:`quad2d.integrators`); ``"euler"`` is the
        post's forward Euler.
    stop_below_ground : bool, optional
        If True, end the run at the first sample whose height is below
        ``-GROUND_EPS``, dropping that sample and everything after it from
        ``t``, ``x`` and ``u`` (the post's crash rule), and set
        ``event="ground"``.  Single trajectories only.

    Returns
    -------
    Trajectory
        Times, states, inputs and the stopping event.

    Raises
    ------
    ValueError
        On an input of the wrong shape or a non-finite value, a time grid that
        is not strictly increasing, an unknown method, or ``stop_below_ground``
        with a batch.
    NonFiniteStateError
        (a ValueError) If the state becomes infinite or NaN; it names the step.

    Examples
    --------
    A slow climb, the post's first scenario:

    >>> import numpy as np
    >>> p = Params()
    >>> traj = simulate(np.zeros(6), [p.m * p.g + 0.01, 0.0], np.linspace(0, 15, 1000))
    >>> traj.x.shape
    (1000, 6)
    """
    check_params(params)
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    step = METHODS[method]
    t = _check_time_grid(t)
    x0 = as_float_array(x0, "x0")
    if x0.shape != (6,) and not (x0.ndim == 2 and x0.shape[1] == 6 and x0.shape[0] > 0):
        raise ValueError(
            "x0 must have shape (6,) holding [y, z, phi, y_dot, z_dot, phi_dot] "
            f"or (N, 6) for a batch, got shape {x0.shape}"
        )
    check_finite(x0, "x0")
    batch = x0.shape[:-1]
    if stop_below_ground and batch:
        raise ValueError(
            "stop_below_ground truncates the time grid, so it needs a single "
            f"initial state of shape (6,), got a batch of shape {x0.shape}"
        )
    n = t.size
    policy = u if callable(u) else None
    table = None if policy else _input_table(u, n, batch)

    x = np.empty((n, *x0.shape))
    x[0] = x0
    uu = np.empty((n, *batch, 2))
    event = None
    end = n
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(n):
            if stop_below_ground and x[i, 1] < -GROUND_EPS:
                event, end = "ground", i
                break
            uu[i] = _policy_input(policy, t[i], x[i].copy(), batch) if policy else table[i]
            if i == n - 1:
                break
            x[i + 1] = step(x[i], uu[i], t[i + 1] - t[i], params)
            if not np.isfinite(x[i + 1]).all():
                raise NonFiniteStateError(i, float(t[i]), method)
    return Trajectory(t=t[:end], x=x[:end], u=uu[:end], event=event, params=params, method=method)
