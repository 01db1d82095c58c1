"""Sphinx tweaks of the book's site.

sphinx-thebe (part of Jupyter Book 1) registers its inline configuration script
twice; the second copy re-declares ``const THEBE_JS_URL`` and throws a
JavaScript error on every page. This drops repeated inline scripts from each page.
"""


def _drop_repeated_inline_scripts(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, kept = set(), []
    for script in scripts:
        body = getattr(script, "attributes", {}).get("body") if not isinstance(script, str) else None
        if body:
            if body in seen:
                continue
            seen.add(body)
        kept.append(script)
    scripts[:] = kept


def setup(app):
    app.connect("html-page-context", _drop_repeated_inline_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
