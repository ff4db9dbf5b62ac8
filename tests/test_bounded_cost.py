"""Bounded cost within the documented limits (issue 17, item 6): each hostile input of the
issue, sized down, through the public entry points, asserting what comes out (never a time:
benchmarks/bench_bounded_cost.py times the full sizes).

- the search for input regions where no rule can fire stops after MAX_NO_FIRE_WORK and says
  so (W425); hand-written rule bases list the term combinations they miss (W423) as before;
- a polygon's self-intersection check tests only edges whose boxes overlap, with the answers
  of the pairwise check (a randomized comparison), and refuses more than MAX_POLYGON_PAIRS
  such pairs (E612);
- an FCL point list is trimmed of its flat ends in one pass;
- a config file is read and parsed once by ``validate``, PyYAML's slow parser included.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.config import source
from fuzzyengine.config.validation import validate
from fuzzyengine.semantics import partitions
from fuzzyengine.world import checks
from fuzzyengine.world.model import Point

REPO = Path(__file__).resolve().parents[1]


def _variable(name: str, terms: int) -> str:
    return (f"      {name}:\n        universe: [0, {terms - 1}]\n        terms:\n" + "".join(
        f"          t{k}: {{shape: triangle, params: [{k - 1}, {k}, {k + 1}]}}\n"
        for k in range(terms)))


def _ruleset(inputs: dict[str, int], rules: str) -> str:
    return ("kind: ruleset\nname: g\nbehaviours:\n  b:\n    inputs:\n"
            + "".join(_variable(name, terms) for name, terms in inputs.items())
            + "    outputs:\n      v:\n        universe: [0, 1]\n"
            "        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}\n"
            f"        no_rule_fired: {{action: error}}\n    rules: {rules}\n")


def _messages(path: Path) -> list[tuple[str, str]]:
    return [(d.code, d.message) for d in validate(path)]


def test_a_large_grid_is_searched_to_the_end_and_a_bounded_search_says_it_stopped(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A complete grid has no region where no rule fires; with the bound on the search's work
    (measured: this grid needs 6.3 million words) below what it needs, the search stops and
    W425 says so for the behaviour."""
    path = tmp_path / "grid.yaml"
    path.write_text(_ruleset({"x": 40, "y": 40, "z": 2}, '"grid x, y, z then v is ?"'))
    assert _messages(path) == []
    monkeypatch.setattr(partitions, "MAX_NO_FIRE_WORK", 1_000_000)
    assert _messages(path) == [("W425", "the search for input regions where no rule of "
                                "behaviour 'b' can fire stopped early; there may be more "
                                "than listed")]


