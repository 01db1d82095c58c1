"""Tracks against bad and hostile input: validation cost, bounded lengths and files, starts touching a post.

No wall-clock is asserted: the cost of validation is counted as the pairs of gates that reach the pair
test (``quad2d.race.tracks._segment_gaps``), which grows with the number of near pairs, not as G^2.
The Hypothesis suite at the end feeds the track surface random and malformed input: every call must end in
a Track or a ValueError, and a valid Track must come back equal from its serialised form.
"""

from __future__ import annotations

import itertools
import json
import math
import tempfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from quad2d import Params
from quad2d.race import BUILTIN, DEFAULT_POST_RADIUS, Gate, Track, builtin_track, load_track, make_track, post_contacts
from quad2d.race import tracks
from quad2d.race.tracks import COORDINATE_LIMIT, MAX_FILE_BYTES, MAX_GATES, MAX_JSON_DEPTH

R = DEFAULT_POST_RADIUS
L = Params.realistic().l  # the arm make_track checks the start with by default


@pytest.fixture
def pair_tests(monkeypatch):
    """Count the gate pairs make_track hands to its pair test."""
    seen = [0]
    exact = tracks._segment_gaps

    def counted(p0, p1, q0, q1):
        seen[0] += len(p0)
        return exact(p0, p1, q0, q1)

    monkeypatch.setattr(tracks, "_segment_gaps", counted)
    return seen


def zigzag(n):
    """n horizontal gates end to end along a row, every other one 0.093 m higher: neighbouring bars end
    0.04 m apart in y, hypot(0.04, 0.093) = 0.101 m > 2 R apart in all, and no direction the sweep looks
    along (axes, diagonals, normals) nor either bar's line sets them 2 R apart, so every neighbouring
    pair needs the pair test; bars two apart are far apart."""
    return [(1.04 * k, 1.5 + 0.093 * (k % 2), 1.0, 0.5 * math.pi) for k in range(n)]


def all_pairs_first_overlap(track_gates, post_radius):
    """The first (i, j) whose bars touch, testing every pair in turn (the reference the sweep must agree with)."""
    posts = np.array([g.posts for g in track_gates])
    for i, j in itertools.combinations(range(len(posts)), 2):
        gap = tracks._segment_gaps(posts[i:i + 1, 0], posts[i:i + 1, 1], posts[j:j + 1, 0], posts[j:j + 1, 1])
        if gap[0] <= 2.0 * post_radius:
            return i, j
    return None


# -- 1. validation cost ------------------------------------------------------------------------------------

def test_zigzag_posts_are_what_the_geometry_says():
    gates = [Gate(g[:2], g[2], g[3]) for g in zigzag(3)]
    assert np.allclose(gates[0].posts, [[0.5, 1.5], [-0.5, 1.5]])
    assert np.allclose(gates[1].posts, [[1.54, 1.593], [0.54, 1.593]])
    gap = tracks._segment_gaps(gates[0].posts[:1], gates[0].posts[1:], gates[1].posts[:1], gates[1].posts[1:])
    assert gap[0] == pytest.approx(math.hypot(0.04, 0.093), rel=1e-12) and gap[0] > 2 * R
    assert all_pairs_first_overlap(gates, R) is None


@pytest.mark.parametrize("n", [10, 100, 1000, 10_000])
def test_pair_tests_grow_with_the_near_pairs_not_as_n_squared(n, pair_tests):
    track = make_track(zigzag(n), start=(-2.0, 1.0), arena=(-3.0, 1.04 * n + 2.0, 5.0))
    assert track.n_gates == n
    assert pair_tests[0] == n - 1  # each neighbouring pair once; testing all pairs would take n (n - 1) / 2


def test_a_row_of_ten_thousand_gates_is_checked_without_pair_tests(pair_tests):
    track = make_track([(i, 1.5, 0.5, 0) for i in range(10_000)], (-1, 1), arena=(-2, 10001, 5))
    assert track.n_gates == 10_000 and track.gates[-1].center == (9999.0, 1.5)
    assert pair_tests[0] == 0  # no two boxes meet


