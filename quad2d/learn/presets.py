"""Hyperparameters tuned per environment: what ``train`` uses when none are given.

The learners' own defaults (:class:`~quad2d.learn.es.ESConfig`,
:class:`~quad2d.learn.ppo.PPOConfig`, ...) are tuned on ``quad2d/Hover-v0``;
racing needs others (longer episodes, a longer horizon).  :func:`config`
returns the settings for a pair of environment and learner.
"""

from __future__ import annotations

from dataclasses import replace

__all__ = ["config"]


def _race_ppo():
    from .ppo import PPOConfig

    return PPOConfig()


_PRESETS = {("quad2d/Race-v0", "ppo"): _race_ppo}


def config(env_id: str, algo: str, iterations: int | None = None):
    """The tuned configuration of ``algo`` on ``env_id`` (the learner's default if none is tuned).

    Parameters
    ----------
    env_id : str
        Environment id.
    algo : str
        Learner name: ``"es"``, ``"ppo"``, ``"bptt"`` or ``"reinforce"``.
    iterations : int, optional
        Overrides the number of training iterations.

    Returns
    -------
    dataclass
        The learner's config (an ``ESConfig``, ``PPOConfig``, ...).
    """
    from .bptt import BPTTConfig
    from .es import ESConfig
    from .ppo import PPOConfig
    from .reinforce import ReinforceConfig

    defaults = {"es": ESConfig, "ppo": PPOConfig, "bptt": BPTTConfig, "reinforce": ReinforceConfig}
    if algo not in defaults:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {sorted(defaults)}")
    cfg = _PRESETS.get((env_id, algo), defaults[algo])()
    return cfg if iterations is None else replace(cfg, iterations=iterations)
