"""The limits of what quad2d.learn allocates or accepts from a file, and its memory estimates.

A policy file is data from elsewhere: its sizes and its environment options
are checked against these limits before anything is allocated (the members'
headers are read before their data), so that a small crafted file cannot
ask for gigabytes or hours.  A learner or an evaluation estimates the
memory its buffers would take from its settings, before it builds them,
and refuses with the figure when it exceeds :data:`MAX_MEMORY`.

The estimates are upper bounds of the arrays a run keeps (float64, 8 bytes
an entry) plus a fixed cost per sub-environment, :data:`ENV_BYTES`; they
are meant to tell 1 GB from 1 TB, not to the byte.
"""

from __future__ import annotations

__all__ = ["MAX_MEMORY", "MAX_WIDTH", "MAX_LAYERS", "MAX_PARAMS", "MAX_FILE_BYTES", "MAX_SUBSTEPS",
           "MAX_STEPS", "MAX_LAPS", "ENV_BYTES", "FILE_ENV_OPTIONS", "network_bytes", "env_bytes"]

#: Largest memory a run may ask for (bytes, 2 GiB): the estimate is checked before allocating.
MAX_MEMORY = 2 * 2**30
#: Widest layer of a policy network (units).
MAX_WIDTH = 4096
#: Most layers of a policy network (input and output included).
MAX_LAYERS = 16
#: Most parameters of a policy network (entries of theta: 10**7, 80 MB).
MAX_PARAMS = 10**7
#: Largest uncompressed size of a policy file's members together (bytes, 256 MiB).
MAX_FILE_BYTES = 256 * 2**20
#: Most physics substeps per control step an environment option from a file may ask for.
MAX_SUBSTEPS = 100
#: Most actions per episode (``max_steps``) an environment option from a file may ask for.
MAX_STEPS = 10_000
#: Most laps per episode an environment option from a file may ask for.
MAX_LAPS = 100
#: Estimated memory of one sub-environment apart from the learners' buffers (bytes; measured about 1.6 KB).
ENV_BYTES = 4096
#: The environment options a policy file may carry, per environment id (the rest are refused).
FILE_ENV_OPTIONS = {
    "quad2d/Hover-v0": ("action_mode", "dt", "substeps", "max_steps", "domain_randomisation", "gusts", "target"),
    "quad2d/Race-v0": ("action_mode", "dt", "substeps", "max_steps", "domain_randomisation", "gusts", "track",
                       "laps", "reward"),
}


def network_bytes(sizes, rows: int) -> int:
    """Bytes of the activations of a network of layer widths ``sizes`` on ``rows`` inputs at once.

    Parameters
    ----------
    sizes : sequence of int
        Layer widths, input first.
    rows : int
        Inputs in one call (e.g. the sub-environments).

    Returns
    -------
    int
        ``8 rows sum(sizes)`` twice over (the forward values and a gradient of the same size).
    """
    return 2 * 8 * int(rows) * sum(int(s) for s in sizes)


def env_bytes(num_envs: int, per_env_entries: int = 0) -> int:
    """Bytes of ``num_envs`` sub-environments and ``per_env_entries`` float64 entries kept for each.

    Parameters
    ----------
    num_envs : int
        Sub-environments.
    per_env_entries : int
        Entries a run keeps per sub-environment (e.g. a rollout buffer's ``T (n_obs + 5)``).

    Returns
    -------
    int
    """
    return int(num_envs) * (ENV_BYTES + 8 * int(per_env_entries))
