"""Property-based tests: random valid rulesets, random damage to valid files, mirror symmetry.

Hypothesis generates rulesets as YAML text (random shapes, parameters, terms, operators,
defuzzifiers, policies and rules), byte-level mutations of the shipped and fixture files, and
rulesets symmetric under x -> -x.  The properties:

- the loader and validator accept a file or report our diagnostics, never another exception;
- an accepted ruleset infers without NaN unless its no-fire policy is a NaN default (with
  ``action: error``: a value or NoRuleFiredError); memberships lie in [0, height]; every
  Mamdani output (and a weighted average of constants) lies in its output universe; the
  single-sample path equals the batch path; no numpy warning escapes;
- a ruleset symmetric under x -> -x gives f(-x) = -f(x) within 1e-9 (centroids of symmetric
  sets come out ~1e-17 from 0, not 0).

Deterministic (``derandomize=True``, no example database) and modest in size: the file runs in
well under a minute.
"""

from __future__ import annotations

import contextlib
import math
import random
import shutil
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from fuzzyengine.config.validation import load, validate
from fuzzyengine.errors import ConfigError, Diagnostic, InputError, NoRuleFiredError
from fuzzyengine.expressions.expression import parse_expression
from fuzzyengine.fuzzy.norms import SNORMS, TNORMS
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.inference.evaluation import evaluate, infer_one, memberships

REPO = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.filterwarnings("error")


def fuzz(examples: int) -> Any:
    """Hypothesis settings for this file: deterministic, no database, ``examples`` cases."""
    return settings(max_examples=examples, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.function_scoped_fixture])


def write(folder: Path, data: dict[str, Any]) -> Path:
    path = folder / "fuzzed.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False, width=10_000), encoding="utf-8")
    return path


def ours(diagnostics: list[Diagnostic]) -> None:
    """Every diagnostic is one of ours: a known code family, a location, a message."""
    for d in diagnostics:
        assert isinstance(d, Diagnostic) and d.code[0] in "EW" and d.code[1:].isdigit(), d
        assert d.message and d.location.line >= 1 and d.location.column >= 1, d


# --- random valid rulesets ------------------------------------------------------------------

INPUT_SHAPES = ["triangle", "trapezoid", "left_shoulder", "right_shoulder", "gaussian", "bell",
                "sigmoid", "ramp", "rectangle"]
LINEAR_SHAPES = {"triangle", "trapezoid", "rectangle"}
GRID_METHODS = ["centroid", "centroid_midpoint", "bisector", "mean_of_maximum",
                "smallest_of_maximum", "largest_of_maximum"]
HEDGE_WORDS = ["very", "somewhat", "extremely", "not"]


def numbers(low: float, high: float) -> st.SearchStrategy[float]:
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


@st.composite
def terms_of(draw: st.DrawFn, low: float, high: float, shapes: list[str], count: int
             ) -> dict[str, dict[str, Any]]:
    """``count`` terms of the given shapes over (a bit beyond) [low, high]."""
    width = high - low
    point = numbers(low - width / 10, high + width / 10)
    result = {}
    for k in range(count):
        shape = draw(st.sampled_from(shapes))
        p: list[float]
        if shape in ("triangle", "trapezoid", "rectangle"):
            n = {"triangle": 3, "trapezoid": 4, "rectangle": 2}[shape]
            p = sorted(draw(st.lists(point, min_size=n, max_size=n)))
            shoulder = draw(st.sampled_from([None, "left", "right"])) if n == 4 else None
            if shoulder == "left":
                p[:2] = [-math.inf, -math.inf]
            elif shoulder == "right":
                p[2:] = [math.inf, math.inf]
        elif shape in ("left_shoulder", "right_shoulder", "ramp"):
            a, b = draw(point), draw(point)
            a, b = (a, b) if a != b else (a, a + width / 8)
            p = sorted([a, b]) if shape != "ramp" else [a, b]
        elif shape == "gaussian":
            p = [draw(point), draw(numbers(width / 50, width))]
        elif shape == "bell":
            p = [draw(point), draw(numbers(width / 50, width)) * draw(st.sampled_from([1, -1])),
                 draw(numbers(-4, 8))]
        else:  # sigmoid
            p = [draw(point), draw(numbers(-50 / width, 50 / width))]
        term: dict[str, Any] = {"shape": shape, "params": p}
        if draw(st.booleans()):
            term["height"] = draw(numbers(0.05, 1.0))
        result[f"t{k}"] = term
    return result


