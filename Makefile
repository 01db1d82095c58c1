# The book's two commands: `make book` builds the site, `make test` runs every test.
# Both start from a fresh clone: they create the environment and install everything pinned.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
ENV_OK := $(VENV)/.installed
NODE_OK := node_modules/.installed
VENDOR := book/_extra/vendor
VENDOR_OK := $(VENDOR)/.installed
SITE   := _build/html
PORT   ?= 8000

STUDENT := _build/student/html
ASSIGNMENTS := _build/assignments

.PHONY: help env vendor book serve test test-unit test-js bench bench-peers clean book-student assignments pdf

help:
	@echo "make book    build the site into $(SITE) (creates .venv, installs pinned packages)"
	@echo "make serve   serve the built site on http://127.0.0.1:$(PORT)"
	@echo "make test    build the book and run all tests (unit, notebooks, real browser)"
	@echo "make test-unit  only the quick tests of quad2d and the notebook sources"
	@echo "make test-js    only the unit tests of the player's JavaScript (node --test)"
	@echo "make bench   run the benchmarks and print their table"
	@echo "make bench-peers  SB3 and CleanRL-style PPO on the envs, beside quad2d's learners (own venv with torch, opt-in)"
	@echo "make book-student  the student edition (no solutions) into $(STUDENT)"
	@echo "make assignments   the problem sets' student notebooks and autograders into $(ASSIGNMENTS)"
	@echo "make pdf     the whole book as one PDF, _build/pdf/book.pdf"
	@echo "make clean   remove the build, keep the environment"

env: $(ENV_OK)
$(ENV_OK): requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $@

# The widget and math JavaScript the site serves itself (pinned in package-lock.json).
$(NODE_OK): package.json package-lock.json
	@command -v npm >/dev/null || { echo "error: npm is needed to install the pinned widget JavaScript (Debian: apt-get install npm)"; exit 1; }
	npm ci --ignore-scripts --no-audit --no-fund
	touch $@

vendor: $(VENDOR_OK)
$(VENDOR_OK): $(NODE_OK)
	rm -rf $(VENDOR)
	mkdir -p $(VENDOR)/html-manager $(VENDOR)/anywidget $(VENDOR)/mathjax
	cp node_modules/requirejs/require.js $(VENDOR)/require.js
	cp node_modules/@jupyter-widgets/html-manager/dist/embed-amd.js $(VENDOR)/html-manager/
	cp node_modules/anywidget/dist/index.js $(VENDOR)/anywidget/index.js
	cd node_modules/mathjax/es5 && cp -r tex-mml-chtml.js a11y adaptors input output ui ../../../$(VENDOR)/mathjax/
	touch $@

book: $(ENV_OK) $(VENDOR_OK)
	$(BIN)/jupyter-book build . --warningiserror --keep-going
	@echo
	@echo "The book is built: open $(SITE)/index.html, or run 'make serve' and visit http://127.0.0.1:$(PORT)"

# The same site without a single solution (pages and downloadable notebooks), for students.
# Built after the full edition, whose jupyter-cache it reads: nothing is executed twice.
book-student: book
	rm -rf _build/student
	QUAD2D_EDITION=student $(BIN)/jupyter-book build . --path-output _build/student --warningiserror --keep-going
	mv _build/student/_build/html $(STUDENT)
	rm -rf _build/student/_build
	@echo "The student edition is built: $(STUDENT)/index.html"

# Problem sets: student notebooks and autograder zips (otter-grader) from assignments/*.ipynb.
assignments: $(ASSIGNMENTS)/.built
$(ASSIGNMENTS)/.built: $(ENV_OK) $(wildcard assignments/*.ipynb) tools/build_assignments.py
	$(BIN)/python tools/build_assignments.py $(ASSIGNMENTS)
	touch $@

# One PDF of the whole book, printed page by page from the built site by headless Chromium.
pdf: book
	bash tools/ensure-chromium.sh
	bash tools/ensure-poppler.sh
	$(BIN)/python tools/make_pdf.py $(SITE) _build/pdf/book.pdf

serve:
	@test -f $(SITE)/index.html || { echo "error: no site yet: run 'make book' first"; exit 1; }
	$(BIN)/python -m http.server --bind 127.0.0.1 --directory $(SITE) $(PORT)

# Unit, property and notebook-source tests, then the built site in a real browser.
# The build itself executes every notebook and fails on any error or warning.
test: book typecheck book-student assignments pdf
	bash tools/ensure-chromium.sh
	node --test tests/js/
	$(BIN)/python -m pytest

# The type hints of quad2d, checked by mypy (settings in mypy.ini).
typecheck: $(ENV_OK)
	$(BIN)/python -m mypy

# Quick loop while editing quad2d: everything but the built-site and JupyterLab tests.
test-unit: $(ENV_OK)
	$(BIN)/python -m pytest -m "not site and not lab"

# The player's pure JavaScript parts, with Node's own test runner (no npm packages).
test-js:
	node --test tests/js/

# Machine-specific timings, not tests: prints a table, writes benchmarks/results.json
# (shown in the book's appendix). QUAD2D_BENCH_SKIP_BUILD=1 skips the book-build timing.
bench: $(ENV_OK) $(VENDOR_OK)
	$(BIN)/python benchmarks/run.py

# Opt-in: Stable-Baselines3 on the environments, beside quad2d's own learners, in a venv of its own
# (.venv-peers: torch, several GB); never part of make book or make test. Rows merged into results.json.
bench-peers:
	test -x .venv-peers/bin/python || $(PYTHON) -m venv .venv-peers
	.venv-peers/bin/python -m pip install --quiet --disable-pip-version-check -r benchmarks/peers/requirements-peers.txt
	.venv-peers/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -e .
	.venv-peers/bin/python benchmarks/bench_peers.py --merge

clean:
	rm -rf _build
