# Jupyter Book 1.x configuration of the book. Build it with `make book`.
title: "Flying a planar quadcopter from first principles"
author: "The quad2d authors"
copyright: "2026"
# The bibliography of the book (cited with {cite}`key`; listed on the References page).
bibtex_bibfiles:
  - references.bib
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv-peers
  - node_modules
  - _build
  - tests
  - benchmarks
  - README.md
  - "**/.ipynb_checkpoints"
  - .pytest_cache
  - .hypothesis
  - tools

execute:
  # Every notebook is executed by the build; unchanged notebooks come from the cache.
  execute_notebooks: cache
  # One cache for both editions (make book, make book-student), relative to the repository root.
  cache: _build/.jupyter_cache
  # Time limit of one cell, s. Budgets are iterations and env steps, never seconds: a cell that trains
  # takes as long as the machine needs. 600 s fits every cell of chapters 0-13 several times over on a
  # slow machine. The chapters whose cells train many seeds at once have their own limit in their
  # notebook's metadata (execution.timeout): 1800 s for chapters 14 (four learners over ten seeds) and 16
  # (policies trained three ways), 3600 s for the racers of chapter 15. A stalled cell still fails the
  # build within its limit (tests/test_build_budget.py holds both).
  timeout: 600
  allow_errors: false
  # Anything a cell writes to stderr (a Python warning, say) becomes a Sphinx warning,
  # and the build (run with -W) fails on it.
  stderr_output: warn

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - deflist
    - dollarmath

repository:
  url: https://github.com/quad2d-book/quad2d-book
  branch: main

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com
  thebe: false

html:
  use_repository_button: true
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true
  extra_footer: |
    <p>The text and figures of this book are licensed under
    <a href="https://creativecommons.org/licenses/by/4.0/">CC BY 4.0</a>;
    its code, the <code>quad2d</code> package included, under the MIT License (see LICENSE).</p>

latex:
  latex_documents:
    targetname: book.tex

sphinx:
  extra_extensions:
    - sphinx_exercise
  local_extensions:
    quad2d_site: book/_ext
    # Figures and exercises numbered per chapter (Exercise 9.3): see book/_ext/chapter_numbers.py.
    chapter_numbers: book/_ext
    # 150-dpi figures as 256-colour PNGs, to keep pages light: see book/_ext/light_images.py.
    light_images: book/_ext
    # make book-student (QUAD2D_EDITION=student) drops every solution.
    student_edition: book/_ext
    # Reader notebooks (plain Markdown, numbers resolved) for downloads, Colab and Binder.
    reader_notebooks: book/_ext
    # Chapters that moved up a number keep their old addresses as redirects.
    moved_pages: book/_ext
  config:
    # Served by the site itself, at its root: MathJax, require.js, the widget manager
    # and anywidget (copied from node_modules by `make vendor`) and the require.js
    # paths that point at them. Kept out of _static, whose scripts land on every page.
    html_extra_path: ["book/_extra"]
    mathjax_path: "../vendor/mathjax/tex-mml-chtml.js"
    nb_ipywidgets_js:
      ../vendor/require.js: {}
      ../require-config.js: {}
      ../vendor/html-manager/embed-amd.js: {}
    html_show_sourcelink: false
    # Binder and Colab open the reader notebooks, which the publishing workflow pushes to
    # this branch of the repository (at the chapters' paths).
    quad2d_reader_branch: notebooks
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
    # Citations read (Author, year) in the text.
    bibtex_reference_style: author_year
    # A cell error stops the build at once, with the traceback.
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
