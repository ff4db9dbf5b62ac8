"""Tests of the expression language of signals and selectors.

Precedence, vectorised evaluation, prev(), where-reductions, the paper's eqs. 17, 18, 27 and 28
on hand-made numbers, and the exact words of the error messages.
"""

from __future__ import annotations

import io
import math
import tokenize
import warnings
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from fuzzyengine.errors import ConfigError, InputError, Location
from fuzzyengine.expressions import check as expressions_check
from fuzzyengine.expressions import evaluation as expressions_eval
from fuzzyengine.expressions import expression as expressions
from fuzzyengine.expressions import syntax as expressions_syntax
from fuzzyengine.expressions.expression import check_names, parse_expression


def value(text: str, **env: object) -> object:
    return parse_expression(text).evaluate(env).tolist()


@pytest.mark.parametrize(("text", "expected"), [
    ("1 + 2 * 3", 7.0), ("(1 + 2) * 3", 9.0), ("1 - 2 - 3", -4.0), ("8 / 4 / 2", 1.0),
    ("2^3^2", 512.0), ("-2^2", -4.0), ("2^-1", 0.5), ("2 * 3^2", 18.0), ("- -2", 2.0),
    ("1e-3 * 1000", 1.0), (".5 + 1.5e1", 15.5), ("12 / 3 * 2", 8.0),
    ("1 + 1 == 2", True), ("1 < 2 or 1 < 2 and 2 < 1", True), ("not 1 < 2 or 1 < 2", True),
    ("not (1 < 2 or 1 < 2)", False), ("1 + 1 when 1 < 2 else 0", 2.0),
    ("1 when 2 < 1 else 2 when 1 < 2 else 3", 2.0), ("5 when 2 < 1", 0.0),
    ("pi / 4", math.pi / 4), ("-inf < -1e300", True), ("1 / 0", math.inf),
], ids=lambda x: str(x))
def test_precedence_and_associativity(text: str, expected: object) -> None:
    assert value(text) == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("min(3, 1, 2)", 1.0), ("max(3, 1, 2)", 3.0), ("clip(5, 0, 2)", 2.0), ("clip(-1, 0, 2)", 0.0),
    ("atan2(1, -1)", 3 * math.pi / 4), ("sign(-2)", -1.0), ("floor(-1.5)", -2.0),
    ("ceil(1.2)", 2.0), ("abs(-3)", 3.0), ("sqrt(16)", 4.0), ("exp(0)", 1.0), ("log(1)", 0.0),
    ("sin(0) + cos(0) + tan(0)", 1.0), ("sqrt(-1) == sqrt(-1)", False),
])
def test_functions(text: str, expected: float) -> None:
    assert value(text) == pytest.approx(expected)


def test_unary_minus_binds_looser_than_power_on_variables() -> None:
    assert value("-x^2", x=np.array([3.0, -2.0])) == [-9.0, -4.0]


def test_vectorised_when_with_both_branches_computed_quietly() -> None:
    x = np.array([-2.0, 0.0, 0.5, 3.0])
    expr = parse_expression("x^2 - 1 when x > 0 else 1 / x")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 1/0 in the unselected branch must not warn
        result = expr.evaluate({"x": x})
    assert result.tolist() == [-0.5, math.inf, -0.75, 8.0]
    assert result.dtype == np.float64


def test_conditions_evaluate_to_bool_arrays() -> None:
    expr = parse_expression("x > 1 and not x > 3")
    assert expr.kind == "boolean"
    assert expr.evaluate({"x": np.array([0, 2, 4])}).tolist() == [False, True, False]


def test_names_uses_prev_and_equality_ignore_positions() -> None:
    expr = parse_expression("abs(prev(psi)) - abs(psi) + R * pi")
    assert expr.names == {"psi", "R"} and expr.uses_prev == {"psi"}
    assert parse_expression("1+x").root == parse_expression("1 +\n   x").root


def test_eq17_avoidance_failure_signal() -> None:
    expr = parse_expression("-1.0 when min(d1, d2, d3, d4, d5) < R * (1 + eps) else 0")
    d = np.array([[0.5, 0.9, 0.37, 1.0, 0.7],     # closest 0.37 < R (1 + eps) = 0.375: failure
                  [0.375, 0.5, 0.5, 0.5, 0.5],    # exactly 0.375: no failure (strict <)
                  [0.4, 0.4, 0.4, 0.4, 0.4]])
    env = {f"d{i + 1}": d[:, i] for i in range(5)} | {"R": 0.25, "eps": 0.5}
    assert expr.evaluate(env).tolist() == [-1.0, 0.0, 0.0]


