"""``import quad2d`` needs NumPy only; the heavier libraries load with the submodules that use them."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("scipy", "matplotlib", "sympy", "ipywidgets", "anywidget", "IPython")


def _loaded_after(statement: str) -> set:
    code = f"import sys\n{statement}\nprint(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
    ).stdout
    return set(out.split())


def test_import_quad2d_needs_numpy_only():
    assert _loaded_after("import quad2d") == set()


def test_simulating_with_fixed_steps_needs_numpy_only():
    statement = (
        "import numpy as np, quad2d\n"
        "quad2d.simulate(np.zeros(6), [8.0, 0.0], np.linspace(0, 1, 11), method='rk4', ground=True)"
    )
    assert _loaded_after(statement) == set()


@pytest.mark.parametrize(
    "statement, needed",
    [
        ("import quad2d.symbolic", {"sympy"}),
        ("import quad2d.widgets", {"anywidget", "ipywidgets"}),
        ("import numpy as np, quad2d; quad2d.simulate(np.zeros(6), [8.0, 0.0], [0.0, 0.1], method='dop853')", {"scipy"}),
    ],
)
def test_submodules_bring_what_they_use(statement, needed):
    assert needed <= _loaded_after(statement)
