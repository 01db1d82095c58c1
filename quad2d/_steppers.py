"""How :func:`quad2d.simulate` advances the state over one step of its time grid.

A *stepper* is a callable ``stepper(i, t0, t1, x, u, d, w) -> x_new``: the
state at ``t1`` from the state ``x`` at ``t0`` (s), over step ``i``, with the
input ``u``, disturbance ``d`` and wind ``w`` held (component tuples, see
:mod:`quad2d._sources`; ``d`` and ``w`` may be None).  It raises
:class:`NonFiniteStateError` if the new state is not finite.  Two kinds:

* :func:`fixed_stepper` - one step of a fixed-step rule
  (:data:`quad2d.integrators.METHODS`) on the vector field of
  :func:`quad2d.dynamics.vector_field`, rebuilt only when an input changes;
* :func:`interval_stepper` - an adaptive SciPy solve of the interval
  (:mod:`quad2d.adaptive`).

A stepper for a larger state (e.g. the vehicle and its rotors' thrusts) is the
same call with a ``field`` over more components.
"""

from __future__ import annotations

from typing import Callable

from .adaptive import NonFiniteRate, SolverFailed, Work, WorkLimit, solve_interval

__all__ = ["NonFiniteStateError", "fixed_stepper", "interval_stepper", "work_limit_error"]


class NonFiniteStateError(ValueError):
    """The state became infinite or NaN during integration.

    Parameters
    ----------
    step : int
        Index ``i`` of the step (from ``t[i]`` to ``t[i + 1]``) whose result
        is not finite.
    time : float
        Time at the start of that step, ``t[i]``, s.
    method : str
        The integration method that was running.

    Attributes
    ----------
    step : int
        Index of the step whose result is not finite.
    time : float
        Time at the start of that step, s.
    method : str
        The integration method that was running.
    """

    def __init__(self, step: int, time: float, method: str):
        self.step = step
        self.time = time
        self.method = method
        super().__init__(
            f"the state became non-finite in step {step} (t = {time:.6g} s) of "
            f"method {method!r}: the inputs are too large for this model or the "
            "step is too long for the method"
        )

    def __reduce__(self):
        return (type(self), (self.step, self.time, self.method))


def fixed_stepper(rule: Callable, field: Callable, params, layout, method: str) -> Callable:
    """A stepper that takes one step of ``rule`` (``rule(f, x, dt)``).

    ``field(u, params, d, w)`` builds the vector field ``f`` for held inputs;
    it is rebuilt only when one of ``u, d, w`` is not the object it was at the
    step before.
    """
    finite = layout.finite
    held_u = held_d = held_w = f = _NOTHING

    def step(i, t0, t1, x, u, d, w):
        nonlocal held_u, held_d, held_w, f
        if u is not held_u or d is not held_d or w is not held_w:
            f, held_u, held_d, held_w = field(u, params, d, w), u, d, w
        try:
            x_new = rule(f, x, t1 - t0)
        except (ValueError, OverflowError):  # math.sin(inf) within the step
            raise NonFiniteStateError(i, t0, method) from None
        if not finite(x_new):
            raise NonFiniteStateError(i, t0, method)
        return x_new

    return step


_NOTHING = object()


def interval_stepper(params, layout, method: str, rtol: float, atol: float, work: Work) -> Callable:
    """A stepper that solves each interval with SciPy's adaptive ``method`` (budget ``work``)."""
    array, parts = layout.array, layout.parts

    def step(i, t0, t1, x, u, d, w):
        try:
            x_new = solve_interval(array(x), array(u), params, None if d is None else array(d),
                                   None if w is None else array(w), t0, t1, method, rtol, atol, work)
        except (NonFiniteRate, SolverFailed):
            raise NonFiniteStateError(i, t0, method) from None
        except WorkLimit as exc:
            raise work_limit_error(exc, method, rtol, atol) from None
        x_new = parts(x_new)
        if not layout.finite(x_new):
            raise NonFiniteStateError(i, t0, method)
        return x_new

    return step


def work_limit_error(exc: WorkLimit, method: str, rtol: float, atol: float) -> ValueError:
    """The ValueError that says why an adaptive run stopped and what to do."""
    return ValueError(
        f"method {method!r} stopped at t = {exc.t:.6g} s: the run would take {exc.steps:.3g} solver "
        f"steps, more than its budget, because the state changes too fast for rtol = {rtol:g}, "
        f"atol = {atol:g} (e.g. a fast spin); loosen rtol and atol, shorten the run, or use a "
        "fixed-step method ('rk4') on a grid fine enough for the motion"
    )
