"""The built site (after ``make book``): self-contained pages of bounded weight."""

from __future__ import annotations

import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "_build" / "html"

sys.path.insert(0, str(ROOT / "book" / "_ext"))
from moved_pages import MOVED  # noqa: E402  (the old addresses of chapters that moved: redirects, not pages)

PAGES = sorted(p for p in (SITE / "book").glob("*.html") if f"book/{p.stem}" not in MOVED)
REDIRECTS = sorted(p for p in (SITE / "book").glob("*.html") if f"book/{p.stem}" in MOVED)
MAX_PAGE_BYTES = 1_000_000

pytestmark = pytest.mark.site  # needs the built site (make book)


def _page_weight(page: Path) -> int:
    """Bytes of a page plus the images it embeds (shared scripts and styles excluded)."""
    html = page.read_text(encoding="utf-8")
    total = len(html.encode("utf-8"))
    for src in set(re.findall(r'<img[^>]+src="([^"]+)"', html)):
        if not src.startswith("data:"):
            total += (page.parent / unquote(src.split("?")[0])).stat().st_size
    return total


def test_site_was_built():
    assert (SITE / "index.html").exists(), "run 'make book' first"
    assert PAGES


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_page_weighs_under_one_megabyte(page):
    assert _page_weight(page) <= MAX_PAGE_BYTES


class _Resources(HTMLParser):
    """Collect the URLs a page makes the browser fetch as it loads."""

    def __init__(self):
        super().__init__()
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "img", "iframe", "audio", "video", "source") and a.get("src"):
            self.urls.append(a["src"])
        if tag == "link" and a.get("href") and set((a.get("rel") or "").split()) & {
            "stylesheet", "preload", "modulepreload", "icon", "prefetch"
        }:
            self.urls.append(a["href"])


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_page_loads_nothing_from_other_sites(page):
    parser = _Resources()
    parser.feed(page.read_text(encoding="utf-8"))
    assert parser.urls, "no resources found: the parser is not reading the page"
    external = [u for u in parser.urls if re.match(r"^(https?:)?//", u)]
    assert not external, f"{page.name} loads {external}"


@pytest.mark.parametrize("page", REDIRECTS, ids=lambda p: p.stem)
def test_a_moved_page_s_redirect_loads_nothing_and_stays_on_the_site(page):
    parser = _Resources()
    parser.feed(page.read_text(encoding="utf-8"))
    assert parser.urls == [], f"{page.name} fetches {parser.urls}"
    targets = re.findall(r'url=([^"]+)"|replace\("([^"]+)"|href="([^"]+)"', page.read_text(encoding="utf-8"))
    targets = {t for group in targets for t in group if t}
    assert targets == {Path(MOVED[f"book/{page.stem}"]).name + ".html"}, targets