@st.composite
def universes(draw: st.DrawFn) -> tuple[float, float]:
    low = draw(numbers(-1000, 1000))
    return low, low + draw(numbers(1e-3, 1000))


@dataclass
class Spec:
    """A generated behaviour, and what the properties need to know about it."""

    data: dict[str, Any]
    kind: str
    universes: list[tuple[float, float]]
    outputs: list[tuple[str, float, float, str, float | None, bool]] = field(default_factory=list)
    """Per output: name, universe low, high, no-fire action, default value, bounded (the
    output must lie in its universe)."""


@st.composite
def outputs_of(draw: st.DrawFn, kind: str, index: int, operators: dict[str, Any]
               ) -> tuple[str, dict[str, Any], tuple[str, float, float, str, float | None, bool]]:
    low, high = draw(universes())
    name = f"y{index}"
    spec: dict[str, Any] = {"universe": [low, high]}
    bounded = True
    if kind == "takagi_sugeno":
        linear = draw(st.booleans())
        spec["terms"] = {f"s{k}": ({"shape": "linear", "coefficients": {"x0": draw(numbers(-5, 5))},
                                    "constant": draw(numbers(low, high))} if linear else
                                   {"shape": "constant", "params": [draw(numbers(low, high))]})
                         for k in range(draw(st.integers(1, 3)))}
        method = draw(st.sampled_from(["weighted_average", "weighted_sum"]))
        bounded = method == "weighted_average" and not linear
        spec["defuzzifier"] = {"method": method}
    elif draw(st.booleans()):  # per-rule output sets
        shape = draw(st.sampled_from(["triangle", "rectangle", "gaussian"]))
        spec["rule_sets"] = {"shape": shape, "half_width": (high - low) * draw(numbers(0.05, 0.5)),
                             "initial_centre": draw(numbers(low, high))}
        method = draw(st.sampled_from(["centroid", "weighted_average"]
                                      + (["centroid_exact"] if shape != "gaussian" else [])))
        spec["defuzzifier"] = {"method": method} | ({"points": 201} if method == "centroid" else {})
    else:
        shapes = draw(st.sampled_from([["triangle", "trapezoid", "rectangle"],
                                       ["triangle", "gaussian", "bell", "trapezoid"]]))
        spec["terms"] = draw(terms_of(low, high, shapes, draw(st.integers(1, 3))))
        methods = GRID_METHODS + (["centroid_exact"] if set(shapes) <= LINEAR_SHAPES else [])
        method = draw(st.sampled_from(methods))
        size = draw(st.integers(2, 300))
        spec["defuzzifier"] = {"method": method} | (
            {} if method == "centroid_exact" else {"resolution": size}
            if method == "centroid_midpoint" else {"points": size})
    default = draw(st.one_of(numbers(low, high), st.just(math.nan)))
    action = draw(st.sampled_from(["default", "default", "error"]))
    spec["no_rule_fired"] = {"action": action} | ({"value": default} if action == "default" else {})
    return name, spec, (name, low, high, action, default if action == "default" else None, bounded)


