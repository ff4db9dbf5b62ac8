"""Differential test: random Mamdani and Takagi-Sugeno systems, built in fuzzyengine and in
pyfuzzylite 8.0.6 (from FuzzyLite Language text), agree within 1e-6.

Conventions matched (see fuzzylite's sources): centroid_midpoint at fuzzylite's resolution;
pyfuzzylite fires every rule (threshold 0); rule weights multiply the degree; hedges apply
right to left; Takagi-Sugeno firings of the same term merge by the aggregation S-norm;
inputs are not clamped (out_of_range: evaluate), and a linear term reads the raw inputs.
One deliberate difference: the Hamacher sum, rearranged near 1 where pyfuzzylite's formula
cancels (:func:`_rearranged_hamacher_sums`).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.dsl.statements import And, Atom, Consequent, Or, Rule
from fuzzyengine.inference.evaluation import evaluate
from fuzzyengine.inference.firing import firing
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RangePolicy,
    Term,
    Variable,
)

try:
    import fuzzylite as fl
except ModuleNotFoundError:  # the tests here are skipped then (conftest.py)
    fl = None

pytestmark = pytest.mark.conformance

T_NAMES = {"min": "Minimum", "product": "AlgebraicProduct", "bounded_difference": "BoundedDifference",
           "drastic_product": "DrasticProduct", "einstein_product": "EinsteinProduct",
           "hamacher_product": "HamacherProduct", "nilpotent_minimum": "NilpotentMinimum"}
S_NAMES = {"max": "Maximum", "probabilistic_sum": "AlgebraicSum", "bounded_sum": "BoundedSum",
           "drastic_sum": "DrasticSum", "einstein_sum": "EinsteinSum", "hamacher_sum": "HamacherSum",
           "nilpotent_maximum": "NilpotentMaximum", "normalized_sum": "NormalizedSum",
           "unbounded_sum": "UnboundedSum"}
FL_SHAPES = {"triangle": "Triangle", "trapezoid": "Trapezoid", "gaussian": "Gaussian", "bell": "Bell",
             "sigmoid": "Sigmoid", "ramp": "Ramp", "rectangle": "Rectangle"}
FL_DEFUZZIFIERS = {"centroid_midpoint": "Centroid", "bisector": "Bisector",
                   "mean_of_maximum": "MeanOfMaximum", "weighted_average": "WeightedAverage",
                   "weighted_sum": "WeightedSum"}


def _random_term(rng: np.random.Generator, name: str, low: float, high: float, shapes: list[str]) -> Term:
    span = high - low
    shape = str(rng.choice(shapes))
    points = np.sort(rng.uniform(low - 0.1 * span, high + 0.1 * span, 4))
    centre, width = float(rng.uniform(low, high)), float(rng.uniform(0.05, 0.4) * span)
    params = {"triangle": points[:3], "trapezoid": points, "left_shoulder": points[:2],
              "right_shoulder": points[2:], "ramp": points[:2] if rng.random() < 0.5 else points[1::-1],
              "rectangle": points[1:3], "gaussian": (centre, width),
              "bell": (centre, width, rng.uniform(1, 3)),
              "sigmoid": (centre, rng.choice([-1, 1]) * rng.uniform(2, 10) / span)}[shape]
    height = 1.0 if rng.random() < 0.6 else float(rng.uniform(0.5, 1.0))
    return Term(name, shape, tuple(float(p) for p in params), height)


def _fl_term(term: Term) -> str:
    p = list(term.params)
    shape = FL_SHAPES.get(term.shape, "Ramp")
    if term.shape == "left_shoulder":
        p = p[::-1]  # Ramp(d, c) falls from 1 at c to 0 at d
    tail = "" if term.height == 1.0 else f" {term.height!r}"
    return f"term: {term.name} {shape} {' '.join(repr(v) for v in p)}{tail}"


def _premise(rng: np.random.Generator, inputs: tuple[Variable, ...], depth: int = 0):
    if depth == 2 or rng.random() < 0.35:
        variable = inputs[int(rng.integers(len(inputs)))]
        hedges = tuple(str(h) for h in rng.choice(["very", "somewhat", "not", "extremely"],
                                                  size=int(rng.choice([0, 0, 0, 1, 2]))))
        return Atom(variable.name, variable.terms[int(rng.integers(len(variable.terms)))].name, hedges)
    node = And if rng.random() < 0.6 else Or
    return node(tuple(_premise(rng, inputs, depth + 1) for _ in range(int(rng.integers(2, 4)))))


def _fl_premise(p) -> str:
    if isinstance(p, Atom):
        return " ".join((p.variable, "is", *p.hedges, p.term))
    word = " and " if isinstance(p, And) else " or "
    return "(" + word.join(_fl_premise(q) for q in p.operands) + ")"


def random_system(seed: int, kind: str, grid: bool = False) -> Behaviour:
    """A random system; ``grid``: a full grid of conjunctive rules (the cell-table path)."""
    rng = np.random.default_rng(seed)
    inputs = []
    for i in range(int(rng.integers(1, 4))):
        low = float(rng.uniform(-5, 5))
        high = low + float(rng.uniform(1, 10))
        shapes = ["triangle", "trapezoid", "gaussian", "bell", "sigmoid", "ramp", "rectangle",
                  "left_shoulder", "right_shoulder"]
        terms = tuple(_random_term(rng, f"t{k}", low, high, shapes) for k in range(int(rng.integers(2, 5))))
        inputs.append(Variable(f"x{i}", (low, high), terms))
    outputs = []
    for o in range(int(rng.integers(1, 3))):
        low = float(rng.uniform(-5, 5))
        high = low + float(rng.uniform(1, 10))
        if kind == "mamdani":
            shapes = ["triangle", "trapezoid", "gaussian", "bell", "rectangle"]
            terms = tuple(_random_term(rng, f"s{k}", low, high, shapes)
                          for k in range(int(rng.integers(2, 5))))
            method = str(rng.choice(["centroid_midpoint"] * 4 + ["bisector", "mean_of_maximum"]))
            defuzzifier = Defuzzifier(method, resolution=int(rng.integers(50, 400)))
        else:
            terms = tuple(Term(f"s{k}", "constant", (float(rng.uniform(low, high)),)) if rng.random() < 0.5
                          else Term(f"s{k}", "linear", (float(rng.normal()),),
                                    coefficients=tuple((v.name, float(rng.normal())) for v in inputs))
                          for k in range(int(rng.integers(2, 5))))
            defuzzifier = Defuzzifier(str(rng.choice(["weighted_average", "weighted_sum"])))
        outputs.append(OutputVariable(f"y{o}", (low, high), terms, defuzzifier=defuzzifier,
                                      no_rule_fired=NoFirePolicy("default", float("nan"))))
    cells = itertools.product(*(v.terms for v in inputs))
    premises = [And(tuple(Atom(v.name, t.name) for v, t in zip(inputs, cell, strict=True)))
                for cell in cells] if grid \
        else [_premise(rng, tuple(inputs)) for _ in range(int(rng.integers(2, 9)))]
    rules = []
    for premise in premises:
        chosen = [v for v in outputs if rng.random() < 0.7] or outputs[:1]
        then = tuple(Consequent(v.name, v.terms[int(rng.integers(len(v.terms)))].name) for v in chosen)
        weight = 1.0 if rng.random() < 0.7 else float(rng.uniform(0.2, 1.0))
        rules.append(Rule(premise, then, weight))
    ops = Operators(str(rng.choice(list(T_NAMES))), str(rng.choice(list(S_NAMES))),
                    str(rng.choice(list(T_NAMES))), str(rng.choice(list(S_NAMES))))
    return Behaviour(f"s{seed}", tuple(inputs), tuple(outputs), tuple(rules), ops,
                     RangePolicy("evaluate"), kind)


def fll(b: Behaviour) -> str:
    """The behaviour in the FuzzyLite Language."""
    ops = b.operators
    lines = [f"Engine: {b.name}"]
    for v in b.inputs:
        lines += [f"InputVariable: {v.name}", "  enabled: true",
                  f"  range: {v.universe[0]!r} {v.universe[1]!r}", "  lock-range: false"]
        lines += [f"  {_fl_term(t)}" for t in v.terms]
    for v in b.outputs:
        method = FL_DEFUZZIFIERS[v.defuzzifier.method]
        argument = v.defuzzifier.resolution if b.kind == "mamdani" else "TakagiSugeno"
        lines += [f"OutputVariable: {v.name}", "  enabled: true",
                  f"  range: {v.universe[0]!r} {v.universe[1]!r}", "  lock-range: false",
                  f"  aggregation: {S_NAMES[ops.aggregation]}", f"  defuzzifier: {method} {argument}",
                  "  default: nan", "  lock-previous: false"]
        for t in v.terms:
            if t.shape == "constant":
                lines.append(f"  term: {t.name} Constant {t.params[0]!r}")
            elif t.shape != "linear":
                lines.append(f"  {_fl_term(t)}")
            else:
                coefficients = dict(t.coefficients)
                values = [coefficients[i.name] for i in b.inputs] + [t.params[0]]
                lines.append(f"  term: {t.name} Linear {' '.join(repr(c) for c in values)}")
    lines += ["RuleBlock: rules", "  enabled: true", f"  conjunction: {T_NAMES[ops.conjunction]}",
              f"  disjunction: {S_NAMES[ops.disjunction]}",
              f"  implication: {T_NAMES[ops.implication] if b.kind == 'mamdani' else 'none'}",
              "  activation: General"]
    for r in b.rules:
        then = " and ".join(f"{c.variable} is {c.term}" for c in r.consequents)
        weight = "" if r.weight == 1.0 else f" with {r.weight!r}"
        lines.append(f"  rule: if {_fl_premise(r.premise)} then {then}{weight}")
    return "\n".join(lines) + "\n"


def _rearranged_hamacher_sums(engine) -> None:
    """Give ``engine`` fuzzyengine's Hamacher sum where pyfuzzylite's has one.  pyfuzzylite
    computes (a + b - 2ab) / (1 - ab), which cancels when a b is near 1 (a = 1, b one ulp
    below: a + b rounds to 2, and the result is 2, outside [0, 1]); fuzzyengine rearranges it
    where max(a, b) >= 1/2 as 1 - (1 - a)(1 - b) / (1 - ab) (tests/test_norms.py).  Everything
    else stays pyfuzzylite's."""
    class Rearranged(fl.HamacherSum):
        def compute(self, a, b):
            a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                near_one = 1.0 - (1.0 - a) * (1.0 - b) / (1.0 - a * b)
                near_zero = (a + b - 2.0 * a * b) / (1.0 - a * b)
                return np.where(a * b != 1.0, np.where(np.maximum(a, b) >= 0.5, near_one,
                                                       near_zero), 1.0)

    for block in engine.rule_blocks:
        if isinstance(block.disjunction, fl.HamacherSum):
            block.disjunction = Rearranged()
    for variable in engine.output_variables:
        if isinstance(variable.fuzzy.aggregation, fl.HamacherSum):
            variable.fuzzy.aggregation = Rearranged()


