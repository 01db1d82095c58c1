"""A learned policy: an MLP from observations to actions, saved and loaded as ``.npz``.

A policy file holds the layer sizes, the flat parameter vector, whether the
output is squashed by ``tanh`` (deterministic policies: ES, BPTT) or clipped
to [-1, 1] (the mean of PPO's Gaussian policy), the Gaussian's log standard
deviations when there are any, and the environment (id and options, as JSON)
it was trained on.  Files are written to a temporary file and renamed, so a
failed save never leaves half a file behind; the temporary files of a save
that was killed are removed by the next save to the same place.

A file is read as data from elsewhere: :func:`load_policy` reads the
members' headers (dtype and shape) before their data and refuses, with a
ValueError, networks and arrays beyond the limits of
:mod:`quad2d.learn.limits`, environment options other than those of
:data:`~quad2d.learn.limits.FILE_ENV_OPTIONS` (or beyond their limits), and
anything that is not what :meth:`Policy.save` writes.
"""

from __future__ import annotations

import json
import os
import re
import struct
import tempfile
import zipfile
import zlib

import numpy as np

from .._checks import as_float_array, check_finite, format_bytes, positive_number, show, whole_number
from .limits import (FILE_ENV_OPTIONS, MAX_FILE_BYTES, MAX_LAPS, MAX_LAYERS, MAX_PARAMS, MAX_STEPS, MAX_SUBSTEPS,
                     MAX_WIDTH)
from .mlp import MLP

__all__ = ["Policy", "load_policy", "check_output_path", "check_file_env_kwargs", "N_ACTIONS"]

_KEYS = {"sizes", "theta", "squash", "log_std", "env_id", "env_kwargs", "algo"}
#: Actions of every quad2d environment (rotor commands or rate setpoints), the policy's outputs.
N_ACTIONS = 2
#: Longest text member of a policy file (characters): the env id, the learner, the options as JSON.
_MAX_TEXT = 65536
_TMP_PREFIX = ".policy-"
_TMP_SUFFIX = ".tmp"


class Policy:
    """A deterministic action map ``a = pi(obs)`` in [-1, 1].

    Parameters
    ----------
    net : MLP
        The network.
    theta : ndarray, shape (net.n_params,)
        Its parameters (real numbers).
    log_std : ndarray, shape (n_out,), optional
        Log standard deviations of a Gaussian policy around the output (PPO,
        REINFORCE); ``act`` ignores them (it acts with the mean).
    env_id : str
        The environment the policy is for.
    env_kwargs : dict, optional
        Its options (e.g. ``{"action_mode": "rate"}``).
    algo : str
        How it was trained.
    """

    def __init__(self, net: MLP, theta, log_std=None, env_id: str = "quad2d/Hover-v0", env_kwargs=None,
                 algo: str = ""):
        if not isinstance(net, MLP):
            raise ValueError(f"net must be a quad2d.learn.MLP, got {type(net).__name__}")
        theta = as_float_array(theta, "theta")
        if theta.shape != (net.n_params,):
            raise ValueError(f"theta must have shape ({net.n_params},) for sizes {net.sizes}, got {theta.shape}")
        if log_std is not None:
            log_std = as_float_array(log_std, "log_std")
            if log_std.shape != (net.sizes[-1],):
                raise ValueError(f"log_std must have shape ({net.sizes[-1]},), one per output, got {log_std.shape}")
            log_std = log_std.copy()
        if env_kwargs is not None and not isinstance(env_kwargs, dict):
            raise ValueError(f"env_kwargs must be a dict of environment options, got {show(env_kwargs)}")
        if not isinstance(env_id, str) or not isinstance(algo, str):
            raise ValueError(f"env_id and algo must be strings, got {show(env_id)} and {show(algo)}")
        self.net, self.theta = net, theta.copy()
        self.log_std = log_std
        self.env_id, self.env_kwargs, self.algo = env_id, dict(env_kwargs or {}), algo

    def act(self, obs) -> np.ndarray:
        """Actions for observations (..., n_in): float64 in [-1, 1], shape (..., n_out).

        Parameters
        ----------
        obs : array_like, shape (..., n_in)

        Returns
        -------
        ndarray, shape (..., n_out)
        """
        y = self.net.forward(self.theta, np.asarray(obs, dtype=float))
        return y if self.net.squash else np.clip(y, -1.0, 1.0)

    __call__ = act

    def is_finite(self) -> bool:
        """Whether every parameter (theta and log_std) is finite.

        Returns
        -------
        bool
        """
        return bool(np.all(np.isfinite(self.theta)) and (self.log_std is None or np.all(np.isfinite(self.log_std))))

    def save(self, path) -> None:
        """Write the policy to ``path`` (.npz) atomically (temporary file, then rename).

        The temporary files of earlier saves to ``path`` that were killed
        (their process is gone) are removed first.

        Parameters
        ----------
        path : str or os.PathLike

        Raises
        ------
        ValueError
            If a parameter is not finite (such a policy is never written),
            or ``path`` is not a writable file name (:func:`check_output_path`).
        """
        if not self.is_finite():
            raise ValueError("the policy has non-finite parameters: it is not saved")
        path = check_output_path(path, "path")
        folder, name = os.path.split(os.path.abspath(path))
        _remove_leftovers(folder, name)
        fd, tmp = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}{name}-{os.getpid()}-", suffix=_TMP_SUFFIX, dir=folder)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(
                    f, sizes=np.array(self.net.sizes), theta=self.theta, squash=np.array(self.net.squash),
                    log_std=np.zeros(0) if self.log_std is None else self.log_std,
                    env_id=np.array(self.env_id), env_kwargs=np.array(json.dumps(self.env_kwargs)),
                    algo=np.array(self.algo),
                )
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return False  # this process is not saving there now
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def _remove_leftovers(folder: str, name: str) -> None:
    """Remove the temporary files of saves to ``folder/name`` whose process is gone (a kill during a save)."""
    pattern = re.compile(re.escape(f"{_TMP_PREFIX}{name}-") + r"(\d+)-[^/]*" + re.escape(_TMP_SUFFIX) + "$")
    try:
        entries = os.listdir(folder)
    except OSError:
        return
    for entry in entries:
        match = pattern.match(entry)
        if match and not _pid_alive(int(match.group(1))):
            try:
                os.remove(os.path.join(folder, entry))
            except OSError:
                pass


