"""The book's build time (clean and cached) and the weight of its heaviest page.

Run from the repository root::

    python benchmarks/bench_site.py

It copies the working tree (without ``_build``, ``.venv``, ``node_modules``,
``.git`` and caches; with the vendored JavaScript of ``book/_extra/vendor``)
into a temporary directory and builds the book there twice with the same
command as ``make book``: once from nothing (every notebook executed), then
again with nothing changed (the cached rebuild).  The real ``_build`` is not
touched.  The copy's own ``quad2d`` is put first on the notebooks' import
path, so the build runs the code of the tree it builds.

The page weight is the size of a page's HTML plus the image files it
references (``<img src=...>``; images inlined in the HTML count with the
HTML); the target for every page is 1 MB (10**6 bytes).  Scripts, fonts and
style sheets, which every page shares, are not counted.

This benchmark is slow (minutes); ``QUAD2D_BENCH_SKIP_BUILD=1`` skips it.
"""

from __future__ import annotations

import argparse
import html.parser
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchlib import ROOT, Result, Target, failed, skipped, standalone

SKIP_ENV = "QUAD2D_BENCH_SKIP_BUILD"
MAX_PAGE_MB = 1.0
TIMEOUT_S = 3600
# Never copied: build output, environments, version control, caches.
IGNORED = {"_build", ".venv", "node_modules", ".git", ".hypothesis", ".pytest_cache",
           ".jupyter_cache", "__pycache__", ".ipynb_checkpoints"}
# Generated pages that are not chapters.
NOT_PAGES = {"genindex.html", "search.html", "py-modindex.html"}
VENDOR = Path("book") / "_extra" / "vendor"


def _ignore(directory, names):
    return {n for n in names if n in IGNORED or n.endswith(".egg-info")}


def copy_tree(dest: Path) -> Path:
    """Copy the working tree into ``dest / "book-copy"`` and return that path."""
    if not (ROOT / VENDOR / ".installed").exists():
        raise FileNotFoundError(f"{VENDOR} is missing: run `make vendor` first")
    target = dest / "book-copy"
    shutil.copytree(ROOT, target, ignore=_ignore, symlinks=True)
    return target


def build(tree: Path, log: Path) -> float:
    """Build the book in ``tree`` as ``make book`` does; returns the wall time, s."""
    jb = ROOT / ".venv" / "bin" / "jupyter-book"
    if not jb.exists():
        jb = Path(sys.executable).with_name("jupyter-book")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tree), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    # The notebooks run in book/ of the copy: check they import the copy's quad2d.
    where = subprocess.run([sys.executable, "-c", "import quad2d; print(quad2d.__file__)"],
                           cwd=tree / "book", env=env, capture_output=True, text=True, check=True)
    if not Path(where.stdout.strip()).resolve().is_relative_to(tree.resolve()):
        raise RuntimeError(f"the copy's notebooks would import quad2d from {where.stdout.strip()}")
    t0 = time.perf_counter()
    with log.open("w") as out:
        proc = subprocess.run([str(jb), "build", ".", "--warningiserror", "--keep-going"],
                              cwd=tree, env=env, stdout=out, stderr=subprocess.STDOUT,
                              timeout=TIMEOUT_S)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = log.read_text().splitlines()[-15:]
        raise RuntimeError(f"jupyter-book build failed ({proc.returncode}):\n" + "\n".join(tail))
    return elapsed


class _Images(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.sources = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            src = dict(attrs).get("src") or ""
            if src and not src.startswith(("data:", "http:", "https:", "//")):
                self.sources.append(src.split("#")[0].split("?")[0])


def page_weights(site: Path) -> list:
    """(page, total bytes, HTML bytes, image bytes) for every page of the built site."""
    weights = []
    for page in sorted(site.rglob("*.html")):
        rel = page.relative_to(site)
        if rel.parts[0].startswith("_") or rel.parts[0] == "vendor" or rel.name in NOT_PAGES:
            continue
        parser = _Images()
        text = page.read_text(encoding="utf-8", errors="replace")
        parser.feed(text)
        images = {(page.parent / src).resolve() for src in parser.sources}
        image_bytes = sum(p.stat().st_size for p in images if p.is_file())
        html_bytes = page.stat().st_size
        weights.append((rel.as_posix(), html_bytes + image_bytes, html_bytes, image_bytes))
    return weights


def measure() -> list:
    names = {
        "clean": ("book build from clean (jupyter-book build, every notebook executed)", "s"),
        "cached": ("book rebuild with nothing changed (cached)", "s"),
        "page": ("heaviest page of the site (HTML + its images)", "MB"),
    }
    page_target = Target("value", "<=", MAX_PAGE_MB)
    if os.environ.get(SKIP_ENV, "") not in ("", "0"):
        why = f"skipped: {SKIP_ENV} is set"
        return [skipped("book_build_clean", *names["clean"], why),
                skipped("book_build_cached", *names["cached"], why),
                skipped("largest_page", *names["page"], why, page_target)]
    with tempfile.TemporaryDirectory(prefix="quad2d-bench-site-") as tmp:
        tmp = Path(tmp)
        try:
            tree = copy_tree(tmp)
            clean = build(tree, tmp / "clean.log")
            cached = build(tree, tmp / "cached.log")
        except (OSError, RuntimeError, subprocess.TimeoutExpired) as exc:
            why = str(exc)
            print(why, file=sys.stderr)
            return [failed("book_build_clean", *names["clean"], why),
                    failed("book_build_cached", *names["cached"], why),
                    failed("largest_page", *names["page"], why, page_target)]
        weights = page_weights(tree / "_build" / "html")
    heaviest = max(weights, key=lambda w: w[1])
    return [
        Result("book_build_clean", names["clean"][0], clean, "s", details={"pages": len(weights)}),
        Result("book_build_cached", names["cached"][0], cached, "s",
               ratio=cached / clean, ratio_of="cached / clean"),
        Result("largest_page", names["page"][0], heaviest[1] / 1e6, "MB", target=page_target,
               ratio=heaviest[1] / 1e6 / MAX_PAGE_MB, ratio_of="value / limit",
               details={"page": heaviest[0], "html_MB": heaviest[2] / 1e6,
                        "images_MB": heaviest[3] / 1e6,
                        "pages_MB": {w[0]: round(w[1] / 1e6, 4) for w in weights}}),
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    return standalone(measure())


if __name__ == "__main__":
    sys.exit(main())
