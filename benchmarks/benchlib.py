"""Shared pieces of the benchmarks: a result row, timing, the table and the results file.

Every benchmark module returns a list of :class:`Result`; ``run.py`` prints
them as one table and writes them, with a description of the machine, to
``benchmarks/results.json``.  The format of that file is checked by
:func:`validate_results` (and by ``tests/test_benchmarks_format.py``); the
book's benchmark appendix reads it.

Conventions
-----------
* A *target* bounds either the row's ``value`` or its ``ratio``
  (``Target.quantity``), with ``<=`` or ``>=``.
* ``ratio`` is always explained by ``ratio_of``, e.g. ``"quad2d / reference"``
  (a comparison measured in the same run) or ``"value / limit"`` (the share of
  an absolute budget used).
* ``ok`` is True or False for a row with a target, None for a row that is
  there for information or comparison, or that was skipped.
* MB means 10**6 bytes, KB 10**3 bytes.
"""

from __future__ import annotations

import datetime as _dt
import gc
import json
import math
import os
import platform
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Optional

ROOT = Path(__file__).resolve().parents[1]
RESULTS_PATH = ROOT / "benchmarks" / "results.json"
SCHEMA = 1
STATUSES = ("ok", "missed", "info", "skipped", "failed")


@dataclass(frozen=True)
class Target:
    """A bound on a row's value or ratio: ``quantity op limit``."""

    quantity: str  # "value" or "ratio"
    op: str  # "<=" or ">="
    limit: float

    def met(self, value: float) -> bool:
        return value <= self.limit if self.op == "<=" else value >= self.limit

    def describe(self, unit: str = "") -> str:
        if self.quantity == "ratio":
            return f"ratio {self.op} {self.limit:g}"
        return f"{self.op} {self.limit:g} {unit}".rstrip()


@dataclass
class Result:
    """One row of the table.

    Parameters
    ----------
    id : str
        Stable key (letters, digits, underscores), used by the book's appendix.
    name : str
        What was measured, in words.
    value : float or None
        The measurement, in ``unit`` (None if skipped or failed).
    unit : str
        Unit of ``value``, e.g. ``"drone-steps/s"``, ``"ms"``, ``"MB"``, ``"s"``.
    target : Target or None
        What ``value`` or ``ratio`` must satisfy; None for information rows.
    ratio : float or None
        A dimensionless comparison, explained by ``ratio_of``.
    ratio_of : str
        What ``ratio`` divides by what.
    details : dict
        Anything else worth keeping (baseline values, sizes, repeats, ...);
        JSON-serialisable.
    status : str
        Filled in by :meth:`finish`: one of :data:`STATUSES`.
    """

    id: str
    name: str
    value: Optional[float]
    unit: str
    target: Optional[Target] = None
    ratio: Optional[float] = None
    ratio_of: str = ""
    details: dict = field(default_factory=dict)
    status: str = ""
    ok: Optional[bool] = None

    def __post_init__(self):
        if self.status == "":
            self.finish()

    def finish(self) -> "Result":
        """Set ``ok`` and ``status`` from the target."""
        if self.status in ("skipped", "failed"):
            self.ok = None if self.status == "skipped" else False
            return self
        if self.target is None:
            self.ok, self.status = None, "info"
            return self
        checked = self.value if self.target.quantity == "value" else self.ratio
        self.ok = checked is not None and math.isfinite(checked) and self.target.met(checked)
        self.status = "ok" if self.ok else "missed"
        return self

    def to_json(self) -> dict:
        d = asdict(self)
        d["target"] = None if self.target is None else asdict(self.target)
        return d


def skipped(id: str, name: str, unit: str, reason: str, target: Optional[Target] = None) -> Result:
    """A row for a benchmark that did not run, saying why."""
    return Result(id, name, None, unit, target, details={"reason": reason}, status="skipped")


def failed(id: str, name: str, unit: str, reason: str, target: Optional[Target] = None) -> Result:
    """A row for a benchmark that could not produce its number (counts as a miss)."""
    return Result(id, name, None, unit, target, details={"reason": reason}, status="failed")


