"""Number figures, exercises and other numbered items per chapter: "Exercise 9.3", "Figure 3.1".

The chapters carry their number in their file name and title (``book/09_...``,
"9. Following a trajectory"), and the table of contents is not numbered (a
numbered one would add a second number to every title, and give the
introduction, the root page, no number at all).  With an unnumbered table of
contents Sphinx numbers every figure and exercise in one run through the whole
book ("Exercise 35").  After Sphinx has assigned those numbers, this rewrites
each one as (chapter, position in the chapter): the chapter is the two digits
that start the file name (0 for the introduction), a letter for an appendix, and the
position counts that kind of item (figure, exercise, table, code block) from 1
in each chapter, in the order Sphinx found them (document order).
Cross-references made with ``{ref}`` or ``{numref}`` show the same numbers.
"""

from __future__ import annotations

import re

_CHAPTER = re.compile(r"(?:^|/)(\d+)_[^/]*$")
_APPENDIX = re.compile(r"(?:^|/)appendix_([^/]*)$")
#: The appendices' letters, in the order of the table of contents (an appendix not listed is "A").
APPENDIX_LETTERS = {"benchmarks": "A", "reproducibility": "B", "libraries": "C"}


def chapter_of(docname: str):
    """The chapter "number" of a document: 9 for ``book/09_x``, a letter for an appendix, else None."""
    match = _CHAPTER.search(docname)
    if match:
        return int(match.group(1))
    appendix = _APPENDIX.search(docname)
    if appendix:
        return APPENDIX_LETTERS.get(appendix.group(1), "A")
    return None


def _number_per_chapter(app, env):
    changed = []
    for docname, by_type in env.toc_fignumbers.items():
        chapter = chapter_of(docname)
        if chapter is None:
            continue
        for figtype, numbers in by_type.items():
            in_order = sorted(numbers, key=lambda ident: numbers[ident])
            renumbered = {ident: (chapter, k) for k, ident in enumerate(in_order, start=1)}
            if renumbered != numbers:
                numbers.clear()
                numbers.update(renumbered)
                changed.append(docname)
    return sorted(set(changed))


def setup(app):
    # After Sphinx's own toctree collector (priority 500) has assigned the numbers.
    app.connect("env-get-updated", _number_per_chapter, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
