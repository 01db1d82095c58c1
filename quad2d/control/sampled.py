"""Sample and hold: what every controller that plans at a sample period of its own shares.

A model predictive controller (:class:`~quad2d.control.MPC`,
:class:`~quad2d.control.TrackingMPC`, :class:`quad2d.race.ContouringMPC`)
solves an optimisation problem at the samples ``t0, t0 + dt, t0 + 2 dt, ...``
of its period ``dt`` and holds the first input of its plan until the next
sample (a zero-order hold), whatever the step of the simulation that calls it.
:class:`SampledController` does that part once: when a call re-solves, the
held input, each vehicle's stored plan and predicted states, the fallback to
the rest of the last plan when a solve fails, the counters of solves and
fallbacks, and the start of a new run.  A subclass supplies the solve of one
vehicle.
"""

from __future__ import annotations

import numpy as np

from .._checks import positive_number as positive
from .._checks import whole_number
from ..params import Params
from ._base import Controller

__all__ = ["SampledController", "PERIOD_SLACK"]

#: Relative slack on the sample period: a call within ``PERIOD_SLACK * dt`` of the next sample instant re-solves.
PERIOD_SLACK = 1e-6


class SampledController(Controller):
    """Base of the controllers that re-plan once per sample period ``dt`` and hold the input in between.

    A call at time ``t`` (s) re-solves, from the state it is given, when
    ``t`` is at least one period after the last solve (to a relative slack
    :data:`PERIOD_SLACK`, so that a grid whose step divides ``dt`` re-solves
    exactly on the samples), and otherwise returns the input of that solve
    again.  On a grid whose step does not divide ``dt`` it re-solves at the
    first call at or after each period.  A call at a time before the last
    solve, or with another batch shape, starts a new run (plans and warm
    starts forgotten); so does :meth:`reset`.  A batch of states (shape
    (n, 6), n <= :attr:`MAX_VEHICLES`) is solved one vehicle at a time, each
    keeping its own plan and warm start.

    A subclass implements ``_solve_vehicle(i, x, context)``: solve vehicle
    ``i``'s problem from state ``x`` (shape (6,)) and return its input
    ``[u1, u2]`` (N), through ``_store`` (a solved plan) or ``_fall_back``
    (no solution); it counts its solves, iterations and solver statuses in
    :attr:`stats` itself (``_store`` and ``_fall_back`` count the rest).
    Optional hooks: ``_prepare(t)`` gives the ``context`` shared by the
    vehicles of one sample (default ``t``), and ``_start_run(X)`` checks or
    sets up a new run of states ``X`` (n, 6) before anything is stored.

    Parameters
    ----------
    params : Params
        Physical parameters (one vehicle; ``F_max`` the rotor limit, N).
    horizon : int, optional
        Number ``N`` of planned inputs (samples), 1 to :attr:`MAX_HORIZON`; default 20.
    dt : float, optional
        Sample period, s (> 0); default 0.02 s (50 Hz).
    last_resort : str, optional
        Name of the count, in :attr:`stats`, of the fallbacks that found no
        plan left to shift (e.g. ``"lqr"``); default ``"last_resort"``.
    timed : bool, optional
        Whether :attr:`stats` has a ``"seconds"`` list for the wall time of
        each solve (filled by the subclass; for benchmarks, never for a test).

    Attributes
    ----------
    horizon : int
    dt : float
        s.
    plan : ndarray, shape (N, 2) or (n, N, 2), or None
        The inputs ``[u1, u2]`` (N) of each vehicle's last solved plan (zeros
        for a vehicle not yet solved in this run); None before the first call of a run.
    predicted : ndarray, shape (N + 1, 6) or (n, N + 1, 6), or None
        The states that plan predicts (units of the state).
    fallbacks : int
        How many solves fell back, over the controller's life.
    stats : dict
        Counts over the controller's life: ``"solves"`` (problems solved or
        attempted), ``"solved"``, ``"fallbacks"`` (``"shifted"`` plans plus
        the ``last_resort`` count), ``"iterations"`` (the solver's, summed) and
        ``"status"`` (a count of each status the solver reported), and
        ``"seconds"`` when ``timed``.

    Raises
    ------
    ValueError
        On malformed parameters, a horizon outside ``[1, MAX_HORIZON]`` or a
        non-positive ``dt``; a call with a batch of more than
        :attr:`MAX_VEHICLES` states.

    Examples
    --------
    A controller whose "plan" is to hold the state's height as the input
    ``u1``: between samples it returns the input of the last solve.

    >>> import numpy as np
    >>> from quad2d import Params
    >>> class Height(SampledController):
    ...     def _solve_vehicle(self, i, x, context):
    ...         return self._store(i, np.tile([x[1], 0.0], (self.horizon, 1)), np.tile(x, (self.horizon + 1, 1)))
    >>> ctrl = Height(Params(), horizon=5, dt=0.1)
    >>> ctrl.command(0.0, [0, 1.0, 0, 0, 0, 0]).tolist(), ctrl.command(0.05, [0, 2.0, 0, 0, 0, 0]).tolist()
    ([1.0, 0.0], [1.0, 0.0])
    >>> ctrl.command(0.1, [0, 2.0, 0, 0, 0, 0]).tolist(), ctrl.stats["solved"]
    ([2.0, 0.0], 2)
    """

    #: Most vehicles one controller serves (one problem per vehicle and sample).
    MAX_VEHICLES = 100
    #: Longest horizon accepted, samples.
    MAX_HORIZON = 1000
    #: What each vehicle solves, for messages ("QP", "NLP").
    problem = "problem"

    def __init__(self, params: Params, horizon: int = 20, dt: float = 0.02, *, last_resort: str = "last_resort",
                 timed: bool = False):
        super().__init__(params)
        self.horizon = whole_number(horizon, "horizon", low=1, high=self.MAX_HORIZON, what=" (samples)")
        self.dt = positive(dt, "dt", "s")
        if not isinstance(last_resort, str) or last_resort in ("solves", "solved", "fallbacks", "shifted",
                                                                 "iterations", "status", "seconds"):
            raise ValueError(f"last_resort must be the name of a count of its own, got {last_resort!r}")
        self._last_resort = last_resort
        self.stats: dict = {"solves": 0, "solved": 0, "fallbacks": 0, "shifted": 0, last_resort: 0,
                            "iterations": 0, "status": {}}
        if timed:
            self.stats["seconds"] = []
        self.reset()

    @property
    def fallbacks(self) -> int:
        """How many solves fell back (shifted plan or last resort), over the controller's life."""
        return int(self.stats["fallbacks"])

    def reset(self) -> None:
        """Forget plans, warm starts and the held input: the next call starts a new run."""
        N = self.horizon
        self._t_solve: float | None = None
        self._shape: tuple | None = None  # of the run's states: (6,) or (n, 6)
        self._held = np.zeros((0, 2))  # the input of the last solve, per vehicle
        self._plans = np.zeros((0, N, 2))
        self._states = np.zeros((0, N + 1, 6))
        self._age = np.zeros(0, dtype=int)  # samples since each plan was solved; -1: none to shift
        self._planned = np.zeros(0, dtype=bool)  # whether each vehicle has solved a plan in this run
        self._warm: list = []

    @property
    def plan(self) -> np.ndarray | None:
        """Inputs ``[u1, u2]`` (N) of each vehicle's last solved plan, shape (N, 2) or (n, N, 2)."""
        if self._shape is None:
            return None
        return self._plans[0].copy() if self._shape == (6,) else self._plans.copy()

    @property
    def predicted(self) -> np.ndarray | None:
        """States predicted by each vehicle's last plan, shape (N + 1, 6) or (n, N + 1, 6)."""
        if self._shape is None:
            return None
        return self._states[0].copy() if self._shape == (6,) else self._states.copy()

    # -- the hooks -----------------------------------------------------------------------------

    def _start_run(self, X: np.ndarray) -> None:
        """Check (or set up) a new run from states ``X`` (n, 6); called before anything is stored."""

    def _prepare(self, t: float):
        """What the vehicles of the sample at ``t`` share (e.g. a reference); default ``t``."""
        return t

    def _solve_vehicle(self, i: int, x: np.ndarray, context) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    # -- the hold ------------------------------------------------------------------------------

    def _command(self, t, x):
        X = x.reshape(-1, 6)
        n = len(X)
        if n > self.MAX_VEHICLES:
            raise ValueError(f"{type(self).__name__} solves one {self.problem} per vehicle and serves at most "
                             f"{self.MAX_VEHICLES} vehicles, got a batch of {n}")
        new_run = self._t_solve is None or x.shape != self._shape or t < self._t_solve
        if not new_run and t - self._t_solve < self.dt * (1.0 - PERIOD_SLACK):
            return self._held.reshape(x.shape[:-1] + (2,)).copy()
        if new_run:
            self._start_run(X)
            N = self.horizon
            self._shape = x.shape
            self._plans = np.zeros((n, N, 2))
            self._states = np.zeros((n, N + 1, 6))
            self._age = np.full(n, -1)
            self._planned = np.zeros(n, dtype=bool)
            self._warm = [None] * n
        context = self._prepare(t)
        held = np.empty((n, 2))
        for i in range(n):
            held[i] = self._solve_vehicle(i, X[i], context)
        self._t_solve = t
        self._held = held
        return held.reshape(x.shape[:-1] + (2,)).copy()

    def _store(self, i: int, plan, predicted, warm=None) -> np.ndarray:
        """Keep vehicle ``i``'s solved plan (N, 2), its predicted states (N + 1, 6) and warm start; its first input."""
        self.stats["solved"] += 1
        self._warm[i] = warm
        self._plans[i] = plan
        self._states[i] = predicted
        self._age[i] = 0
        self._planned[i] = True
        return self._plans[i, 0].copy()

    def _fall_back(self, i: int, last_resort) -> np.ndarray:
        """Vehicle ``i``'s input after a failed solve: its last plan one sample on if one is left, else a last resort.

        ``last_resort`` is an input ``[u1, u2]`` (N), shape (2,); the warm start is left as it is.
        """
        stats = self.stats
        stats["fallbacks"] += 1
        if 0 <= self._age[i] < self.horizon - 1:
            stats["shifted"] += 1
            self._age[i] += 1
            return self._plans[i, self._age[i]].copy()
        stats[self._last_resort] += 1
        self._age[i] = -1
        return np.asarray(last_resort, dtype=float)
