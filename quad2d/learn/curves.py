"""Learning curves: callbacks that evaluate the policy as it learns.

:class:`SuccessCurve` (hovering) and :class:`LapCurve` (racing) are passed as
``callback=`` to any learner.  Every ``every`` iterations they evaluate the
current policy on the same ``episodes`` held-out starts (seeds from ``seed``,
below the training seeds and apart from the final tests at seed 0) and
record the result against the training wall-clock (their own time excluded)
and env steps; with ``stop_at`` a :class:`SuccessCurve` ends training once
that success rate is reached.
"""

from __future__ import annotations

import math

from .._checks import check_fraction, check_seed, whole_number
from .evaluate import evaluate, evaluate_race

__all__ = ["SuccessCurve", "LapCurve", "CURVE_SEED"]

#: First seed of the starts the learning curves are measured on.
CURVE_SEED = 500_000


class _Curve:
    """What both curves share: evaluate every ``every`` iterations and keep the points."""

    def __init__(self, episodes: int, every: int, seed: int, env_kwargs):
        self.episodes, self.every = whole_number(episodes, "episodes"), whole_number(every, "every")
        self.seed, self.env_kwargs = check_seed(seed, purpose="the first start of the curve's evaluations"), env_kwargs
        self.points: list[dict] = []

    def _measure(self, policy) -> dict:
        raise NotImplementedError

    def _stop(self, point: dict) -> bool:
        return False

    def __call__(self, policy, record) -> bool:
        """Evaluate (every ``every`` iterations); return True to stop training.

        Parameters
        ----------
        policy : Policy
        record : dict
            The learner's history record of this iteration.
        """
        if record["iteration"] % self.every:
            return False
        point = {**record, **self._measure(policy)}
        self.points.append(point)
        return self._stop(point)


class SuccessCurve(_Curve):
    """Record ``(iteration, env_steps, seconds, success_rate)`` while training.

    Parameters
    ----------
    env_id : str
        Environment id.
    episodes : int
        Starts per evaluation.
    every : int
        Evaluate after every ``every`` iterations.
    stop_at : float, optional
        Stop training once the success rate reaches this.
    seed : int
        First seed of the evaluation starts.
    env_kwargs : dict, optional
        Environment options.

    Attributes
    ----------
    points : list of dict
        One per evaluation.
    """

    def __init__(self, env_id: str = "quad2d/Hover-v0", episodes: int = 200, every: int = 5, stop_at=None,
                 seed: int = CURVE_SEED, env_kwargs=None):
        super().__init__(episodes, every, seed, env_kwargs)
        self.env_id = env_id
        self.stop_at = None if stop_at is None else check_fraction(stop_at, "stop_at")

    def _measure(self, policy) -> dict:
        res = evaluate(policy, self.env_id, self.episodes, self.seed, self.env_kwargs)
        return {"success_rate": res["success_rate"]}

    def _stop(self, point: dict) -> bool:
        return self.stop_at is not None and point["success_rate"] >= self.stop_at

    def first_reaching(self, level: float):
        """The first point whose success rate is at least ``level``, or None.

        Parameters
        ----------
        level : float
        """
        return next((p for p in self.points if p["success_rate"] >= level), None)


class LapCurve(_Curve):
    """Record gates, finished laps and lap times of a racer while it trains.

    Every ``every`` iterations the deterministic policy flies one lap from
    each of ``episodes`` fixed starts of ``quad2d/Race-v0``
    (:func:`~quad2d.learn.evaluate.evaluate_race`, nominal vehicle).

    Parameters
    ----------
    episodes : int
        Starts per evaluation.
    every : int
        Evaluate after every ``every`` iterations.
    seed : int
        First seed of the evaluation starts.
    env_kwargs : dict, optional
        Environment options (the training's; its randomisation is left out
        by :func:`~quad2d.learn.evaluate.evaluate_race`).

    Attributes
    ----------
    points : list of dict
        One per evaluation: the learner's record (``iteration``,
        ``env_steps``, ``seconds``, ...) with ``gate_pass_rate``,
        ``finish_rate`` and ``lap_time`` (the median lap time of the finished
        laps, s; NaN if none).
    """

    def __init__(self, episodes: int = 16, every: int = 5, seed: int = CURVE_SEED, env_kwargs=None):
        super().__init__(episodes, every, seed, env_kwargs)

    def _measure(self, policy) -> dict:
        res = evaluate_race(policy, self.episodes, self.seed, self.env_kwargs)
        lap = res["lap_time_p50"]
        return {"gate_pass_rate": res["gate_pass_rate"], "finish_rate": res["finish_rate"],
                "lap_time": math.nan if lap is None else lap}

    def first_lap(self):
        """The first point at which a lap was completed from one of the starts, or None."""
        return next((p for p in self.points if p["finish_rate"] > 0), None)
