"""The curved input shapes in C (fuzzyengine/interop/c_shapes.py) give the engine's memberships.

Each shape gets a behaviour of one input on [0, 10] whose terms are that shape with several
parameter sets (ordinary, as narrow as the shape allows, reaching beyond the universe or lying
outside it), heights below 1 among them.  Output ``y{k}`` is the weighted average of
``x is t{k} -> 1`` and ``x is not t{k} -> 0``: the membership m of t{k} (m / (m + (1 - m)), to
rounding), and the default -1 only where m is NaN (no rule fires then, and 0 is not NaN).
Under every ``out_of_range`` policy the compiled C must give the engine's statuses and
numbers (:func:`test_export_c.assert_agrees`) on its 10,000 inputs and on the shapes' corners
(each parameter, its neighbouring doubles, midpoints, a cosine's ends), infinities and the
universe's ends.  A behaviour with every curved shape on three inputs checks the groups'
parameter strides together (``discrete`` among them, its point lists of several lengths).
Tsukamoto outputs of every monotonic shape check the shapes' inverses.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import pytest
from test_export_c import assert_agrees, needs_cc

from fuzzyengine.dsl.statements import And, Atom, Consequent, Rule
from fuzzyengine.errors import ConfigError
from fuzzyengine.fuzzy.shapes import SHAPES
from fuzzyengine.interop.c_export import export_c
from fuzzyengine.interop.c_shapes import SHAPES as C_SHAPES
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RangePolicy,
    Ruleset,
    Term,
    Variable,
)

UNIVERSE = (0.0, 10.0)
ABOVE_5 = float(np.nextafter(5.0, 6.0))
BELOW_5 = float(np.nextafter(5.0, 4.0))
CASES: dict[str, tuple[tuple[float, ...], ...]] = {
    "s_shape": ((2, 8), (-3, 4), (6, 14), (5, ABOVE_5), (-20, -10)),
    "z_shape": ((2, 8), (-3, 4), (6, 14), (5, ABOVE_5), (12, 20)),
    "pi_shape": ((1, 3, 5, 9), (-4, 2, 2, 12), (BELOW_5, 5, 5, ABOVE_5), (-10, -5, 15, 20)),
    "spike": ((5, 2), (0, 20), (5, 1e-12), (12, 1)),
    "cosine": ((5, 4), (0, 30), (5, 1e-12), (9, 3), (-2, 3)),
    "concave": ((2, 6), (6, 2), (5, ABOVE_5), (-20, 20), (20, -20), (12, 15)),
    "semi_ellipse": ((2, 8), (3.9, 9.6), (-5, 15), (5, ABOVE_5), (9, 11)),
    "arc": ((2, 8), (8, 2), (-5, 15), (15, -5), (5, ABOVE_5)),
    "sigmoid_difference": ((3, 2, 2, 7), (3, 0, 0, 7), (7, -3, 1, 3), (5, 800, 800, 5.5),
                           (-5, 1, 1, 15)),
    "sigmoid_product": ((3, 2, -2, 7), (3, 0, 0, 7), (7, -3, 1, 3), (5, 800, -800, 5.5),
                        (-5, 1, -1, 15)),
    "gaussian_product": ((3, 1, 7, 2), (7, 1, 3, 2), (5, 1e-12, 5, 1e-12), (-5, 20, 15, 20)),
    "binary": ((5, np.inf), (5, -np.inf), (5, 6), (5, 4), (0, 10), (10, -1)),
    # point lists of different lengths in one group (the compiler pads the shorter with NaN)
    "discrete": ((0, 0, 5, 1, 10, 0), (2, 0.5, 3, 1), (-5, 1, 0, 0.25, 4, 0.75, 6, 0, 15, 1),
                 (5, 0, ABOVE_5, 1), (12, 1, 14, 0)),
}
"""Parameter sets of every curved shape (universe [0, 10]).  The semi-ellipse (3.9, 9.6) rounds
r^2 - (x - c)^2 below 0 at its start (the square root is of it clipped at 0)."""
HEIGHTS = (1.0, 0.75, 1.0, 0.5)


def _terms(shape: str) -> tuple[Term, ...]:
    return tuple(Term(f"t{k}", shape, tuple(float(v) for v in params), HEIGHTS[k % len(HEIGHTS)])
                 for k, params in enumerate(CASES[shape]))


def _one_per_term(shape: str, policy: str) -> Behaviour:
    """Input x with ``shape``'s terms; output y{k} the membership of t{k}, -1 where it is NaN
    (see the module docstring)."""
    terms = _terms(shape)
    ends = (Term("one", "singleton", (1.0,)), Term("zero", "singleton", (0.0,)))
    outputs = tuple(OutputVariable(f"y{k}", (0.0, 1.0), ends,
                                   defuzzifier=Defuzzifier("weighted_average"),
                                   no_rule_fired=NoFirePolicy("default", -1.0))
                    for k in range(len(terms)))
    rules = tuple(Rule(Atom("x", t.name, hedges), (Consequent(f"y{k}", end),), 1.0)
                  for k, t in enumerate(terms) for end, hedges in (("one", ()), ("zero", ("not",))))
    return Behaviour(shape, (Variable("x", UNIVERSE, terms),), outputs, rules,
                     Operators("min", "max", "min", "max"), RangePolicy(policy), "mamdani")


def _corners(terms: tuple[Term, ...]) -> np.ndarray:
    """Inputs (rows of one value) where the shapes switch formula, the doubles either side,
    the universe's ends and the infinities."""
    points = {-np.inf, np.inf, *UNIVERSE}
    for term in terms:
        finite = [v for v in term.params if np.isfinite(v)]
        points |= set(finite)
        points |= {0.5 * (a + b) for a, b in itertools.combinations(finite, 2)}
        if term.shape == "cosine":
            points |= {term.params[0] - 0.5 * term.params[1], term.params[0] + 0.5 * term.params[1]}
    finite = np.array(sorted(p for p in points if np.isfinite(p)))
    x = np.concatenate([[-np.inf, np.inf], finite, np.nextafter(finite, np.inf),
                        np.nextafter(finite, -np.inf)])
    return x.reshape(-1, 1)