@pytest.mark.parametrize("seed", range(6))
def test_the_sweep_reports_the_first_overlap_testing_all_pairs_would(seed):
    rng = np.random.default_rng(seed)
    for _ in range(40):
        n = int(rng.integers(2, 30))
        gates = [(float(rng.uniform(-3, 3)), float(rng.uniform(1.5, 4.5)), float(rng.uniform(0.5, 1.5)),
                  float(rng.choice([0.0, 0.5 * math.pi, rng.uniform(-4, 4)]))) for _ in range(n)]
        radius = float(rng.choice([0.0, 0.05, 0.2]))
        expected = all_pairs_first_overlap([Gate(g[:2], g[2], g[3]) for g in gates], radius)
        if expected is None:
            assert make_track(gates, start=(-9.0, 9.0), post_radius=radius).n_gates == n
        else:
            with pytest.raises(ValueError, match=f"gates {expected[0]} and {expected[1]} overlap"):
                make_track(gates, start=(-9.0, 9.0), post_radius=radius)


def test_ten_thousand_gates_in_one_place_are_refused_naming_the_first_pair():
    with pytest.raises(ValueError, match="gates 0 and 1 overlap"):
        make_track([(0.0, 1.5, 0.5, 0.0)] * 10_000, (-1, 1), arena=(-2, 10001, 5))


def test_long_parallel_bars_are_swept_across(pair_tests):
    # 1000 diagonal bars 1.2 km long, 0.15 m apart: every box meets every other, the bars never touch.
    gates = [(0.15 * i, 500.0, 1200.0, 0.25 * math.pi) for i in range(1000)]
    assert make_track(gates, start=(-500.0, 1.0), arena=(-600.0, 1200.0, 1000.0)).n_gates == 1000
    assert pair_tests[0] == 0


def test_more_than_max_gates_are_refused_even_from_an_endless_iterator():
    with pytest.raises(ValueError, match=f"at most MAX_GATES = {MAX_GATES} gates"):
        make_track([(i, 1.5, 0.5, 0) for i in range(MAX_GATES + 1)], (-1, 1), arena=(-2, MAX_GATES + 2, 5))
    with pytest.raises(ValueError, match="at most MAX_GATES"):
        make_track(itertools.repeat((0.0, 1.5, 0.5, 0.0)), (-1, 1))


def test_segment_gaps_closed_forms():
    P = np.array

    def gap(p0, p1, q0, q1):
        return float(tracks._segment_gaps(P([p0], float), P([p1], float), P([q0], float), P([q1], float))[0])

    assert gap((0, 0), (2, 0), (1, -1), (1, 1)) == 0.0  # crossing
    assert gap((0, 0), (2, 0), (0, 0.3), (2, 0.3)) == pytest.approx(0.3, abs=1e-15)  # parallel
    assert gap((0, 0), (2, 0), (3, 4), (5, 4)) == pytest.approx(math.hypot(1, 4), rel=1e-15)  # end to end
    assert gap((1, 1), (1, 1), (4, 5), (4, 5)) == 5.0  # two points (the old formula gave NaN)
    assert gap((1, 1), (1, 1), (0, 0), (2, 0)) == 1.0  # a point and a segment


def test_segment_gaps_agree_with_a_scalar_formula():
    def scalar(p0, p1, q0, q1):
        def cross(a, b):
            return a[0] * b[1] - a[1] * b[0]

        r, s, d = p1 - p0, q1 - q0, q0 - p0
        if cross(r, s) != 0.0:
            a, b = cross(d, s) / cross(r, s), cross(d, r) / cross(r, s)
            if 0 <= a <= 1 and 0 <= b <= 1:
                return 0.0

        def point(p, a, b):
            lam = min(max(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0), 1.0)
            return math.dist(p, a + lam * (b - a))

        return min(point(p0, q0, q1), point(p1, q0, q1), point(q0, p0, p1), point(q1, p0, p1))

    rng = np.random.default_rng(3)
    seg = rng.uniform(-2, 2, (500, 4, 2))
    got = tracks._segment_gaps(seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3])
    want = [scalar(*s) for s in seg]
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
    assert np.count_nonzero(got == 0.0) > 50  # crossings among them too


