"""The package on its own: its metadata, and a wheel that installs and runs outside this repository.

The book's environments are meant to be taken to other RL libraries, so ``quad2d`` must install from a wheel
with NumPy only, and with Gymnasium for ``quad2d[envs]``.  The build and install tests make an sdist and a wheel
from a copy of the tree with the pinned ``build`` (``--no-isolation``: nothing is downloaded to build), check
them with ``twine``, and install the wheel into fresh virtual environments (pip fetches NumPy and Gymnasium from
the package index).  The repository's address is set in _config.yml; pyproject.toml and CITATION.cff must agree.
"""

from __future__ import annotations

import ast
import email.parser
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from importlib import metadata
from pathlib import Path

import pytest
import yaml
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

import quad2d

tomllib = pytest.importorskip("tomllib")  # Python 3.11+

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
PROJECT = PYPROJECT["project"]
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
CITATION = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
RELEASE = ROOT / ".github" / "workflows" / "release.yml"
EXTRAS = {"envs", "race", "mpc", "learn", "widgets", "book"}
# Never in the wheel: the book, its tests and tools.
NOT_IN_WHEEL = ("tests/", "book/", "benchmarks/", "assignments/", "tools/")
# Not copied to the build's source tree: environments, caches and build output.
NOT_COPIED = shutil.ignore_patterns(".git", ".venv", "node_modules", "_build", "build", "dist", "*.egg-info",
                                    "__pycache__", ".pytest_cache", ".hypothesis", ".jupyter_cache",
                                    ".ipynb_checkpoints", "vendor")


def _names(requirements) -> set:
    return {canonicalize_name(Requirement(r).name) for r in requirements}


def _requirement_closure(names) -> set:
    """The distributions ``names`` bring along, read from the metadata installed here (extras not taken)."""
    seen, todo = set(), [canonicalize_name(n) for n in names]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        for line in requires:
            req = Requirement(line)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(canonicalize_name(req.name))
    return seen


def _third_party(modules) -> set:
    """The distributions that provide the top-level modules ``modules`` (the standard library and quad2d left out)."""
    provided = metadata.packages_distributions()
    out = set()
    for module in modules:
        if module in sys.stdlib_module_names or module in ("quad2d", "__future__"):
            continue
        if any((ROOT / "benchmarks").rglob(f"{module}.py")):
            continue  # the repository's own scripts (an appendix imports the peers adapter from there)
        assert module in provided, f"no installed distribution provides the module {module!r}"
        out |= {canonicalize_name(d) for d in provided[module]}
    return out


def _imports_of_package(sub: str) -> set:
    """Top-level modules imported anywhere in quad2d/<sub> (lazy imports inside functions too)."""
    modules = set()
    for path in (ROOT / "quad2d" / sub).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                modules |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules.add(node.module.split(".")[0])
    return modules


def _imports_of_notebooks() -> set:
    modules = set()
    for path in sorted((ROOT / "book").glob("*.ipynb")):
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            if cell["cell_type"] != "code":
                continue
            for line in "".join(cell["source"]).splitlines():
                line = line.strip()
                if m := re.match(r"from\s+(\w+)[\w.]*\s+import\s", line):
                    modules.add(m.group(1))
                elif m := re.match(r"import\s+(.+)", line):
                    modules |= {part.split()[0].split(".")[0] for part in m.group(1).split(",") if part.strip()}
    assert "quad2d" in modules and "numpy" in modules  # the scan found the chapters' imports
    return modules


# ---------------------------------------------------------------- metadata, read without building


def test_repository_address_agrees_with_config_and_citation():
    url = CONFIG["repository"]["url"]
    assert PROJECT["urls"]["Repository"] == url
    assert CITATION["repository-code"] == url
    for name, link in PROJECT["urls"].items():
        assert link == url or link.startswith(url + "/"), f"project.urls {name} is not under {url}"


