"""The benchmark results file: its format, and what the book's appendix reads from it.

No timings are asserted here (they belong to ``make bench``, and depend on the
machine); these tests check that ``benchmarks/results.json`` is well formed,
that the checker really rejects malformed documents, and that every result the
appendix looks up is in the committed file.
"""

from __future__ import annotations

import copy
import json
import math
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import benchlib  # noqa: E402
from benchlib import Result, Target  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results.json"
APPENDIX = ROOT / "book" / "appendix_benchmarks.ipynb"


@pytest.fixture(scope="module")
def committed():
    return json.loads(RESULTS.read_text())


def _doc(results):
    return benchlib.results_document(results, {"cpu": "test cpu", "cores": 1, "python": "3", "numpy": "2"},
                                     "2026-01-01T00:00:00+00:00", 1.0)


def _sample():
    return [
        Result("fast", "throughput", 2.0e6, "drone-steps/s", Target("ratio", ">=", 0.9), ratio=1.2,
               ratio_of="quad2d / reference"),
        Result("slow", "one run", 3.0, "ms", Target("ratio", "<=", 1.5), ratio=1.6, ratio_of="quad2d / loop"),
        Result("mem", "memory", 250.0, "MB", Target("value", "<=", 200.0), ratio=1.25, ratio_of="value / limit"),
        Result("info_row", "for comparison", 4.2, "s"),
        benchlib.skipped("build", "book build", "s", "skipped: env"),
    ]


def test_committed_results_are_well_formed(committed):
    assert benchlib.validate_results(committed) == []
    machine = committed["machine"]
    assert machine["cores"] >= 1 and machine["cpu"] and re.fullmatch(r"\d+\.\d+\.\d+", machine["python"])


def test_committed_results_hold_everything_the_appendix_reads(committed):
    source = "".join("".join(c["source"]) for c in json.loads(APPENDIX.read_text())["cells"])
    wanted = set(re.findall(r'rows\["(\w+)"\]', source))
    assert wanted, "the appendix looks up no results by id"
    ids = {b["id"] for b in committed["benchmarks"]}
    assert wanted <= ids, f"the appendix reads {sorted(wanted - ids)}, absent from results.json"
    batch = [b for b in committed["benchmarks"] if b["id"].startswith("rk4_batch_")]
    assert sorted(b["details"]["N"] for b in batch) == [1_000, 10_000, 100_000]
    for b in batch:
        assert b["details"]["reference_rate"] > 0 and b["ratio_of"] == "quad2d / reference"


def test_status_follows_the_target():
    rows = {r.id: r for r in _sample()}
    assert (rows["fast"].status, rows["fast"].ok) == ("ok", True)
    assert (rows["slow"].status, rows["slow"].ok) == ("missed", False)  # ratio 1.6 > 1.5
    assert (rows["mem"].status, rows["mem"].ok) == ("missed", False)  # value 250 > 200
    assert (rows["info_row"].status, rows["info_row"].ok) == ("info", None)
    assert (rows["build"].status, rows["build"].ok) == ("skipped", None)
    nan = Result("nan", "broken timer", math.nan, "ms", Target("value", "<=", 50.0))
    assert nan.status == "missed"


def test_a_document_survives_json_and_validates():
    doc = _doc(_sample())
    again = json.loads(json.dumps(doc, allow_nan=False))
    assert benchlib.validate_results(again) == []
    assert again["all_ok"] is False  # two rows missed their targets
    assert _doc([_sample()[0], _sample()[3]])["all_ok"] is True


@pytest.mark.parametrize("break_it, complaint", [
    (lambda d: d["machine"].pop("cpu"), "machine lacks 'cpu'"),
    (lambda d: d.__setitem__("date", "yesterday"), "not ISO 8601"),
    (lambda d: d["benchmarks"][1].__setitem__("id", "fast"), "duplicate id"),
    (lambda d: d["benchmarks"][0].__setitem__("status", "missed"), "disagrees"),
    (lambda d: d["benchmarks"][0].__setitem__("ok", None), "ok is None"),
    (lambda d: d["benchmarks"][2].__setitem__("value", float("inf")), "finite number"),
    (lambda d: d["benchmarks"][0].__setitem__("ratio_of", ""), "needs a ratio_of"),
    (lambda d: d["benchmarks"][3].__setitem__("target", {"quantity": "speed", "op": "<", "limit": 1}), "target must be"),
    (lambda d: d.__setitem__("all_ok", True), "all_ok disagrees"),
    (lambda d: d.__setitem__("schema", 2), "schema is 2"),
])
def test_the_checker_rejects_a_broken_document(break_it, complaint):
    doc = copy.deepcopy(_doc(_sample()))
    break_it(doc)
    problems = benchlib.validate_results(doc)
    assert any(complaint in p for p in problems), problems


def test_write_refuses_a_broken_document(tmp_path):
    doc = _doc(_sample())
    doc["benchmarks"][0]["status"] = "missed"
    with pytest.raises(ValueError, match="malformed"):
        benchlib.write_results(doc, tmp_path / "results.json")
    assert not (tmp_path / "results.json").exists()


def test_the_table_has_a_row_per_benchmark_with_its_verdict():
    lines = benchlib.format_table(_sample()).splitlines()
    assert lines[0].split() == ["benchmark", "value", "target", "ratio", "ok?"]
    body = lines[2:]
    assert len(body) == len(_sample())
    assert body[0].endswith("yes") and body[1].endswith("NO") and body[4].endswith("skipped")
    assert "ratio >= 0.9" in body[0] and "<= 200 MB" in body[2]
