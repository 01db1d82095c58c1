"""The chapters as committed: clean notebooks that follow the book's chapter template.

The notebooks are executed by the book build (``make book``, part of ``make test``),
which fails on any cell error or output on stderr; these tests check the sources.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _toc_files() -> list[str]:
    text = (ROOT / "_toc.yml").read_text()
    return re.findall(r"^\s*(?:root|- file):\s*(\S+)", text, flags=re.M)


CHAPTERS = _toc_files()
NOTEBOOKS = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "book").glob("*.ipynb"))


def test_every_notebook_is_in_the_table_of_contents():
    assert CHAPTERS[0] == "book/00_introduction"
    assert sorted(f + ".ipynb" for f in CHAPTERS if (ROOT / (f + ".ipynb")).exists()) == NOTEBOOKS
    for f in CHAPTERS:
        assert (ROOT / (f + ".ipynb")).exists() or (ROOT / (f + ".md")).exists(), f


@pytest.mark.parametrize("path", NOTEBOOKS)
def test_notebook_is_committed_without_outputs(path):
    nb = json.loads((ROOT / path).read_text())
    dirty = [
        i for i, c in enumerate(nb["cells"])
        if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count") is not None)
    ]
    assert not dirty, f"{path}: cells {dirty} keep outputs or execution counts"
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3"


@pytest.mark.parametrize("path", NOTEBOOKS)
def test_chapter_follows_the_template(path):
    nb = json.loads((ROOT / path).read_text())
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    headings = re.findall(r"^## (.+?)\s*$", markdown, flags=re.M)
    required = ["Objectives", "Prerequisites", "Summary", "Exercises", "What's next"]
    positions = []
    for name in required:
        assert name in headings, f"{path}: no '## {name}' section"
        positions.append(headings.index(name))
    assert positions == sorted(positions), f"{path}: sections out of order: {headings}"
    assert len(headings) > len(required), f"{path}: no body sections between the template's"
    exercises = re.findall(r"```\{exercise\}.*?:label:\s*(\S+)", markdown, flags=re.S)
    assert exercises, f"{path}: no exercises"
    for label in exercises:
        assert re.search(r"```\{solution\}\s+" + re.escape(label) + r"\b", markdown), (
            f"{path}: exercise {label} has no solution"
        )
    assert markdown.count(":class: dropdown") >= len(exercises), f"{path}: solutions not in dropdowns"
