"""Compiled inference: hand-computed outputs, aggregation, policies, batch == single, API."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.compiler.tables import AND, NOT, OR
from fuzzyengine.dsl.statements import And, Atom, Consequent, Not, Or, Rule
from fuzzyengine.errors import ConfigError, InputError, Location, NoRuleFiredError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.inference.evaluation import defuzzify, evaluate, infer_batch, infer_one
from fuzzyengine.inference.explain import explain
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RangePolicy,
    Ruleset,
    RuleSetShape,
    Term,
    Variable,
)

UP = Term("up", "right_shoulder", (0.0, 1.0))          # mu(x) = x on [0, 1]
DOWN = Term("down", "left_shoulder", (0.0, 1.0))       # mu(x) = 1 - x on [0, 1]
ERROR = NoFirePolicy("error")


def unit(name: str, *terms: Term) -> Variable:
    return Variable(name, (0.0, 1.0), terms or (UP, DOWN))


def output(name="y", universe=(0.0, 4.0), terms=(), method="centroid", points=5,
           resolution=None, no_fire=ERROR, rule_sets=None) -> OutputVariable:
    return OutputVariable(name, universe, tuple(terms), defuzzifier=Defuzzifier(method, points, resolution),
                          no_rule_fired=no_fire, rule_sets=rule_sets)


def rule(premise, *then, weight=1.0) -> Rule:
    return Rule(premise, tuple(Consequent(v, t) if isinstance(t, str) else Consequent(v, centre=t)
                               for v, t in then), weight)


def behaviour(inputs, outputs, rules, kind="mamdani", range_action="clamp", **ops) -> Behaviour:
    return Behaviour("b", tuple(inputs), tuple(outputs), tuple(rules), Operators(**ops),
                     RangePolicy(range_action), kind)


# y on [0, 4] sampled at 0..4: A = 1 at 0 and 1, B = 1 at 3 and 4
A = Term("A", "rectangle", (0.0, 1.0))
B = Term("B", "rectangle", (3.0, 4.0))
SAME_CONSEQUENT = [rule(Atom("x1", "up"), ("y", "A")), rule(Atom("x2", "up"), ("y", "A")),
                   rule(Atom("x3", "up"), ("y", "B"))]


def same_consequent(aggregation: str) -> Behaviour:
    return behaviour([unit("x1"), unit("x2"), unit("x3")], [output(terms=(A, B))],
                     SAME_CONSEQUENT, aggregation=aggregation)


@pytest.mark.parametrize(("aggregation", "expected"), [
    ("max", 4.1 / 2.2),                  # mu = .6 .6 0 .5 .5: (.6 + 1.5 + 2) / 2.2
    ("unbounded_sum", 4.4 / 2.8),        # mu = .9 .9 0 .5 .5: (.9 + 3.5) / 2.8
    ("probabilistic_sum", 4.22 / 2.44),  # .3 + .6 - .18 = .72: (.72 + 3.5) / 2.44
])
def test_rules_with_the_same_consequent_aggregate_and_never_overwrite(aggregation, expected):
    # strengths .3 and .6 both imply A, .5 implies B; overwriting would give (.3 + 3.5) / 1.6
    tables = compile_behaviour(same_consequent(aggregation))
    x = np.array([0.3, 0.6, 0.5])
    assert evaluate(tables, x).outputs[0, 0] == pytest.approx(expected, abs=1e-12)
    assert infer_one(tables, x)[0] == pytest.approx(expected, abs=1e-12)
    np.testing.assert_allclose(evaluate(tables, x).strengths, [[0.3, 0.6, 0.5]])


def test_programs_hedges_and_weights():
    rules = [rule(Atom("x1", "up", ("very",)), ("y", "A")),                      # .5^2 = .25
             rule(Not(Atom("x1", "up")), ("y", "A")),                            # 1 - .5
             rule(Or((Atom("x1", "up"), Atom("x2", "up"))), ("y", "A")),         # max(.5, .8)
             rule(And((Atom("x1", "up"), Or((Atom("x2", "up"), Atom("x2", "down"))))),
                  ("y", "B"), weight=0.5),                                       # .5 * min(.5, .8)
             rule(And((Atom("x1", "up"), Atom("x2", "down", ("not",)))), ("y", "B"))]  # min(.5, .8)
    tables = compile_behaviour(behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))], rules))
    assert list(tables.premises.program_rules) == [1, 2, 3]
    strengths = evaluate(tables, np.array([0.5, 0.8])).strengths
    np.testing.assert_allclose(strengths, [[0.25, 0.5, 0.8, 0.25, 0.5]], atol=1e-15)


def test_unused_premise_slots_read_the_ones_column():
    # the premise matrix points an input a rule does not use at the ones column (after the
    # derived hedged columns), so the dense path reads it without rewriting it per call
    rules = [rule(Atom("x1", "up", ("very",)), ("y", "A")),
             rule(And((Atom("x1", "up"), Atom("x2", "down"))), ("y", "B")),
             rule(Not(Atom("x2", "up")), ("y", "A"))]
    tables = compile_behaviour(behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))], rules))
    assert tables.inputs.ones_column == 5  # 4 base terms, 1 derived column
    np.testing.assert_array_equal(tables.premises.premise, [[4, 5], [0, 3], [5, 5]])
    strengths = evaluate(tables, np.array([0.5, 0.8])).strengths
    np.testing.assert_allclose(strengths, [[0.25, 0.2, 0.2]], atol=1e-15)


def test_activation_threshold_drops_weak_rules():
    tables = compile_behaviour(behaviour([unit("x1"), unit("x2"), unit("x3")], [output(terms=(A, B))],
                                         SAME_CONSEQUENT, activation_threshold=0.55))
    # only the .6 rule fires: mu = .6 .6 0 0 0 -> centroid .5
    assert evaluate(tables, np.array([0.3, 0.6, 0.5])).outputs[0, 0] == pytest.approx(0.5)
    np.testing.assert_allclose(evaluate(tables, np.array([0.3, 0.6, 0.5])).strengths, [[0, 0.6, 0]])


def test_seldom_is_fuzzylites_seldom():
    # fuzzylite 8 Seldom: sqrt(x/2) for x <= .5, else 1 - sqrt((1 - x)/2)
    rules = [rule(Atom("x1", "up", ("seldom",)), ("y", "A")),
             rule(Atom("x1", "down", ("seldom",)), ("y", "B"))]
    tables = compile_behaviour(behaviour([unit("x1")], [output(terms=(A, B))], rules))
    strengths = evaluate(tables, np.array([[0.18], [0.5], [1.0]])).strengths
    np.testing.assert_allclose(strengths, [[0.3, 1 - math.sqrt(0.09)], [0.5, 0.5], [1.0, 0.0]],
                               atol=1e-15)


def test_a_power_hedge_raises_the_membership_to_its_exponent():
    rules = [rule(Atom("x1", "up", ("^3",)), ("y", "A")),                  # .5^3 = .125
             rule(Atom("x2", "up", ("not", "^1.5")), ("y", "B")),         # 1 - .64^1.5 = .488
             rule(Atom("x2", "down", ("^0.5", "very")), ("y", "A"))]     # sqrt(.36^2) = .36
    tables = compile_behaviour(behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))], rules))
    x = np.array([0.5, 0.64])
    np.testing.assert_allclose(evaluate(tables, x).strengths, [[0.125, 0.488, 0.36]], atol=1e-15)
    # mu = .36 .36 0 .488 .488 -> (.36 + 3 * .488 + 4 * .488) / (2 * .36 + 2 * .488)
    expected = (0.36 + 7 * 0.488) / (0.72 + 0.976)
    assert evaluate(tables, x).outputs[0, 0] == pytest.approx(expected, abs=1e-12)
    assert infer_one(tables, x)[0] == pytest.approx(expected, abs=1e-12)


def test_consequent_hedges_modify_the_degree():
    rules = [Rule(Atom("x1", "up"), (Consequent("y", "A", hedges=("very",)),)),
             Rule(Atom("x2", "up"), (Consequent("y", "B"),))]
    tables = compile_behaviour(behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))], rules))
    # very .6 = .36: mu = .36 .36 0 .5 .5 -> (.36 + 3.5) / 1.72
    assert evaluate(tables, np.array([0.6, 0.5])).outputs[0, 0] == pytest.approx(3.86 / 1.72)
    cubed = compile_behaviour(behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))], [
        Rule(Atom("x1", "up"), (Consequent("y", "A", hedges=("^3",)),)), rules[1]]))
    # .6^3 = .216: mu = .216 .216 0 .5 .5 -> (.216 + 3.5) / 1.432
    assert evaluate(cubed, np.array([0.6, 0.5])).outputs[0, 0] == pytest.approx(3.716 / 1.432)


def takagi_sugeno(method: str, aggregation: str = "max") -> Behaviour:
    terms = (Term("c", "constant", (2.0,)), Term("l", "linear", (1.0,), coefficients=(("x", 3.0),)))
    rules = [rule(Atom("x", "down"), ("z", "c")), rule(Atom("x", "up"), ("z", "l"), weight=0.5),
             rule(Atom("x", "down"), ("z", "c"), weight=0.5)]
    return behaviour([unit("x")], [output("z", (0.0, 10.0), terms, method)], rules,
                     kind="takagi_sugeno", aggregation=aggregation)


def test_takagi_sugeno_weighted_average_and_sum():
    # x = .25: w = .75 (c = 2) and .5 * .25 = .125 (l = 3 * .25 + 1 = 1.75); the third rule
    # (.375, also c) merges into c by max, as fuzzylite 8 does
    x = np.array([[0.25]])
    average = evaluate(compile_behaviour(takagi_sugeno("weighted_average")), x).outputs[0, 0]
    assert average == pytest.approx((0.75 * 2 + 0.125 * 1.75) / 0.875)
    total = evaluate(compile_behaviour(takagi_sugeno("weighted_sum")), x).outputs[0, 0]
    assert total == pytest.approx(0.75 * 2 + 0.125 * 1.75)
    # with a sum the duplicate's .375 adds to c: (1.125 * 2 + .21875) / 1.25
    summed = evaluate(compile_behaviour(takagi_sugeno("weighted_average", "unbounded_sum")), x)
    assert summed.outputs[0, 0] == pytest.approx((1.125 * 2 + 0.21875) / 1.25)


def per_rule(method="centroid", points=101, resolution=None, half_width=0.5, **ops) -> Behaviour:
    sets = RuleSetShape("triangle", half_width, 1.0)
    rules = [Rule(And((Atom("x1", a), Atom("x2", b))),
                  (Consequent("y", centre=c) if c is not None else Consequent("y", learned=True),))
             for (a, b), c in zip([("up", "up"), ("up", "down"), ("down", "up"), ("down", "down")],
                                  [0.5, 2.0, None, 3.5], strict=True)]
    out = output(method=method, points=points, resolution=resolution, rule_sets=sets,
                 no_fire=NoFirePolicy("default", -1.0))
    return behaviour([unit("x1"), unit("x2")], [out], rules, **ops)


def test_learned_consequents_start_at_the_initial_centre():
    tables = compile_behaviour(per_rule())
    np.testing.assert_array_equal(tables.consequents.centres[:, 0], [0.5, 2.0, 1.0, 3.5])
    assert tables.one_sample.fast_single


def test_exact_centroid_equals_a_fine_midpoint_grid():
    x = np.array([[0.3, 0.8], [0.9, 0.1], [0.5, 0.5]])
    exact = evaluate(compile_behaviour(per_rule("centroid_exact")), x).outputs
    fine = evaluate(compile_behaviour(per_rule("centroid_midpoint", None, 200_000)), x).outputs
    np.testing.assert_allclose(exact, fine, atol=1e-6)


def test_batch_equals_single_bit_for_bit():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(0, 1, (300, 2)), [[0, 0], [1, 1], [0.5, 0.5], [0, 1]]])
    three = np.c_[x, x[:, :1]] * 0.9 + 0.05  # something always fires
    for system, inputs in ((per_rule(), x), (per_rule(implication="product", aggregation="unbounded_sum"), x),
                           (per_rule(conjunction="product", method="bisector"), x),
                           (same_consequent("max"), three)):
        tables = compile_behaviour(system)
        single = np.array([infer_one(tables, row) for row in inputs])
        np.testing.assert_array_equal(evaluate(tables, inputs).outputs, single)


def test_mamdani_rules_fired_in_python_equal_the_batch_bit_for_bit():
    """The tipper's ``or`` rules are fired in plain Python, each by one getter of its columns
    (``rule_reads``); a ``not`` premise runs its program: both give the batch numbers."""
    from fuzzyengine.config.validation import load

    tipper = load(Path(__file__).resolve().parent.parent / "rulesets/examples/tipper.yaml")
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(0, 10, (300, 2)), [[0, 0], [10, 10], [5, 5], [0, 10]]])
    for system in (tipper.behaviours[0], weighted_mix("max")):
        tables = compile_behaviour(system)
        assert tables.one_sample.python_single
        inputs = x if system is tipper.behaviours[0] else x / 10
        single = np.array([infer_one(tables, row) for row in inputs])
        np.testing.assert_array_equal(evaluate(tables, inputs).outputs, single)
    reads = compile_behaviour(weighted_mix("max")).one_sample.rule_reads
    # weighted_mix's rules: or, and, x2 alone, x1 alone, not, x2 alone; the batch order lists
    # the conjunctive ones (1, 2, 3, 5), then the programs (0: or, 4: not)
    assert [(r, op, read is None) for r, op, read in reads] == [
        (1, AND, False), (2, AND, False), (3, AND, False), (5, AND, False), (0, OR, False),
        (4, NOT, True)]


def weighted_mix(aggregation: str) -> Behaviour:
    """Weighted averages of named terms and per-rule sets, fired by conjunctions, ``or`` and
    ``not`` (program rules, which the batch path lists after the conjunctive ones)."""
    x1, x2 = (lambda t: Atom("x1", t)), (lambda t: Atom("x2", t))
    rules = [rule(Or((x1("up"), x2("down"))), ("y", 0.5)), rule(And((x1("up"), x2("up"))), ("y", "A")),
             rule(x2("up"), ("y", 3.0)), rule(x1("down"), ("y", "A"), weight=0.5),
             rule(Not(x1("up")), ("y", "B")), rule(x2("down"), ("y", 1.5), weight=0.25)]
    out = output(method="weighted_average", terms=(A, B),
                 rule_sets=RuleSetShape("triangle", 0.5, 1.0))
    return behaviour([unit("x1"), unit("x2")], [out], rules, aggregation=aggregation)


def test_weighted_outputs_single_equal_batch_bit_for_bit():
    """The plain-Python path of weighted averages and sums (merging by max or sum, per-rule
    sets in the batch path's order, Takagi-Sugeno linear terms; fired in Python or by the cell
    table, as the cart-pole's 162 rules) gives the batch numbers."""
    from fuzzyengine.config.validation import load

    rng = np.random.default_rng(11)
    x2 = np.concatenate([rng.uniform(0, 1, (300, 2)), [[0, 0], [1, 1], [0.5, 0.5], [0, 1]]])
    cartpole = load(Path(__file__).resolve().parent.parent / "rulesets/cartpole/cartpole.yaml")
    x4 = rng.uniform(-1.5, 1.5, (300, 4)) * [2.4, 2.0, 0.21, 2.0]
    for system, x, cells in ((weighted_mix("max"), x2, False), (weighted_mix("unbounded_sum"), x2, False),
                             (takagi_sugeno("weighted_sum"), x2[:, :1], False),  # 2 rules, 1 cell
                             (takagi_sugeno("weighted_average", "unbounded_sum"), x2[:, :1], False),
                             (cartpole.behaviours[0], x4, True)):
        tables = compile_behaviour(system)
        assert tables.one_sample.weighted_single
        assert (tables.one_sample.fast_single, tables.one_sample.python_single) == (cells, not cells)
        single = np.array([infer_one(tables, row) for row in x])
        np.testing.assert_array_equal(evaluate(tables, x).outputs, single)
    tables = compile_behaviour(weighted_mix("max"))
    moved = rng.uniform(0, 4, (6, 1))
    np.testing.assert_array_equal(np.array([infer_one(tables, r, moved) for r in x2]),
                                  evaluate(tables, x2, centres=moved).outputs)


@pytest.mark.parametrize("aggregation", ["max", "unbounded_sum"])
def test_dense_weighted_batches_equal_the_sparse_path_and_the_single_one(aggregation: str) -> None:
    """Batches of weighted outputs of named terms are defuzzified from dense strengths; the
    numbers are the sparse path's and the single path's, bit for bit, with three rules on one
    term (their sum's order matters), an ``or`` rule (a premise program, fired last) and
    hedged consequents (``not`` of an unfired rule's 0 must stay 0)."""
    import dataclasses

    terms = (Term("c", "constant", (2.0,)), Term("l", "linear", (1.0,), coefficients=(("x1", 3.0),)),
             Term("k", "constant", (-1.0,)))
    rules = [rule(Atom("x1", "down"), ("z", "c")), rule(Atom("x1", "up"), ("z", "l"), weight=0.5),
             rule(Or((Atom("x1", "down"), Atom("x2", "up"))), ("z", "c"), weight=0.3),
             rule(Atom("x2", "down"), ("z", "c"), weight=0.7),
             Rule(Atom("x2", "up"), (Consequent("z", "k", hedges=("not",)),)),
             Rule(Atom("x1", "up"), (Consequent("z", "l", hedges=("very", "^1.5")),)),
             Rule(Atom("x2", "down"), (Consequent("z", "k", hedges=("extremely", "somewhat")),))]
    system = behaviour([unit("x1"), unit("x2")], [output("z", (0.0, 10.0), terms, "weighted_average")],
                       rules, kind="takagi_sugeno", aggregation=aggregation)
    tables = compile_behaviour(system)
    assert tables.one_sample.dense_weighted
    sparse = dataclasses.replace(tables, one_sample=dataclasses.replace(tables.one_sample,
                                                                        dense_weighted=False))
    x = np.concatenate([np.random.default_rng(12).uniform(0, 1, (500, 2)),
                        [[0, 0], [1, 1], [0, 1], [1, 0]]])  # up or down 0: rules unfired
    batch = evaluate(tables, x)
    np.testing.assert_array_equal(batch.outputs, evaluate(sparse, x).outputs)
    np.testing.assert_array_equal(batch.strengths, evaluate(sparse, x).strengths)
    np.testing.assert_array_equal(batch.outputs, np.array([infer_one(tables, r) for r in x]))
    # the outputs alone (the strengths never listed), in chunks as the batch path cuts them
    wide = np.random.default_rng(13).uniform(0, 1, (20_000, 2))
    np.testing.assert_array_equal(infer_batch(tables, wide), evaluate(sparse, wide).outputs)


def test_infer_batch_gives_evaluate_s_outputs() -> None:
    """Outputs alone equal :func:`evaluate`'s on every path: grids (numpy and policies), per-rule
    centres moved, weighted outputs, a NaN row, several chunks."""
    import dataclasses

    x = np.random.default_rng(14).uniform(-0.1, 1.1, (20_000, 2))  # some outside: clamped
    moved = np.array([[0.2], [2.5], [1.5], [3.0]])
    for system, centres in ((per_rule(), None), (per_rule(), moved),
                            (weighted_mix("unbounded_sum"), None)):
        tables = compile_behaviour(system)
        np.testing.assert_array_equal(infer_batch(tables, x, centres),
                                      evaluate(tables, x, centres).outputs)
    x[7] = np.nan  # NaN outputs before the no-fire policy, under out_of_range: evaluate
    tables = compile_behaviour(dataclasses.replace(per_rule(), out_of_range=RangePolicy("evaluate")))
    np.testing.assert_array_equal(infer_batch(tables, x), evaluate(tables, x).outputs)


def test_a_learner_moves_per_rule_centres_without_recompiling():
    moved = np.array([[0.2], [2.5], [1.5], [3.0]])
    rules = [Rule(r.premise, (Consequent("y", centre=float(c)),))
             for r, c in zip(per_rule().rules, moved[:, 0], strict=True)]
    recompiled = compile_behaviour(Behaviour("b", per_rule().inputs, per_rule().outputs, tuple(rules)))
    tables = compile_behaviour(per_rule())
    x = np.random.default_rng(5).uniform(0, 1, (50, 2))
    expected = evaluate(recompiled, x).outputs
    np.testing.assert_array_equal(evaluate(tables, x, centres=moved).outputs, expected)
    np.testing.assert_array_equal(defuzzify(tables, evaluate(tables, x).strengths, moved), expected)
    np.testing.assert_array_equal(np.array([infer_one(tables, r, moved) for r in x]), expected)


def test_out_of_range_policies():
    x = np.array([[1.5, 0.5]])
    clamp = compile_behaviour(per_rule())
    np.testing.assert_array_equal(evaluate(clamp, x).outputs, evaluate(clamp, [[1.0, 0.5]]).outputs)
    strict = compile_behaviour(Behaviour("b", per_rule().inputs, per_rule().outputs, per_rule().rules,
                                         out_of_range=RangePolicy("error")))
    with pytest.raises(InputError, match=r"^behaviour 'b': input 'x1' = 1.5 is outside its universe "
                                         r"\[0, 1\] \(row 0; out_of_range: error\)$"):
        evaluate(strict, x)
    warned = compile_behaviour(Behaviour("b", per_rule().inputs, per_rule().outputs, per_rule().rules,
                                         out_of_range=RangePolicy("clamp", warn=True)))
    with pytest.warns(UserWarning, match="input 'x1' = 1.5 is outside its universe"):
        infer_one(warned, x[0])
    with pytest.raises(InputError, match=r"input 'x2' is NaN .*only allowed with out_of_range: evaluate"):
        evaluate(clamp, [[0.5, math.nan]])


def test_evaluate_policy_extrapolates_and_propagates_nan():
    raw = compile_behaviour(Behaviour("b", per_rule().inputs, per_rule().outputs, per_rule().rules,
                                      out_of_range=RangePolicy("evaluate")))
    # x1 = 1.5: up is still 1 and down 0 (shoulders), like the clamped 1.0
    np.testing.assert_array_equal(evaluate(raw, [[1.5, 0.3]]).outputs, evaluate(raw, [[1.0, 0.3]]).outputs)
    # a NaN input gives NaN, then the no_rule_fired default (-1) applies, as fuzzylite
    assert evaluate(raw, [[math.nan, 0.3]]).outputs[0, 0] == -1.0


def no_fire(policy: NoFirePolicy) -> Behaviour:
    rules = [rule(Atom("x1", "up"), ("y", "A"))]
    return behaviour([unit("x1")], [output(terms=(A, B), no_fire=policy)], rules)


def test_no_rule_fired_policies():
    message = (r"^behaviour 'b': no rule fired for output 'y' at "
               r"inputs x1=0 \(1 of 1 evaluation\(s\); no_rule_fired: error\)$")
    with pytest.raises(NoRuleFiredError, match=message):
        infer_one(compile_behaviour(no_fire(ERROR)), np.array([0.0]))
    warned = compile_behaviour(no_fire(NoFirePolicy("default", 7.0, warn=True)))
    with pytest.warns(UserWarning, match="using its declared default 7"):
        assert evaluate(warned, [[0.0], [0.5]]).outputs[:, 0].tolist() == [7.0, 0.5]
    silent_nan = compile_behaviour(no_fire(NoFirePolicy("default", math.nan)))
    assert math.isnan(infer_one(silent_nan, np.array([0.0]))[0])


def test_engine_api():
    other = Behaviour("other", per_rule().inputs, per_rule().outputs, per_rule().rules)
    engine = compile_ruleset(Ruleset("r", (per_rule(), other)))
    single = compile_ruleset(Ruleset("r", (per_rule(),)))
    result = single.infer({"x1": 0.3, "x2": 0.8})
    assert set(result) == {"y"}
    assert result["y"] == single.infer(np.array([0.3, 0.8]))[0]
    assert engine.infer(np.array([[0.3, 0.8], [0.1, 0.1]]), behaviour="other").shape == (2, 1)
    with pytest.raises(InputError, match=r"has 2 behaviours \(b, other\); say which: --behaviour NAME"):
        engine.infer({"x1": 0.3, "x2": 0.8})
    with pytest.raises(InputError, match="takes inputs x1, x2; missing x2; unknown speed"):
        single.infer({"x1": 0.3, "speed": 1.0})
    with pytest.raises(InputError, match=r"takes arrays of shape \(N, 2\) \(x1, x2\); found shape \(3,\)"):
        single.infer(np.zeros(3))


def test_explain_lists_fired_rules_and_aggregated_sets():
    tables = compile_behaviour(same_consequent("max"))
    report = explain(tables, np.array([0.3, 0.6, 0.5]))
    assert [(f.index, f.strength) for f in report.fired] == [(1, 0.6), (2, 0.5), (0, 0.3)]
    assert report.fired[0].label == "if x2 is up then y is A"
    assert report.memberships["x1"] == {"up": 0.3, "down": pytest.approx(0.7)}
    y = report.outputs[0]
    assert (y.height, y.support, y.rules_fired) == (0.6, (0.0, 4.0), 3)
    np.testing.assert_allclose(y.membership, [0.6, 0.6, 0, 0.5, 0.5])
    assert y.value == pytest.approx(4.1 / 2.2)


def test_tables_are_read_only():
    tables = compile_behaviour(per_rule())
    with pytest.raises(ValueError, match="read-only"):
        tables.consequents.centres[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        tables.outputs[0].window[0, 0] = 1.0


def test_compile_errors_name_the_place():
    where = Location("r.yaml", 12, 7)
    bad = behaviour([unit("x1")], [output(terms=(A,))], [rule(Atom("x1", "sideways", loc=where), ("y", "A"))])
    with pytest.raises(ConfigError, match=r"r.yaml:12:7: error\[E201\]: 'x1 is sideways' names no input "
                                          r"term of behaviour 'b'"):
        compile_behaviour(bad)
    gaussian_exact = behaviour([unit("x1")], [output(terms=(Term("g", "gaussian", (1, 1)),),
                                                     method="centroid_exact")],
                               [rule(Atom("x1", "up"), ("y", "g"))])
    with pytest.raises(ConfigError, match="output 'y': centroid_exact needs piecewise-linear output sets"):
        compile_behaviour(gaussian_exact)


@pytest.mark.parametrize("operator", ["conjunction", "disjunction", "implication", "aggregation"])
def test_a_model_built_in_code_with_an_unknown_norm_is_refused_at_compile_time(operator: str):
    """The schema refuses unknown norm names in files; a Behaviour built in code gets the same
    words from the compiler, not a KeyError at inference."""
    bad = behaviour([unit("x1")], [output(terms=(A,))], [rule(Atom("x1", "up"), ("y", "A"))],
                    **{operator: "sum"})
    with pytest.raises(ConfigError, match=rf"E012\]: behaviour 'b': operators.{operator} must be "
                                          r"one of .*; found 'sum'"):
        compile_behaviour(bad)


def discrete_and_binary(method: str, resolution: int | None = None, **ops) -> Behaviour:
    """x1 up -> y is dots (discrete points), x2 up -> y is step (binary from 3 on)."""
    dots = Term("dots", "discrete", (0.0, 0.0, 1.0, 1.0, 2.0, 0.4, 3.5, 0.0))
    step = Term("step", "binary", (3.0, math.inf), height=0.5)
    out = output(terms=(dots, step), method=method, points=None, resolution=resolution)
    return behaviour([unit("x1"), unit("x2")], [out],
                     [rule(Atom("x1", "up"), ("y", "dots")), rule(Atom("x2", "up"), ("y", "step"))],
                     **ops)


@pytest.mark.parametrize("ops", [{"implication": "min"}, {"implication": "product",
                                                           "aggregation": "unbounded_sum"}])
def test_exact_centroid_of_discrete_and_binary_sets(ops):
    """Points and steps are piecewise linear: centroid_exact integrates them, and agrees
    with a fine midpoint grid."""
    x = np.array([[0.3, 0.8], [0.9, 0.1], [0.5, 0.5], [1.0, 0.0]])
    exact = evaluate(compile_behaviour(discrete_and_binary("centroid_exact", **ops)), x).outputs
    fine = evaluate(compile_behaviour(discrete_and_binary("centroid_midpoint", 200_000, **ops)),
                    x).outputs
    np.testing.assert_allclose(exact, fine, atol=1e-6)


def test_discrete_terms_of_different_inputs_read_their_own_input():
    """Each input's discrete term at its own value (they were all read at the first input's).
    x1 = 0.3 on rise (0, 0)-(1, 1): 0.3; x2 = 0.8 on fall (0, 1)-(1, 0.2): 1 - 0.8 * 0.8 = 0.36.
    With A (y in [0, 1]) from x1 and B (y in [3, 4]) from x2, the centroid on the points
    0..4 is (0.3 * (0 + 1) + 0.36 * (3 + 4)) / (2 * 0.3 + 2 * 0.36) = 2.82 / 1.32."""
    rise = Term("rise", "discrete", (0.0, 0.0, 1.0, 1.0))
    fall = Term("fall", "discrete", (0.0, 1.0, 1.0, 0.2))
    b = behaviour([unit("x1", rise, fall), unit("x2", rise, fall)], [output(terms=(A, B))],
                  [rule(Atom("x1", "rise"), ("y", "A")), rule(Atom("x2", "fall"), ("y", "B"))])
    tables = compile_behaviour(b)
    got = explain(tables, np.array([0.3, 0.8]))
    assert sorted(r.strength for r in got.fired) == pytest.approx([0.3, 0.36])
    assert infer_one(tables, np.array([0.3, 0.8]))[0] == pytest.approx(2.82 / 1.32)
    batch = evaluate(tables, np.array([[0.3, 0.8], [0.8, 0.3]])).outputs[:, 0]
    # second row: x1 = 0.8 -> 0.8; x2 = 0.3 -> 1 - 0.8 * 0.3 = 0.76: (0.8 + 0.76 * 7) / 3.12
    assert batch == pytest.approx([2.82 / 1.32, (0.8 + 0.76 * 7) / (2 * 0.8 + 2 * 0.76)])


@pytest.mark.parametrize("conjunction", ["bounded_difference", "nilpotent_minimum",
                                         "drastic_product", "hamacher_product", "min"])
def test_a_rule_over_some_inputs_fires_at_its_own_degree(conjunction):
    """x1 = 2.6e-18 on up (mu = x): the rule mentions only x1, so its degree is 2.6e-18
    under every t-norm (folding in x2's absent slot as a membership of 1 gave
    bounded_difference max(0, 1 + 2.6e-18 - 1) = 0: no rule fired).  Its output is B's
    centroid on the points 0..4: (3 + 4) / 2 = 3.5."""
    b = behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))],
                  [rule(Atom("x1", "up"), ("y", "B"))], conjunction=conjunction)
    tables = compile_behaviour(b)
    x = np.array([[2.6e-18, 0.3], [2.6e-18, 1.0]])
    assert evaluate(tables, x).outputs[:, 0] == pytest.approx([3.5, 3.5], abs=1e-12)
    assert explain(tables, x[0]).fired[0].strength == 2.6e-18


