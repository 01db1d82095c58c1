# Release the quad2d package on PyPI when a tag v<version> is pushed (git tag v0.1.0 && git push origin v0.1.0):
# build the sdist and the wheel with the pinned build tools of requirements.txt, check them with twine, check that
# the tag is quad2d.__version__ and that the wheel installs and runs on its own, then publish them by trusted
# publishing (no token: PyPI trusts this workflow and its `pypi` environment, set up once on PyPI's side).
# The changes of each version are in CHANGELOG.md.
name: Release the package

on:
  push:
    tags: ["v*"]

permissions:
  contents: read

jobs:
  build:
    runs-on: ubuntu-latest
    timeout-minutes: 20
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the pinned build tools
        # requirements.txt as constraints: only build, twine, setuptools and their dependencies, at its pins.
        run: python -m pip install --disable-pip-version-check -c requirements.txt build twine setuptools
      - name: Check that the tag is quad2d.__version__
        run: |
          python - <<'EOF'
          import ast, os, pathlib, sys
          tree = ast.parse(pathlib.Path("quad2d/__init__.py").read_text(encoding="utf-8"))
          version = next(node.value.value for node in tree.body if isinstance(node, ast.Assign)
                         and any(getattr(t, "id", None) == "__version__" for t in node.targets))
          tag = os.environ["GITHUB_REF_NAME"]
          if tag != f"v{version}":
              sys.exit(f"error: the tag {tag} is not v{version}, quad2d.__version__; bump it or fix the tag")
          print(f"releasing quad2d {version}")
          EOF
      - name: Build the sdist and the wheel
        run: python -m build --no-isolation --outdir dist .
      - name: Check them with twine
        run: python -m twine check --strict dist/*
      - name: The wheel installs and runs on its own
        run: |
          python -m venv /tmp/wheel-venv
          /tmp/wheel-venv/bin/pip install --disable-pip-version-check -q "$(ls dist/*.whl)[envs]"
          cd /tmp
          /tmp/wheel-venv/bin/python -c "import gymnasium; gymnasium.make('quad2d.envs:quad2d/Hover-v0').reset(seed=0)"
          /tmp/wheel-venv/bin/quad2d --help
      - uses: actions/upload-artifact@v4
        with:
          name: dist
          path: dist/
          if-no-files-found: error

  publish:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: pypi
      url: https://pypi.org/project/quad2d/
    permissions:
      id-token: write  # trusted publishing
    steps:
      - uses: actions/download-artifact@v4
        with:
          name: dist
          path: dist/
      - uses: pypa/gh-action-pypi-publish@release/v1