@st.composite
def premises(draw: st.DrawFn, inputs: dict[str, dict[str, Any]], depth: int = 0) -> str:
    choice = draw(st.integers(0, 3 if depth < 2 else 0))
    if choice == 0:
        name = draw(st.sampled_from(sorted(inputs)))
        hedges = draw(st.lists(st.sampled_from(HEDGE_WORDS), max_size=2))
        return " ".join([name, "is", *hedges, draw(st.sampled_from(sorted(inputs[name]["terms"])))])
    if choice == 1:
        return f"not ({draw(premises(inputs, depth + 1))})"
    parts = draw(st.lists(premises(inputs, depth + 1), min_size=2, max_size=3))
    return "(" + (" and " if choice == 2 else " or ").join(parts) + ")"


@st.composite
def consequents(draw: st.DrawFn, outputs: dict[str, dict[str, Any]]) -> str:
    chosen = draw(st.lists(st.sampled_from(sorted(outputs)), min_size=1, unique=True))
    parts = []
    for name in chosen:
        spec = outputs[name]
        if "rule_sets" in spec:
            low, high = spec["universe"]
            value = "?" if draw(st.booleans()) else repr(draw(numbers(low, high)))
        else:
            value = draw(st.sampled_from(sorted(spec["terms"])))
        parts.append(f"{name} is {value}")
    return ", ".join(parts)


@st.composite
def rulesets(draw: st.DrawFn) -> Spec:
    kind = draw(st.sampled_from(["mamdani"] * 4 + ["takagi_sugeno"]))
    inputs = {}
    for i in range(draw(st.integers(1, 3))):
        low, high = draw(universes())
        inputs[f"x{i}"] = {"universe": [low, high],
                           "terms": draw(terms_of(low, high, INPUT_SHAPES,
                                                  draw(st.integers(1, 4))))}
    operators = {"conjunction": draw(st.sampled_from(sorted(TNORMS))),
                 "disjunction": draw(st.sampled_from(sorted(SNORMS))),
                 "implication": draw(st.sampled_from(sorted(TNORMS))),
                 "aggregation": draw(st.sampled_from(sorted(SNORMS))),
                 "activation_threshold": draw(st.sampled_from([0.0, 0.0, 0.0, 0.1]))}
    made = [draw(outputs_of(kind, o, operators)) for o in range(draw(st.integers(1, 2)))]
    outputs = {name: spec for name, spec, _ in made}
    statements = []
    for _ in range(draw(st.integers(1, 5))):
        if draw(st.integers(0, 3)) == 0:
            axes = draw(st.lists(st.sampled_from(sorted(inputs)), min_size=1, unique=True))
            statements.append(f"grid {', '.join(axes)} then {draw(consequents(outputs))}")
        else:
            weight = draw(st.sampled_from(["", "", " with 0.5", " with 1"]))
            statements.append(f"if {draw(premises(inputs))} then {draw(consequents(outputs))}"
                              + weight)
    behaviour = {"kind": kind, "inputs": inputs, "outputs": outputs, "operators": operators,
                 "out_of_range": {"action": draw(st.sampled_from(["clamp", "error", "evaluate"]))},
                 "rules": "\n".join(statements)}
    data = {"kind": "ruleset", "name": "fuzzed", "behaviours": {"b": behaviour}}
    return Spec(data, kind, [tuple(v["universe"]) for v in inputs.values()],
                [summary for _, _, summary in made])


def _coverage_is_exact(behaviour: dict[str, Any]) -> bool:
    """Whether the semantic pass's "some rule can fire everywhere" is exact for this behaviour
    (fuzzyengine.semantics.partitions): min/max or product/probabilistic sum, no activation threshold,
    inputs inside their universes, and memberships whose zeros are exact (no curved tails that
    underflow to 0)."""
    ops = behaviour["operators"]
    curved = {t["shape"] for v in behaviour["inputs"].values() for t in v["terms"].values()} \
        & {"gaussian", "bell", "sigmoid"}
    return (ops["conjunction"] in ("min", "product") and ops["activation_threshold"] == 0
            and ops["disjunction"] in ("max", "probabilistic_sum") and not curved
            and behaviour["out_of_range"]["action"] != "evaluate")