def test_explain_says_which_inputs_it_clamped_and_from_what():
    """x1 = 1.5 on [0, 1] under the clamp policy is explained at 1 (up is 1, down 0), with
    the given 1.5 named; x2 = 0.25 is inside and not mentioned."""
    b = behaviour([unit("x1"), unit("x2")], [output(terms=(A, B))],
                  [rule(Atom("x1", "up"), ("y", "B")), rule(Atom("x2", "up"), ("y", "A"))])
    got = explain(compile_behaviour(b), np.array([1.5, 0.25]))
    assert got.inputs == {"x1": 1.0, "x2": 0.25} and got.clamped == {"x1": 1.5}
    assert got.memberships["x1"] == {"up": 1.0, "down": 0.0}
    assert "x1 = 1   (up 1, clamped from 1.5 into its universe)" in got.render()
    assert "x2 = 0.25   (up 0.25, down 0.75)" in got.render()
    assert got.as_dict()["clamped"] == {"x1": 1.5}


def test_tsukamoto_weighs_where_each_monotonic_set_reaches_its_degree():
    """A = ramp(0, 1) reaches w at w, b = ramp(4, 2) at 4 - 2w.  At x = 0.25: w_a = 0.25,
    w_b = 0.75 -> (0.25 * 0.25 + 0.75 * 2.5) / 1 = 1.9375."""
    a, b = Term("a", "ramp", (0.0, 1.0)), Term("b", "ramp", (4.0, 2.0))
    out = output(terms=(a, b), method="tsukamoto", points=None)
    tsukamoto = behaviour([unit("x")], [out], [rule(Atom("x", "up"), ("y", "a")),
                                               rule(Atom("x", "down"), ("y", "b"))])
    tables = compile_behaviour(tsukamoto)
    got = evaluate(tables, np.array([[0.25], [1.0]])).outputs[:, 0]
    np.testing.assert_allclose(got, [1.9375, 1.0])
    assert infer_one(tables, np.array([0.25]))[0] == pytest.approx(1.9375)