def test_version_comes_from_the_package_and_agrees_with_citation_and_changelog():
    assert "version" not in PROJECT and "version" in PROJECT["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "quad2d.__version__"}
    Version(quad2d.__version__)  # a valid version
    assert str(CITATION["version"]) == quad2d.__version__
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert f"## [{quad2d.__version__}] - " in changelog and "## [Unreleased]" in changelog


def test_core_needs_numpy_only_and_the_extras_cover_the_subpackages():
    assert _names(PROJECT["dependencies"]) == {"numpy"}
    extras = PROJECT["optional-dependencies"]
    assert set(extras) == EXTRAS
    assert "gymnasium>=1.4" in extras["envs"]
    core = _requirement_closure(["numpy"])
    covered = {name: _requirement_closure(_names(reqs)) | core for name, reqs in extras.items()}
    needs = {
        "envs": _imports_of_package("envs"),
        "race": _imports_of_package("race"),
        "mpc": _imports_of_package("control"),
        "learn": _imports_of_package("learn") | _imports_of_package("envs"),  # the learners train on the envs
        "widgets": _imports_of_package("widgets"),
        "book": _imports_of_notebooks(),
    }
    for extra, modules in needs.items():
        missing = _third_party(modules) - covered[extra]
        assert not missing, f"quad2d[{extra}] does not install {sorted(missing)}"
    # The book's extra is a superset of the others.
    for extra in EXTRAS - {"book"}:
        assert _names(extras[extra]) <= _names(extras["book"]), extra


def test_console_script_is_the_learn_command_line():
    assert PROJECT["scripts"] == {"quad2d": "quad2d.learn.__main__:main"}
    from quad2d.learn.__main__ import main

    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    assert exit_.value.code == 0


def test_requirements_pin_the_build_tools_the_build_system_needs():
    pins = {}
    for line in (ROOT / "requirements.txt").read_text(encoding="utf-8").splitlines():
        line = line.split("#")[0].strip()
        if line:
            req = Requirement(line)
            (spec,) = req.specifier
            assert spec.operator == "==", line
            pins[canonicalize_name(req.name)] = spec.version
    for tool in ("build", "twine", "setuptools"):
        assert tool in pins, f"requirements.txt does not pin {tool}"
    for line in PYPROJECT["build-system"]["requires"]:
        req = Requirement(line)
        assert req.specifier.contains(pins[canonicalize_name(req.name)]), f"the pin does not satisfy {line}"


def _release_version_check() -> str:
    flow = yaml.safe_load(RELEASE.read_text(encoding="utf-8"))
    steps = flow["jobs"]["build"]["steps"]
    (run,) = [s["run"] for s in steps if "__version__" in s.get("name", "")]
    return run.split("<<'EOF'\n", 1)[1].rsplit("EOF", 1)[0]


def test_release_workflow_publishes_a_version_tag_by_trusted_publishing():
    flow = yaml.safe_load(RELEASE.read_text(encoding="utf-8"))
    on = flow.get("on", flow.get(True))  # YAML reads a bare `on` as True
    assert on == {"push": {"tags": ["v*"]}}
    runs = "\n".join(s.get("run", "") for s in flow["jobs"]["build"]["steps"])
    assert "python -m build" in runs and "twine check" in runs
    publish = flow["jobs"]["publish"]
    assert publish["needs"] == "build"
    assert publish["permissions"] == {"id-token": "write"}
    assert publish["environment"]["name"] == "pypi"
    assert any(s.get("uses", "").startswith("pypa/gh-action-pypi-publish@") for s in publish["steps"])
    assert "id-token" not in flow.get("permissions", {}), "only the publishing job gets an OIDC token"


@pytest.mark.parametrize("tag, ok", [(f"v{quad2d.__version__}", True), (f"v{quad2d.__version__}.1", False),
                                     (quad2d.__version__, False)])
def test_release_refuses_a_tag_that_is_not_the_version(tag, ok):
    result = subprocess.run([sys.executable, "-c", _release_version_check()], cwd=ROOT, capture_output=True,
                            text=True, env=dict(os.environ, GITHUB_REF_NAME=tag))
    assert (result.returncode == 0) == ok, result.stderr
    if not ok:
        assert "quad2d.__version__" in result.stderr


# ---------------------------------------------------------------- the built sdist and wheel


@pytest.fixture(scope="module")
def dists(tmp_path_factory):
    """An sdist and a wheel built from a copy of the tree (the tree itself is not written to)."""
    base = tmp_path_factory.mktemp("packaging")
    src, out = base / "src", base / "dist"
    shutil.copytree(ROOT, src, ignore=NOT_COPIED, symlinks=True)
    result = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(src)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    (sdist,) = out.glob("*.tar.gz")
    (wheel,) = out.glob("*.whl")
    return sdist, wheel


def _wheel_metadata(wheel: Path):
    with zipfile.ZipFile(wheel) as zf:
        (name,) = [n for n in zf.namelist() if n.endswith(".dist-info/METADATA")]
        return email.parser.Parser().parsestr(zf.read(name).decode("utf-8"))


def test_twine_check_passes(dists):
    result = subprocess.run([sys.executable, "-m", "twine", "check", "--strict", *map(str, dists)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.count("PASSED") == 2


def test_wheel_holds_the_package_and_nothing_of_the_book(dists):
    sdist, wheel = dists
    assert wheel.name == f"quad2d-{quad2d.__version__}-py3-none-any.whl"
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "quad2d").rglob("*.py")
               if "__pycache__" not in p.parts}
    assert modules - names == set(), "every module of the tree is in the wheel"
    assert {"quad2d/widgets/player.js", "quad2d/widgets/player.css"} <= names
    assert not [n for n in names if n.startswith(NOT_IN_WHEEL)]
    assert all(n.startswith(("quad2d/", f"quad2d-{quad2d.__version__}.dist-info/")) for n in names)
    meta = _wheel_metadata(wheel)
    assert meta["Version"] == quad2d.__version__
    assert meta["License-Expression"] == "MIT"
    assert set(meta.get_all("Provides-Extra")) == EXTRAS
    core = [r for r in meta.get_all("Requires-Dist") if "extra ==" not in r]
    assert _names(core) == {"numpy"}
    assert f"Repository, {CONFIG['repository']['url']}" in meta.get_all("Project-URL")
    with zipfile.ZipFile(wheel) as zf:
        entry_points = zf.read(f"quad2d-{quad2d.__version__}.dist-info/entry_points.txt").decode()
    assert re.search(r"^\[console_scripts\]\s*\nquad2d = quad2d\.learn\.__main__:main$", entry_points, re.M)
    with tarfile.open(sdist) as tf:
        sdist_names = tf.getnames()
    assert f"quad2d-{quad2d.__version__}/quad2d/widgets/player.js" in sdist_names


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def _pip_install(bin_dir: Path, requirement: str) -> None:
    result = subprocess.run([str(bin_dir / "python"), "-m", "pip", "install", "--disable-pip-version-check", "-q",
                             "--no-compile", requirement], capture_output=True, text=True, env=_clean_env())
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def _run(bin_dir: Path, *args, cwd: Path):
    """Run a program of the fresh environment outside the repository (so only the installed quad2d is found)."""
    result = subprocess.run([str(bin_dir / args[0]), *args[1:]], cwd=cwd, capture_output=True, text=True,
                            env=_clean_env())
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout


PROBE = """
import json, sys
import quad2d
loaded = [m for m in ("gymnasium", "scipy", "matplotlib", "sympy") if m in sys.modules]
import numpy as np
run = quad2d.simulate(np.zeros(6), [quad2d.Params().m * quad2d.Params().g, 0.0], np.linspace(0, 1, 11), method="rk4")
print(json.dumps({"version": quad2d.__version__, "file": quad2d.__file__, "loaded": loaded,
                  "z_end": float(run.x[-1, 1])}))
"""


@pytest.fixture(scope="module")
def wheel_venv(dists, tmp_path_factory):
    """A fresh virtual environment (not the project's): the bare wheel installed and probed, then ``[envs]``.

    Returns the environment's bin directory and what the bare install held (a probe of ``import quad2d``, and
    the installed distributions), so that one environment serves both (creating one is the slow part).
    """
    venv = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, env=_clean_env())
    bin_dir = venv / "bin"
    cwd = tmp_path_factory.mktemp("bare")
    _pip_install(bin_dir, str(dists[1]))
    probe = json.loads(_run(bin_dir, "python", "-c", PROBE, cwd=cwd))
    listed = _run(bin_dir, "python", "-m", "pip", "list", "--format=json", "--disable-pip-version-check", cwd=cwd)
    bare = {"probe": probe, "installed": {canonicalize_name(d["name"]) for d in json.loads(listed)}}
    _pip_install(bin_dir, f"{dists[1]}[envs]")
    return bin_dir, bare


