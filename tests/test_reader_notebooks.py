"""Reader notebooks (written by the build in place of the download button's source copies):
plain Markdown that Colab and a plain JupyterLab render, and code that runs top to bottom.

Needs ``make book`` (the reader notebooks are ``_build/html/_sources/book/*.ipynb``).
"""

from __future__ import annotations

import ast
import json
import re
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
READERS = sorted((ROOT / "_build" / "html" / "_sources" / "book").glob("*.ipynb"))
SOURCES = {p.stem for p in (ROOT / "book").glob("*.ipynb")}

pytestmark = pytest.mark.site  # needs the built site (make book)

# MyST that plain Markdown renderers show raw: roles, directive fences, targets, comments.
MYST = [
    (re.compile(r"\{[a-zA-Z][\w:-]*\}`"), "a role"),
    (re.compile(r"^\s*(`{3,}|:{3,})\s*\{[\w:-]+\}", re.M), "a directive"),
    (re.compile(r"^\s*\([\w-]+\)=\s*$", re.M), "a target label"),
    (re.compile(r"^\s*:(label|class|name|tags):", re.M), "a directive option"),
]


def _shown(value: str, spec: str) -> str:
    """A glued value (its text/plain repr) as myst-nb's {glue:text} shows it with a format spec."""
    try:
        number = ast.literal_eval(value)
    except (ValueError, SyntaxError):  # nan, inf, or a bare string such as PPO or 64 × 64
        if value in ("nan", "inf", "-inf"):
            number = float(value)
        else:
            return value.strip("'\"")
    return format(number, spec) if spec else value.strip("'\"")


def _cell_timeout(stem: str) -> int:
    """The build's time limit of one cell of a chapter, s: the chapter's own (notebook metadata
    ``execution.timeout``, set where training takes long on a slow machine) or the book's (_config.yml)."""
    import yaml

    default = int(yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))["execute"]["timeout"])
    source = ROOT / "book" / f"{stem}.ipynb"
    if not source.exists():
        return default
    meta = json.loads(source.read_text(encoding="utf-8")).get("metadata", {})
    return int(meta.get("execution", {}).get("timeout", default))


def _markdown(nb) -> list[str]:
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"]


def test_every_chapter_has_a_reader_notebook():
    assert READERS, "no reader notebooks: run 'make book' first"
    assert SOURCES <= {p.stem for p in READERS}