@pytest.mark.parametrize("aggregation", ["max", "unbounded_sum"])
def test_tsukamoto_batches_from_dense_strengths_equal_the_sparse_path(aggregation: str) -> None:
    """Tsukamoto outputs of every monotonic shape, rising and falling, take the dense path; its
    numbers are the sparse path's (terms inverted one by one) and the single path's, bit for
    bit, with two rules on one term (merged by the aggregation) and an ``or`` rule."""
    import dataclasses

    terms = (Term("r", "ramp", (0.0, 4.0)), Term("f", "ramp", (3.5, 0.5)),
             Term("s", "sigmoid", (2.0, -3.0)), Term("ss", "s_shape", (0.5, 3.0)),
             Term("zs", "z_shape", (1.0, 3.5)), Term("c", "concave", (1.0, 3.0)),
             Term("a", "arc", (4.0, 0.0)), Term("ls", "left_shoulder", (1.0, 2.0)),
             Term("rs", "right_shoulder", (2.0, 3.0)))
    premises = (Atom("x1", "up"), Atom("x1", "down"), Atom("x2", "up"), Atom("x2", "down"))
    rules = [rule(premises[k % 4], ("y", t.name)) for k, t in enumerate(terms)]
    rules += [rule(Atom("x2", "up"), ("y", "r"), weight=0.5),
              rule(Or((Atom("x1", "down"), Atom("x2", "up"))), ("y", "c"), weight=0.3)]
    system = behaviour([unit("x1"), unit("x2")], [output(terms=terms, method="tsukamoto", points=None)],
                       rules, aggregation=aggregation)
    tables = compile_behaviour(system)
    assert tables.one_sample.dense_weighted
    sparse = dataclasses.replace(tables, one_sample=dataclasses.replace(tables.one_sample,
                                                                        dense_weighted=False))
    x = np.concatenate([np.random.default_rng(15).uniform(0, 1, (2_000, 2)), [[0, 0], [1, 1], [0, 1]]])
    batch = evaluate(tables, x).outputs
    assert np.isfinite(batch[:-2]).all()  # x2 = 1 fires the sigmoid fully: fuzzylite's -inf
    np.testing.assert_array_equal(batch, evaluate(sparse, x).outputs)
    picked = np.r_[:300, len(x) - 3:len(x)]
    np.testing.assert_array_equal(batch[picked], np.array([infer_one(tables, x[k]) for k in picked]))