def test_bare_wheel_installs_and_imports_with_numpy_only(wheel_venv):
    bin_dir, bare = wheel_venv
    probe = bare["probe"]
    assert probe["version"] == quad2d.__version__
    assert Path(probe["file"]).is_relative_to(bin_dir.parent), "the installed copy, not the tree"
    assert probe["loaded"] == []
    assert probe["z_end"] == pytest.approx(0.0, abs=1e-12)  # the hover thrust holds the vehicle still
    assert bare["installed"] - {"pip", "setuptools", "wheel"} == {"quad2d", "numpy"}


@pytest.fixture(scope="module")
def envs_venv(wheel_venv):
    """The bin directory of the fresh environment with ``quad2d[envs]``."""
    return wheel_venv[0]


def test_wheel_with_envs_imports_light_and_makes_the_environments(envs_venv, tmp_path_factory):
    cwd = tmp_path_factory.mktemp("envs")
    probe = json.loads(_run(envs_venv, "python", "-c", PROBE, cwd=cwd))
    assert probe["version"] == quad2d.__version__
    assert Path(probe["file"]).is_relative_to(envs_venv.parent)
    assert probe["loaded"] == [], "import quad2d pulls in none of gymnasium, scipy, matplotlib, sympy"
    code = """
import json, sys
import gymnasium as gym
out = {}
# With the module named in the id, no import is needed (how other libraries are given an env id).
for env_id in ("quad2d.envs:quad2d/Hover-v0", "quad2d/Hover-v0", "quad2d/Race-v0"):
    env = gym.make(env_id)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    out[env_id] = float(reward)
    env.close()
out["scipy"] = "scipy" in sys.modules
print(json.dumps(out))
"""
    out = json.loads(_run(envs_venv, "python", "-c", code, cwd=cwd))
    assert out.pop("scipy") is False
    assert set(out) == {"quad2d.envs:quad2d/Hover-v0", "quad2d/Hover-v0", "quad2d/Race-v0"}


