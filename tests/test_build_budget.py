"""The build and the tests do not depend on the speed of the machine.

Budgets are iterations and env steps; seconds are measured and reported (glued), and their targets
live in ``make bench``. So no notebook cell and no test asserts a wall-clock time, and every cell has
a time limit that a slow machine meets while a stalled cell still fails the build in bounded time.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "book").glob("*.ipynb"))
TESTS = sorted((ROOT / "tests").glob("*.py"))

#: Calls that read a clock.
CLOCKS = {"perf_counter", "perf_counter_ns", "monotonic", "monotonic_ns", "process_time", "time", "time_ns"}
#: Names of results that hold measured seconds (dictionary keys and attributes of the package's reports).
SECONDS = {"seconds", "solve_time", "wall_s", "train_s", "execution_seconds"}

#: Longest time limit of one cell, s: a stalled cell fails the build within this.
MAX_CELL_TIMEOUT = 3600


def _reads_clock(node: ast.AST, tainted: set[str]) -> bool:
    for sub in ast.walk(node):
        if isinstance(sub, ast.Call):
            f = sub.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            base = f.value.id if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) else ""
            if name in CLOCKS and (base in ("time", "") and name != "time" or base == "time"):
                return True
        if isinstance(sub, ast.Name) and sub.id in tainted:
            return True
        if isinstance(sub, ast.Attribute) and sub.attr in SECONDS:
            return True
        if isinstance(sub, ast.Subscript) and isinstance(sub.slice, ast.Constant) and sub.slice.value in SECONDS:
            return True
    return False


def wall_clock_asserts(source: str) -> list[str]:
    """The assert statements of ``source`` that test a value computed from a clock reading.

    A name is tainted when it is assigned from an expression that reads a clock (``time.perf_counter()``
    and friends) or a measured-seconds field (``report["seconds"]``, ``result.solve_time``), or from a
    tainted name; an assert is flagged when its test reads a clock or a tainted name.
    """
    tree = ast.parse(source)
    tainted: set[str] = set()
    changed = True
    while changed:  # propagate through chains of assignments, in any order
        changed = False
        for node in ast.walk(tree):
            targets, value = [], None
            if isinstance(node, ast.Assign):
                targets, value = node.targets, node.value
            elif isinstance(node, (ast.AugAssign, ast.AnnAssign)) and node.value is not None:
                targets, value = [node.target], node.value
            if value is None or not _reads_clock(value, tainted):
                continue
            for target in targets:
                names = target.elts if isinstance(target, (ast.Tuple, ast.List)) else [target]
                for name in names:  # plain names only: x[k] = ... taints neither x nor k
                    if isinstance(name, ast.Name) and name.id not in tainted:
                        tainted.add(name.id)
                        changed = True
    return [ast.unparse(node.test) for node in ast.walk(tree)
            if isinstance(node, ast.Assert) and _reads_clock(node.test, tainted)]


def _code(path: Path) -> str:
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    lines = []
    for cell in cells:
        if cell["cell_type"] == "code":
            src = "".join(cell["source"])
            # IPython magics (%pip, !cmd) become `pass` at their indentation, so that the cell parses.
            lines.append("\n".join(line[: len(line) - len(line.lstrip())] + "pass"
                                   if line.lstrip().startswith(("%", "!")) else line for line in src.splitlines()))
    return "\n\n".join(lines)


def test_the_detector_finds_what_it_should():
    assert wall_clock_asserts("t0 = time.perf_counter()\nrun()\nwall = time.perf_counter() - t0\nassert wall < 5")
    assert wall_clock_asserts("import time\nstart = time.perf_counter()\nassert time.perf_counter() - start < 30")
    assert wall_clock_asserts("train_s = [r[1][-1]['seconds'] for r in runs]\nassert max(train_s) < 180.0")
    assert wall_clock_asserts("lap = solve()\nassert lap.solve_time < 20")
    # Simulated times are not wall-clock times.
    assert not wall_clock_asserts("t_s = settling_time(run)\nassert t_s < 4.0")
    assert not wall_clock_asserts("rate = n / (time.perf_counter() - t0)\nprint(rate)\nassert n > 0")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_notebook_asserts_a_wall_clock_time(path):
    found = wall_clock_asserts(_code(path))
    assert not found, f"{path.name} asserts wall-clock times: {found}"


@pytest.mark.parametrize("path", TESTS, ids=lambda p: p.stem)
def test_no_test_asserts_a_wall_clock_time(path):
    if path.name == Path(__file__).name:
        return  # the detector's own examples
    found = wall_clock_asserts(path.read_text(encoding="utf-8"))
    assert not found, f"{path.name} asserts wall-clock times: {found}"


def test_every_cell_has_a_bounded_time_limit():
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
    default = config["execute"]["timeout"]
    assert isinstance(default, int) and 0 < default <= MAX_CELL_TIMEOUT
    own = {}
    for path in NOTEBOOKS:
        meta = json.loads(path.read_text(encoding="utf-8")).get("metadata", {})
        if "execution" in meta:
            own[path.stem] = meta["execution"].get("timeout")
    for stem, timeout in own.items():
        assert isinstance(timeout, int) and default < timeout <= MAX_CELL_TIMEOUT, (stem, timeout)
    # The racer's training (several PPO runs in one cell) has its own, longer limit.
    assert "15_racing" in own
