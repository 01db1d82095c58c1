"""A one-line text progress bar for training loops (terminal or notebook)."""

from __future__ import annotations

import time

__all__ = ["Progress", "TrainingClock", "check_finite_policy"]


def check_finite_policy(policy, record: dict) -> None:
    """Raise a ValueError if training has driven a parameter of ``policy`` to a non-finite value.

    Parameters
    ----------
    policy : Policy
        The policy as it stands after an iteration.
    record : dict
        The learner's record of that iteration (``iteration``, ...).
    """
    finite = getattr(policy, "is_finite", None)
    if finite is not None and not finite():
        algo = getattr(policy, "algo", "") or "the learner"
        raise ValueError(f"training diverged: {algo}'s parameters are not finite after iteration "
                         f"{record.get('iteration')} (a smaller step size or a smaller initial spread may help); "
                         "the policy is not saved")


class Progress:
    """Draw ``label [#####.....] k/n  note  12.3 s`` on one line, redrawn in place.

    Parameters
    ----------
    total : int
        Number of units of work.
    label : str
        Shown first.
    stream : file-like, optional
        Where to draw (``sys.stderr`` on a terminal, ``sys.stdout`` in a
        notebook); None draws nothing.
    width : int
        Characters of the bar.
    """

    def __init__(self, total: int, label: str = "", stream=None, width: int = 30):
        self.total, self.label, self.stream, self.width = max(int(total), 1), label, stream, width
        self.t0 = time.perf_counter()

    def update(self, done: int, note: str = "") -> None:
        """Redraw after ``done`` units.

        Parameters
        ----------
        done : int
        note : str
            Extra text (e.g. the latest return).
        """
        if self.stream is None:
            return
        filled = round(self.width * min(done, self.total) / self.total)
        bar = "#" * filled + "." * (self.width - filled)
        seconds = time.perf_counter() - self.t0
        self.stream.write(f"\r{self.label} [{bar}] {done}/{self.total}  {note}  {seconds:5.1f} s")
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()


class TrainingClock:
    """Training time: wall-clock seconds since the start, less the time spent in callbacks.

    A learner reads :attr:`seconds` for its records and hands each record to
    :meth:`report`, so that a callback that evaluates the policy (e.g.
    :class:`~quad2d.learn.curves.SuccessCurve`) is not counted as training.
    """

    def __init__(self):
        self.t0 = time.perf_counter()

    @property
    def seconds(self) -> float:
        """Training seconds so far."""
        return time.perf_counter() - self.t0

    def report(self, callback, policy, record: dict) -> bool:
        """Call ``callback(policy, record)`` (if any) off the clock; return whether it asks to stop.

        Parameters
        ----------
        callback : callable or None
            ``callback(policy, record) -> bool``.
        policy : Policy
            The policy as it stands.
        record : dict
            The learner's record of this iteration.

        Returns
        -------
        bool

        Raises
        ------
        ValueError
            If a parameter of ``policy`` is not finite: training diverged
            (the run stops there, and nothing non-finite is ever saved).
        """
        check_finite_policy(policy, record)
        if callback is None:
            return False
        paused = time.perf_counter()
        stop = callback(policy, record)
        self.t0 += time.perf_counter() - paused
        return bool(stop)
