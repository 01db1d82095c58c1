"""Shared test setup: import path, Hypothesis profile and small helpers."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

# Let ``pytest tests`` import the package from the source tree even when it is
# not installed (an installed copy would otherwise be used; the tree wins).
_ROOT = Path(__file__).resolve().parents[1]
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

# Modest example counts so the whole suite runs in seconds; no deadline because
# the first call of a test pays for NumPy warm-up on a shared machine.
settings.register_profile(
    "quad2d",
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
# A longer hunt for edge cases: ``pytest tests --hypothesis-profile=thorough``.
settings.register_profile("thorough", max_examples=2000, deadline=None)
settings.load_profile("quad2d")


@pytest.fixture(scope="session")
def p():
    """The default (post's) parameters; immutable, so one instance serves all tests."""
    from quad2d import Params

    return Params()
