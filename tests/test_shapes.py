"""Membership shapes against hand-computed values, the scalar twins, NaN policy and checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyengine.model import SHAPES as DECLARED_SHAPES
from fuzzyengine.shapes import (SHAPES, check_params, check_rule_sets, membership,
                                rule_set_params, support)

# (shape, params, height, x, expected) -- the arithmetic is in the comment of each line.
CASES = [
    ("triangle", (0, 2, 4), 1.0, 1.0, 0.5),            # (1 - 0) / (2 - 0)
    ("triangle", (0, 2, 4), 1.0, 3.5, 0.25),           # (4 - 3.5) / (4 - 2)
    ("triangle", (0, 2, 4), 1.0, 2.0, 1.0),            # x == b
    ("triangle", (0, 2, 4), 1.0, -0.1, 0.0),           # outside [a, c]
    ("triangle", (0, 2, 4), 1.0, 4.0, 0.0),            # (4 - 4) / 2
    ("triangle", (2, 2, 4), 1.0, 2.0, 1.0),            # vertical left side: 1 at x == a == b
    ("triangle", (2, 2, 4), 1.0, 1.999, 0.0),          # left of the vertical side
    ("triangle", (0, 4, 4), 1.0, 4.0, 1.0),            # vertical right side
    ("triangle", (0, 2, 4), 0.5, 1.0, 0.25),           # height 0.5 * 0.5
    ("trapezoid", (0, 1, 3, 4), 1.0, 0.5, 0.5),        # (0.5 - 0) / (1 - 0)
    ("trapezoid", (0, 1, 3, 4), 1.0, 2.0, 1.0),        # on [b, c]
    ("trapezoid", (0, 1, 3, 4), 1.0, 3.75, 0.25),      # (4 - 3.75) / (4 - 3)
    ("trapezoid", (0, 1, 3, 4), 1.0, 4.5, 0.0),
    ("trapezoid", (-math.inf, -math.inf, 3, 4), 1.0, -1e9, 1.0),  # open left shoulder
    ("trapezoid", (-math.inf, -math.inf, 3, 4), 1.0, 3.5, 0.5),   # (4 - 3.5) / 1
    ("trapezoid", (0, 1, math.inf, math.inf), 1.0, 1e9, 1.0),     # open right shoulder
    ("left_shoulder", (1, 3), 1.0, 0.0, 1.0),          # x <= c
    ("left_shoulder", (1, 3), 1.0, 2.5, 0.25),         # (3 - 2.5) / (3 - 1)
    ("left_shoulder", (1, 3), 1.0, 3.0, 0.0),
    ("right_shoulder", (7, 9), 1.0, 8.5, 0.75),        # (8.5 - 7) / (9 - 7)
    ("right_shoulder", (7, 9), 1.0, 7.0, 0.0),
    ("right_shoulder", (7, 9), 1.0, 10.0, 1.0),
    ("gaussian", (5, 2), 1.0, 7.0, math.exp(-0.5)),    # exp(-(2^2) / (2 * 2^2))
    ("gaussian", (5, 2), 0.8, 5.0, 0.8),               # height at the mean
    ("bell", (0, 2, 1), 1.0, 2.0, 0.5),                # 1 / (1 + |2/2|^2)
    ("bell", (0, 2, 2), 1.0, 4.0, 1.0 / 17.0),         # 1 / (1 + 2^4)
    ("sigmoid", (0, 2), 1.0, 0.0, 0.5),                # 1 / (1 + e^0)
    ("sigmoid", (1, 1), 1.0, 1.0 + math.log(3), 0.75),  # 1 / (1 + 1/3)
    ("ramp", (2, 4), 1.0, 3.0, 0.5),                   # (3 - 2) / (4 - 2)
    ("ramp", (2, 4), 1.0, 2.0, 0.0),
    ("ramp", (2, 4), 1.0, 4.0, 1.0),
    ("ramp", (4, 2), 1.0, 2.5, 0.75),                  # mirrored: (4 - 2.5) / (4 - 2)
    ("ramp", (4, 2), 1.0, 1.0, 1.0),
    ("ramp", (4, 2), 1.0, 5.0, 0.0),
    ("rectangle", (1, 2), 1.0, 1.0, 1.0),              # closed interval
    ("rectangle", (1, 2), 1.0, 2.0, 1.0),
    ("rectangle", (1, 2), 1.0, 2.0001, 0.0),
    ("singleton", (3,), 1.0, 3.0, 1.0),
    ("singleton", (3,), 1.0, 3.1, 0.0),
]


@pytest.mark.parametrize(("shape", "params", "height", "x", "expected"), CASES,
                         ids=[f"{c[0]}{c[1]}@{c[3]}" for c in CASES])
def test_membership_matches_hand_computed(shape, params, height, x, expected):
    vector = membership(shape, np.array([x]), np.array([params]), np.array([height]))[0, 0]
    scalar = SHAPES[shape].scalar(x, params, height)
    assert vector == pytest.approx(expected, abs=1e-15)
    assert scalar == pytest.approx(expected, abs=1e-15)


MEMBERSHIP_SHAPES = [s for s in SHAPES.values() if not s.value]


@pytest.mark.parametrize("shape", MEMBERSHIP_SHAPES, ids=lambda s: s.name)
def test_scalar_twin_equals_kernel_everywhere(shape):
    params = {"triangle": (1, 2, 4), "trapezoid": (0, 1, 3, 5), "left_shoulder": (1, 3),
              "right_shoulder": (2, 4), "gaussian": (2, 1.5), "bell": (2, 1.5, 2),
              "sigmoid": (2, 3), "ramp": (4, 1), "rectangle": (1, 3), "singleton": (2,)}[shape.name]
    xs = np.concatenate([np.linspace(-1, 6, 701), params])
    vector = membership(shape.name, xs, np.array([params]), np.array([0.7]))[:, 0]
    scalar = np.array([shape.scalar(float(x), params, 0.7) for x in xs])
    np.testing.assert_allclose(vector, scalar, rtol=0, atol=1e-15)


@pytest.mark.parametrize("shape", MEMBERSHIP_SHAPES, ids=lambda s: s.name)
def test_nan_in_gives_nan_out(shape):
    params = np.zeros((1, len(shape.params))) + np.arange(len(shape.params)) + 1.0
    assert np.isnan(membership(shape.name, np.array([np.nan]), params, np.ones(1))[0, 0])
    assert math.isnan(shape.scalar(math.nan, tuple(params[0]), 1.0))


def test_kernel_evaluates_many_terms_at_once():
    # three triangles at x = 1.5: (1.5-0)/(2-0)=0.75, (1.5-1)/(2-1)=0.5, 0 (outside [2, 4])
    params = np.array([[0, 2, 4], [1, 2, 3], [2, 3, 4]], dtype=float)
    got = membership("triangle", np.array([1.5, 2.0]), params, np.ones(3))
    np.testing.assert_array_equal(got, [[0.75, 0.5, 0.0], [1.0, 1.0, 0.0]])


def test_takagi_sugeno_linear_and_constant():
    # linear 2*x1 - x2 + 3 at (1, 4): 2 - 4 + 3 = 1; constant 7 has zero coefficients
    params = np.array([[2.0, -1.0, 3.0], [0.0, 0.0, 7.0]])
    got = SHAPES["linear"].kernel(np.array([[1.0, 4.0]]), params, np.ones(2))
    np.testing.assert_array_equal(got, [[1.0, 7.0]])


def test_registry_matches_declared_names():
    assert set(SHAPES) == set(DECLARED_SHAPES)


@pytest.mark.parametrize(("shape", "params", "message"), [
    ("triangle", (1, 2), "triangle needs 3 parameters (a, b, c); found 2"),
    ("triangle", (3, 2, 1), "triangle needs a <= b <= c; found [3, 2, 1]"),
    ("left_shoulder", (3, 3), "left_shoulder needs c < d; found [3, 3]"),
    ("gaussian", (0, 0), "gaussian needs sigma > 0; found sigma = 0"),
    ("ramp", (2, 2), "ramp needs start != end; found [2, 2]"),
    ("bell", (0, 0, 1), "bell needs width != 0; found width = 0"),
    ("triangle", (0, 1, math.inf), "triangle parameters must be finite; found [0, 1, inf]"),
    ("trapezoid", (-math.inf, 0, 1, 2),
     "trapezoid may only be open as a = b = -inf or c = d = inf; found [-inf, 0, 1, 2]"),
    ("blob", (1,), "unknown shape 'blob'"),
])
def test_check_params_explains_the_problem(shape, params, message):
    problem = check_params(shape, params)
    assert problem is not None and problem.startswith(message)


def test_check_params_accepts_valid_and_open_trapezoids():
    assert check_params("trapezoid", (-math.inf, -math.inf, 1, 2)) is None
    assert check_params("trapezoid", (0, 1, math.inf, math.inf)) is None
    assert check_params("triangle", (1, 1, 2)) is None


def test_rule_sets_params_and_checks():
    np.testing.assert_array_equal(rule_set_params("triangle", np.array([1.0]), 0.5), [[0.5, 1.0, 1.5]])
    np.testing.assert_array_equal(rule_set_params("rectangle", np.array([1.0]), 0.5), [[0.5, 1.5]])
    assert check_rule_sets("trapezoid", 0.1).startswith("per-rule output sets must be one of")
    assert check_rule_sets("triangle", 0.0) == "rule_sets.half_width must be a positive number; found 0"
    assert check_rule_sets("triangle", 0.05) is None


def test_support_of_open_shapes():
    low, high = support("left_shoulder", np.array([[1.0, 3.0]]))
    assert (low[0], high[0]) == (-math.inf, 3.0)
    low, high = support("ramp", np.array([[4.0, 2.0]]))
    assert (low[0], high[0]) == (-math.inf, 4.0)