def _inputs(rng: random.Random, spec: Spec, inside: bool) -> np.ndarray:
    rows = []
    for _ in range(6):
        row = []
        for low, high in spec.universes:
            width = high - low
            x = rng.uniform(low, high) if inside else rng.uniform(low - width, high + width)
            row.append(rng.choice([x, x, x, low, high]))
        rows.append(row)
    return np.array(rows)


@fuzz(200)
@given(rulesets(), st.integers(0, 2**32 - 1))
def test_random_rulesets_validate_and_infer_within_their_policies(tmp_path: Path, spec: Spec,
                                                                  seed: int) -> None:
    path = write(tmp_path, spec.data)
    diagnostics = validate(path)
    ours(diagnostics)
    codes = sorted({d.code for d in diagnostics if d.severity == "error"})
    event(f"refused ({', '.join(codes)})" if codes else "accepted")
    if codes:
        with pytest.raises(ConfigError):
            load(path)
        return
    tables = compile_ruleset(load(path)).behaviour()
    rng = random.Random(seed)
    x = _inputs(rng, spec, inside=tables.inputs.range_action == "error")
    m = memberships(tables, x)
    assert ((m >= 0) & (m <= 1)).all()
    for group in tables.inputs.groups:  # each base term at most its height
        assert (m[:, group.columns] <= group.heights).all(), group.shape
    try:
        outputs = evaluate(tables, x).outputs
    except NoRuleFiredError:
        assert any(action == "error" for _, _, _, action, _, _ in spec.outputs)
        assert not _coverage_is_exact(spec.data["behaviours"]["b"])  # validation said it fires
        event("NoRuleFiredError (declared)")
        return
    for o, (name, low, high, _, default, bounded) in enumerate(spec.outputs):
        column = outputs[:, o]
        if default is None or not math.isnan(default):
            assert not np.isnan(column).any(), name
        finite = column[~np.isnan(column)]
        if bounded:
            span = (high - low) * 1e-9
            assert ((finite >= low - span) & (finite <= high + span)).all(), (name, finite)
    for row, expected in zip(x, outputs, strict=True):
        np.testing.assert_allclose(infer_one(tables, row), expected, rtol=1e-9, atol=1e-9)


# --- random damage to valid files --------------------------------------------------------

SOURCES = [REPO / "rulesets" / "examples" / "tipper.yaml",
           REPO / "rulesets" / "navigator" / "avoidance.yaml",
           REPO / "rulesets" / "navigator" / "ruleset.yaml",
           *sorted((REPO / "tests" / "fixtures" / "valid").glob("*.yaml"))]
INTERESTING = [b":", b"[", b"]", b"{", b"}", b"-", b"&a ", b"*a", b"!!python/name:os.system ",
               b"\t", b"\x00", b"\xff", b"'", b'"', b"\n", b"  ", b"#", b" if ", b" then ",
               b" grid ", b"(", b"?", b"1e999", b".nan", b"-.inf", b"include: [../x.yaml]\n",
               b"<<: *a\n", b"%YAML 1.1\n", b"---\n", b"|", b">", b"not (" * 70]


@st.composite
def mutations(draw: st.DrawFn) -> tuple[Path, bytes]:
    source = draw(st.sampled_from(SOURCES))
    data = bytearray(source.read_bytes())
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["insert", "delete", "replace", "flip", "digit", "digit"]))
        piece = draw(st.one_of(st.sampled_from(INTERESTING), st.binary(min_size=1, max_size=8)))
        if action == "insert":
            data[at:at] = piece
        elif action == "delete":
            del data[at:at + draw(st.integers(1, 40))]
        elif action == "replace":
            data[at:at + len(piece)] = piece
        elif action == "digit":  # a number changed: damage the schema and semantic passes see
            digits = [k for k, byte in enumerate(data) if chr(byte).isdigit()]
            if digits:
                data[draw(st.sampled_from(digits))] = ord(draw(st.sampled_from("0123456789-.")))
        elif data:
            data[min(at, len(data) - 1)] ^= 1 << draw(st.integers(0, 7))
    return source, bytes(data)


