"""Pages that moved keep their old addresses: each old page is a small redirect to the new one.

A chapter's file name is its address (``book/10_real_world.html``), and the number in
it is the chapter's number.  When a chapter is inserted, the ones after it move up a
number and get new addresses; a link someone saved, a course page or a search engine
still points at the old ones.  For each moved page this writes, at its old address, a
page that sends the reader to the new one, keeping the part after ``#`` (with the
chapter's number in a figure's or exercise's anchor moved along, ``#fig-ch10-...`` to
``#fig-ch11-...``).  The redirect loads nothing and works offline.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

#: Old document name -> new document name (without ``.html``), and the chapter numbers of
#: anchors (``ch10`` in ``fig-ch10-lag``) that moved with them.
MOVED = {
    "book/10_real_world": "book/11_real_world",
    "book/11_sensors_delays": "book/12_sensors_delays",
    "book/12_learning_to_hover": "book/13_learning_to_hover",
    "book/13_policy_gradients": "book/14_policy_gradients",
    "book/14_racing": "book/15_racing",
}
ANCHOR_SHIFT = {f"ch{n}": f"ch{n + 1}" for n in range(10, 15)}

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>Moved: {title}</title>
<link rel="canonical" href="{target}">
<meta http-equiv="refresh" content="0; url={target}">
<script>
(function () {{
  var shift = {shift};
  var hash = window.location.hash.replace(/ch1[0-4](?=[-_])/, function (c) {{ return shift[c] || c; }});
  window.location.replace("{target}" + hash);
}})();
</script>
</head>
<body>
<p>This page has moved: <a href="{target}">{title}</a>.</p>
</body>
</html>
"""


def redirect_page(old: str, new: str) -> str:
    """The HTML of the redirect from the document ``old`` to ``new`` (both without ``.html``)."""
    target = Path(new).name + ".html"  # the old and the new page sit in the same folder
    return _PAGE.format(title=html.escape(Path(new).name), target=target, shift=json.dumps(ANCHOR_SHIFT))


def _write_redirects(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir)
    for old, new in MOVED.items():
        if old in app.env.found_docs:  # a page of that name exists again: it is not a redirect
            raise RuntimeError(f"{old} is both a page and a moved page's old address")
        if new not in app.env.found_docs:
            raise RuntimeError(f"{old} moved to {new}, which is not in the book")
        path = out / (old + ".html")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(redirect_page(old, new), encoding="utf-8")


def setup(app):
    app.connect("build-finished", _write_redirects)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
