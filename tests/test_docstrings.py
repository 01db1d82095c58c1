"""Every public function and class of quad2d passes the numpydoc checks that matter (numpydoc.validate)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest
from numpydoc.docscrape import ClassDoc
from numpydoc.validate import validate

def _modules() -> list:
    """Every public module of quad2d, found by walking the package (so that no new module escapes the test).

    Private modules (a name part starting with ``_``, ``__main__`` included) are left out: what they
    define is not public.
    """
    import quad2d

    names = ["quad2d"]
    for info in pkgutil.walk_packages(quad2d.__path__, prefix="quad2d."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


MODULES = _modules()


def _public():
    seen = set()
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            seen.add(id(obj))
            yield pytest.param(obj, id=f"{obj.__module__}.{obj.__qualname__}")


#: The numpydoc checks that matter here (numpydoc.validate's codes): a docstring
#: with a summary, every argument documented and none that does not exist, a
#: Returns section for what returns something.
CHECKS = {
    "GL08": "no docstring",
    "SS01": "no summary",
    "PR01": "an argument is not documented",
    "PR02": "a documented argument does not exist",
    "RT01": "no Returns section",
}


def _attributes(obj) -> set:
    """Names a class documents under Attributes (a dataclass's or NamedTuple's fields are its arguments)."""
    if not inspect.isclass(obj):
        return set()
    return {name.strip() for item in ClassDoc(obj, config={"show_class_members": False})["Attributes"]
            for name in item.name.split(",")}


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # ipywidgets' deprecated class attributes
@pytest.mark.parametrize("obj", list(_public()))
def test_docstring_passes_the_numpydoc_checks_that_matter(obj):
    result = validate(f"{obj.__module__}.{obj.__qualname__}")
    problems = [(code, message) for code, message in result["errors"] if code in CHECKS]
    attributes = _attributes(obj)
    if attributes:  # fields documented as Attributes count as documented arguments
        missing = set(_undocumented(obj)) - attributes
        problems = [(c, m) for c, m in problems if c != "PR01"] + ([("PR01", f"not documented: {sorted(missing)}")]
                                                                  if missing else [])
    assert not problems, f"{obj.__qualname__}: " + "; ".join(f"{CHECKS[c]} ({c}: {m})" for c, m in problems)


def _undocumented(obj) -> list:
    """Arguments of a class's constructor that its Parameters section leaves out."""
    params = {name.strip() for item in ClassDoc(obj, config={"show_class_members": False})["Parameters"]
              for name in item.name.split(",")}
    init = obj.__init__ if inspect.isfunction(obj.__init__) else None
    try:
        signature = inspect.signature(obj) if init is None else inspect.signature(init)
    except (TypeError, ValueError):
        return []
    return [a for a, p in signature.parameters.items()
            if a != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and a not in params]


def _half_documented(a, b):
    """Add two numbers.

    Parameters
    ----------
    a : float
        The first.

    Returns
    -------
    float
        The sum.
    """
    return a + b


def test_the_checks_catch_an_undocumented_argument():
    codes = {code for code, _ in validate(f"{__name__}._half_documented")["errors"]}
    assert "PR01" in codes and not {"GL08", "SS01", "PR02", "RT01"} & codes
