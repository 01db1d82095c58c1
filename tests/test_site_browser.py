"""A real browser over the built site.

Playwright drives headless Chromium (Debian's, at ``$CHROMIUM``) over ``_build/html``
served on 127.0.0.1. Every page of the book is opened; the test fails on any request
that leaves that origin and on any JavaScript error. On each page with animations it
presses Play on every one and checks that the frame index advances and the picture
changes. Screenshots go to ``_build/screenshots/``.

Run it after ``make book`` (``make test`` does both).
"""

from __future__ import annotations

import functools
import http.server
import os
import re
import sys
import threading
from pathlib import Path
from urllib.parse import urlparse

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "_build" / "html"
SHOTS = ROOT / "_build" / "screenshots"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")

pytestmark = pytest.mark.site

sys.path.insert(0, str(ROOT / "book" / "_ext"))
from moved_pages import MOVED  # noqa: E402  (the old addresses of chapters that moved: redirects, not pages)

# The book's chapters, from the table of contents (index.html and the moved pages' old addresses only redirect).
PAGES = sorted(p.relative_to(SITE).as_posix() for p in (SITE / "book").glob("*.html")
               if f"book/{p.stem}" not in MOVED)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep the test output readable
        pass


@pytest.fixture(scope="module")
def site_url():
    if not (SITE / "index.html").exists():
        pytest.fail(f"no built site at {SITE}: run 'make book' first")
    handler = functools.partial(_QuietHandler, directory=str(SITE))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    thread.join()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).exists():
        pytest.fail(f"Chromium not found at {CHROMIUM} (make test installs Debian's chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
            ],
        )
        yield b
        b.close()


class PageWatch:
    """Open a page while recording requests to other origins and page errors."""

    def __init__(self, browser, site_url):
        self.origin = urlparse(site_url).netloc
        self.outside: list[str] = []
        self.errors: list[str] = []
        self.context = browser.new_context(viewport={"width": 1280, "height": 900})
        self.context.route("**/*", self._route)
        self.page = self.context.new_page()
        self.page.on("pageerror", lambda exc: self.errors.append(str(exc)))
        self.page.on("response", self._response)

    def _route(self, route):
        url = urlparse(route.request.url)
        if url.scheme in ("data", "blob") or url.netloc == self.origin:
            route.continue_()
        else:
            self.outside.append(route.request.url)
            route.abort()

    def _response(self, response):
        # A script or stylesheet of the site's own that is missing is an error too.
        # (The widget manager's icon fonts are not served: no widget here uses them.)
        if response.status >= 400 and response.request.resource_type in ("script", "stylesheet"):
            self.errors.append(f"HTTP {response.status} for {response.url}")

    def close(self):
        self.context.close()


def test_site_has_the_chapters():
    assert PAGES, f"no chapter pages under {SITE / 'book'}"
    names = {Path(p).stem for p in PAGES}
    for slug in ("00_introduction", "01_free_body_diagram", "02_state_space", "03_euler_simulation",
                 "04_euler_accuracy", "05_many_quadcopters", "06_hovering", "07_feedback_pd", "08_lqr",
                 "09_trajectory_tracking", "10_model_predictive_control", "11_real_world", "12_sensors_delays", "13_learning_to_hover", "14_policy_gradients",
                 "15_racing", "16_reality_gap",
                 "appendix_benchmarks", "appendix_reproducibility", "appendix_libraries"):
        assert slug in names


