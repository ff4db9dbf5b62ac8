"""validate()/load(): golden diagnostics for broken configs, clean valid ones, the semantic pass.

Each ``tests/fixtures/invalid/NAME.yaml`` has ``NAME.expected``: exactly what ``validate``
renders for it (paths relative to the repository).  After a deliberate change, regenerate with
``FUZZYENGINE_UPDATE_SNAPSHOTS=1 pytest tests/test_validate.py`` and review every changed
snapshot by eye before committing it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from fuzzyengine.config.kinds import KINDS, SECTIONS, resolve
from fuzzyengine.config.source import parse_yaml
from fuzzyengine.config.validation import load, load_with_diagnostics, validate
from fuzzyengine.errors import ConfigError, Diagnostic, Location
from fuzzyengine.model.build import build_ruleset
from fuzzyengine.model.declarations import Term, Variable
from fuzzyengine.semantics.checks import check_ruleset
from fuzzyengine.semantics.partitions import Partition, support_and_core

REPO = Path(__file__).resolve().parent.parent
FIXTURES = REPO / "tests" / "fixtures"
INVALID = sorted((FIXTURES / "invalid").glob("*.yaml"))
VALID = sorted((FIXTURES / "valid").glob("*.yaml"))
TIPPER = REPO / "rulesets" / "examples" / "tipper.yaml"


def rendered(diagnostics: list[Diagnostic]) -> str:
    return "\n".join(d.render() for d in diagnostics).replace(f"{REPO}{os.sep}", "") + "\n"


@pytest.mark.parametrize("fixture", INVALID, ids=lambda p: p.stem)
def test_broken_config_renders_its_golden_diagnostics(fixture: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    text = rendered(validate(fixture.relative_to(REPO)))
    snapshot = fixture.with_suffix(".expected")
    if os.environ.get("FUZZYENGINE_UPDATE_SNAPSHOTS") == "1":
        snapshot.write_text(text, encoding="utf-8")
    assert snapshot.is_file(), "no snapshot: run with FUZZYENGINE_UPDATE_SNAPSHOTS=1, review it"
    assert text.strip(), "a broken fixture must produce a diagnostic"
    assert text == snapshot.read_text(encoding="utf-8")


def test_every_snapshot_belongs_to_a_fixture_and_there_are_enough() -> None:
    snapshots = {p.stem for p in (FIXTURES / "invalid").glob("*.expected")}
    assert snapshots == {p.stem for p in INVALID}
    assert len(INVALID) >= 30


@pytest.mark.parametrize("fixture", VALID, ids=lambda p: p.stem)
def test_valid_config_has_no_diagnostics(fixture: Path) -> None:
    assert validate(fixture) == []


def test_a_folder_of_valid_configs_and_the_example_are_clean() -> None:
    assert validate(FIXTURES / "valid") == []
    assert validate(TIPPER) == []


def test_every_schema_problem_is_reported_in_one_round() -> None:
    diagnostics = validate(FIXTURES / "invalid" / "multi_error.yaml")
    assert len(diagnostics) == 14
    assert {d.code for d in diagnostics} == {"E010", "E011", "E012"}
    assert all(d.context is not None for d in diagnostics)  # each shows its line with a caret


def test_load_gives_the_model_and_raises_every_error_at_once() -> None:
    ruleset = load(FIXTURES / "valid" / "tipper_covered.yaml")
    assert ruleset.name == "tipper-covered" and len(ruleset.behaviours[0].rules) == 4
    with pytest.raises(ConfigError) as caught:
        load(FIXTURES / "invalid" / "names_unknown_variables.yaml")
    assert [d.code for d in caught.value.errors] == ["E201"] * 4
    with pytest.raises(ConfigError) as caught:
        load(FIXTURES / "invalid" / "yaml_python_tag.yaml")
    context = caught.value.diagnostics[0].context
    assert context == 'name: !!python/object/apply:os.system ["echo pwned"]'


def test_load_with_diagnostics_returns_the_warnings() -> None:
    assert load_with_diagnostics(TIPPER)[1] == []
    gaps = FIXTURES / "invalid" / "semantic_coverage_gap.yaml"
    ruleset, diagnostics = load_with_diagnostics(gaps)
    assert ruleset.name == "gaps"
    assert [(d.code, d.severity) for d in diagnostics] == [("W304", "warning")] * 2
    assert diagnostics[0].context == "      d1:"


def test_load_refuses_a_document_of_another_kind() -> None:
    world = REPO / "worlds" / "local_minimum.yaml"
    with pytest.raises(ConfigError) as caught:
        load(world)
    line = next(i for i, text in enumerate(world.read_text(encoding="utf-8").splitlines(), 1)
                if text.startswith("kind:"))
    assert caught.value.diagnostics[0].render().splitlines()[0] == (
        f"{world}:{line}:7: error[E012]: 'kind' must be one of 'ruleset'; found 'world'")


def test_every_kind_and_section_in_the_table_resolves_and_has_its_schema() -> None:
    schemas = {p.name.removesuffix(".schema.json") for p in (REPO / "schemas").glob("*.json")}
    for name, kind in KINDS.items():
        assert kind.schema in schemas, name
        assert callable(resolve(kind.check)), name
        assert kind.plant is None or callable(resolve(kind.plant)), name
    # A section's schema is named after one of its entries ("controllers" holds "controller"s).
    section_schemas = {"learning": "learning", "training": "training",
                       "controllers": "controller", "selector": "selector"}
    assert set(section_schemas) == set(SECTIONS)
    for section, check in SECTIONS.items():
        assert section_schemas[section] in schemas and callable(resolve(check)), section
    # Every schema is a document kind's or a ruleset section's, so none is left unchecked.
    assert schemas == set(KINDS) | set(section_schemas.values())


def test_a_kinds_own_checks_run_only_after_a_clean_schema_pass(tmp_path: Path) -> None:
    # The start inside the trap's wall is a world check (E6xx); a goal whose tolerance is a
    # string is a schema error.  Alone, each is found; together, only the schema error is.
    text = (REPO / "worlds" / "local_minimum.yaml").read_text(encoding="utf-8")
    inside = text.replace("S: {x: 1.5, y: 5.0", "S: {x: 6.2, y: 5.0")
    untyped = text.replace("tolerance: 0.2", "tolerance: wide")
    both = inside.replace("tolerance: 0.2", "tolerance: wide")
    codes = {}
    for name, variant in {"inside": inside, "untyped": untyped, "both": both}.items():
        path = REPO / "worlds" / f".test-{name}.yaml"  # beside the robot file it includes
        try:
            path.write_text(variant, encoding="utf-8")
            codes[name] = {d.code for d in validate(path) if d.severity == "error"}
        finally:
            path.unlink()
    assert codes["inside"] and all(code.startswith("E6") for code in codes["inside"])
    assert codes["untyped"] and all(code.startswith("E01") for code in codes["untyped"])
    assert codes["both"] == codes["untyped"]


MISSPELT_KIND = """
import json, sys
from pathlib import Path
if sys.argv[1] == "after-imports":
    import fuzzyengine.cli, fuzzyengine.world, fuzzyengine.plants.cartpole
    import fuzzyengine.reproduction, fuzzyengine.training.train, fuzzyengine.runs.episodes