@pytest.mark.parametrize("path", READERS, ids=lambda p: p.stem)
def test_reader_notebook_has_no_myst_syntax(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    if (ROOT / "book" / path.name).exists():
        source = _markdown(json.loads((ROOT / "book" / path.name).read_text(encoding="utf-8")))
    else:  # a MyST Markdown notebook
        source = [(ROOT / "book" / (path.stem + ".md")).read_text(encoding="utf-8")]
    for text in _markdown(nb):
        for pattern, what in MYST:
            m = pattern.search(text)
            assert not m, f"{path.name}: {what} left in a Markdown cell: {text[max(0, m.start() - 60):m.end() + 60]!r}"
    # The numbers were resolved: every glued value the source cites now reads as a number.
    glue_file = ROOT / "_build" / "jupyter_execute" / "book" / (path.stem + ".glue.json")
    glue = json.loads(glue_file.read_text(encoding="utf-8")) if glue_file.exists() else {}
    text = "\n".join(_markdown(nb))
    for key, spec in re.findall(r"\{glue:text\}`([\w-]+):?([^`]*)`", "\n".join(source)):
        value = glue[key]["data"]["text/plain"]
        shown = _shown(value, spec)
        assert shown in text, f"{path.name}: the glued {key} should read {shown!r}"
    # Figures as on the page: the executed outputs came along.
    code_outputs = [c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"]
    images = [t for t in _markdown(nb) if "<img src=\"data:image/" in t]
    assert any(code_outputs) or images, f"{path.name}: no outputs and no figures"
    # Labelled equations are $$ ... \tag{n} $$.
    n_labelled = sum(len(re.findall(r"^:label:\s*eq", t, flags=re.M)) for t in source)
    assert "\n".join(_markdown(nb)).count("\\tag{") >= n_labelled


def _declares_long_cells(stem: str) -> bool:
    """Whether a chapter declares its own, longer cell limit (metadata ``execution.timeout``):
    the chapters whose training takes most of the build's time (chapters 14-16)."""
    source = ROOT / "book" / f"{stem}.ipynb"
    if not source.exists():
        return False
    return "timeout" in json.loads(source.read_text(encoding="utf-8")).get("metadata", {}).get("execution", {})


def _code_cells(nb: dict) -> list[str]:
    return ["".join(c["source"]) if isinstance(c["source"], list) else c["source"]
            for c in nb["cells"] if c["cell_type"] == "code"]


@pytest.mark.parametrize("path", [p for p in READERS if (ROOT / "book" / p.name).exists()], ids=lambda p: p.stem)
def test_reader_notebook_code_is_the_code_the_build_executed(path):
    """The reader notebook's code is the chapter's, cell for cell, with only the glue import replaced by
    a no-op: the build executed exactly this code top to bottom in a fresh kernel started where the
    chapters live (jupyter-cache, failing on any error), so what runs there runs here."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("reader_notebooks", ROOT / "book" / "_ext" / "reader_notebooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    shim = module.GLUE_SHIM
    source = _code_cells(json.loads((ROOT / "book" / path.name).read_text(encoding="utf-8")))
    reader = _code_cells(json.loads(path.read_text(encoding="utf-8")))
    assert len(reader) == len(source), f"{path.name}: {len(reader)} code cells, the chapter has {len(source)}"
    for i, (ours, theirs) in enumerate(zip(reader, source)):
        expected = re.sub(r"^from myst_nb import glue\s*$", shim, theirs, flags=re.M)
        assert ours == expected, f"{path.name}: code cell {i} differs from the chapter's"


@pytest.mark.parametrize("path", sorted((ROOT / "book").glob("*.ipynb")), ids=lambda p: p.stem)
def test_glue_is_only_ever_called_for_its_effect(path):
    """The reader notebooks replace ``glue`` by a function that returns None; that is harmless only
    if no chapter uses what ``glue`` returns or passes it on (every call is a statement of its own)."""
    for i, code in enumerate(_code_cells(json.loads(path.read_text(encoding="utf-8")))):
        # IPython's magics (%pip) are not Python: each becomes a pass at its own indentation.
        lines = [ln[: len(ln) - len(ln.lstrip())] + "pass" if ln.lstrip().startswith(("%", "!")) else ln
                 for ln in code.splitlines()]
        tree = ast.parse("\n".join(lines))
        statements = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "glue":
                assert id(node) in statements, f"{path.name}: code cell {i} uses the value of glue(...) (line {node.lineno})"
            if isinstance(node, ast.Name) and node.id == "glue" and not isinstance(node.ctx, ast.Load):
                raise AssertionError(f"{path.name}: code cell {i} rebinds the name glue (line {node.lineno})")


def test_reader_notebooks_run_top_to_bottom_in_a_fresh_kernel():
    """The chapters, one after the other, each in a new kernel started where the chapters live: the
    reader's route (the install cell, the glue shim, no Sphinx). A chapter that declares long cells
    (its training is most of the build's time) is not executed a second time: its code is the code the
    build executed (the test above), so running it again would repeat the build, not test the reader's route."""
    import nbformat
    from nbclient import NotebookClient

    timings, skipped = {}, []
    for path in READERS:
        if _declares_long_cells(path.stem):
            skipped.append(path.stem)
            continue
        nb = nbformat.reads(path.read_text(encoding="utf-8"), as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        start = time.perf_counter()
        NotebookClient(nb, timeout=_cell_timeout(path.stem), kernel_name="python3",
                       resources={"metadata": {"path": str(ROOT / "book")}}).execute()
        timings[path.stem] = round(time.perf_counter() - start, 1)
    # Only chapters that train (the learning part, from chapter 13 on) may declare long cells; the reader's
    # route is still executed for most of the book, including a learning chapter.
    assert all(int(stem[:2]) >= 13 for stem in skipped), f"only training chapters may skip: {skipped}"
    assert len(timings) >= len(READERS) - 4, f"too few chapters executed the reader's way: {sorted(timings)}"
    print(f"reader notebooks executed in {sum(timings.values()):.0f} s: {timings}; checked by their code only: {skipped}")
