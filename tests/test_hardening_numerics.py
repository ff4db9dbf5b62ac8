"""Numerical edge cases, each under its declared policy, with numpy's warnings as errors.

NaN and infinite inputs, inputs far outside universes, zero-width terms, nothing firing and
extreme parameters: every case gives a number, or InputError / NoRuleFiredError / ConfigError
with a message saying why, and no RuntimeWarning leaks from numpy (``filterwarnings("error")``
makes any warning fail the test, unless a test expects it).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.config.validation import load, validate
from fuzzyengine.errors import InputError, NoRuleFiredError
from fuzzyengine.fuzzy.defuzzifiers import bisector
from fuzzyengine.fuzzy.shapes import SHAPES, membership
from fuzzyengine.inference.engine import Engine, compile_ruleset
from fuzzyengine.inference.evaluation import evaluate
from fuzzyengine.limits import MAX_MAGNITUDE

pytestmark = pytest.mark.filterwarnings("error")

INF = math.inf
EXTREME_INPUTS = [math.nan, INF, -INF, 1e300, -1e300, 1.7976931348623157e308, 5e-324, -0.0]


def engine(tmp_path: Path, *args: str, **kwargs: str) -> Engine:
    """A one-input ruleset (see :func:`write`), validated clean and compiled."""
    path = write(tmp_path, *args, **kwargs)
    assert [d for d in validate(path) if d.severity == "error"] == []
    return compile_ruleset(load(path))


def write(tmp_path: Path, terms: str, outputs: str = "", policy: str = "clamp",
          rules: str = "if x is a then y is s", kind: str = "mamdani",
          universe: str = "[0, 1]") -> Path:
    """A ruleset of input x with ``terms`` and (by default) output y written to a file."""
    outputs = outputs or ("      y:\n        universe: [0, 1]\n"
                          "        terms: {s: {shape: triangle, params: [0, 0.5, 1]}}\n"
                          "        no_rule_fired: {action: default, value: 0.125}\n")
    path = tmp_path / "r.yaml"
    path.write_text(f"kind: ruleset\nname: n\nbehaviours:\n  b:\n    kind: {kind}\n"
                    f"    inputs:\n      x:\n        universe: {universe}\n        terms: {terms}\n"
                    f"    outputs:\n{outputs}    out_of_range: {{action: {policy}}}\n"
                    f"    rules: '{rules}'\n", encoding="utf-8")
    return path


def both(e: Engine, x: float) -> float:
    """The output by the single-sample path and by the batch path, which must agree."""
    one = float(e.infer(np.array([x]))[0])
    batch = float(e.infer(np.array([[x]]))[0, 0])
    assert one == batch or (math.isnan(one) and math.isnan(batch))
    return one


# --- every shape at extreme inputs -------------------------------------------------------------

SHAPE_CASES = [
    ("triangle", (0, 0.5, 1)), ("triangle", (0.5, 0.5, 0.5)), ("triangle", (0, 5e-324, 1e-323)),
    ("trapezoid", (-INF, -INF, 0, 1)), ("trapezoid", (0, 1, INF, INF)), ("trapezoid", (0, 0, 0, 0)),
    ("left_shoulder", (0, 5e-324)), ("right_shoulder", (-1e150, 1e150)),
    ("gaussian", (0, 1e-300)), ("gaussian", (0, 1e150)), ("gaussian", (1e150, 1)),
    ("bell", (0, 1e-300, 1e150)), ("bell", (0, 1, -2)), ("bell", (0, 1, 0)), ("bell", (0, -1, 1)),
    ("sigmoid", (0, 1e150)), ("sigmoid", (0, 0)), ("sigmoid", (0, -1e-300)),
    ("ramp", (1, 0)), ("ramp", (0, 5e-324)), ("rectangle", (0.5, 0.5)), ("singleton", (0,)),
]


@pytest.mark.parametrize(("shape", "params"), SHAPE_CASES, ids=[f"{s}{p}" for s, p in SHAPE_CASES])
def test_memberships_stay_in_0_to_the_height_at_extreme_inputs(shape: str, params: tuple[float, ...]
                                                              ) -> None:
    xs = np.array([*EXTREME_INPUTS, *params, 0.0, 0.25, 1.0, -1.0])
    xs = xs[np.isfinite(xs) | np.isinf(xs) | np.isnan(xs)]
    mu = membership(shape, xs, [params], [0.75])[:, 0]
    scalar = SHAPES[shape].scalar
    assert scalar is not None
    for x, m in zip(xs, mu, strict=True):
        if math.isnan(x):
            assert math.isnan(m) and math.isnan(scalar(x, params, 0.75))
            continue
        assert 0.0 <= m <= 0.75, (x, m)
        assert scalar(float(x), params, 0.75) == pytest.approx(m, rel=1e-12, abs=1e-300)


def test_a_gaussian_narrower_than_any_float_gap_is_a_spike_not_nan() -> None:
    mu = membership("gaussian", [0.0, 1e-300, 0.1, INF], [(0.0, 1e-300)], [1.0])[:, 0]
    np.testing.assert_array_equal(mu, [1.0, math.exp(-0.5), 0.0, 0.0])


# --- inputs: NaN, infinities, far outside --------------------------------------------------

TRIANGLE = "{a: {shape: triangle, params: [0, 0.5, 1]}}"


def test_nan_inputs_are_refused_unless_evaluate(tmp_path: Path) -> None:
    for policy in ("clamp", "error"):
        e = engine(tmp_path, TRIANGLE, policy=policy)
        with pytest.raises(InputError, match=r"input 'x' is NaN \(row 0\); NaN inputs are only "
                                             "allowed with out_of_range: evaluate"):
            e.infer({"x": math.nan})
        with pytest.raises(InputError, match=r"\(row 2\)"):
            e.infer(np.array([[0.5], [0.2], [math.nan]]))
    evaluated = engine(tmp_path, TRIANGLE, policy="evaluate")
    assert both(evaluated, math.nan) == 0.125  # NaN memberships fire nothing: the default


@pytest.mark.parametrize("x", [INF, -INF, 1e300, -1e300, 1.7976931348623157e308])
def test_far_and_infinite_inputs_under_each_policy(x: float, tmp_path: Path) -> None:
    bound = 1.0 if x > 0 else 0.0
    clamped = engine(tmp_path, "{a: {shape: ramp, params: [0, 1]}}", policy="clamp")
    assert both(clamped, x) == both(clamped, bound)
    strict = engine(tmp_path, TRIANGLE, policy="error")
    with pytest.raises(InputError, match=re.escape(f"input 'x' = {x:g} is outside its universe "
                                                   "[0, 1] (row 0; out_of_range: error)")):
        strict.infer({"x": x})
    evaluated = engine(tmp_path, "{a: {shape: gaussian, params: [0.5, 0.2]}}", policy="evaluate")
    assert both(evaluated, x) == 0.125  # exp(-inf) = 0: nothing fires, the default applies


def test_evaluate_extrapolates_shoulders_to_infinity(tmp_path: Path) -> None:
    e = engine(tmp_path, "{a: {shape: right_shoulder, params: [0.2, 0.8]}}", policy="evaluate")
    assert both(e, INF) == pytest.approx(0.5, abs=1e-12)  # a = 1: the whole of s
    assert both(e, -INF) == 0.125


def test_takagi_sugeno_outputs_of_huge_inputs_do_not_warn(tmp_path: Path) -> None:
    outputs = ("      y:\n        universe: [-1, 1]\n"
               "        terms: {s: {shape: linear, coefficients: {x: 1e150}, constant: 0}}\n"
               "        no_rule_fired: {action: default, value: 0}\n")
    e = engine(tmp_path, "{a: {shape: sigmoid, params: [0, 1]}}", outputs, policy="evaluate",
               kind="takagi_sugeno")
    assert both(e, 1e300) == INF  # 1e150 * 1e300 overflows, as written: the declared policy
    assert both(e, 1.0) == pytest.approx(1e150)


# --- zero-width terms ---------------------------------------------------------------------

def test_zero_width_input_terms_fire_only_at_their_point(tmp_path: Path) -> None:
    for terms in ("{a: {shape: triangle, params: [0.5, 0.5, 0.5]}}",
                  "{a: {shape: rectangle, params: [0.5, 0.5]}}",
                  "{a: {shape: trapezoid, params: [0.5, 0.5, 0.5, 0.5]}}"):
        e = engine(tmp_path, terms)
        assert both(e, 0.5) == pytest.approx(0.5, abs=1e-12)
        assert both(e, np.nextafter(0.5, 1)) == 0.125


def test_zero_width_output_sets_are_sampled_on_a_point_or_refused(tmp_path: Path) -> None:
    spike = ("      y:\n        universe: [0, 1]\n"
             "        terms: {{s: {{shape: rectangle, params: [{at}, {at}]}}}}\n"
             "        defuzzifier: {{method: {method}}}\n"
             "        no_rule_fired: {{action: default, value: 0.125}}\n")
    for method in ("centroid, points: 101", "bisector, points: 101", "mean_of_maximum, points: 11"):
        e = engine(tmp_path, TRIANGLE, spike.format(at=0.5, method=method))
        assert both(e, 0.25) == pytest.approx(0.5, abs=1e-12), method
    for at, method, message in [
            (0.305, "centroid, points: 101", "term 's' of 'y' is 0 on the 101 points centroid "
                                             "samples (spacing 0.01)"),
            (0.5, "centroid_exact", "term 's' of 'y' has zero width, so no area for "
                                    "centroid_exact")]:
        path = write(tmp_path, TRIANGLE, spike.format(at=at, method=method))
        (problem,) = [d for d in validate(path) if d.severity == "error"]
        assert problem.code == "E311" and problem.message.startswith(message)


def test_the_bisector_of_a_spike_is_the_spike() -> None:
    grid = np.linspace(0, 1, 11)
    mu = np.zeros((2, 11))
    mu[0, 3] = 0.5  # fuzzylite's rule: every gap is 1/2, the mean of the grid (0.5)
    mu[1, 3:6] = 1.0
    np.testing.assert_array_equal(bisector(grid, mu), [grid[3], grid[4]])


# --- nothing fires ------------------------------------------------------------------------

GAPPED = ("{a: {shape: triangle, params: [0, 0.2, 0.4]}, "
          "c: {shape: triangle, params: [0.6, 0.8, 1]}}")
TWO_RULES = "if x is a then y is s if x is c then y is s"


def _no_fire(tmp_path: Path, policy: str) -> Engine:
    outputs = ("      y:\n        universe: [0, 1]\n"
               "        terms: {s: {shape: triangle, params: [0, 0.5, 1]}}\n"
               f"        no_rule_fired: {policy}\n")
    return engine(tmp_path, GAPPED, outputs, rules=TWO_RULES)


def test_nothing_firing_follows_the_declared_policy(tmp_path: Path) -> None:
    assert both(_no_fire(tmp_path, "{action: default, value: 0.25}"), 0.5) == 0.25
    assert math.isnan(both(_no_fire(tmp_path, "{action: default, value: .nan}"), 0.5))
    warned = _no_fire(tmp_path, "{action: default, value: 0.25, warn: true}")
    with pytest.warns(UserWarning, match=r"no rule fired for output 'y' at inputs x=0.5 "
                                         r"\(1 of 2 evaluation\(s\)\); using its declared default"):
        np.testing.assert_allclose(evaluate(warned.behaviour(), [[0.5], [0.2]]).outputs,
                                   [[0.25], [0.5]], atol=1e-12)
    text = (tmp_path / "r.yaml").read_text(encoding="utf-8")
    (tmp_path / "r.yaml").write_text(text.replace("{action: default, value: 0.25, warn: true}",
                                                  "{action: error}"), encoding="utf-8")
    assert [d.message for d in validate(tmp_path / "r.yaml") if d.severity == "error"] == [
        f"no rule of behaviour 'b' can fire when x {where}" for where in ("= 0", "in [0.4, 0.6]",
                                                                         "= 1")]


def test_no_rule_fired_error_where_validation_cannot_see_it(tmp_path: Path) -> None:
    # The coverage analysis ignores the activation threshold (it never gives a false alarm),
    # so at x = 0.5, where both terms are 0.5 < 0.6, nothing fires: the declared error.
    outputs = ("      y:\n        universe: [0, 1]\n"
               "        terms: {s: {shape: triangle, params: [0, 0.5, 1]}}\n"
               "        no_rule_fired: {action: error}\n")
    terms = ("{a: {shape: left_shoulder, params: [0, 1]}, "
             "c: {shape: right_shoulder, params: [0, 1]}}")
    rules = "if x is a then y is s if x is c then y is s"
    for policy, x in (("clamp", 0.5), ("evaluate", math.nan)):
        path = write(tmp_path, terms, outputs, policy=policy, rules=rules)
        path.write_text(path.read_text(encoding="utf-8").replace(
            "    rules:", "    operators: {activation_threshold: 0.6}\n    rules:"),
            encoding="utf-8")
        assert [d for d in validate(path) if d.severity == "error"] == []
        e = compile_ruleset(load(path))
        assert both(e, 0.9) == pytest.approx(0.5, abs=1e-12)
        with pytest.raises(NoRuleFiredError, match=(
                rf"behaviour 'b': no rule fired for output 'y' at inputs x={x:g} \(1 of 2 "
                r"evaluation\(s\); no_rule_fired: error\)")):
            e.infer(np.array([[0.9], [x]]))


# --- extreme parameters -------------------------------------------------------------------

def test_numbers_beyond_the_declared_magnitude_are_config_errors(tmp_path: Path) -> None:
    big = f"{MAX_MAGNITUDE * 10:.1e}"
    path = tmp_path / "r.yaml"
    path.write_text(f"""kind: ruleset