from fuzzyengine import validate
print(json.dumps([d.render() for d in validate(sys.argv[2])]))
"""


@pytest.mark.parametrize("order", ["fresh", "after-imports"])
def test_a_misspelt_kind_lists_every_kind_the_same_way_through_the_api_and_the_cli(
        order: str, tmp_path: Path) -> None:
    config = tmp_path / "w.yaml"
    config.write_text("kind: wrld\n", encoding="utf-8")
    api = subprocess.run([sys.executable, "-c", MISSPELT_KIND, order, str(config)], cwd=REPO,
                         capture_output=True, text=True, timeout=120, check=True)
    [rendered_api] = json.loads(api.stdout)
    cli = subprocess.run([sys.executable, "-m", "fuzzyengine.cli", "validate", str(config)],
                         cwd=REPO, capture_output=True, text=True, timeout=120, check=False)
    assert cli.returncode == 1
    expected = (f"{config}:1:7: error[E012]: 'kind' must be one of 'cartpole', 'reproduction', "
                "'ruleset', 'sweep', 'world', 'world_family'; found 'wrld'; did you mean 'world'?")
    assert rendered_api.splitlines()[0] == expected
    assert cli.stdout.splitlines()[0] == expected


def test_folders_are_walked_and_included_fragments_are_checked_with_their_includer(
        tmp_path: Path) -> None:
    base = (FIXTURES / "valid" / "parts" / "base.yaml").read_text(encoding="utf-8")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "top.yaml").write_text("include: [fragment.yaml]\n" + base,
                                               encoding="utf-8")
    (tmp_path / "sub" / "fragment.yaml").write_text("description: no kind, but included\n",
                                                    encoding="utf-8")
    (tmp_path / "sub" / "keep.rules").write_text("if x is any then y is mid\n", encoding="utf-8")
    (tmp_path / "notes.yml").write_text("title: not a config\n", encoding="utf-8")
    (tmp_path / "notes.txt").write_text("kind: nothing\n", encoding="utf-8")
    diagnostics = validate(tmp_path)
    assert [(Path(d.location.file).name, d.code) for d in diagnostics] == [("notes.yml", "E010")]


def test_a_file_named_or_reached_only_by_a_cycle_is_checked(tmp_path: Path) -> None:
    """A fragment named on the command line is checked itself, though its includer is checked
    too; two files that include each other (and nothing else includes) were both dropped as
    included, and the folder passed as valid."""
    base = (FIXTURES / "valid" / "parts" / "base.yaml").read_text(encoding="utf-8")
    top = tmp_path / "top.yaml"
    top.write_text("include: [fragment.yaml]\n" + base, encoding="utf-8")
    fragment = tmp_path / "fragment.yaml"
    fragment.write_text("description: no kind, but included\n", encoding="utf-8")
    (tmp_path / "keep.rules").write_text("if x is any then y is mid\n", encoding="utf-8")
    assert validate(tmp_path) == []                    # the fragment is checked with top.yaml
    assert [(Path(d.location.file).name, d.code) for d in validate(top, fragment)] == [
        ("fragment.yaml", "E010")]                     # named: checked as a document itself
    cycle = tmp_path / "cycle"
    cycle.mkdir()
    (cycle / "a.yaml").write_text("kind: ruleset\nname: a\ninclude: [b.yaml]\n")
    (cycle / "b.yaml").write_text("kind: ruleset\nname: b\ninclude: [a.yaml]\n")
    assert {(Path(d.location.file).name, d.code) for d in validate(cycle)} == {
        ("a.yaml", "E103"), ("b.yaml", "E103")}


def test_unreadable_files_are_diagnostics_not_exceptions(tmp_path: Path) -> None:
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"kind: \xff\n")
    problems = validate(tmp_path / "missing.yaml", binary)
    assert [(d.code, d.message) for d in problems] == [
        ("E001", "cannot read file: No such file or directory"),
        ("E001", "file is not UTF-8 text (byte 6)")]


def test_an_included_files_problems_name_it_as_the_include_does(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Relative, as written: a fragment's problem named it by its absolute path."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cfg" / "parts").mkdir(parents=True)
    (tmp_path / "cfg" / "main.yaml").write_text("kind: ruleset\nname: m\n"
                                                "include: [parts/../parts/bad.yaml]\n")
    (tmp_path / "cfg" / "parts" / "bad.yaml").write_text("name: [\n")
    [problem] = validate("cfg/main.yaml")
    assert problem.location.file == "cfg/parts/bad.yaml" and problem.code == "E001"


def test_a_long_found_value_is_quoted_cut_to_a_line(tmp_path: Path) -> None:
    """A wrong file read as YAML is one long plain string (/etc/passwd came back whole as the
    "found string" of E012); the message quotes its first 57 characters and '...'."""
    words = " ".join(f"user{i}:x:{i}:{i}::/home/user{i}:/bin/sh" for i in range(200))
    config = tmp_path / "long.yaml"
    config.write_text(f"kind: ruleset\nname: n\nbehaviours: {words}\n", encoding="utf-8")
    [problem] = [d for d in validate(config) if "behaviours" in d.message]
    assert problem.code == "E012" and problem.message.endswith(
        f"found string {repr(words)[:57]}...") and "user3:" not in problem.message


# --- the semantic pass, on hand-computed cases ---------------------------------------------

@pytest.mark.parametrize(("shape", "params", "support", "core"), [
    ("triangle", (0, 1, 2), (0, 2, False, False), (1, 1, True, True)),
    ("triangle", (0, 0, 2), (0, 2, True, False), (0, 0, True, True)),  # vertical left side
    ("trapezoid", (0, 1, 2, 2), (0, 2, False, True), (1, 2, True, True)),
    ("left_shoulder", (1, 2), (-float("inf"), 2, True, False), (-float("inf"), 1, True, True)),
    ("right_shoulder", (1, 2), (1, float("inf"), False, True), (2, float("inf"), True, True)),
    ("ramp", (3, 1), (-float("inf"), 3, True, False), (-float("inf"), 1, True, True)),
    ("rectangle", (1, 2), (1, 2, True, True), (1, 2, True, True)),
    ("gaussian", (5, 1), (-float("inf"), float("inf"), True, True), (5, 5, True, True)),
    ("sigmoid", (5, 1), (-float("inf"), float("inf"), True, True), None),
])
def test_supports_and_cores_are_exact(shape: str, params: tuple[float, ...],
                                      support: tuple[float, ...], core: object) -> None:
    assert support_and_core(Term("t", shape, tuple(map(float, params)))) == (support, core)
    assert support_and_core(Term("t", shape, tuple(map(float, params)), height=0.5))[1] is None


def test_pieces_are_cut_at_every_support_and_core_end() -> None:
    variable = Variable("d", (0.0, 1.0), (Term("a", "triangle", (0.0, 0.0, 0.4)),
                                          Term("b", "trapezoid", (0.6, 0.8, 1.0, 1.0))))
    partition = Partition.of(variable)
    assert partition.points == (0.0, 0.4, 0.6, 0.8, 1.0)
    uncovered = partition.full & ~(partition.mask(support_and_core(variable.terms[0])[0])
                                   | partition.mask(support_and_core(variable.terms[1])[0]))
    assert [partition.describe(*run) for run in partition.runs(uncovered)] == ["[0.4, 0.6]"]


def semantic(text: str) -> list[str]:
    ruleset, problems = build_ruleset(parse_yaml(text, "s.yaml"))
    assert problems == []
    return [d.message for d in check_ruleset(ruleset)]


TWO_INPUTS = """\
kind: ruleset
name: s
behaviours:
  b:
    inputs:
      x:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.2, 0.6]}
          hi: {shape: right_shoulder, params: [0.4, 0.8]}
      z:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.2, 0.6]}
          hi: {shape: right_shoulder, params: [0.4, 0.8]}
    outputs:
      y:
        universe: [0, 1]
        terms: {s: {shape: triangle, params: [0, 0, 1]}}
        no_rule_fired: {action: error}
    rules: |