def _inputs(b: Behaviour, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed + 1000)
    columns = []
    for v in b.inputs:
        low, high = v.universe
        edges = [low, high, *(p for t in v.terms for p in t.params if low <= p <= high)]
        samples = rng.uniform(low - 0.05 * (high - low), high + 0.05 * (high - low), 60)
        columns.append(np.concatenate([samples, rng.choice(edges, 20)]))
    return np.stack(columns, axis=1)


@pytest.mark.parametrize(("kind", "grid"), [("mamdani", False), ("takagi_sugeno", False),
                                            ("mamdani", True), ("takagi_sugeno", True)])
@pytest.mark.parametrize("seed", range(25))
def test_fuzzyengine_matches_pyfuzzylite(seed, kind, grid):
    system = random_system(seed, kind, grid)
    x = _inputs(system, seed)
    engine = fl.FllImporter().from_string(fll(system))
    _rearranged_hamacher_sums(engine)
    engine.input_values = x
    engine.process()
    # per variable: pyfuzzylite's output_values cannot stack an output that came out scalar
    expected = np.stack([np.broadcast_to(np.atleast_1d(v.value), len(x)) for v in engine.output_variables],
                        axis=1)
    ours = evaluate(compile_behaviour(system), x).outputs
    for o, variable in enumerate(system.outputs):
        got, want = ours[:, o], expected[:, o]
        if variable.defuzzifier.method == "weighted_sum":
            # pyfuzzylite sums to 0 when nothing fired; fuzzyengine says NaN (then the policy)
            want = np.where(np.isnan(got) & (want == 0.0), np.nan, want)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6, equal_nan=True,
                                   err_msg=f"{variable.name} of\n{fll(system)}")


