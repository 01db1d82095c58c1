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


def test_reader_notebooks_run_top_to_bottom_in_a_fresh_kernel():
    """All chapters, one after the other, each in a new kernel started where the chapters live."""
    import nbformat
    from nbclient import NotebookClient

    timings = {}
    for path in READERS:
        nb = nbformat.reads(path.read_text(encoding="utf-8"), as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        start = time.perf_counter()
        NotebookClient(nb, timeout=_cell_timeout(path.stem), kernel_name="python3",
                       resources={"metadata": {"path": str(ROOT / "book")}}).execute()
        timings[path.stem] = round(time.perf_counter() - start, 1)
    print(f"reader notebooks executed in {sum(timings.values()):.0f} s: {timings}")
