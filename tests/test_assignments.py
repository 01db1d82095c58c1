"""The graded problem sets: each one's autograder gives the reference solution full marks,
the blank student notebook zero on every question, and a submission with typical mistakes
partial marks with messages that say what is wrong.

Needs ``make assignments`` (part of ``make test``), which builds ``_build/assignments``.
Grading runs offline and in this process, with otter-grader's ``otter run`` machinery.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BUILT = ROOT / "_build" / "assignments"
NAMES = sorted(p.stem for p in (ROOT / "assignments").glob("*.ipynb"))
MISTAKES = yaml.safe_load((ROOT / "assignments" / "wrong_submissions.yml").read_text())

pytestmark = [
    pytest.mark.site,  # needs the build (make assignments)
    # otter-grader 7.0.0 calls DataFrame.drop(inplace=True), which pandas 3.1 deprecates.
    pytest.mark.filterwarnings("ignore:The inplace keyword:DeprecationWarning"),
]


def _paths(name):
    grader = BUILT / name / "autograder" / f"{name}-autograder.zip"
    if not grader.exists():
        pytest.fail(f"{grader} is missing: run 'make assignments' first")
    return {
        "zip": grader,
        "solution": BUILT / name / "autograder" / f"{name}.ipynb",
        "student": BUILT / name / "student" / f"{name}.ipynb",
    }


def _grade(notebook: Path, grader: Path) -> dict:
    """Grade one notebook offline; return {question: (score, possible, failure messages)}."""
    import otter.run

    results = otter.run.main(str(notebook), autograder=str(grader), output_dir=None, no_logo=True)
    graded = {}
    for question, result in results.results.items():
        messages = [tc.message for tc in result.test_case_results if not tc.passed]
        graded[question] = (result.score, result.possible, "\n".join(messages))
    assert graded, f"no questions graded in {notebook}"
    return graded


def _questions(name) -> list[str]:
    nb = json.loads((ROOT / "assignments" / f"{name}.ipynb").read_text())
    names = []
    for cell in nb["cells"]:
        source = "".join(cell["source"])
        if cell["cell_type"] == "raw" and source.startswith("# BEGIN QUESTION"):
            names.append(yaml.safe_load(source.split("\n", 1)[1])["name"])
    return names


def test_every_problem_set_has_a_wrong_submission():
    assert len(NAMES) >= 8, NAMES  # six problem sets and two capstones
    assert sorted(MISTAKES) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_reference_solution_gets_full_marks(name):
    paths = _paths(name)
    graded = _grade(paths["solution"], paths["zip"])
    assert sorted(graded) == sorted(_questions(name))
    for question, (score, possible, messages) in graded.items():
        assert possible > 0, question
        assert score == possible, f"{name} {question}: {score}/{possible}\n{messages}"


@pytest.mark.parametrize("name", NAMES)
def test_blank_student_notebook_gets_zero(name):
    paths = _paths(name)
    student = json.loads(paths["student"].read_text())
    text = "\n".join("".join(c["source"]) for c in student["cells"])
    assert "BEGIN SOLUTION" not in text and "# SOLUTION" not in text and "HIDDEN" not in text
    graded = _grade(paths["student"], paths["zip"])
    for question, (score, possible, _) in graded.items():
        assert score == 0, f"{name} {question}: a blank answer scored {score}/{possible}"


@pytest.mark.parametrize("name", NAMES)
def test_wrong_submission_gets_partial_marks_and_says_why(name, tmp_path):
    paths = _paths(name)
    nb = json.loads(paths["solution"].read_text())
    wrong = {}
    for mistake in MISTAKES[name]:
        hits = [c for c in nb["cells"] if c["cell_type"] == "code" and mistake["find"] in "".join(c["source"])]
        assert len(hits) == 1, f"{name}: {mistake['find']!r} must be in exactly one code cell"
        hits[0]["source"] = "".join(hits[0]["source"]).replace(mistake["find"], mistake["replace"])
        wrong.setdefault(mistake["question"], []).append(mistake["message"])
    submission = tmp_path / f"{name}.ipynb"
    submission.write_text(json.dumps(nb))
    graded = _grade(submission, paths["zip"])
    total = sum(score for score, _, _ in graded.values())
    possible = sum(p for _, p, _ in graded.values())
    assert 0 < total < possible, f"{name}: the wrong submission scored {total}/{possible}"
    for question, (score, possible_q, messages) in graded.items():
        if question not in wrong:
            assert score == possible_q, f"{name} {question}: no mistake, yet {score}/{possible_q}\n{messages}"
            continue
        assert score < possible_q, f"{name} {question}: the mistake was not caught"
        for expected in wrong[question]:
            assert expected in messages, f"{name} {question}: no message says {expected!r}:\n{messages}"
