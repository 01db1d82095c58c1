"""quad2d's native vector env as a Stable-Baselines3 ``VecEnv``: the adapter, and nothing more.

Stable-Baselines3 (SB3) does not take a Gymnasium ``VectorEnv``: its learners
step their own ``VecEnv`` class (``reset()`` with no arguments, seeds set
beforehand by ``seed``, ``step_async``/``step_wait``, a list of one info dict
per sub-environment).  :class:`NativeVecEnvAdapter` maps one API onto the
other.  quad2d's vector env autoresets in ``SAME_STEP`` mode: when an episode
ends, the observation it returns is already the next episode's first one,
and ``infos["final_obs"]`` (masked by ``infos["_final_obs"]``) holds the last
observation of the episode that ended.  SB3 expects exactly that layout
under other names, per sub-environment:

* ``info["terminal_observation"]``: the last observation of the ended
  episode (SB3 bootstraps a time-limit cut with its value);
* ``info["TimeLimit.truncated"]``: True when the episode was cut by the time
  limit and not ended by the task (set on every step, as SB3's own
  ``DummyVecEnv`` does);
* ``dones = terminated | truncated``.

This module imports only NumPy and Gymnasium.  :func:`sb3_vec_env` imports
SB3 when it is called and builds the adapter on SB3's ``VecEnv`` base class;
without SB3 (as in the project's tests) :class:`StubVecEnv` stands in for that
base, with the same methods the adapter relies on (``seed``, ``step``, the
``reset_infos``, ``_seeds`` and ``_options`` lists).

Examples
--------
With SB3 installed (the ``.venv-peers`` environment of ``make bench-peers``)::

    from stable_baselines3 import PPO
    from sb3_adapter import sb3_vec_env

    venv = sb3_vec_env("quad2d/Hover-v0", num_envs=8)
    model = PPO("MlpPolicy", venv, device="cpu", seed=1_000_000)
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

__all__ = ["StubVecEnv", "NativeVecEnvAdapter", "adapter_class", "sb3_vec_env", "SB3Policy"]


class StubVecEnv:
    """The part of SB3's ``VecEnv`` base class that the adapter relies on (for use without SB3).

    It mirrors SB3 2.x's ``stable_baselines3.common.vec_env.VecEnv``: the
    constructor's attributes, ``seed`` (sub-environment i gets ``seed + i`` at
    the next ``reset``), ``step`` (``step_async`` then ``step_wait``) and the
    helpers that forget the seeds and options once used.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments N.
    observation_space, action_space : gymnasium.spaces.Space
        The spaces of one sub-environment.
    """

    def __init__(self, num_envs: int, observation_space, action_space):
        self.num_envs = num_envs
        self.observation_space = observation_space
        self.action_space = action_space
        self.reset_infos: list = [{} for _ in range(num_envs)]
        self._seeds: list = [None for _ in range(num_envs)]
        self._options: list = [{} for _ in range(num_envs)]
        self.render_mode = None
        self.metadata: dict = {"render_modes": []}

    def seed(self, seed=None) -> list:
        """Seeds for the next ``reset``: ``seed + i`` for sub-environment i (SB3's rule).

        Parameters
        ----------
        seed : int, optional
            None draws one from NumPy's global generator, as SB3 does.

        Returns
        -------
        list of int
        """
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return self._seeds

    def _reset_seeds(self) -> None:
        self._seeds = [None for _ in range(self.num_envs)]

    def _reset_options(self) -> None:
        self._options = [{} for _ in range(self.num_envs)]

    def step(self, actions):
        """``step_async(actions)`` then ``step_wait()`` (SB3's ``VecEnv.step``)."""
        self.step_async(actions)
        return self.step_wait()


class NativeVecEnvAdapter:
    """The adapter's logic: a quad2d native vector env behind SB3's ``VecEnv`` methods.

    Use it through :func:`adapter_class` (which puts it in front of SB3's base
    class or of :class:`StubVecEnv`) or :func:`sb3_vec_env`.

    Parameters
    ----------
    venv : gymnasium.vector.VectorEnv
        A vector env with ``SAME_STEP`` autoreset (``quad2d.envs.make_vec``).

    Raises
    ------
    ValueError
        If ``venv`` does not autoreset in ``SAME_STEP`` mode (the mapping below
        would then be wrong).
    """

    def __init__(self, venv):
        mode = venv.metadata.get("autoreset_mode")
        if mode != gym.vector.AutoresetMode.SAME_STEP:
            raise ValueError(f"the adapter needs a vector env with SAME_STEP autoreset, got {mode!r}")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: np.ndarray | None = None

    def _split(self, infos: dict, index) -> list:
        """One dict per sub-environment from a batched info dict (its masks applied)."""
        out: list = [{} for _ in range(self.num_envs)]
        for key, value in infos.items():
            if key.startswith("_") or key in ("final_obs", "final_info"):
                continue
            mask = infos.get("_" + key, np.ones(self.num_envs, dtype=bool))
            for i in index:
                if mask[i]:
                    out[i][key] = value[i].item() if isinstance(value, np.ndarray) else value[i]
        return out

    def reset(self) -> np.ndarray:
        """Start an episode in every sub-environment; observations (N, obs_dim), float32.

        The seeds set by ``seed`` (if any) are used once, then forgotten, as in
        SB3; the per-sub-environment info dicts go to ``reset_infos``.
        """
        if any(self._options):
            raise ValueError("the adapter takes no per-environment reset options; quad2d's vector env takes "
                             "one batched options dict (see quad2d.envs.QuadVectorEnv.reset)")
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, infos = self.venv.reset(seed=seeds)
        self.reset_infos = self._split(infos, range(self.num_envs))
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions) -> None:
        """Keep the actions (N, 2) for :meth:`step_wait`."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple:
        """Step every sub-environment; returns ``obs, rewards, dones, infos`` in SB3's layout.

        Returns
        -------
        obs : ndarray, shape (N, obs_dim), float32
            Where an episode ended, the first observation of the next one.
        rewards : ndarray, shape (N,), float32
        dones : ndarray, shape (N,), bool
            ``terminated | truncated``.
        infos : list of dict
            Each with ``"TimeLimit.truncated"``; where done, also
            ``"terminal_observation"`` (the ended episode's last observation,
            shape (obs_dim,)) and the task's final info.
        """
        if self._actions is None:
            raise ValueError("step_wait() needs step_async(actions) first")
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        out = [{"TimeLimit.truncated": bool(truncated[i] and not terminated[i])} for i in range(self.num_envs)]
        if dones.any():
            index = np.flatnonzero(dones)
            final = self._split(infos["final_info"], index)
            for i in index:
                out[i].update(final[i])
                out[i]["terminal_observation"] = infos["final_obs"][i].copy()
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        """Close the native vector env."""
        self.venv.close()

    def _indices(self, indices) -> list:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list:
        """The native vector env's attribute, once per index (it is one object for all N)."""
        if attr_name == "render_mode":
            return [None for _ in self._indices(indices)]
        value = getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        """Set an attribute of the native vector env (shared by all N: only all indices at once)."""
        if self._indices(indices) != list(range(self.num_envs)):
            raise ValueError("the native vector env is one object: set_attr applies to all sub-environments")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        """Call a method of the native vector env once; its result given for each index."""
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list:
        """False for each index: the native vector env wraps no single envs."""
        return [False for _ in self._indices(indices)]


def adapter_class(base=None) -> type:
    """The adapter class on top of ``base`` (default: SB3's ``VecEnv``, imported here).

    Parameters
    ----------
    base : type, optional
        The VecEnv base class; :class:`StubVecEnv` to use the adapter without SB3.

    Returns
    -------
    type
        A class whose constructor takes the native vector env.
    """
    if base is None:
        from stable_baselines3.common.vec_env import VecEnv as base
    return type("QuadSB3VecEnv", (NativeVecEnvAdapter, base), {"__doc__": NativeVecEnvAdapter.__doc__})


def sb3_vec_env(env_id: str = "quad2d/Hover-v0", num_envs: int = 8, base=None, **env_kwargs):
    """An SB3 ``VecEnv`` over quad2d's native vector env of ``env_id``.

    Parameters
    ----------
    env_id : str
        ``"quad2d/Hover-v0"`` or ``"quad2d/Race-v0"``.
    num_envs : int
        Sub-environments N.
    base : type, optional
        See :func:`adapter_class`.
    **env_kwargs
        Environment options.

    Returns
    -------
    VecEnv
    """
    import quad2d.envs

    return adapter_class(base)(quad2d.envs.make_vec(env_id, num_envs, **env_kwargs).unwrapped)


class SB3Policy:
    """An SB3 model as a quad2d policy: ``act(obs)`` is its deterministic action (for ``quad2d.learn.evaluate``).

    Parameters
    ----------
    model : stable_baselines3 algorithm
        Anything with ``predict(obs, deterministic=True) -> (actions, state)``.
    """

    def __init__(self, model):
        self.model = model

    def act(self, obs) -> np.ndarray:
        """Actions (N, 2) in [-1, 1] for observations (N, obs_dim): the policy's mean, clipped."""
        actions, _ = self.model.predict(obs, deterministic=True)
        return np.clip(np.asarray(actions, dtype=float), -1.0, 1.0)
