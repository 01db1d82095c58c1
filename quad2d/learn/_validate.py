"""Checks shared by the learners' configurations and training functions (messages from :mod:`quad2d._checks`)."""

from __future__ import annotations

import dataclasses

from .._checks import (check_bool, check_fraction, check_memory, check_seed, positive_number, real_number, show,
                       whole_number)
from .limits import MAX_LAYERS, MAX_MEMORY, MAX_WIDTH, network_bytes

#: Largest observation of the quad2d environments (Race-v0: 13) and the default episode length used in estimates.
_OBS, _STEPS = 13, 500


def check_hidden(hidden, name: str = "hidden") -> tuple:
    """Hidden widths as a tuple of whole numbers in [1, MAX_WIDTH], at most MAX_LAYERS - 2 of them."""
    if not isinstance(hidden, (tuple, list)) or len(hidden) > MAX_LAYERS - 2:
        raise ValueError(f"{name} must be a tuple of at most {MAX_LAYERS - 2} layer widths, got {show(hidden)}")
    return tuple(whole_number(h, f"{name}[{k}]", 1, MAX_WIDTH) for k, h in enumerate(hidden))


def check_fields(cfg, spec: dict) -> None:
    """Check each field of the dataclass ``cfg`` by its kind in ``spec`` and store the checked value.

    Kinds: ``"count"`` (whole number >= 1), ``"count0"`` (>= 0), ``"positive"``
    (finite > 0), ``"nonneg"`` (finite >= 0), ``"real"`` (finite),
    ``"fraction"`` ([0, 1]), ``"bool"``, ``"hidden"``, ``"count_or_none"``.
    """
    name = type(cfg).__name__
    for field, kind in spec.items():
        value = getattr(cfg, field)
        label = f"{name}.{field}"
        if kind == "count":
            value = whole_number(value, label, 1)
        elif kind == "count_or_none":
            value = None if value is None else whole_number(value, label, 1, what=" or None")
        elif kind == "positive":
            value = positive_number(value, label, "")
        elif kind == "nonneg":
            value = real_number(value, label, low=0.0)
        elif kind == "real":
            value = real_number(value, label)
        elif kind == "fraction":
            value = check_fraction(value, label)
        elif kind == "bool":
            value = check_bool(value, label)
        elif kind == "hidden":
            value = check_hidden(value, label)
        else:  # pragma: no cover - a kind this module does not know
            raise AssertionError(kind)
        object.__setattr__(cfg, field, value)


def check_env_object(env, env_kwargs, what: str) -> None:
    """Check an environment given as an object: a ``gymnasium.vector.VectorEnv``, with no options beside it.

    Parameters
    ----------
    env : object
        What was given in place of an environment id.
    env_kwargs : dict or None
        Options given with it (there must be none: the env was built with its own).
    what : str
        The caller or argument, for the message (e.g. ``"evaluate"``).

    Raises
    ------
    ValueError
        If ``env`` is not a vector env, or options came with it.
    """
    from gymnasium.vector import VectorEnv  # only for an env object: an id needs no gymnasium here

    if not isinstance(env, VectorEnv):
        raise ValueError(f"{what} takes an environment id (str) or a gymnasium.vector.VectorEnv, got {show(env)}")
    if env_kwargs:
        raise ValueError(f"env_kwargs {sorted(env_kwargs)} are options for an environment id; the given "
                         f"{type(env).__name__} was built with its own")


def learner_args(env_id, seed, config, cls, env_kwargs) -> tuple:
    """Check a training function's common arguments; return ``(config, seed, env_kwargs)``.

    ``config`` None gives ``cls()``; a given config is checked again (a
    dataclass can be changed after it was made).
    """
    if not isinstance(env_id, str):
        check_env_object(env_id, env_kwargs, "env_id")
    seed = check_seed(seed, purpose="it seeds the training: initial parameters, noise and start states")
    if config is None:
        config = cls()
    elif not isinstance(config, cls):
        raise ValueError(f"config must be a {cls.__name__}, got {type(config).__name__}")
    else:
        config = dataclasses.replace(config)  # a checked copy
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a dict of environment options, got {show(env_kwargs)}")
    return config, seed, dict(env_kwargs or {})


def episode_steps(env_kwargs: dict) -> int:
    """An upper bound of the actions per episode for estimates: the option if given, else the longest default."""
    value = env_kwargs.get("max_steps", _STEPS)
    return value if isinstance(value, int) and value > 0 else _STEPS


def check_training_memory(what: str, num_envs: int, per_env_entries: int, hidden: tuple, rows: int,
                          n_params: int = 0) -> None:
    """Refuse a training whose buffers would exceed MAX_MEMORY (estimated before building anything).

    ``num_envs`` sub-environments each keeping ``per_env_entries`` float64
    entries, the network run on ``rows`` inputs at once, and ``n_params``
    further float64 entries (e.g. a population of parameter vectors).
    """
    from .limits import env_bytes

    sizes = (_OBS, *hidden, 2)
    nbytes = env_bytes(num_envs, per_env_entries) + network_bytes(sizes, rows) + 8 * n_params
    check_memory(nbytes, what, MAX_MEMORY)


def mlp_params(hidden: tuple, n_in: int = _OBS, n_out: int = 2) -> int:
    """Parameters of an MLP ``(n_in, *hidden, n_out)``."""
    sizes = (n_in, *hidden, n_out)
    return sum(a * b + b for a, b in zip(sizes[:-1], sizes[1:]))