INPUT_SHAPES = ["triangle", "trapezoid", "gaussian", "bell", "sigmoid", "ramp", "rectangle",
                "left_shoulder", "right_shoulder", "discrete"]


def _points(rng: np.random.Generator, low: float, high: float) -> tuple[float, ...]:
    """A discrete term's points: 2 to 4 sorted x in the universe, each with a random height."""
    xs = np.sort(rng.uniform(low, high, int(rng.integers(2, 5))))
    return tuple(v for x in xs for v in (float(x), float(rng.uniform(0, 1))))


def coverage_system(seed: int, conjunction: str) -> Behaviour:
    """Three inputs whose terms cover every input shape at every input position (term k of
    input i has shape (seed + i + k) mod the shapes, so that over the seeds each shape lands
    on each input), and conjunctive rules over random non-empty subsets of the inputs under
    ``conjunction``: what the first random systems missed (discrete terms read the first
    input, absent inputs folded in as 1)."""
    rng = np.random.default_rng(seed + 7000)
    inputs = []
    for i in range(3):
        low = float(rng.uniform(-5, 5))
        high = low + float(rng.uniform(1, 10))
        terms = []
        for k in range(4):
            shape = INPUT_SHAPES[(seed + i + 3 * k) % len(INPUT_SHAPES)]
            term = _random_term(rng, f"t{k}", low, high, [shape]) if shape != "discrete" else \
                Term(f"t{k}", "discrete", _points(rng, low, high))
            terms.append(term)
        inputs.append(Variable(f"x{i}", (low, high), tuple(terms)))
    shapes = ["triangle", "trapezoid", "gaussian", "bell", "rectangle"]
    out = OutputVariable("y", (0.0, 10.0),
                         tuple(_random_term(rng, f"s{k}", 0.0, 10.0, shapes) for k in range(3)),
                         defuzzifier=Defuzzifier("centroid_midpoint", resolution=200),
                         no_rule_fired=NoFirePolicy("default", float("nan")))
    rules = []
    for _ in range(8):
        some = [v for v in inputs if rng.random() < 0.5] or [inputs[int(rng.integers(3))]]
        premise = And(tuple(Atom(v.name, v.terms[int(rng.integers(4))].name) for v in some))
        rules.append(Rule(premise, (Consequent("y", f"s{int(rng.integers(3))}"),), 1.0))
    return Behaviour(f"c{seed}", tuple(inputs), (out,), tuple(rules),
                     Operators(conjunction, "max", "min", "max"), RangePolicy("evaluate"),
                     "mamdani")