# -- 2. bounded lengths ------------------------------------------------------------------------------------

@pytest.mark.parametrize("y", [1e150, 1e160, 1e300])
def test_far_away_gates_are_refused_not_overflowed(y):
    crossing = [(y, 1.5, 1.0, 0.0), (y, 1.5, 1.0, 0.5 * math.pi)]  # two bars crossing at one centre
    with pytest.raises(ValueError, match="gate 0 center\\[0\\] must be a finite number of magnitude at most"):
        make_track(crossing, start=(y - 5, 1.0), arena=(-2 * y, 2 * y, 10.0))


def test_crossing_gates_at_the_limit_of_the_scale_are_refused_as_overlapping():
    y = COORDINATE_LIMIT - 10.0
    crossing = [(y, 1.5, 1.0, 0.0), (y, 1.5, 1.0, 0.5 * math.pi)]
    with pytest.raises(ValueError, match="gates 0 and 1 overlap: their bars come within 0 m"):
        make_track(crossing, start=(y - 5, 1.0), arena=(-COORDINATE_LIMIT, COORDINATE_LIMIT, 10.0))
    apart = [(y, 1.5, 1.0, 0.0), (y + 2.0, 1.5, 1.0, 0.5 * math.pi)]
    track = make_track(apart, start=(y - 5, 1.0), arena=(-COORDINATE_LIMIT, COORDINATE_LIMIT, 10.0))
    assert track.gates[0].center == (y, 1.5)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gates": [(0.0, 1.5, 10**400, 0.0), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 width \\(m\\) must be a finite number"),
        ({"gates": [(0.0, 1.5, 1.0, 10**400), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 angle \\(rad\\) must be a finite"),
        ({"gates": [(0.0, 1.5, 2e6, 0.0), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 width \\(m\\) must be .* at most 1e\\+06"),
        ({"post_radius": 10**400}, "post_radius \\(m\\) must be a finite number"),
        ({"start": (10**400, 1.0)}, "start\\[0\\] must be a finite number"),
        ({"arena": (-10.0, 10**400, 10.0)}, "arena\\[1\\] \\(m\\) must be a finite number"),
        ({"arena": (-10.0, 2e6, 10.0)}, "arena\\[1\\] \\(m\\) must be a finite number of magnitude at most"),
        ({"gates": [(Fraction(10**400, 3), 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 center\\[0\\]"),
    ],
)
def test_numbers_beyond_a_float_or_the_scale_get_clear_errors(kwargs, match):
    args = {"gates": [(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], "start": (-2.0, 1.0), **kwargs}
    with pytest.raises(ValueError, match=match):
        make_track(**args)


# -- 3. track files ----------------------------------------------------------------------------------------

def test_deeply_nested_json_is_refused_before_it_is_parsed(tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_text('{"gates": ' + "[" * 100_000 + "]" * 100_000 + ', "start": [0, 1]}')
    with pytest.raises(ValueError, match=f"nests arrays and objects 100001 levels deep.*MAX_JSON_DEPTH = {MAX_JSON_DEPTH}"):
        load_track(deep)
    shallow_but_broken = tmp_path / "broken.json"
    shallow_but_broken.write_text("[[[[")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_track(shallow_but_broken)


def test_brackets_inside_strings_do_not_count_as_nesting(tmp_path):
    track = make_track([(0.0, 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)], start=(-2.0, 1.0), name='[[[{{{"\\' * 20)
    path = tmp_path / "named.json"
    path.write_text(json.dumps(track.to_dict()))
    assert load_track(path) == track


def test_a_file_of_unterminated_strings_is_refused(tmp_path):
    path = tmp_path / "quotes.json"
    path.write_text('"\\"' * 300_000 + "[" * 20)  # escaped quotes only: one string that never ends
    with pytest.raises(ValueError, match="not valid JSON"):
        load_track(path)


def test_files_beyond_max_file_bytes_are_refused(tmp_path):
    text = json.dumps(builtin_track("loop").to_dict())
    path = tmp_path / "padded.json"
    path.write_text(text + " " * (MAX_FILE_BYTES + 1 - len(text)))
    with pytest.raises(ValueError, match=f"larger than MAX_FILE_BYTES = {MAX_FILE_BYTES} bytes"):
        load_track(path)
    path.write_text(text + " " * (MAX_FILE_BYTES - len(text)))  # exactly at the limit: read
    assert load_track(path) == builtin_track("loop")


def test_files_with_too_many_gates_or_bad_bytes_are_refused(tmp_path):
    many = tmp_path / "many.json"
    many.write_text(json.dumps({"start": [-1, 1], "arena": [-2, MAX_GATES + 2, 5],
                                "gates": [[i, 1.5, 0.5, 0] for i in range(MAX_GATES + 1)]}))
    with pytest.raises(ValueError, match="at most MAX_GATES"):
        load_track(many)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b'{"name": "\xff"}')
    with pytest.raises(ValueError, match="not UTF-8 text"):
        load_track(binary)
    huge_int = tmp_path / "int.json"
    huge_int.write_text('{"start": [' + "9" * 5000 + ", 1], \"gates\": []}")
    with pytest.raises(ValueError):
        load_track(huge_int)
    with pytest.raises(ValueError, match="path must be a str or a pathlib.Path"):
        load_track(3)
    not_a_list = tmp_path / "dict.json"
    not_a_list.write_text(json.dumps({"start": [-1, 1], "gates": {"0": [0, 1.5, 1, 0]}}))
    with pytest.raises(ValueError, match="gates must be a list"):
        load_track(not_a_list)


# -- 4. the start ------------------------------------------------------------------------------------------

ONE = [(0.0, 1.5, 1.0, 0.0), (4.0, 1.5, 1.0, 0.0)]  # gate 0's posts at (0, 1) and (0, 2)


@pytest.mark.parametrize(
    "start, arm, touches",
    [
        ((0.0, 1.0), None, True),  # on a post
        ((0.0, 0.96), None, True),  # inside its radius, below it
        ((0.0, 0.94), None, False),  # the arm passes 0.06 m under it
        ((-L - R + 1e-3, 1.0), None, True),  # the arm's tip within the radius
        ((-L - R - 1e-3, 1.0), None, False),
        ((-0.54, 1.0), 0.5, True),  # a longer arm reaches it
        ((-0.54, 1.0), None, False),
        ((4.0, 2.0), None, True),  # gate 1's top post
    ],
)
def test_a_start_touching_a_post_is_refused(start, arm, touches):
    if touches:
        with pytest.raises(ValueError, match=f"start .* touches gate {0 if start[0] < 2 else 1}'s posts"):
            make_track(ONE, start=start, arm_length=arm)
    else:
        assert make_track(ONE, start=start, arm_length=arm).start == start


def test_start_contact_is_the_geometry_modules_contact():
    far = make_track(ONE, start=(-5.0, 5.0))
    rng = np.random.default_rng(1)
    refused = 0
    for y, z in rng.uniform([-0.4, 0.85], [0.4, 1.15], (300, 2)):  # around the post at (0, 1)
        x = np.array([y, z, 0.0, 0.0, 0.0, 0.0])
        contact = bool(post_contacts(far, x, x, L).any())  # a level vehicle at rest there
        try:
            make_track(ONE, start=(y, z))
        except ValueError as exc:
            assert contact and "touches gate 0" in str(exc)
            refused += 1
        else:
            assert not contact
    assert 30 < refused < 270  # both outcomes are exercised


@pytest.mark.parametrize(
    "start, match",
    [
        ((-2.0, 0.0), "start must be above the ground"),
        ((-2.0, -1.0), "start must be above the ground"),
        ((-10.0, 1.0), "outside the arena"),  # on the wall
        ((10.5, 1.0), "outside the arena"),
        ((-2.0, 10.0), "outside the arena"),  # at the ceiling
    ],
)
def test_a_start_outside_the_arena_or_below_ground_is_refused(start, match):
    with pytest.raises(ValueError, match=match):
        make_track(ONE, start=start)


# -- 5. other bad input ------------------------------------------------------------------------------------

def _nested(depth):
    value: list = []
    for _ in range(depth):
        value = [value]
    return value


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gates": "abcd"}, "gates must be a sequence of gates"),
        ({"gates": {"a": 1, "b": 2}}, "gates must be a sequence of gates"),
        ({"gates": 3}, "gates must be a sequence of gates"),
        ({"gates": [np.array([0.0, 1.5, 1.0, 0.0]), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 must be a Gate"),
        ({"gates": [_nested(10_000), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 must be a Gate"),
        ({"gates": [((0.0, 1.5, 2.0), 1.5, 1.0, 0.0), (3.0, 1.5, 1.0, 0.0)]}, "gate 0 center\\[0\\]"),
        ({"gates": [{"center": (0.0, 1.5, 0.0), "width": 1.0, "angle": 0.0}, ONE[1]]}, "gate 0 center must be a pair"),
        ({"gates": [{"center": "ab", "width": 1.0, "angle": 0.0}, ONE[1]]}, "gate 0 center must be a pair"),
        ({"gates": [{"center": (0, 1.5), "width": 1, "angle": 0, 1: 2, "x": 3}, ONE[1]]}, "unknown \\['x', 1\\]"),
        ({"gates": [(True, 1.5, 1.0, 0.0), ONE[1]]}, "gate 0 center\\[0\\] must be a finite number"),
        ({"gates": [(0.0, "1.5", 1.0, 0.0), ONE[1]]}, "gate 0 center\\[1\\] must be a finite number"),
        ({"gates": [(0.0, 1.5, -1.0, 0.0), ONE[1]]}, "gate 0 width must be positive"),
        ({"gates": [(0.0, 1.5, float("inf"), 0.0), ONE[1]]}, "gate 0 width \\(m\\) must be a finite number"),
        ({"gates": [(0.0, 1.5, 1.0, 1j), ONE[1]]}, "gate 0 angle \\(rad\\) must be a finite number"),
        ({"gates": [Gate(("a", 1.5), 1.0, 0.0), ONE[1]]}, "gate 0 center\\[0\\]"),
        ({"start": "ab"}, "start must be a pair"),
        ({"start": (1.0,)}, "start must be a pair"),
        ({"start": np.zeros((2, 2))}, "start must be a pair"),
        ({"start": (-2.0, float("nan"))}, "start\\[1\\] must be a finite number"),
        ({"start": iter((-2.0, 1.0))}, "start must be a pair"),
        ({"arena": "abc"}, "arena must be \\(y_min, y_max, z_max\\)"),
        ({"arena": (-5.0, 5.0)}, "arena must be \\(y_min, y_max, z_max\\)"),
        ({"arena": (5.0, 5.0, 5.0)}, "y_min < y_max"),
        ({"arena": (-5.0, 5.0, 0.0)}, "z_max > 0"),
        ({"arena": (-5.0, 5.0, float("nan"))}, "arena\\[2\\] \\(m\\) must be a finite number"),
        ({"arena": (-5.0, np.bool_(True), 5.0)}, "arena\\[1\\] \\(m\\) must be a finite number"),
        ({"post_radius": True}, "post_radius \\(m\\) must be a finite number"),
        ({"post_radius": "0.05"}, "post_radius \\(m\\) must be a finite number"),
        ({"name": ""}, "name must be a non-empty string"),
        ({"name": 3}, "name must be a non-empty string"),
        ({"arm_length": 0.0}, "arm_length must be positive"),
        ({"arm_length": float("nan")}, "arm_length \\(m\\) must be a finite number"),
    ],
)
def test_bad_input_gets_a_clear_error(kwargs, match):
    args = {"gates": ONE, "start": (-2.0, 1.0), **kwargs}
    with pytest.raises(ValueError, match=match):
        make_track(**args)


@pytest.mark.parametrize("name", [["loop"], None, 3, "", "LOOP", {"loop": 1}])
def test_builtin_track_refuses_what_is_not_a_name(name):
    with pytest.raises(ValueError, match="unknown track"):
        builtin_track(name)


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_builtin_tracks_are_exactly_their_data(name):
    data = BUILTIN[name]
    direct = Track(name, tuple(Gate((float(g["center"][0]), float(g["center"][1])), float(g["width"]),
                                    float(g["angle"])) for g in data["gates"]),
                   (float(data["start"][0]), float(data["start"][1])), DEFAULT_POST_RADIUS,
                   tuple(float(a) for a in data["arena"]))
    track = builtin_track(name)
    assert track == direct and repr(track) == repr(direct)  # the same values, of the same types
    assert Track.from_dict(track.to_dict()) == track


def test_from_dict_refuses_what_is_not_a_track():
    with pytest.raises(ValueError, match="at least the keys gates and start"):
        Track.from_dict([1, 2])
    with pytest.raises(ValueError, match="unknown keys \\['speed'\\]"):
        Track.from_dict({"gates": ONE, "start": (-2, 1), "speed": 3})


# -- Hypothesis: anything in, a Track or a ValueError out --------------------------------------------------

junk = st.one_of(
    st.none(), st.booleans(), st.text(max_size=3), st.complex_numbers(max_magnitude=10),
    st.integers(min_value=-10**400, max_value=10**400), st.fractions(), st.decimals(allow_nan=True),
    st.floats(), st.just(np.float64(np.nan)), st.just(np.bool_(False)), st.lists(st.floats(), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
)
extreme = st.one_of(st.floats(), st.sampled_from([1e-300, 5e-324, -0.0, 1e6, 1e6 + 1, 1e160, 1e308]),
                    st.integers(min_value=-10**20, max_value=10**20))
bad = st.one_of(extreme, junk)


def mostly(good, worse=bad, odds=9):
    """``odds`` draws in ``odds + 1`` from ``good``, else from ``worse``: most tracks drawn are whole."""
    return st.sampled_from([good] * odds + [worse]).flatmap(lambda drawn: drawn)


y, z, width = st.floats(-8.0, 8.0), st.floats(0.5, 8.0), st.floats(0.2, 2.0)
angle = st.one_of(st.sampled_from([0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi]), st.floats(-7.0, 7.0))


def gate_forms(y, z, width, angle, center):
    return st.one_of(st.tuples(y, z, width, angle),
                     st.builds(lambda c, w, a: {"center": c, "width": w, "angle": a}, center, width, angle),
                     st.builds(Gate, center, width, angle))


gate = mostly(
    gate_forms(y, z, width, angle, st.tuples(y, z)),
    st.one_of(gate_forms(mostly(y), mostly(z), mostly(width, st.one_of(st.floats(0.0, 0.2), bad)), mostly(angle),
                         mostly(st.tuples(y, z), st.one_of(st.lists(y, max_size=3), junk))),
              st.dictionaries(st.sampled_from(["center", "width", "angle", "speed"]), y, max_size=4),
              st.lists(y, max_size=5), junk),
    odds=19,
)
gates = mostly(st.lists(gate, min_size=2, max_size=5), st.one_of(st.lists(gate, max_size=2), junk))
start = mostly(st.tuples(st.floats(-9.5, 9.5), st.floats(0.0, 9.5)), st.one_of(st.tuples(bad, bad), junk))
arena = mostly(st.one_of(st.just((-10.0, 10.0, 10.0)), st.tuples(st.floats(-30, -9), st.floats(9, 30), st.floats(9, 30))),
               st.one_of(st.tuples(bad, bad, bad), st.lists(y, max_size=4), junk))
radius = mostly(st.one_of(st.just(DEFAULT_POST_RADIUS), st.floats(0.0, 0.1)))
name = mostly(st.text(min_size=1, max_size=5), st.one_of(st.just(""), junk))
arm = mostly(st.one_of(st.none(), st.floats(0.01, 0.5)), st.one_of(st.floats(-1.0, 0.0), junk))


def _round_trips(track: Track) -> None:
    text = json.dumps(track.to_dict())
    assert Track.from_dict(json.loads(text)) == track
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "track.json"
        path.write_text(text)
        assert load_track(path) == track


@pytest.mark.filterwarnings("error")  # a NumPy overflow or invalid-value warning is a failure too
@settings(max_examples=400, deadline=None)
@given(gates=gates, start=start, name=name, post_radius=radius, arena=arena, arm_length=arm)
def test_make_track_returns_a_track_or_raises_value_error(gates, start, name, post_radius, arena, arm_length):
    try:
        track = make_track(gates, start, name, post_radius, arena, arm_length)
    except ValueError as exc:
        event(f"refused: {str(exc).split(' must ')[0].split(':')[0][:30]}")
        return
    event("a track")
    assert isinstance(track, Track) and 2 <= track.n_gates <= MAX_GATES
    posts = track.arrays()["posts"]
    y_min, y_max, z_max = track.arena
    assert np.all(posts[..., 1] >= 0.0) and np.all(posts[..., 1] + track.post_radius <= z_max)
    assert np.all((posts[..., 0] - track.post_radius >= y_min) & (posts[..., 0] + track.post_radius <= y_max))
    assert all_pairs_first_overlap(track.gates, track.post_radius) is None
    at_rest = np.array([*track.start, 0.0, 0.0, 0.0, 0.0])
    arm = Params.realistic().l if arm_length is None else arm_length
    assert not post_contacts(track, at_rest, at_rest, arm).any()
    if arm_length is None:
        _round_trips(track)


json_value = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(), st.integers(), st.text(max_size=4)),
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=6), inner, max_size=5)),
    max_leaves=30,
)
json_gate = st.one_of(st.tuples(y, z, width, angle).map(list),
                      st.fixed_dictionaries({"center": st.tuples(y, z).map(list), "width": width, "angle": angle}))
track_like = st.fixed_dictionaries(
    {"start": mostly(st.tuples(st.floats(-9.5, 9.5), st.floats(0.0, 9.5)).map(list), json_value),
     "gates": mostly(st.lists(mostly(json_gate, json_value, odds=19), min_size=2, max_size=5), json_value)},
    optional={"name": mostly(st.text(min_size=1, max_size=5), json_value),
              "post_radius": mostly(st.floats(0.0, 0.1), json_value),
              "arena": mostly(st.just([-10.0, 10.0, 10.0]), json_value)},
)


@pytest.mark.filterwarnings("error")
@settings(max_examples=200, deadline=None)
@given(data=mostly(track_like, st.one_of(json_value, track_like.map(lambda d: {**d, "speed": 1}))))
def test_track_files_load_as_a_track_or_raise_value_error(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "track.json"
        path.write_text(json.dumps(data))
        try:
            track = load_track(path)
        except ValueError:
            event("refused")
            return
    event("a track")
    assert isinstance(track, Track)
    _round_trips(track)


@settings(max_examples=200, deadline=None)
@given(text=st.text(alphabet='[]{}"\\,:0123456789.e-nul ', max_size=200))
def test_any_text_loads_as_a_track_or_raises_value_error(text):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "track.json"
        path.write_text(text)
        try:
            assert isinstance(load_track(path), Track)
        except ValueError:
            pass


@settings(max_examples=100, deadline=None)
@given(name=st.one_of(st.sampled_from(sorted(BUILTIN)), st.text(max_size=8), junk))
def test_builtin_track_returns_a_track_or_raises_value_error(name):
    try:
        track = builtin_track(name)
    except ValueError:
        assert name not in BUILTIN if isinstance(name, str) else True
        return
    assert track.name == name