@pytest.mark.parametrize("page_path", PAGES)
def test_page_is_self_contained_and_animations_play(browser, site_url, page_path):
    watch = PageWatch(browser, site_url)
    page = watch.page
    try:
        page.goto(f"{site_url}/{page_path}", wait_until="load")
        # MathJax typesets every equation, from the site's own copy.
        if page.locator("div.math, span.math").count():
            page.wait_for_selector("mjx-container", state="attached", timeout=20_000)
        players = page.locator(".quad2d-player")
        n_expected = _count_widget_outputs(SITE / page_path)
        if n_expected:
            page.wait_for_function(
                f"document.querySelectorAll('.quad2d-player canvas.quad2d-scene').length >= {n_expected}",
                timeout=30_000,
            )
        assert players.count() == n_expected
        stem = Path(page_path).stem
        SHOTS.mkdir(parents=True, exist_ok=True)
        for k in range(players.count()):
            player = players.nth(k)
            player.scroll_into_view_if_needed()
            frame0 = int(player.get_attribute("data-frame"))
            nframes = int(player.get_attribute("data-nframes"))
            assert nframes > 1
            # The picture: the scene and the strip chart with its time cursor.
            pixels = "el => [...el.querySelectorAll('canvas')].map(c => c.toDataURL()).join()"
            assert player.locator("canvas.quad2d-scene").count() == 1
            before = player.evaluate(pixels)
            player.locator('button[aria-label="Play"]').click()
            # Let a twentieth of the run go by (under a second of scenario A at 1x).
            step = max(5, nframes // 20)
            page.wait_for_function(
                "([el, f]) => Number(el.getAttribute('data-frame')) >= f",
                arg=[player.element_handle(), frame0 + step],
                timeout=15_000,
            )
            after = player.evaluate(pixels)
            assert after != before, f"animation {k} on {page_path}: the picture did not change"
            # While it plays, the same button offers to pause.
            assert player.locator('button[aria-label="Pause"]').count() == 1
            player.screenshot(path=str(SHOTS / f"{stem}-animation-{k}.png"))
        page.screenshot(path=str(SHOTS / f"{stem}.png"), full_page=False)
        assert not watch.outside, f"{page_path} requested other origins: {watch.outside}"
        assert not watch.errors, f"{page_path} raised JavaScript errors: {watch.errors}"
    finally:
        watch.close()


def _count_widget_outputs(html_path: Path) -> int:
    """Number of quad2d animation views that the built page embeds."""
    text = html_path.read_text(encoding="utf-8")
    return len(re.findall(r"application/vnd\.jupyter\.widget-view\+json", text))


# The race of chapter 15: one player (quad2d.widgets.animate_race) with three racers on the loop track.
RACE_PAGE = "book/15_racing.html"
RACE_GATES = 4  # the loop track's
RACE_RACERS = 3  # time-optimal open loop, tracked pipeline, learned


def test_race_player_draws_the_track_and_times_the_laps(browser, site_url):
    if not (SITE / RACE_PAGE).exists():
        pytest.fail(f"no {RACE_PAGE} in the built site: chapter 15 shows the race")
    watch = PageWatch(browser, site_url)
    page = watch.page
    try:
        page.goto(f"{site_url}/{RACE_PAGE}", wait_until="load")
        page.wait_for_selector(".quad2d-player[data-race='on'] canvas.quad2d-scene", timeout=30_000)
        races = page.locator(".quad2d-player[data-race='on']")
        assert races.count() == 1
        race = races.first
        race.scroll_into_view_if_needed()
        # drawn: every gate and racer, a legend line per racer in its own colour, no strip chart
        assert int(race.get_attribute("data-gates")) == RACE_GATES
        assert int(race.get_attribute("data-racers")) == RACE_RACERS
        names = race.locator(".quad2d-racer-name").all_inner_texts()
        assert len(set(names)) == RACE_RACERS and all(n.strip() for n in names)
        swatches = race.evaluate(
            "el => [...el.querySelectorAll('.quad2d-swatch')].map(s => getComputedStyle(s).backgroundColor)")
        assert len(set(swatches)) == RACE_RACERS
        assert race.locator(".quad2d-legend").is_visible() and race.locator("canvas.quad2d-chart").is_hidden()
        status = lambda: race.locator(".quad2d-racer-status").all_inner_texts()  # noqa: E731
        clock = lambda: float(re.search(r"t = (\S+) s", race.locator(".quad2d-time").inner_text()).group(1))  # noqa: E731
        assert status() == [f"0/{RACE_GATES} gates"] * RACE_RACERS
        assert clock() == 0.0
        scene = "el => el.querySelector('canvas.quad2d-scene').toDataURL()"
        before = race.evaluate(scene)
        # play: the timer runs and the picture changes
        race.locator('button[aria-label="Play"]').click()
        page.wait_for_function(
            "el => /t = (\\d+\\.\\d+) s/.test(el.querySelector('.quad2d-time').textContent) && "
            "parseFloat(el.querySelector('.quad2d-time').textContent.slice(4)) >= 0.3",
            arg=race.element_handle(), timeout=15_000)
        assert race.evaluate(scene) != before
        # to the end, at 4x: every racer has finished its lap, crashed or stopped, and one shows a lap time
        race.locator("select.quad2d-speed").select_option("4")
        page.wait_for_selector(".quad2d-player[data-race='on'] button[aria-label='Play']", timeout=30_000)
        assert clock() == pytest.approx(float(race.locator("input.quad2d-scrub").get_attribute("max")), abs=0.006)
        states = race.evaluate("el => [...el.querySelectorAll('.quad2d-racer')].map(li => li.dataset.state)")
        assert "racing" not in states and "finished" in states, states
        for text, state in zip(status(), states):
            if state == "finished":
                assert re.fullmatch(r"lap \d+\.\d\d s", text), text
            if state == "crashed":
                assert re.fullmatch(r"crashed at \d+\.\d\d s", text), text
        SHOTS.mkdir(parents=True, exist_ok=True)
        race.screenshot(path=str(SHOTS / "15_racing-race-end.png"))
        assert not watch.outside, f"{RACE_PAGE} requested other origins: {watch.outside}"
        assert not watch.errors, f"{RACE_PAGE} raised JavaScript errors: {watch.errors}"
    finally:
        watch.close()


def test_a_moved_chapter_s_old_address_leads_to_its_new_page(browser, site_url):
    """An old link, with an anchor whose chapter number moved too, lands on the new page at that anchor."""
    old, new = "book/10_real_world", MOVED["book/10_real_world"]
    html = (SITE / f"{new}.html").read_text(encoding="utf-8")
    anchor = re.search(r'id="(fig-ch11-[\w-]+)"', html)
    assert anchor, f"no figure anchor in {new}.html"
    old_anchor = anchor.group(1).replace("fig-ch11-", "fig-ch10-")
    watch = PageWatch(browser, site_url)
    try:
        watch.page.goto(f"{site_url}/{old}.html#{old_anchor}", wait_until="load")
        watch.page.wait_for_url(re.compile(re.escape(new) + r"\.html#" + anchor.group(1) + "$"), timeout=15_000)
        assert watch.page.locator(f"#{anchor.group(1)}").count() == 1
        assert not watch.outside and not watch.errors, (watch.outside, watch.errors)
    finally:
        watch.close()