def check_output_path(path, name: str = "out") -> str:
    """Return ``path`` as a string if a policy can be written there, else raise a ValueError.

    Checked, before any work is done: that ``path`` names a file (not empty,
    not ending in a separator, not a directory or a device), that its folder
    exists, and that a file can be created and removed beside it.

    Parameters
    ----------
    path : str or os.PathLike
        Where the policy is to be written.
    name : str
        The argument's name, for the message (``"out"``: the command line's ``--out``).

    Returns
    -------
    str
    """
    try:
        text = os.fspath(path)
    except TypeError:
        raise ValueError(f"{name} must be a file name (str or os.PathLike), got {show(path)}") from None
    if not isinstance(text, str):
        raise ValueError(f"{name} must be a file name given as text, got {show(path)}")
    if not text or text.endswith(("/", os.sep)) or os.path.basename(text) in ("", ".", ".."):
        raise ValueError(f"{name} must name a file to write the policy to, got {text!r}")
    if os.path.isdir(text):
        raise ValueError(f"{name} ({text!r}) is a directory: name a file in it, e.g. {os.path.join(text, 'policy.npz')!r}")
    if os.path.lexists(text) and not os.path.isfile(text):
        raise ValueError(f"{name} ({text!r}) exists and is not a regular file")
    folder = os.path.dirname(os.path.abspath(text))
    if not os.path.isdir(folder):
        raise ValueError(f"the folder of {name} ({folder!r}) does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}check-", suffix=_TMP_SUFFIX, dir=folder)
        os.close(fd)
        os.remove(probe)
    except OSError as err:
        raise ValueError(f"cannot write {name} ({text!r}): no file can be created in {folder!r} "
                         f"({err.strerror or err})") from None
    return text


def check_file_env_kwargs(env_id, env_kwargs) -> dict:
    """Return the environment options read from a policy file, or raise unless they are allowed.

    Only the options of :data:`~quad2d.learn.limits.FILE_ENV_OPTIONS` for
    ``env_id`` are accepted (not ``num_envs``, ``render_mode``, ...), and
    ``substeps``, ``max_steps``, ``laps`` and ``dt`` only as whole numbers
    within :data:`~quad2d.learn.limits.MAX_SUBSTEPS`,
    :data:`~quad2d.learn.limits.MAX_STEPS`, :data:`~quad2d.learn.limits.MAX_LAPS`
    (and a positive ``dt``); the environment checks the rest of the values.

    Parameters
    ----------
    env_id : str
        The environment the options are for.
    env_kwargs : object
        What the file holds (a dict from its JSON).

    Returns
    -------
    dict
    """
    if env_id not in FILE_ENV_OPTIONS:
        raise ValueError(f"env_id must be one of {list(FILE_ENV_OPTIONS)}, got {show(env_id)}")
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a JSON object of environment options, got {show(env_kwargs)}")
    allowed = FILE_ENV_OPTIONS[env_id]
    unknown = sorted(set(env_kwargs) - set(allowed))
    if unknown:
        raise ValueError(f"env_kwargs has options {unknown} that a policy file may not set for {env_id}; "
                         f"it may set {list(allowed)}")
    limits = {"substeps": MAX_SUBSTEPS, "max_steps": MAX_STEPS, "laps": MAX_LAPS}
    for key, high in limits.items():
        if key in env_kwargs:
            whole_number(env_kwargs[key], f"env_kwargs['{key}']", 1, high)
    if "dt" in env_kwargs:
        positive_number(env_kwargs["dt"], "env_kwargs['dt']", "s")
    return dict(env_kwargs)


