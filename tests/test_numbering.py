"""Figures and exercises are numbered per chapter ("Exercise 9.3"), by book/_ext/chapter_numbers.py."""

from __future__ import annotations

import re
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))

import chapter_numbers  # noqa: E402


@pytest.mark.parametrize(
    "docname, chapter",
    [("book/00_introduction", 0), ("book/09_trajectory_tracking", 9),
     ("book/11_sensors", 11), ("book/appendix_benchmarks", "A"), ("book/appendix_reproducibility", "B"), ("index", None)],
)
def test_chapter_of_a_document_is_its_file_number(docname, chapter):
    assert chapter_numbers.chapter_of(docname) == chapter


def test_book_wide_numbers_become_chapter_and_position():
    # What Sphinx assigns with an unnumbered table of contents: one run through the book.
    env = SimpleNamespace(toc_fignumbers={
        "book/00_introduction": {"exercise": {"ex-a": (1,), "ex-b": (2,)}},
        "book/03_euler_simulation": {"exercise": {"ex-d": (4,), "ex-c": (3,)},
                                     "figure": {"fig-x": (1,)}},
        "book/appendix_benchmarks": {"figure": {"fig-y": (2,)}},
    })
    changed = chapter_numbers._number_per_chapter(None, env)
    assert env.toc_fignumbers == {
        "book/00_introduction": {"exercise": {"ex-a": (0, 1), "ex-b": (0, 2)}},
        "book/03_euler_simulation": {"exercise": {"ex-c": (3, 1), "ex-d": (3, 2)},
                                     "figure": {"fig-x": (3, 1)}},
        "book/appendix_benchmarks": {"figure": {"fig-y": ("A", 1)}},
    }
    assert changed == sorted(env.toc_fignumbers)


SITE = ROOT / "_build" / "html" / "book"
BUILT = sorted(SITE.glob("[0-9][0-9]_*.html"))


@pytest.mark.site
@pytest.mark.parametrize("page", BUILT, ids=lambda p: p.stem)
def test_built_exercises_and_figures_are_numbered_within_their_chapter(page):
    html = page.read_text(encoding="utf-8")
    chapter = int(page.stem[:2])
    # the numbers of this page's own exercises and figures, in page order
    for kind in ("Exercise", "Figure"):
        own = re.findall(r'<span class="caption-number">' + kind + r" ([0-9A-Z.]+)", html)
        expected = [f"{chapter}.{k}" for k in range(1, len(own) + 1)]
        assert own == expected, (page.stem, kind)
    assert not re.search(r"[Ee]xercise \d+(?![.\d])", re.sub(r"<[^>]+>", "", html)), (
        f"{page.stem}: an exercise referred to without its chapter number (use {{ref}})"
    )



@pytest.mark.parametrize("path", sorted((ROOT / "book").glob("[0-9][0-9]_*.ipynb")), ids=lambda p: p.stem)
def test_chapter_title_carries_its_file_number(path):
    """The number in a chapter's title ("# 12. Sensors, ...") is the one its figures and exercises get."""
    import json

    first = "".join(json.loads(path.read_text(encoding="utf-8"))["cells"][0]["source"]).splitlines()[0]
    number = int(path.name[:2])
    expected = "# Introduction" if number == 0 else f"# {number}. "
    assert first.startswith(expected) or (number == 0 and first.startswith("# ")), (path.name, first)


def test_chapter_files_are_numbered_without_gaps():
    numbers = sorted(int(p.name[:2]) for p in (ROOT / "book").glob("[0-9][0-9]_*.ipynb"))
    assert numbers == list(range(len(numbers)))


def test_moved_pages_point_at_pages_of_the_book():
    """Every old address of a moved chapter redirects to a chapter of the table of contents, and
    no old address is a page again."""
    import moved_pages
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))
    files = {c["file"] for part in toc["parts"] for c in part["chapters"]}
    for old, new in moved_pages.MOVED.items():
        assert new in files and old not in files
        assert not (ROOT / f"{old}.ipynb").exists()
        page = moved_pages.redirect_page(old, new)
        target = Path(new).name + ".html"
        assert f'url={target}"' in page and "http" not in page.replace('http-equiv', '')


@pytest.mark.site
@pytest.mark.parametrize("old", sorted(__import__("moved_pages").MOVED), ids=lambda d: d.split("/")[-1])
def test_built_site_redirects_moved_pages(old):
    import moved_pages

    page = ROOT / "_build" / "html" / f"{old}.html"
    assert page.exists(), f"no redirect at {old}.html"
    target = ROOT / "_build" / "html" / f"{moved_pages.MOVED[old]}.html"
    assert target.exists() and f"url={target.name}" in page.read_text(encoding="utf-8")