def test_the_engine_takes_a_dict_of_arrays_and_gives_each_row_s_single_result() -> None:
    from fuzzyengine import InputError, compile_ruleset, load

    root = Path(__file__).resolve().parent.parent
    engine = compile_ruleset(load(root / "rulesets" / "examples" / "tipper.yaml"))
    service, food = np.array([0.0, 3.0, 7.5, 10.0]), np.array([9.0, 8.0, 2.0, 0.0])
    batched = engine.infer({"service": service, "food": food})
    singles = [engine.infer({"service": s, "food": f}) for s, f in zip(service, food, strict=True)]
    assert batched["tip"].shape == (4,)
    assert batched["tip"].tolist() == [s["tip"] for s in singles]
    broadcast = engine.infer({"service": service, "food": 8.0})["tip"]
    assert broadcast[1] == singles[1]["tip"] and broadcast.shape == (4,)
    with pytest.raises(InputError, match="missing food; unknown fod"):
        engine.infer({"service": service, "fod": food})


@pytest.mark.parametrize(("ruleset", "name"), [("rulesets/navigator/ruleset.yaml", "avoidance"),
                                               ("rulesets/cartpole/cartpole.yaml", "balance")])
def test_dense_firing_and_infer_fired_equal_the_sparse_path(ruleset: str, name: str) -> None:
    """The learner's dense strengths (of many rows, and of a few, whose memberships come from
    the scalar twins) equal firing().dense(), and outputs from them equal infer_one, bit for
    bit (inputs inside and outside the universes)."""
    from fuzzyengine.config.validation import load
    from fuzzyengine.inference.evaluation import apply_range_policy, dense_firing, firing, infer_fired

    model = load(Path(__file__).resolve().parent.parent / ruleset).behaviour(name)
    assert model is not None
    tables = compile_behaviour(model)
    low, high = tables.inputs.universes[:, 0], tables.inputs.universes[:, 1]
    rng = np.random.default_rng(0)
    x = rng.uniform(low - 0.1 * (high - low), high + 0.1 * (high - low), (200, len(low)))
    clamped = apply_range_policy(tables, x)
    mu = dense_firing(tables, clamped)
    np.testing.assert_array_equal(mu, firing(tables, clamped).dense())
    assert tables.one_sample.exact_scalars  # so a few rows' memberships come from plain Python
    few = np.concatenate([dense_firing(tables, clamped[k:k + 3]) for k in range(0, len(x), 3)])
    np.testing.assert_array_equal(few, mu)
    centres = np.array(tables.consequents.centres) + rng.uniform(-0.05, 0.05,
                                                                 tables.consequents.centres.shape)
    for k in range(len(x)):
        np.testing.assert_array_equal(infer_fired(tables, x[k], mu[k], centres),
                                      infer_one(tables, x[k], centres))


def test_an_empty_batch_gives_no_rows_on_every_path() -> None:
    """(0, I) inputs give (0, O) outputs and no firings: dense weighted outputs (plain-Python
    memberships are taken for a few rows, never for none), Tsukamoto's, grids, and the dict of
    empty arrays."""
    ts = takagi_sugeno("weighted_average")
    tsukamoto = behaviour([unit("x")], [output(terms=(Term("a", "ramp", (0.0, 1.0)),),
                                               method="tsukamoto", points=None)],
                          [rule(Atom("x", "up"), ("y", "a"))])
    for system in (ts, tsukamoto, weighted_mix("max")):
        tables = compile_behaviour(system)
        empty = np.zeros((0, len(tables.input_names)))
        assert infer_batch(tables, empty).shape == (0, len(tables.outputs))
        got = evaluate(tables, empty)
        assert got.outputs.shape == (0, len(tables.outputs)) and got.strengths.shape[0] == 0