def test_console_script_trains_and_evaluates_as_the_tree_does(envs_venv, tmp_path_factory):
    cwd = tmp_path_factory.mktemp("cli")
    help_text = _run(envs_venv, "quad2d", "--help", cwd=cwd)
    assert "train" in help_text and "evaluate" in help_text
    policy = cwd / "p.npz"
    summary = json.loads(_run(envs_venv, "quad2d", "train", "quad2d/Hover-v0", "--algo", "es", "--seed", "0",
                              "--iterations", "1", "--out", str(policy), cwd=cwd).splitlines()[-1])
    assert policy.is_file() and summary["iterations"] == 1 and summary["algo"] == "es"
    args = ("evaluate", str(policy), "--episodes", "10", "--seed", "0")
    report = json.loads(_run(envs_venv, "quad2d", *args, cwd=cwd).splitlines()[-1])
    assert report["episodes"] == 10 and 0.0 <= report["success_rate"] <= 1.0
    # The tree's own command line reads the same file to the same report.
    tree = subprocess.run([sys.executable, "-m", "quad2d.learn", *args], cwd=ROOT, capture_output=True, text=True,
                          check=True)
    expected = json.loads(tree.stdout.splitlines()[-1])
    assert report.keys() == expected.keys()
    for key, value in expected.items():
        assert report[key] == (pytest.approx(value, rel=1e-9) if isinstance(value, float) else value), key