def test_a_bounded_search_still_lists_the_regions_it_found(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "gap.yaml"
    path.write_text(_ruleset({"x": 30, "y": 30, "z": 2},
                             '"grid x, y, z in [t0] then v is ?"'))
    found = _messages(path)
    assert found[0] == ("E420", "no rule of behaviour 'b' can fire when z = 1")
    assert "W425" not in {code for code, _ in found}
    monkeypatch.setattr(partitions, "MAX_NO_FIRE_WORK", 1)
    assert _messages(path) == [found[0], ("W425", "the search for input regions where no rule "
                                          "of behaviour 'b' can fire stopped early; there may "
                                          "be more than listed")]


def _missing(sizes: Sequence[int], cells: set[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """The straightforward reference: every combination, against every rule."""
    return [c for c in itertools.product(*map(range, sizes)) if c not in cells]


def test_hand_written_rules_over_many_combinations_list_what_they_miss(tmp_path: Path) -> None:
    """The issue's shape of rule base (every x, y with one z of two) took 464 s at 120 terms;
    the missing combinations are those of the pairwise reference."""
    n = 24
    cells = {(i, j, (i + j) % 2) for i in range(n) for j in range(n)}
    rules = "|\n" + "".join(f"      if x is t{i} and y is t{j} and z is t{k} then v is 0.5\n"
                            for i, j, k in sorted(cells))
    path = tmp_path / "hand.yaml"
    path.write_text(_ruleset({"x": n, "y": n, "z": 2}, rules))
    missing = _missing((n, n, 2), cells)
    listed = "; ".join(f"x is t{i} and y is t{j} and z is t{k}" for i, j, k in missing[:5])
    warnings = [message for code, message in _messages(path) if code == "W423"]
    assert warnings == [f"the rules over x, y, z cover {len(cells)} of their {2 * n * n} term "
                        f"combinations; missing: {listed} and {len(missing) - 5} more"]


def _crossing_reference(vertices: Sequence[Point]) -> tuple[int, int] | None:
    """The pairwise check the sweep replaced, as it was."""
    n = len(vertices)
    edges = [(vertices[i], vertices[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                shared = edges[i][1] if j == i + 1 else edges[i][0]
                far_i = edges[i][0] if j == i + 1 else edges[i][1]
                far_j = edges[j][1] if j == i + 1 else edges[j][0]
                if abs(checks._cross(shared, far_i, far_j)) <= checks._EPSILON and \
                        np.dot(np.subtract(far_i, shared), np.subtract(far_j, shared)) > 0:
                    return i + 1, j + 1
            elif checks.segments_intersect(*edges[i], *edges[j]):
                return i + 1, j + 1
    return None


def _crossing(vertices: Sequence[Point]) -> tuple[int, int] | None:
    return checks._crossing_edges(vertices, checks._Sweep(np.array(vertices, float)))


def test_the_sweep_finds_the_crossing_the_pairwise_check_finds(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Random small polygons, many on a coarse grid of points (so edges touch, overlap and
    lie collinear), tested in batches of a few pairs."""
    monkeypatch.setattr(checks, "_BATCH", 5)
    rng = random.Random(17)
    simple = 0
    for trial in range(1500):
        n = rng.randint(3, 12)
        if trial % 3 == 0:
            vertices = [(rng.uniform(0, 4), rng.uniform(0, 4)) for _ in range(n)]
        else:
            scale = rng.choice((1.0, 0.5, 1e-5))
            vertices = [(rng.randint(0, 3) * scale, rng.randint(0, 3) * scale) for _ in range(n)]
        expected = _crossing_reference(vertices)
        assert _crossing(vertices) == expected, vertices
        simple += expected is None
    assert 50 < simple < 1450  # both answers are well represented


def _polygon_world(path: Path, vertices: Sequence[Point]) -> Path:
    shown = ", ".join(f"[{x!r}, {y!r}]" for x, y in vertices)
    path.write_text(
        "kind: world\nname: big\nbounds: {x: [0, 10], y: [0, 10]}\n"
        "robot: {radius: 0.2, top_speed: 0.35, time_step: 0.25, kinematics: turn_then_move, "
        "max_turn_degrees: 90}\n"
        "sensors: {count: 18, spacing_degrees: 11.25, beam_width_degrees: 11.25, "
        "min_range: 0.01, max_range: 1.6}\n"
        f"obstacles:\n  - {{shape: polygon, name: p, vertices: [{shown}]}}\n"
        "starts:\n  S: {x: 0.5, y: 0.5, heading_degrees: 0}\n"
        "goals:\n  G: {x: 9.5, y: 9.5, tolerance: 0.1}\n")
    return path


def _circle(n: int, radius: float = 2.0) -> list[Point]:
    return [(round(5 + radius * math.cos(2 * math.pi * k / n), 9),
             round(5 + radius * math.sin(2 * math.pi * k / n), 9)) for k in range(n)]


def test_a_polygon_of_thousands_of_vertices_is_checked_through_validate(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    vertices = _circle(3000)
    assert main(["validate", str(_polygon_world(tmp_path / "round.yaml", vertices))]) == 0
    vertices[2000], vertices[2001] = vertices[2001], vertices[2000]  # edges 2000 and 2002 cross
    assert main(["validate", str(_polygon_world(tmp_path / "crossed.yaml", vertices))]) == 1
    assert "error[E602]: obstacles[0] (polygon 'p') is self-intersecting (edge 2000 meets " \
        "edge 2002)" in capsys.readouterr().out


def test_a_polygon_with_too_many_overlapping_edge_boxes_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A star of long spikes: every spike's box overlaps most others' (a circle's do not)."""
    n = 200
    star = [(5 + (3 if k % 2 else 0.5) * math.cos(2 * math.pi * k / n),
             5 + (3 if k % 2 else 0.5) * math.sin(2 * math.pi * k / n)) for k in range(n)]
    pairs = checks._Sweep(np.array(star)).pairs
    assert pairs > 10 * checks._Sweep(np.array(_circle(n))).pairs
    monkeypatch.setattr(checks, "MAX_POLYGON_PAIRS", pairs - 1)
    path = _polygon_world(tmp_path / "star.yaml", star)
    assert _messages(path) == [("E612", f"obstacles[0] (polygon 'p') has {pairs:,} pairs of "
                                f"edges whose bounding boxes overlap, more than the "
                                f"{pairs - 1:,} its check for self-intersection tests: split "
                                "it into simpler polygons")]
    monkeypatch.setattr(checks, "MAX_POLYGON_PAIRS", pairs)
    assert _messages(path) == []


def test_an_fcl_term_of_many_points_is_trimmed_to_its_shape(tmp_path: Path) -> None:
    """A triangle whose flat ends carry 5,000 points each (the issue's 100,000 took 26 s)."""
    flat = 5_000
    left = " ".join(f"({k * 1e-5:.5f}, 0)" for k in range(flat))
    right = " ".join(f"({10 - (flat - 1 - k) * 1e-5:.5f}, 0)" for k in range(flat))
    text = (REPO / "tests/fixtures/interop/tipper.fcl").read_text().replace(
        "TERM good := (1, 0) (4, 1) (6, 1) (9, 0);", f"TERM good := {left} (5, 1) {right};")
    (tmp_path / "big.fcl").write_text(text)
    out = tmp_path / "big.yaml"
    assert main(["import", str(tmp_path / "big.fcl"), "-o", str(out)]) == 0
    assert "good: {shape: triangle, params: [0.04999, 5, 9.95001]}" in out.read_text()


def test_validate_parses_a_file_once_even_with_pyyaml_s_own_parser(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A file libyaml refuses is parsed again by PyYAML's parser (for its message), which
    once read it four times: twice to list includes and load, each a size check and a
    composition."""
    calls = {"parse": 0, "slow": 0}
    parse, compose = source.parse_yaml, source._CheckedLoader.get_single_node

    def counted_parse(text: str, file: str) -> source.Document:
        calls["parse"] += 1
        return parse(text, file)

    def counted_compose(loader: source._CheckedLoader) -> object:
        calls["slow"] += 1
        return compose(loader)

    monkeypatch.setattr(source, "parse_yaml", counted_parse)
    monkeypatch.setattr(source._CheckedLoader, "get_single_node", counted_compose)
    text = (REPO / "rulesets/examples/tipper.yaml").read_text()
    path = tmp_path / "long.yaml"
    path.write_text(text + "#\n" * 20_000 + "x: [\n")
    line = text.count("\n") + 20_002
    assert _messages(path) == [("E001", "invalid YAML: expected the node content, but found "
                                f"'<stream end>' (in a flow node that starts at line {line}, "
                                "column 1)")]
    assert calls == {"parse": 1, "slow": 1}


def test_the_slow_parser_still_refuses_oversized_documents(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The size check runs inside PyYAML's composition: too many nodes are refused (E005),
    at the node that passes the limit."""
    monkeypatch.setattr(source, "MAX_NODES", 50)
    path = tmp_path / "many.yaml"
    path.write_text("kind: world\nvalues: [" + ", ".join("1" for _ in range(100)) + "]\n"
                    "broken: [\n")
    found = validate(path)
    assert [(d.code, d.location.line) for d in found] == [("E005", 2)]
    assert found[0].message.startswith("the document has more than 50 nodes")