name: big
behaviours:
  b:
    kind: takagi_sugeno
    inputs:
      x:
        universe: [-{big}, 1]
        terms: {{a: {{shape: gaussian, params: [0, {big}]}}}}
      z:
        universe: [0, 1]
        terms: {{a: {{shape: triangle, params: [0, 0.5, 1]}}}}
    outputs:
      y:
        universe: [0, 1]
        terms: {{s: {{shape: linear, coefficients: {{z: {big}}}, constant: 0}}}}
        no_rule_fired: {{action: default, value: 0}}
    rules: 'if z is a then y is s'
""", encoding="utf-8")
    assert [(d.code, d.message) for d in validate(path) if d.severity == "error"] == [
        ("E301", "the universe of 'x' must lie within +-1e+150; found [-1e+151, 1]"),
        ("E308", "the coefficients of term 's' of 'y' must be finite numbers within +-1e+150")]
    text = path.read_text(encoding="utf-8").replace(f"[-{big}, 1]", "[-1, 1]")
    path.write_text(text, encoding="utf-8")
    assert [(d.code, d.message) for d in validate(path) if d.severity == "error"] == [
        ("E302", "term 'a' of 'x': gaussian parameters must lie within +-1e+150; found "
                 "[0, 1e+151]"),
        ("E308", "the coefficients of term 's' of 'y' must be finite numbers within +-1e+150")]


@pytest.mark.parametrize(("terms", "universe"), [
    ("{a: {shape: gaussian, params: [0.5, 1e-300]}}", "[0, 1]"),
    ("{a: {shape: bell, params: [0.5, 1e-300, 1e150]}}", "[0, 1]"),
    ("{a: {shape: sigmoid, params: [0.5, 1e150]}}", "[0, 1]"),
    ("{a: {shape: triangle, params: [-1e150, 0, 1e150]}}", "[-1e150, 1e150]"),
    ("{a: {shape: triangle, params: [0, 1e-300, 2e-300]}}", "[0, 2e-300]"),
    ("{a: {shape: trapezoid, params: [-.inf, -.inf, 0, 5e-324]}}", "[-1, 1]"),
], ids=["gaussian-tiny-sigma", "bell-tiny-width", "sigmoid-steep", "huge-universe",
        "tiny-universe", "subnormal-side"])
def test_extreme_but_declared_parameters_infer_finite_values_in_the_universe(
        terms: str, universe: str, tmp_path: Path) -> None:
    e = engine(tmp_path, terms, universe=universe)
    low, high = e.behaviour().inputs.universes[0]
    xs = np.concatenate([np.linspace(low, high, 41), [0.5, 0.0, 5e-324, 1e-300]])
    xs = xs[(xs >= low) & (xs <= high)]
    outputs = e.infer(xs[:, None])[:, 0]
    assert np.isfinite(outputs).all() and ((outputs >= 0) & (outputs <= 1)).all()
    np.testing.assert_array_equal(outputs, [both(e, float(x)) for x in xs])
