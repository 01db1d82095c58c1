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


# The chapters whose exercises are written to run on their own (no solution may lean on a
# variable of the chapter's body): each solution's code, run in a fresh namespace after the
# chapter's first code cell (its imports and parameters), must finish without an error.
SELF_CONTAINED = [
    "book/06_hovering.ipynb",
    "book/07_feedback_pd.ipynb",
    "book/08_lqr.ipynb",
    "book/09_trajectory_tracking.ipynb",
    "book/10_model_predictive_control.ipynb",
    "book/11_real_world.ipynb",
    "book/12_sensors_delays.ipynb",
]

#: Chapters 0-5: solutions that run on their own too, and figures captioned through the code
#: cell's metadata (mystnb figure and image options), checked below.
FIGURE_RULES = [
    "book/00_introduction.ipynb",
    "book/01_free_body_diagram.ipynb",
    "book/02_state_space.ipynb",
    "book/03_euler_simulation.ipynb",
    "book/04_euler_accuracy.ipynb",
    "book/05_many_quadcopters.ipynb",
]


def _solutions(nb) -> list[tuple[str, str]]:
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    found = []
    for match in re.finditer(r"^(`{4,})\{solution\}\s+(\S+)\n(.*?)^\1\s*$", markdown, flags=re.S | re.M):
        code = re.findall(r"^```python\n(.*?)^```\s*$", match.group(3), flags=re.S | re.M)
        found.append((match.group(2), "\n".join(code)))
    return found


def _setup_cell(nb) -> str:
    for c in nb["cells"]:
        if c["cell_type"] == "code" and "remove-cell" not in c.get("metadata", {}).get("tags", []):
            return "".join(c["source"])
    raise AssertionError("no setup cell")


_RUN_SOLUTIONS = r"""
import contextlib, io, json, sys, traceback
import matplotlib
matplotlib.use("Agg")
setup, solutions = json.load(sys.stdin)
base = {"__name__": "__main__"}
with contextlib.redirect_stdout(io.StringIO()):
    exec(compile(setup, "setup cell", "exec"), base)
failed = {}
for label, code in solutions:
    namespace = dict(base)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, label, "exec"), namespace)
    except Exception:
        failed[label] = traceback.format_exc(limit=3)
    import matplotlib.pyplot as plt
    plt.close("all")
print(json.dumps(failed))
"""


#: The learning chapters: solutions that run on their own too (they fly Params.realistic()
#: throughout, so the vehicle rule of chapters 6-12 does not apply).
LEARNING = ["book/13_learning_to_hover.ipynb", "book/14_policy_gradients.ipynb",
            "book/15_racing.ipynb", "book/16_reality_gap.ipynb"]