@fuzz(120)
@given(mutations())
def test_damaged_files_give_our_diagnostics_never_another_exception(
        tmp_path: Path, mutation: tuple[Path, bytes]) -> None:
    source, data = mutation
    folder = tmp_path / "copy"
    shutil.copytree(source.parent, folder, dirs_exist_ok=True)
    damaged = folder / source.name
    damaged.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a declared no-fire warning may apply
        diagnostics = validate(damaged)
        ours(diagnostics)
        try:
            ruleset = load(damaged)
        except ConfigError as caught:
            ours(caught.diagnostics)
            assert any(d.severity == "error" for d in caught.diagnostics)
            event(f"refused ({min(d.code for d in caught.errors)[:3]}x)")
            return
        event("still valid")
        engine = compile_ruleset(ruleset)
        for tables in engine.tables.values():
            centre = tables.inputs.universes.mean(axis=1)
            with contextlib.suppress(InputError, NoRuleFiredError):  # declared policies
                infer_one(tables, centre)


# --- expressions: any token soup parses or is refused with our diagnostic ----------------------

TOKENS = st.sampled_from(["x", "y", "1", "2.5", "1e3", "+", "-", "*", "/", "^", "(", ")", "<",
                          "==", "and", "or", "not", "when", "else", "min(", "sum(", ",", "where",
                          "prev(", "pi", "inf", "@", "\n"])


@fuzz(200)
@given(st.lists(TOKENS, max_size=40), st.integers(0, 80))
def test_expression_text_parses_or_gives_located_diagnostics(tokens: list[str], repeat: int
                                                             ) -> None:
    text = " ".join(tokens) or "x"
    text = "(" * repeat + text + ")" * repeat if repeat % 3 == 0 else "-" * repeat + text
    try:
        parse_expression(text, vectors=["y"])
    except ConfigError as caught:
        ours(caught.diagnostics)
        assert {d.code for d in caught.diagnostics} <= {f"E48{k}" for k in range(8)}


# --- mirror symmetry --------------------------------------------------------------------------

MIRRORED = {"left_shoulder": "right_shoulder", "right_shoulder": "left_shoulder"}


def _mirror(term: dict[str, Any]) -> dict[str, Any]:
    """The term reflected by x -> -x: interval shapes reverse their negated breakpoints, the
    centred ones negate their centre (a sigmoid its slope too)."""
    shape, p = term["shape"], term["params"]
    if shape in ("gaussian", "bell"):
        params = [-p[0], *p[1:]]
    elif shape in ("sigmoid", "ramp"):
        params = [-p[0], -p[1]]
    else:
        params = [-v for v in reversed(p)]
    return {**term, "shape": MIRRORED.get(shape, shape), "params": params}


@st.composite
def symmetric_variable(draw: st.DrawFn, shapes: list[str], prefix: str
                       ) -> tuple[float, dict[str, Any], dict[str, str]]:
    """A universe [-a, a], terms in mirrored pairs plus a centre term, and the mirror map."""
    a = draw(numbers(0.5, 50))
    half = draw(terms_of(0.0, a, shapes, draw(st.integers(1, 3))))
    terms, mirror = {}, {}
    for name, term in half.items():
        terms[f"{prefix}p{name}"], terms[f"{prefix}n{name}"] = term, _mirror(term)
        mirror[f"{prefix}p{name}"] = f"{prefix}n{name}"
        mirror[f"{prefix}n{name}"] = f"{prefix}p{name}"
    width = draw(numbers(a / 10, a))
    centres = {"triangle": [-width, 0.0, width], "gaussian": [0.0, width],
               "rectangle": [-width, width], "trapezoid": [-width, -width / 2, width / 2, width]}
    shape = draw(st.sampled_from([s for s in shapes if s in centres]))
    centre = {"shape": shape, "params": centres[shape]}
    terms[f"{prefix}z"], mirror[f"{prefix}z"] = centre, f"{prefix}z"
    return a, terms, mirror