def test_eq18_goal_signals_read_prev() -> None:
    shrinking = parse_expression("1 when abs(prev(psi)) - abs(psi) > 0 else 0")
    now, before = np.array([0.1, -0.5, 0.3]), np.array([-0.2, 0.4, 0.3])
    assert shrinking.evaluate({"psi": now}, {"psi": before}).tolist() == [1.0, 0.0, 0.0]
    small = parse_expression("1 when abs(psi) < pi / 8 else 0")  # pi / 8 = 0.3927
    assert small.evaluate({"psi": np.array([0.1, -0.5, 0.39, -0.4])}).tolist() == [1, 0, 1, 0]


EQ27 = ("sum(K_r * a_max * v * cos(phi) / max(2 * a_max * (e - R) - v^2 * cos(phi)^2, floor)"
        " where cos(phi) > 0 and e < e_max)")


def test_eq27_repulsive_potential_sums_selected_sensors() -> None:
    # Sensor terms by hand (K_r = 2, a_max = 0.5, R = 0.2, floor = 0.1, v = 1):
    #   phi 0,    e 0.7:  2*0.5*1*1 / max(0.5 - 1, 0.1)       = 10
    #   phi pi/3, e 0.45: 2*0.5*1*0.5 / max(0.25 - 0.25, 0.1) = 5
    #   phi pi:   cos < 0, left out;  e = 1.5 >= e_max: left out;  v = 0: every term 0.
    expr = parse_expression(EQ27, vectors=["e", "phi"])
    phi = np.tile([0.0, math.pi / 3, math.pi], (3, 1))  # N = K = 3: rows must pair with v
    env = {"K_r": 2.0, "a_max": 0.5, "R": 0.2, "floor": 0.1, "e_max": 1.0,
           "v": np.array([1.0, 0.0, 1.0]), "phi": phi,
           "e": np.array([[0.7, 0.45, 0.5], [0.7, 0.45, 0.5], [1.5, 0.45, 0.5]])}
    assert not expr.vector
    assert expr.evaluate(env) == pytest.approx([15.0, 0.0, 5.0])


def test_eq28_attractive_potential() -> None:
    expr = parse_expression("(sqrt(2 * v^2 * cos(psi)^2 + 4 * a_max * z) - v * cos(psi)) / a_max")
    env = {"v": np.array([1.0, 0.0, 2.0]), "psi": np.array([0.0, 1.0, math.pi / 2]),
           "z": np.array([1.0, 2.0, 0.5]), "a_max": 0.5}
    # (sqrt(2 + 2) - 1) / 0.5 = 2;  sqrt(4) / 0.5 = 4;  (sqrt(0 + 1) - 0) / 0.5 = 2
    assert expr.evaluate(env) == pytest.approx([2.0, 4.0, 2.0])


E = np.array([[0.2, 0.8, 1.5, 3.0],
              [2.0, 2.5, 1.0, 4.0]])


@pytest.mark.parametrize(("text", "expected"), [
    ("sum(e)", [5.5, 9.5]), ("sum(e where e < 1)", [1.0, 0.0]), ("count(e < 1)", [2.0, 0.0]),
    ("sum(1 where e >= 1)", [2.0, 4.0]), ("count(e > 1 where e < 3)", [1.0, 2.0]),
    ("min_over(e where e > 0.5)", [0.8, 1.0]), ("max_over(e where e < 2)", [1.5, 1.0]),
    ("min_over(e where e > 3.5)", [math.inf, 4.0]), ("max_over(e where e < 0)", [-math.inf] * 2),
    ("any(e > 3.5)", [False, True]), ("all(e > 0.5 where e > 0.3)", [True, True]),
    ("all(e > 1 where e < 0)", [True, True]), ("sum(e * v)", [11.0, 0.0]),
    ("sum(e where e > v)", [3.0, 9.5]), ("sum(e where e < 1) / count(e < 1)", [0.5, math.nan]),
])
def test_where_reductions(text: str, expected: list[float]) -> None:
    env = {"e": E, "v": np.array([2.0, 0.0])}
    result = parse_expression(text, vectors=["e"]).evaluate(env)
    assert result == pytest.approx(expected, nan_ok=True)


def test_elementwise_with_a_vector_gives_a_vector() -> None:
    expr = parse_expression("min(e, v)", vectors=["e"])
    assert expr.vector
    assert expr.evaluate({"e": E, "v": np.array([1.0, 3.0])}).tolist() == [
        [0.2, 0.8, 1.0, 1.0], [2.0, 2.5, 1.0, 3.0]]