def _read_headers(zf: zipfile.ZipFile) -> dict:
    """Dtype and shape of each member, read from the .npy headers before any data."""
    infos = zf.infolist()
    names = sorted(i.filename for i in infos)
    if names != sorted(f"{k}.npy" for k in _KEYS):
        raise ValueError(f"members {names}, expected {sorted(_KEYS)}")
    total = sum(i.file_size for i in infos)
    if total > MAX_FILE_BYTES:
        raise ValueError(f"its members hold {format_bytes(total)} uncompressed, more than the limit of "
                         f"{format_bytes(MAX_FILE_BYTES)}")
    headers = {}
    for info in infos:
        with zf.open(info) as f:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(f)
            else:
                raise ValueError(f"member {info.filename} has .npy format version {version}")
        headers[info.filename[:-4]] = (dtype, shape)
    return headers


def _check_headers(headers: dict) -> None:
    """Refuse members of the wrong kind or too large, from their headers alone."""
    def need(key, kinds, what, ndim):
        dtype, shape = headers[key]
        if dtype.kind not in kinds or len(shape) != ndim or dtype.hasobject:
            raise ValueError(f"{key} must be {what}, got dtype {dtype} and shape {shape}")
        return shape

    shape = need("sizes", "iu", "a 1-d array of whole numbers (layer widths)", 1)
    if not 2 <= shape[0] <= MAX_LAYERS:
        raise ValueError(f"sizes must hold 2 to {MAX_LAYERS} layer widths, got {shape[0]}")
    shape = need("theta", "f", "a 1-d array of real numbers (float)", 1)
    if shape[0] > MAX_PARAMS:
        raise ValueError(f"theta has {shape[0]} parameters, more than the limit of {MAX_PARAMS}")
    shape = need("log_std", "f", "a 1-d array of real numbers (float)", 1)
    if shape[0] > MAX_WIDTH:
        raise ValueError(f"log_std has {shape[0]} entries, more than the limit of {MAX_WIDTH}")
    need("squash", "b", "True or False (a bool array)", 0)
    for key in ("env_id", "env_kwargs", "algo"):
        dtype, _ = headers[key]
        need(key, "U", "text", 0)
        if dtype.itemsize // 4 > _MAX_TEXT:
            raise ValueError(f"{key} holds {dtype.itemsize // 4} characters, more than the limit of {_MAX_TEXT}")


def _check_sizes(sizes: list) -> None:
    if min(sizes) < 1 or max(sizes) > MAX_WIDTH:
        raise ValueError(f"sizes must be layer widths in [1, {MAX_WIDTH}], got {sizes}")
    if sizes[-1] != N_ACTIONS:
        raise ValueError(f"sizes must end in {N_ACTIONS} outputs (the actions), got {sizes}")
    n_params = sum(a * b + b for a, b in zip(sizes[:-1], sizes[1:]))
    if n_params > MAX_PARAMS:
        raise ValueError(f"sizes {sizes} make {n_params} parameters, more than the limit of {MAX_PARAMS}")


def load_policy(path) -> Policy:
    """Read a policy written by :meth:`Policy.save`.

    The file is checked before its data are loaded: its members, their
    dtypes and shapes (from the ``.npy`` headers), the network's size
    against :mod:`quad2d.learn.limits`, and its environment options
    (:func:`check_file_env_kwargs`).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Policy

    Raises
    ------
    ValueError
        If the file is missing, empty, not an ``.npz`` archive, not a
        consistent quad2d policy, or beyond the limits.
    """
    from .learners import LEARNERS

    try:
        path = os.fspath(path)
    except TypeError:
        raise ValueError(f"path must be a file name (str or os.PathLike), got {show(path)}") from None
    if not isinstance(path, str) or not os.path.isfile(path):
        raise ValueError(f"no policy file at {path!r}")
    try:
        if os.path.getsize(path) == 0:
            raise ValueError("the file is empty")
        with zipfile.ZipFile(path) as zf:
            _check_headers(_read_headers(zf))
        with np.load(path, allow_pickle=False) as data:
            sizes = [int(s) for s in data["sizes"]]
            _check_sizes(sizes)
            theta = data["theta"].astype(float)
            squash = bool(data["squash"])
            log_std = data["log_std"].astype(float)
            env_id, algo = str(data["env_id"]), str(data["algo"])
            env_kwargs = json.loads(str(data["env_kwargs"]))
        if algo not in ("", *LEARNERS):
            raise ValueError(f"algo must be one of {sorted(LEARNERS)} (or empty), got {algo!r}")
        env_kwargs = check_file_env_kwargs(env_id, env_kwargs)
        net = MLP(sizes, squash=squash)
        check_finite(theta, "theta")
        check_finite(log_std, "log_std")
        return Policy(net, theta, log_std if log_std.size else None, env_id, env_kwargs, algo)
    except (ValueError, KeyError, OSError, EOFError, zipfile.BadZipFile, json.JSONDecodeError, TypeError,
            RecursionError, UnicodeDecodeError, NotImplementedError, zlib.error, struct.error) as err:
        raise ValueError(f"{path!r} is not a valid quad2d policy file ({err})") from None