def _discrete_fl_terms(text: str, system: Behaviour) -> str:
    """``fll(system)`` with each discrete input term written as fuzzylite's Discrete."""
    for v in system.inputs:
        for t in v.terms:
            if t.shape == "discrete":
                wrong = f"  {_fl_term(t)}"
                text = text.replace(wrong, f"  term: {t.name} Discrete "
                                           + " ".join(repr(p) for p in t.params), 1)
    return text


def _tails(system: Behaviour, x: np.ndarray) -> np.ndarray:
    """Rows of ``x`` with one input moved into a Gaussian term's far tail, 8.8 widths out,
    where its membership is about 1e-17: a rule over that input alone fires at that degree
    (folded with an absent input's 1 under bounded_difference it was 1 + 1e-17 - 1 = 0)."""
    rows = []
    for i, v in enumerate(system.inputs):
        for t in v.terms:
            if t.shape == "gaussian":
                row = x[i % len(x)].copy()
                row[i] = t.params[0] + 8.8 * t.params[1]
                rows.append(row)
    return np.array(rows).reshape(-1, x.shape[1])


@pytest.mark.parametrize("conjunction", list(T_NAMES))
@pytest.mark.parametrize("seed", range(len(INPUT_SHAPES)))
def test_every_input_shape_at_every_position_and_rules_over_some_inputs(seed, conjunction):
    system = coverage_system(seed, conjunction)
    x = _inputs(system, seed)
    x = np.concatenate([x, _tails(system, x)])
    engine = fl.FllImporter().from_string(_discrete_fl_terms(fll(system), system))
    engine.input_values = x
    engine.process()
    want = np.atleast_1d(engine.output_variables[0].value)
    tables = compile_behaviour(system)
    got = evaluate(tables, x).outputs[:, 0]
    np.testing.assert_allclose(got, np.broadcast_to(want, got.shape), rtol=0, atol=1e-6,
                               equal_nan=True, err_msg=fll(system))
    # every rule's degree, relative: a degree of 1e-17 is not 0 (it decides whether a rule
    # fires at all, which the outputs show only where nothing else fires)
    degrees = np.stack([np.broadcast_to(np.atleast_1d(r.activation_degree), len(x))
                        for r in engine.rule_blocks[0].rules], axis=1)
    np.testing.assert_allclose(firing(tables, x).dense(), degrees, rtol=1e-9, atol=0,
                               err_msg=fll(system))