@needs_cc
@pytest.mark.parametrize("policy", ["evaluate", "clamp", "error"])
@pytest.mark.parametrize("shape", list(CASES))
def test_each_curved_shape_gives_the_engines_memberships(shape: str, policy: str,
                                                         tmp_path: Path) -> None:
    behaviour = _one_per_term(shape, policy)
    assert_agrees(Ruleset("shapes", (behaviour,)), None, tmp_path,
                  extra=_corners(behaviour.inputs[0].terms))


def _every_curve() -> Behaviour:
    """Three inputs sharing out every curved shape's sets (so each group spans inputs), rules
    conjoining one term of some inputs, a centroid output."""
    rng = np.random.default_rng(0)
    terms: list[list[Term]] = [[], [], []]
    for k, (shape, params) in enumerate((s, p) for s in CASES for p in CASES[s]):
        terms[k % 3].append(Term(f"t{k}", shape, tuple(float(v) for v in params),
                                          HEIGHTS[k % len(HEIGHTS)]))
    inputs = tuple(Variable(f"x{i}", UNIVERSE, tuple(ts)) for i, ts in enumerate(terms))
    sets = tuple(Term(f"s{k}", "triangle", (c - 3.0, c, c + 3.0))
                 for k, c in enumerate(range(0, 11, 2)))
    out = OutputVariable("y", (0.0, 10.0), sets, defuzzifier=Defuzzifier("centroid", points=101),
                         no_rule_fired=NoFirePolicy("default", -1.0))
    rules = []
    for _ in range(40):
        some = [v for v in inputs if rng.random() < 0.5] or [inputs[int(rng.integers(3))]]
        premise = And(tuple(Atom(v.name, v.terms[int(rng.integers(len(v.terms)))].name)
                            for v in some))
        rules.append(Rule(premise, (Consequent("y", f"s{int(rng.integers(len(sets)))}"),), 1.0))
    return Behaviour("curves", inputs, (out,), tuple(rules),
                     Operators("product", "max", "min", "max"), RangePolicy("evaluate"), "mamdani")


@needs_cc
def test_every_curved_shape_together_gives_the_engines_numbers(tmp_path: Path) -> None:
    assert_agrees(Ruleset("curves", (_every_curve(),)), None, tmp_path)


def test_every_input_shape_has_a_c_twin() -> None:
    """The Takagi-Sugeno values are outputs only."""
    assert set(C_SHAPES) == set(SHAPES) - {"constant", "linear"}


MONOTONIC = {"ramp": ((2, 8), (8, 2)), "left_shoulder": ((3, 7),), "right_shoulder": ((3, 7),),
             "sigmoid": ((5, 2), (5, -1.5)), "s_shape": ((2, 8),), "z_shape": ((2, 8),),
             "concave": ((2, 6), (8, 4)), "arc": ((2, 8), (8, 2))}
"""Output terms of Tsukamoto systems: every shape with an inverse, rising and falling."""


@needs_cc
@pytest.mark.parametrize("policy", ["evaluate", "error"])
def test_tsukamoto_outputs_of_every_monotonic_shape(policy: str, tmp_path: Path) -> None:
    """Each rule sends one input term to one monotonic output term; the output is where the
    fired terms reach their degrees, weighted (fuzzylite's Tsukamoto)."""
    terms = tuple(Term(f"u{k}", "triangle", (k - 2.0, float(k), k + 2.0)) for k in range(11))
    sets = tuple(Term(f"{shape}{k}", shape, tuple(float(v) for v in params), HEIGHTS[k % 4])
                 for shape, cases in MONOTONIC.items() for k, params in enumerate(cases))
    rules = tuple(Rule(Atom("x", terms[k % len(terms)].name, ()),
                       (Consequent("y", sets[k % len(sets)].name),), 1.0)
                  for k in range(max(len(terms), len(sets))))
    out = OutputVariable("y", UNIVERSE, sets, defuzzifier=Defuzzifier("tsukamoto"),
                         no_rule_fired=NoFirePolicy("error"))
    behaviour = Behaviour("tsukamoto", (Variable("x", UNIVERSE, terms),), (out,), rules,
                          Operators("min", "max", "min", "max"), RangePolicy(policy), "mamdani")
    assert_agrees(Ruleset("tsukamoto", (behaviour,)), None, tmp_path)


def test_centroid_exact_is_refused_naming_it() -> None:
    behaviour = _one_per_term("spike", "evaluate")
    out = dataclasses.replace(behaviour.outputs[0], defuzzifier=Defuzzifier("centroid_exact"))
    changed = dataclasses.replace(behaviour, outputs=(out, *behaviour.outputs[1:]))
    with pytest.raises(ConfigError, match=r"E084.*output 'y0' is defuzzified by "
                                          r"'centroid_exact'"):
        export_c(Ruleset("exact", (changed,)))