@pytest.mark.parametrize("path", FIGURE_RULES + SELF_CONTAINED + LEARNING)
def test_exercise_solutions_run_on_their_own(path):
    import subprocess
    import sys

    nb = json.loads((ROOT / path).read_text())
    solutions = _solutions(nb)
    exercises = re.findall(r"```\{exercise\}.*?:label:\s*(\S+)",
                           "\n".join("".join(c["source"]) for c in nb["cells"]), flags=re.S)
    assert sorted(label for label, _ in solutions) == sorted(exercises)
    with_code = [(label, code) for label, code in solutions if code.strip()]
    assert with_code, f"{path}: no solution has code"
    done = subprocess.run(
        [sys.executable, "-c", _RUN_SOLUTIONS], input=json.dumps([_setup_cell(nb), with_code]),
        capture_output=True, text=True, cwd=ROOT, timeout=900,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    failed = json.loads(done.stdout.strip().splitlines()[-1])
    assert not failed, f"{path}: solutions that do not run on their own: {failed}"


@pytest.mark.parametrize("path", FIGURE_RULES + SELF_CONTAINED + LEARNING)
def test_exercises_have_a_difficulty(path):
    nb = json.loads((ROOT / path).read_text())
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    bodies = re.findall(r"```\{exercise\}[^\n]*\n:label:\s*(\S+)\n(.*?)^```\s*$", markdown, flags=re.S | re.M)
    assert bodies
    for label, body in bodies:
        assert re.search(r"\*Difficulty: (basic|intermediate|advanced)\.\*", body), (
            f"{path}: exercise {label} has no difficulty"
        )


@pytest.mark.parametrize("path", FIGURE_RULES + SELF_CONTAINED + LEARNING)
def test_exercises_are_referred_to_by_label(path):
    # "exercise 3" breaks when exercises move and renders as the book-wide number; {numref} does not.
    nb = json.loads((ROOT / path).read_text())
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert not re.findall(r"\bexercises? \d", markdown, flags=re.I), f"{path}: exercise referred to by number"


@pytest.mark.parametrize("path", FIGURE_RULES + SELF_CONTAINED + LEARNING)
def test_prose_numbers_are_not_in_code_notation(path):
    # "7.1e+05" is code; quad2d.prose.sci writes 7.1 x 10^5 for the prose.
    nb = json.loads((ROOT / path).read_text())
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    assert not re.findall(r"\{glue:text\}`[\w]+:[^`]*[eE]`", markdown), f"{path}: a glued number in e-notation"


@pytest.mark.parametrize("path", SELF_CONTAINED + LEARNING)
def test_figures_have_numbered_captions_and_alt_text(path):
    nb = json.loads((ROOT / path).read_text())
    markdown = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    glued = re.findall(r"glue\(\"(ch\d+_fig_\w+)\", fig", "\n".join(
        "".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"))
    assert glued, f"{path}: no captioned figures"
    for key in glued:
        block = re.search(r"```\{glue:figure\} " + key + r"\n:name: (fig-[\w-]+)\n:alt: (.+?)\n\n(.+?)\n```",
                          markdown, flags=re.S)
        assert block, f"{path}: figure {key} has no glue:figure with a name, alt text and caption"
        assert len(block.group(2).split()) >= 12, f"{path}: alt text of {key} does not describe it"
    shown = [i for i, c in enumerate(nb["cells"]) if c["cell_type"] == "code" and "plt.show()" in "".join(c["source"])]
    assert not shown, f"{path}: figures shown without a caption, cells {shown}"


@pytest.mark.parametrize("path", SELF_CONTAINED)
def test_chapter_says_which_vehicle_it_flies(path):
    # The post's vehicle (Params()) is the main one of these chapters; the realistic one is named
    # wherever a conclusion rests on the post's very small moment of inertia.
    nb = json.loads((ROOT / path).read_text())
    cells = [c for c in nb["cells"] if c["cell_type"] == "markdown"]
    opening = "\n".join("".join(c["source"]) for c in cells[:3])  # title, objectives, prerequisites
    assert "`Params()`" in opening and "`Params.realistic()`" in opening, (
        f"{path}: the opening does not say which vehicle the chapter uses"
    )


# --- Chapters 0-5: figures captioned in their code cell's metadata, folded check cells ------------

def _cells(path):
    return json.loads((ROOT / path).read_text())["cells"]


def _shows_a_figure(source):
    return bool(re.search(r"plt\.show\(\)|^\s*(fig\s*=\s*)?plot_states\(|free_body_diagram\(", source, re.M))


@pytest.mark.parametrize("path", FIGURE_RULES)
def test_every_figure_has_a_numbered_caption_and_alt_text(path):
    chapter = int(Path(path).name[:2])
    markdown = "\n".join("".join(c["source"]) for c in _cells(path) if c["cell_type"] == "markdown")
    for cell in _cells(path):
        tags = cell.get("metadata", {}).get("tags", [])
        source = "".join(cell["source"])
        if cell["cell_type"] != "code" or not _shows_a_figure(source):
            continue
        if {"remove-output", "remove-cell"} & set(tags):
            continue  # an explorer's live output, not a figure of the page
        options = cell["metadata"].get("mystnb", {})
        figure, image = options.get("figure", {}), options.get("image", {})
        name = figure.get("name", "")
        assert name.startswith(f"fig-ch{chapter}-"), f"{path} cell {cell['id']}: no figure name"
        assert len(figure.get("caption", "")) > 40, f"{path}: {name} has no real caption"
        alt = image.get("alt", "")
        assert len(alt) > 60 and not re.search(r"\.(png|svg|jpg)\b|_images/", alt), (
            f"{path}: {name} needs alt text that describes the figure"
        )
        assert re.search(r"\{numref\}`" + re.escape(name) + "`", markdown), (
            f"{path}: the text never refers to {name}"
        )


@pytest.mark.parametrize("path", FIGURE_RULES)
def test_long_check_cells_are_folded(path):
    """A cell that is mostly asserts is folded (its checks still run), not shown in full."""
    for cell in _cells(path):
        if cell["cell_type"] != "code":
            continue
        lines = [line for line in "".join(cell["source"]).splitlines()
                 if line.strip() and not line.strip().startswith("#")]
        checks = [line for line in lines if re.match(r"\s*(assert\b|np\.testing\.assert)", line)]
        if len(lines) >= 5 and len(checks) >= len(lines) / 2:
            tags = set(cell.get("metadata", {}).get("tags", []))
            assert tags & {"hide-input", "remove-input", "remove-cell"}, (
                f"{path} cell {cell['id']}: a long check cell, fold it (tag hide-input)"
            )