@st.composite
def symmetric_rulesets(draw: st.DrawFn) -> tuple[dict[str, Any], list[float]]:
    inputs, mirrors, bounds = {}, {}, []
    for i in range(draw(st.integers(1, 2))):
        a, terms, mirror = draw(symmetric_variable(INPUT_SHAPES, "t"))
        inputs[f"x{i}"] = {"universe": [-a, a], "terms": terms}
        mirrors[f"x{i}"], bounds = mirror, [*bounds, a]
    piecewise = draw(st.booleans())
    b, out_terms, out_mirror = draw(symmetric_variable(
        sorted(LINEAR_SHAPES) if piecewise else ["triangle", "gaussian", "trapezoid"], "s"))
    methods = ["centroid"] + (["centroid_exact"] if piecewise else [])
    method = draw(st.sampled_from(methods))
    output = {"universe": [-b, b], "terms": out_terms,
              "defuzzifier": {"method": method} | ({"points": draw(st.integers(11, 301))}
                                                   if method == "centroid" else {}),
              "no_rule_fired": {"action": "default", "value": 0.0}}
    rules: dict[str, str] = {}  # premise -> consequent: a premise is given one, or two rules
    for _ in range(draw(st.integers(1, 4))):  # would contradict each other
        atoms = {name: draw(st.sampled_from(sorted(v["terms"])))
                 for name, v in inputs.items() if draw(st.booleans())} or \
            {"x0": draw(st.sampled_from(sorted(inputs["x0"]["terms"])))}
        hedge = draw(st.sampled_from(["", "very ", "somewhat ", "not "]))
        then = draw(st.sampled_from(sorted(out_terms)))
        mirrored = {name: mirrors[name][t] for name, t in atoms.items()}
        if mirrored == atoms:
            then = "sz"  # a premise that is its own mirror must give a symmetric set
        texts = [" and ".join(f"{n} is {hedge}{t}" for n, t in premise.items())
                 for premise in (atoms, mirrored)]
        if texts[0] not in rules and texts[1] not in rules:
            rules[texts[0]], rules[texts[1]] = then, out_mirror[then]
    conjunction = draw(st.sampled_from(["min", "product"]))
    operators = {"conjunction": conjunction, "disjunction": "max",
                 "implication": draw(st.sampled_from(["min", "product"])),
                 "aggregation": draw(st.sampled_from(["max", "unbounded_sum"]))}
    behaviour = {"inputs": inputs, "outputs": {"y": output}, "operators": operators,
                 "rules": "\n".join(f"if {p} then y is {t}" for p, t in rules.items())}
    return {"kind": "ruleset", "name": "mirror", "behaviours": {"b": behaviour}}, bounds


@fuzz(100)
@given(symmetric_rulesets(), st.lists(st.floats(-1, 1), min_size=4, max_size=4))
def test_rulesets_symmetric_under_reflection_give_odd_outputs(
        tmp_path: Path, generated: tuple[dict[str, Any], list[float]],
        fractions: list[float]) -> None:
    data, bounds = generated
    path = write(tmp_path, data)
    diagnostics = validate(path)
    ours(diagnostics)
    errors = [d for d in diagnostics if d.severity == "error"]
    # only a set the universe or the grid cannot see (the generator reaches past universes)
    assert {d.code for d in errors} <= {"E303", "E311"}, errors
    event("refused (a set it cannot see)" if errors else "accepted")
    if errors:
        return
    tables = compile_ruleset(load(path)).behaviour()
    x = np.array([[f * a for a in bounds] for f in (*fractions, 0.0, 1.0)])
    outputs = evaluate(tables, np.concatenate([x, -x])).outputs[:, 0]
    right, left = outputs[:len(x)], outputs[len(x):]
    np.testing.assert_allclose(left, -right, rtol=0, atol=1e-9)
    assert abs(infer_one(tables, np.zeros(len(bounds)))[0]) < 1e-9
