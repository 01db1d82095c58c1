"""The package's layers: which part of quad2d may import which, and no part reaching into another's private names.

The layers, bottom up: the core (the model, the simulation and their helpers, the root modules), the controllers
(``quad2d.control``), then the racing geometry and planners (``quad2d.race``) and the real vehicle
(``quad2d.reality``), the environments (``quad2d.envs``), the learners (``quad2d.learn``); the widgets
(``quad2d.widgets``) draw the core's and the races' results. A layer imports only from layers below it. Two root
modules stand above the controllers (they analyse and estimate around a controller): ``quad2d.frequency`` and
``quad2d.kalman``; the environments (their estimate observation) and the learners stand on them.

Private names (a leading underscore) stay inside their package: another package uses only public names, except
the package-wide input checks of ``quad2d._checks``, which every layer shares.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "quad2d"
SUBPACKAGES = sorted(p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists())

#: What each part may import (besides itself); "core" is the root modules.
ALLOWED = {
    "core": set(),
    "control": {"core"},
    "analysis": {"core", "control"},  # quad2d.frequency and quad2d.kalman
    "race": {"core", "control"},
    "reality": {"core", "control"},
    "envs": {"core", "control", "analysis", "race", "reality"},
    "learn": {"core", "control", "analysis", "envs", "race", "reality"},
    "widgets": {"core", "race"},
}
ABOVE_CONTROL = {"frequency", "kalman"}
SHARED_PRIVATE = {"quad2d._checks"}


def _part(module: str) -> str:
    """The layer of a dotted module name of quad2d."""
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in SUBPACKAGES:
        return parts[1]
    if len(parts) > 1 and parts[1] in ABOVE_CONTROL:
        return "analysis"
    return "core"


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, me: str):
    """(line, imported module, imported names) for every import of quad2d in a file (module ``me``), lazy ones too."""
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "quad2d" or target.startswith("quad2d."):
                names = [a.name for a in node.names]
                if target == "quad2d":  # from quad2d import control: the subpackage itself
                    for name in names:
                        if name in SUBPACKAGES:
                            yield node.lineno, f"quad2d.{name}", []
                    names = [n for n in names if n not in SUBPACKAGES]
                yield node.lineno, target, names
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("quad2d"):
                    yield node.lineno, alias.name, []


FILES = sorted(PACKAGE.rglob("*.py"))


def _check_layers(path: Path, module: str) -> None:
    me = _part(module)
    for line, target, _ in _imports(path, module):
        theirs = _part(target)
        if theirs != me:
            assert theirs in ALLOWED[me], (f"{module}:{line} imports {target} ({theirs}), "
                                           f"but the {me} layer may import only from {sorted(ALLOWED[me])}")


def _check_private(path: Path, module: str) -> None:
    mine = module.split(".")
    my_package = ".".join(mine[:2]) if len(mine) > 1 and mine[1] in SUBPACKAGES else "quad2d"
    for line, target, names in _imports(path, module):
        parts = target.split(".")
        their_package = ".".join(parts[:2]) if len(parts) > 1 and parts[1] in SUBPACKAGES else "quad2d"
        if their_package == my_package or target in SHARED_PRIVATE:
            continue
        private_module = any(p.startswith("_") for p in parts[1:])
        private_names = [n for n in names if n.startswith("_")]
        assert not private_module and not private_names, (
            f"{module}:{line} takes {private_names or target} from {their_package}, "
            "a private part of another package: use a public name"
        )


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_a_layer_imports_only_from_layers_below(path):
    _check_layers(path, _module_name(path))


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_package_reaches_into_anothers_private_names(path):
    _check_private(path, _module_name(path))


def test_the_checks_see_both_kinds_of_violation(tmp_path):
    """A controller module that imports a learner and a private helper of the racing geometry fails both."""
    probe = tmp_path / "probe.py"
    probe.write_text("from ..learn import train\nfrom ..race.gates import _cross\nfrom .._checks import show\n",
                     encoding="utf-8")
    found = list(_imports(probe, "quad2d.control.probe"))
    assert (1, "quad2d.learn", ["train"]) in found and (2, "quad2d.race.gates", ["_cross"]) in found
    with pytest.raises(AssertionError, match="may import only"):
        _check_layers(probe, "quad2d.control.probe")
    probe.write_text("from ..race.gates import _cross\nfrom .._checks import show\n", encoding="utf-8")
    with pytest.raises(AssertionError, match="private part of another package"):
        _check_private(probe, "quad2d.control.probe")
    probe.write_text("from .._checks import show\nfrom ._base import _allocate\n", encoding="utf-8")
    _check_private(probe, "quad2d.control.probe")  # the shared checks and the package's own privates are fine