@pytest.mark.parametrize(("text", "env", "prev", "message"), [
    ("x + y", {"x": 1.0}, None, "'x + y' needs 'y', missing from the environment"),
    ("prev(x) - x", {"x": 1.0}, None,
     "'prev(x) - x' needs 'x', missing from the previous values"),
    ("sum(e)", {"e": np.ones(3)}, None, "in 'sum(e)': sum(...) reduces over the last axis of "
     "vectors of shape (N, K), but its argument has shape (3,)"),
    ("x + 1", {"x": np.ones((2, 3))}, None, "'x + 1' gave shape (2, 3), not (N,)"),
    ("x + y", {"x": np.ones(2), "y": np.ones(3)}, None,
     "cannot evaluate 'x + y' on inputs of shapes x: (2,), y: (3,)"),
])
def test_evaluation_errors(text: str, env: dict[str, object], prev: dict[str, object] | None,
                           message: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_expression(text, vectors=["e"]).evaluate(env, prev)
    assert str(caught.value).startswith(message)


def errors(text: str, **kwargs: object) -> str:
    with pytest.raises(ConfigError) as caught:
        parse_expression(text, **kwargs)  # type: ignore[arg-type]
    return str(caught.value)


GOLDEN = [
    ("2 * )", "<expression>:1:5: error[E480]: expected an expression after '*', found ')'\n"
     "    2 * )\n        ^"),
    ("min(a, b", "<expression>:1:9: error[E480]: expected ',', ')' or 'where' after 'b', found "
     "the end of the expression\n    min(a, b\n            ^"),
    ("a b", "<expression>:1:3: error[E480]: expected an operator or the end of the expression "
     "after 'a', found 'b'\n    a b\n      ^"),
    ("a < b < c", "<expression>:1:7: error[E480]: expected an operator or the end of the "
     "expression after 'b', found '<' (comparisons do not chain: write 'a < b and b < c')\n"
     "    a < b < c\n          ^"),
    ("x = 1", "<expression>:1:3: error[E480]: expected an operator or the end of the expression "
     "after 'x', found '=' (equality is written '==')\n    x = 1\n      ^"),
    ("2 ** 3", "<expression>:1:4: error[E480]: expected an expression after '*', found '*' "
     "(powers are written 'x^2')\n    2 ** 3\n       ^"),
    ("a when b when c", "<expression>:1:10: error[E480]: expected an operator, 'else' or the "
     "end of the expression after 'b', found 'when'\n    a when b when c\n             ^"),
    ("", "<expression>:1:1: error[E480]: expected an expression, found the end of the expression"),
    ("x +\n  * 2", "<expression>:2:3: error[E480]: expected an expression after '+', found '*'"
     "\n      * 2\n      ^"),
    ("cosh(x)", "<expression>:1:1: error[E481]: unknown function 'cosh'; did you mean 'cos'?"
     "\n    cosh(x)\n    ^"),
    ("min(e)", "<expression>:1:1: error[E482]: min takes at least 2 arguments, found 1 "
     "(to reduce over a vector, use min_over)\n    min(e)\n    ^"),
    ("abs(x, y)", "<expression>:1:1: error[E482]: abs takes 1 argument, found 2\n"
     "    abs(x, y)\n    ^"),
    ("clip(x, 1)", "<expression>:1:1: error[E482]: clip takes 3 arguments, found 2\n"
     "    clip(x, 1)\n    ^"),
    ("sum(e, x)", "<expression>:1:1: error[E482]: sum takes 1 argument (and an optional "
     "'where' test), found 2\n    sum(e, x)\n    ^"),
    ("a + (x < 1)", "<expression>:1:6: error[E483]: the right side of '+' must be a number, "
     "found a condition\n    a + (x < 1)\n         ^"),
    ("x < 1 and y", "<expression>:1:11: error[E483]: the right side of 'and' must be a "
     "condition, found a number\n    x < 1 and y\n              ^"),
    ("1 when x else 0", "<expression>:1:8: error[E483]: the test after 'when' must be a "
     "condition, found a number\n    1 when x else 0\n           ^"),
    ("count(e)", "<expression>:1:7: error[E483]: the argument of count must be a condition, "
     "found a number\n    count(e)\n          ^"),
    ("prev(x + 1)", "<expression>:1:1: error[E484]: prev takes one variable name, e.g. "
     "prev(psi)\n    prev(x + 1)\n    ^"),
    ("abs(e where e > 0)", "<expression>:1:13: error[E484]: 'where' only goes in a reduction "
     "(sum, min_over, max_over, count, any, all); abs is elementwise\n"
     "    abs(e where e > 0)\n                ^"),
    ("sum(x where x > 0)", "<expression>:1:1: error[E486]: sum reduces over a vector, but its "
     "argument reads no vector variable (declared vectors: e)\n    sum(x where x > 0)\n    ^"),
]


@pytest.mark.parametrize(("text", "expected"), GOLDEN, ids=[g[0] or "empty" for g in GOLDEN])
def test_golden_parse_errors(text: str, expected: str) -> None:
    assert errors(text, vectors=["e"]) == expected


def test_every_problem_is_reported_in_one_error() -> None:
    with pytest.raises(ConfigError) as caught:
        parse_expression("abs(x, y) + (1 when x else 0) + -(x < 1)")
    codes = [(d.location.column, d.code) for d in caught.value.diagnostics]
    assert codes == [(1, "E482"), (21, "E483"), (35, "E483")]


def test_positions_are_placed_in_the_file() -> None:
    def locate(line: int, column: int) -> Location:  # the text starts at nav.yaml:12:11
        return Location("nav.yaml", 12, 10 + column) if line == 1 else Location("x", 0, 0)

    assert errors("1 + * 2", locate=locate) == (
        "nav.yaml:12:15: error[E480]: expected an expression after '+', found '*'\n"
        "              1 + * 2\n"
        "                  ^")


def test_check_names_suggests_and_rejects_prev_of_constants() -> None:
    expr = parse_expression("phii + prev(R) + Psi + foo + psi")
    rendered = [d.render().splitlines()[0] for d in check_names(expr, ["phi", "psi"], ["R"])]
    assert rendered == [
        "<expression>:1:1: error[E485]: unknown name 'phii'; did you mean 'phi'?",
        "<expression>:1:13: error[E484]: prev() reads an input's value at the previous step; "
        "'R' is a constant",
        "<expression>:1:18: error[E485]: unknown name 'Psi'; did you mean 'psi'?",
        "<expression>:1:24: error[E485]: unknown name 'foo'; the known names are R, phi, psi",
    ]
    assert check_names(expr, ["phii", "Psi", "foo", "psi"], ["R"])[0].code == "E484"
    assert check_names(parse_expression("x + y"), ["x", "y"], []) == []


def test_eq17_evaluation_is_compiled_not_parsed_per_call(
        count_calls: Callable[..., Any]) -> None:
    """Evaluating runs the closures compiled once by parse_expression: nothing is parsed,
    checked or compiled per call, and the calls made do not grow with the batch (numpy does
    the per-sample work).  Counted, not timed: the count does not depend on the machine."""
    text = "-1.0 when min(d1, d2, d3, d4, d5) < R * (1 + eps) else 0"
    expressions._compiled_text.cache_clear()  # a text is compiled once per process: count it
    expr, parsing = count_calls(lambda: parse_expression(text))
    per_call = set()
    rng = np.random.default_rng(17)
    for samples in (256, 4096):
        env = {f"d{i}": rng.uniform(0.0, 1.0, samples) for i in range(1, 6)} | {
            "R": 0.2, "eps": 0.1}
        value, work = count_calls(lambda env=env: expr.evaluate(env))
        nearest = np.min([env[f"d{i}"] for i in range(1, 6)], axis=0)
        assert np.array_equal(value, np.where(nearest < 0.2 * (1 + 0.1), -1.0, 0.0))
        assert not {f for f in work.files if "lark" in Path(f).parts
                    or f in (expressions_syntax.__file__, expressions_check.__file__)}
        assert not {c.co_name for c in work.functions} & {"_compile", "build_evaluator"}
        per_call.add(work.calls)
    (calls,) = per_call                      # the same for 256 and 4,096 samples
    assert calls < parsing.calls / 10        # one parse alone costs far more (34 vs 5,039)


@pytest.mark.parametrize("module", [expressions, expressions_eval])
def test_no_eval_or_exec(module: ModuleType) -> None:
    source = Path(str(module.__file__)).read_text(encoding="utf-8")
    names = {tok.string for tok in tokenize.generate_tokens(io.StringIO(source).readline)
             if tok.type == tokenize.NAME}
    assert not names & {"eval", "exec", "compile", "__import__"}


def test_a_text_compiled_once_is_still_placed_where_each_use_is() -> None:
    """The compilation of a text is shared (a selector included by many variants), its
    locations are not: each use reports at its own file and line."""
    def at(file: str) -> Callable[[int, int], Location]:
        return lambda line, column: Location(file, line + 10, column)

    for _ in range(2):
        for file in ("a.yaml", "b.yaml"):
            with pytest.raises(ConfigError) as caught:
                parse_expression("x + (y < 1)", at(file))
            (problem,) = caught.value.diagnostics
            assert (problem.code, problem.location.file, problem.location.line) == (
                "E483", file, 11)
    first, second = parse_expression("x * 2", at("a.yaml")), parse_expression("x * 2", at("b"))
    assert first.evaluator is second.evaluator and first.locate is not second.locate