"""


def test_no_fire_regions_are_exact_and_minimal() -> None:
    # lo > 0 on [0, 0.6), hi > 0 on (0.4, 1]; 'not lo' > 0 where lo < 1: (0.2, 1].
    assert semantic(TWO_INPUTS + "      if x is lo and z is lo then y is s\n"
                                 "      if x is hi then y is s\n") == [
        "no rule of behaviour 'b' can fire when x in [0, 0.4] and z in [0.6, 1]"]
    assert semantic(TWO_INPUTS + "      if x is not lo or z is hi then y is s\n") == [
        "no rule of behaviour 'b' can fire when x in [0, 0.2] and z in [0, 0.4]"]
    assert semantic(TWO_INPUTS + "      if not (x is lo or z is lo) then y is s\n"
                                 "      if x is lo then y is s\n") == [
        "no rule of behaviour 'b' can fire when x in [0.6, 1] and z in [0, 0.2]"]


def test_contradictions_duplicates_and_dead_rules() -> None:
    messages = semantic(TWO_INPUTS + "      if x is lo then y is s\n"
                                     "      if x is lo then y is very s\n"
                                     "      if x is hi then y is s with 0.5\n"
                                     "      if x is hi then y is s\n"
                                     "      if z is lo and z is hi and x is lo then y is s\n")
    assert messages == [
        "this rule contradicts the rule at line 22: same premise, but 'y' is 's' there and "
        "'very s' here",
        "this rule repeats the rule at line 24"]


def test_a_rule_over_fewer_inputs_covers_every_combination_it_agrees_with() -> None:
    partial = ("      if x is lo then y is s\n"
               "      if x is hi and z is lo then y is s\n")
    assert semantic(TWO_INPUTS + partial + "      if x is hi and z is hi then y is s\n") == []
    assert semantic(TWO_INPUTS + partial + "      if x is lo and z is hi then y is s\n") == [
        "the rules over x, z cover 3 of their 4 term combinations; missing: x is hi and z is hi",
        "no rule of behaviour 'b' can fire when x in [0.6, 1] and z in [0.6, 1]"]


def test_a_rule_base_that_never_fires_says_so_once() -> None:
    disjoint = TWO_INPUTS.replace("params: [0.2, 0.6]", "params: [0.1, 0.3]")
    assert semantic(disjoint + "      if x is lo and x is hi and z is lo then y is s\n")[-2:] == [
        "this rule can never fire: no input values make its premise greater than 0",
        "no rule of behaviour 'b' can fire for any input"]


def _grid(terms: int, inputs: int, axes: str) -> str:
    variables = "".join(
        f"      d{i}:\n        universe: [0, {terms - 1}]\n        terms:\n" + "".join(
            f"          t{k}: {{shape: triangle, params: [{k - 1}, {k}, {k + 1}]}}\n"
            for k in range(terms)) for i in range(1, inputs + 1))
    return (f"kind: ruleset\nname: g\nbehaviours:\n  b:\n    inputs:\n{variables}"
            "    outputs:\n      v:\n        universe: [0, 1]\n"
            "        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}\n"
            f"        no_rule_fired: {{action: error}}\n    rules: \"grid {axes} then v is ?\"\n")


def test_a_6_input_5_term_grid_is_checked_in_work_linear_in_its_conditions(
        count_calls: Callable[..., Any]) -> None:
    """Counted, not timed (a time depends on the machine and its load): the checks' calls grow
    with the rules' conditions, 3,125 x 5 for five inputs and 15,625 x 6 for six, so at most
    6 times (measured: 5.59), where comparing rules pairwise or searching the inputs'
    pieces without pruning would cost 25 times or more."""
    ruleset, problems = build_ruleset(parse_yaml(_grid(5, 6, "d1, d2, d3, d4, d5, d6"), "g"))
    assert problems == [] and len(ruleset.behaviours[0].rules) == 15_625
    smaller, problems = build_ruleset(parse_yaml(_grid(5, 5, "d1, d2, d3, d4, d5"), "g"))
    assert problems == [] and len(smaller.behaviours[0].rules) == 3_125
    found, six = count_calls(lambda: check_ruleset(ruleset))
    assert found == []
    found, five = count_calls(lambda: check_ruleset(smaller))
    assert found == []
    assert six.calls <= (15_625 * 6) / (3_125 * 5) * five.calls


def test_a_missing_term_is_one_region_not_thousands() -> None:
    # t2 = (1, 3) is the only term > 0 at d6 = 2, and no rule uses it there.
    text = _grid(5, 6, "d1, d2, d3, d4, d5, d6 in [t0, t1, t3, t4]")
    assert semantic(text) == ["no rule of behaviour 'b' can fire when d6 = 2"]


def test_long_lists_are_cut_with_a_count_of_the_rest() -> None:
    lines = "".join(f"      if x is {a} and z is {b} then y is s\n"
                    for a in ("lo", "hi") for b in ("lo", "hi"))
    duplicated = semantic(TWO_INPUTS + lines * 4)
    assert len(duplicated) == 11
    assert duplicated[-1] == "... and 2 more repeated rules in behaviour 'b'"


def test_locations_of_semantic_problems_point_at_their_node() -> None:
    ruleset, _ = build_ruleset(parse_yaml(TWO_INPUTS + "      if x is lo then y is s\n", "s.yaml"))
    (unused, gap) = check_ruleset(ruleset)
    assert (unused.code, unused.location) == ("W201", Location("s.yaml", 11, 7))
    assert gap.code == "E420" and gap.location == Location("s.yaml", 4, 3)