def best_time(fn: Callable[[], object], repeats: int) -> float:
    """Shortest wall-clock time of ``repeats`` calls of ``fn``, s."""
    best = math.inf
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict:
    """The machine and software the numbers were measured on."""
    import numpy

    info = {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "platform": platform.platform(),
        "threads_env": {k: os.environ.get(k) for k in
                        ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")},
    }
    try:
        info["load_average_at_start"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    try:
        import scipy

        info["scipy"] = scipy.__version__
    except ImportError:
        pass
    try:
        import matplotlib

        info["matplotlib"] = matplotlib.__version__
    except ImportError:
        pass
    try:
        from importlib.metadata import version

        info["jupyter_book"] = version("jupyter-book")
    except Exception:  # not installed: the build benchmark says so itself
        pass
    return info


def source_info() -> dict:
    """The commit the package was measured at, and whether quad2d/ had uncommitted changes."""
    import subprocess

    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()

    try:
        return {"commit": git("rev-parse", "HEAD"),
                "quad2d_modified": bool(git("status", "--porcelain", "--", "quad2d"))}
    except (OSError, subprocess.CalledProcessError):  # not a git checkout
        return {"commit": None, "quad2d_modified": None}


def _number(v) -> str:
    if v is None:
        return "-"
    a = abs(v)
    if a != 0 and (a >= 1e5 or a < 1e-2):
        return f"{v:.3g}"
    if a >= 100:
        return f"{v:.0f}"
    if a >= 10:
        return f"{v:.1f}"
    return f"{v:.2f}"


def table_rows(results: list) -> list:
    """The table's cells: benchmark, value, target, ratio, ok?"""
    rows = [("benchmark", "value", "target", "ratio", "ok?")]
    for r in results:
        value = "-" if r.value is None else f"{_number(r.value)} {r.unit}".rstrip()
        target = "-" if r.target is None else r.target.describe(r.unit)
        ratio = "-" if r.ratio is None else f"{_number(r.ratio)} ({r.ratio_of})"
        ok = {"ok": "yes", "missed": "NO", "failed": "FAILED", "skipped": "skipped", "info": ""}[r.status]
        rows.append((r.name, value, target, ratio, ok))
    return rows


def format_table(results: list) -> str:
    """A plain-text table of the results, one row per benchmark."""
    rows = table_rows(results)
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    lines = []
    for k, row in enumerate(rows):
        lines.append("  ".join(c.ljust(w) if i in (0, 2, 3, 4) else c.rjust(w)
                               for i, (c, w) in enumerate(zip(row, widths))).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def results_document(results: list, machine: dict, started: str, seconds: float) -> dict:
    """The content of results.json."""
    return {
        "schema": SCHEMA,
        "date": started,
        "duration_s": round(seconds, 1),
        "command": "make bench",
        "machine": machine,
        "source": source_info(),
        "all_ok": all(r.ok is not False for r in results),
        "benchmarks": [r.to_json() for r in results],
    }


def now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(timespec="seconds")


def write_results(doc: dict, path: Path = RESULTS_PATH) -> None:
    problems = validate_results(doc)
    if problems:
        raise ValueError("results document is malformed: " + "; ".join(problems))
    path.write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n")


def validate_results(doc) -> list:
    """Problems with a results document (an empty list if it is well formed)."""
    p = []
    if not isinstance(doc, dict):
        return ["the document is not a JSON object"]
    for key, kind in (("schema", int), ("date", str), ("machine", dict), ("all_ok", bool),
                      ("benchmarks", list), ("command", str)):
        if not isinstance(doc.get(key), kind):
            p.append(f"{key!r} missing or not a {kind.__name__}")
    if p:
        return p
    if doc["schema"] != SCHEMA:
        p.append(f"schema is {doc['schema']}, expected {SCHEMA}")
    try:
        _dt.datetime.fromisoformat(doc["date"])
    except ValueError:
        p.append(f"date {doc['date']!r} is not ISO 8601")
    for key in ("cpu", "cores", "python", "numpy"):
        if key not in doc["machine"]:
            p.append(f"machine lacks {key!r}")
    ids = set()
    for i, b in enumerate(doc["benchmarks"]):
        where = f"benchmarks[{i}]"
        if not isinstance(b, dict):
            p.append(f"{where} is not an object")
            continue
        bid = b.get("id")
        if not (isinstance(bid, str) and bid.replace("_", "").isalnum() and bid.isascii()):
            p.append(f"{where}: id {bid!r} is not letters, digits and underscores")
        elif bid in ids:
            p.append(f"{where}: duplicate id {bid!r}")
        ids.add(bid)
        for key in ("name", "unit", "ratio_of", "status"):
            if not isinstance(b.get(key), str):
                p.append(f"{where}: {key!r} missing or not a string")
        if b.get("status") not in STATUSES:
            p.append(f"{where}: status {b.get('status')!r} not one of {STATUSES}")
        for key in ("value", "ratio"):
            v = b.get(key, "absent")
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool)
                                      and math.isfinite(v)):
                p.append(f"{where}: {key} must be a finite number or null, got {v!r}")
        if b.get("ratio") is not None and not b.get("ratio_of"):
            p.append(f"{where}: a ratio needs a ratio_of saying what it divides")
        t = b.get("target")
        if t is not None:
            if not (isinstance(t, dict) and t.get("quantity") in ("value", "ratio")
                    and t.get("op") in ("<=", ">=") and isinstance(t.get("limit"), (int, float))):
                p.append(f"{where}: target must be {{quantity: value|ratio, op: <=|>=, limit: number}}")
        if not isinstance(b.get("details"), dict):
            p.append(f"{where}: details must be an object")
        status, ok = b.get("status"), b.get("ok")
        expected = {"ok": True, "missed": False, "failed": False, "info": None, "skipped": None}.get(status, ok)
        if ok is not expected:
            p.append(f"{where}: ok is {ok!r} but status is {status!r}")
        if status in ("ok", "missed", "info") and b.get("value") is None:
            p.append(f"{where}: status {status!r} needs a value")
        if status in ("ok", "missed") and t is None:
            p.append(f"{where}: status {status!r} needs a target")
        if status == "info" and t is not None:
            p.append(f"{where}: a row with a target cannot be 'info'")
        if status in ("ok", "missed") and isinstance(t, dict) and t.get("quantity") in ("value", "ratio"):
            checked = b.get(t["quantity"])
            if checked is None:
                p.append(f"{where}: the target bounds {t['quantity']}, which is null")
            elif (checked <= t["limit"] if t["op"] == "<=" else checked >= t["limit"]) != (status == "ok"):
                p.append(f"{where}: status {status!r} disagrees with {t['quantity']} {checked} {t['op']} {t['limit']}")
    if not p and doc["all_ok"] != all(b["ok"] is not False for b in doc["benchmarks"]):
        p.append("all_ok disagrees with the rows")
    return p


def standalone(results: list) -> int:
    """Print one module's rows and return its exit status (1 if a target was missed)."""
    print(format_table(results))
    bad = [r.name for r in results if r.ok is False]
    if bad:
        print("missed: " + "; ".join(bad), file=sys.stderr)
        return 1
    return 0
