"""The built chapters' figures: crisp, described, numbered; prose numbers written for prose."""

from __future__ import annotations

import re
import struct
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "_build" / "html" / "book"
#: Pages held to the figure and prose-number rules (the other chapters join as they adopt them).
CHECKED = ["00_introduction", "01_free_body_diagram", "02_state_space", "03_euler_simulation",
           "04_euler_accuracy", "05_many_quadcopters", "06_hovering", "07_feedback_pd", "08_lqr",
           "09_trajectory_tracking", "10_model_predictive_control", "11_real_world", "12_sensors_delays", "13_learning_to_hover",
           "14_policy_gradients", "15_racing", "16_reality_gap", "appendix_benchmarks",
           "appendix_reproducibility", "appendix_libraries"]
PAGES = [SITE / f"{name}.html" for name in CHECKED if (SITE / f"{name}.html").exists()]

site = pytest.mark.site  # needs the built site (make book)


def png_dpi(path: Path) -> float:
    """Horizontal resolution of a PNG from its pHYs chunk, in dots per inch (0 if absent)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos = 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"pHYs":
            x, _, unit = struct.unpack(">IIB", data[pos + 8:pos + 17])
            return x * 0.0254 if unit == 1 else 0.0
        pos += 12 + length
    return 0.0


def images(html: str):
    """(src, alt) of every image in the page's main content."""
    main = html[html.find('<main'):html.find('</main>')]
    for tag in re.findall(r"<img\b[^>]*>", main):
        src = re.search(r'src="([^"]+)"', tag)
        alt = re.search(r'alt="([^"]*)"', tag)
        yield (src.group(1) if src else ""), (alt.group(1) if alt else "")


@site
@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_figures_are_crisp_described_and_numbered(page):
    html = page.read_text(encoding="utf-8")
    for src, alt in images(html):
        if "_images/" not in src or not src.endswith(".png"):
            continue  # not a figure of the chapter (a logo, an inline image)
        path = page.parent / unquote(src.split("?")[0])
        assert png_dpi(path) >= 149.5, f"{page.stem}: {src} is below 150 dpi"
        assert len(alt) > 40 and not re.search(r"\.(png|svg)\b|_images", alt), (
            f"{page.stem}: {src} has no alt text describing it ({alt!r})"
        )
    if page.stem != "appendix_benchmarks":
        figures = re.findall(r"<figure\b", html)
        captions = re.findall(r'<span class="caption-number">Figure (?:\d+|[A-Z])\.\d+', html)  # 14.2, C.1
        assert len(captions) == len(figures), page.stem


@site
@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_prose_has_no_e_notation(page):
    """Numbers in the text read 7.1 × 10⁵ (quad2d.prose), never 7.1e+05 or 3e-04."""
    html = page.read_text(encoding="utf-8")
    main = html[html.find('<main'):html.find('</main>')]
    # the prose: drop code, outputs, math and scripts, keep paragraphs, lists, tables, captions
    prose = re.sub(r"<(pre|script|style|code)\b.*?</\1>", " ", main, flags=re.S)
    prose = re.sub(r'<div class="(?:cell_output|output)[^"]*".*?</div>', " ", prose, flags=re.S)
    prose = re.sub(r'<span class="math[^"]*">.*?</span>|<div class="math[^"]*">.*?</div>', " ", prose,
                   flags=re.S)
    text = re.sub(r"<[^>]+>", " ", prose)
    hits = re.findall(r"\b\d+(?:\.\d+)?[eE][+-]?\d+\b", text)
    assert not hits, f"{page.stem}: numbers in e-notation in the prose: {hits[:5]}"


def test_palette_png_keeps_size_and_resolution(tmp_path):
    import sys

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import light_images

    fig, ax = plt.subplots(figsize=(4, 3), dpi=150)
    ax.plot([0, 1, 2], [0, 1, 0])
    ax.fill_between([0, 1, 2], 0, [0, 1, 0], alpha=0.3)
    path = tmp_path / "f.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    before = Image.open(path).convert("RGB")
    size = path.stat().st_size
    assert light_images.to_palette(path) and not light_images.to_palette(path)
    after = Image.open(path)
    assert after.mode == "P" and after.size == before.size and png_dpi(path) >= 149.5
    assert path.stat().st_size < size
    # visually the same: no pixel moves by more than a few levels of 255
    import numpy as np

    diff = np.abs(np.asarray(after.convert("RGBA").convert("RGB"), float) - np.asarray(before, float))
    assert diff.mean() < 3.0 and np.percentile(diff, 99.9) < 40
