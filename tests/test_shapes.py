"""Membership shapes against hand-computed values, the scalar twins, NaN policy and checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyengine.fuzzy.shapes import (
    SHAPES,
    check_params,
    check_rule_sets,
    membership,
    padded,
    rule_set_params,
    support,
    zones,
)
from fuzzyengine.model.declarations import SHAPES as DECLARED_SHAPES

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
    ("s_shape", (0, 4), 1.0, 1.0, 0.125),              # 2 (1/4)^2
    ("s_shape", (0, 4), 1.0, 2.0, 0.5),                # midpoint: 2 (2/4)^2
    ("s_shape", (0, 4), 1.0, 3.0, 0.875),              # 1 - 2 ((3-4)/4)^2
    ("s_shape", (0, 4), 1.0, 0.0, 0.0),
    ("s_shape", (0, 4), 1.0, 4.0, 1.0),
    ("z_shape", (0, 4), 1.0, 1.0, 0.875),              # 1 - 2 (1/4)^2
    ("z_shape", (0, 4), 1.0, 3.0, 0.125),              # 2 ((3-4)/4)^2
    ("z_shape", (0, 4), 1.0, -1.0, 1.0),
    ("z_shape", (0, 4), 1.0, 4.0, 0.0),
    ("pi_shape", (0, 2, 3, 5), 1.0, 1.0, 0.5),         # S(0, 2) at its midpoint, Z = 1
    ("pi_shape", (0, 2, 3, 5), 1.0, 2.5, 1.0),
    ("pi_shape", (0, 2, 3, 5), 0.5, 4.0, 0.25),        # 0.5 * Z(3, 5) at its midpoint 0.5
    ("spike", (0, 10), 1.0, 1.0, math.exp(-1.0)),      # exp(-|10/10 * 1|)
    ("cosine", (0, 2), 1.0, 0.5, 0.5),                 # (1 + cos(pi/2)) / 2
    ("cosine", (0, 2), 1.0, 0.0, 1.0),
    ("cosine", (0, 2), 1.0, 1.5, 0.0),                 # outside [-1, 1]
    ("concave", (0, 2), 1.0, 0.0, 0.5),                # (2 - 0) / (4 - 0 - 0)
    ("concave", (0, 2), 1.0, 1.0, 2 / 3),              # 2 / (4 - 1)
    ("concave", (0, 2), 1.0, 3.0, 1.0),
    ("concave", (2, 0), 1.0, 1.0, 2 / 3),              # decreasing: (2 - 0) / (2 - 0 + 1)
    ("concave", (2, 0), 1.0, -1.0, 1.0),
    ("semi_ellipse", (0, 4), 1.0, 1.0, math.sqrt(3) / 2),  # sqrt(2^2 - 1^2) / 2
    ("semi_ellipse", (0, 4), 1.0, 2.0, 1.0),
    ("semi_ellipse", (0, 4), 1.0, 0.0, 0.0),
    ("semi_ellipse", (0, 4), 1.0, 5.0, 0.0),
    ("arc", (0, 2), 1.0, 1.0, math.sqrt(3) / 2),       # sqrt(2^2 - (1-2)^2) / 2
    ("arc", (0, 2), 1.0, 0.0, 0.0),
    ("arc", (0, 2), 1.0, 3.0, 1.0),                    # beyond the end
    ("arc", (2, 0), 1.0, 1.0, math.sqrt(3) / 2),       # mirrored
    ("arc", (2, 0), 1.0, -1.0, 1.0),
    ("arc", (2, 0), 1.0, 3.0, 0.0),
    ("sigmoid_difference", (0, 2, 2, 1), 1.0, 0.5, math.tanh(0.5)),  # 1/(1+e^-1) - 1/(1+e)
    ("sigmoid_product", (0, 2, -2, 1), 1.0, 0.5, 1 / (1 + math.exp(-1)) ** 2),
    ("gaussian_product", (1, 1, 2, 0.5), 1.0, 1.5, 1.0),  # between the means
    ("gaussian_product", (1, 1, 2, 0.5), 1.0, 0.0, math.exp(-0.5)),
    ("gaussian_product", (1, 1, 2, 0.5), 1.0, 3.0, math.exp(-2.0)),  # exp(-(1/0.5)^2 / 2)
    ("binary", (1, math.inf), 1.0, 1.0, 1.0),          # x >= start
    ("binary", (1, math.inf), 1.0, 0.9, 0.0),
    ("binary", (1, -math.inf), 0.5, 0.9, 0.5),         # x <= start, times the height
    ("binary", (1, -math.inf), 1.0, 1.1, 0.0),
    ("discrete", (0, 0, 1, 1, 3, 0.5), 1.0, 0.25, 0.25),  # (0.25 - 0) / (1 - 0)
    ("discrete", (0, 0, 1, 1, 3, 0.5), 1.0, 2.0, 0.75),   # 1 + (0.5 - 1)(2 - 1)/(3 - 1)
    ("discrete", (0, 0, 1, 1, 3, 0.5), 0.8, 5.0, 0.4),    # after the last point: 0.8 * 0.5
    ("discrete", (0, 0.2, 1, 1), 1.0, -1.0, 0.2),         # before the first point: y1
]


@pytest.mark.parametrize(("shape", "params", "height", "x", "expected"), CASES,
                         ids=[f"{c[0]}{c[1]}@{c[3]}" for c in CASES])
def test_membership_matches_hand_computed(shape, params, height, x, expected):
    vector = membership(shape, np.array([x]), np.array([params]), np.array([height]))[0, 0]
    scalar = SHAPES[shape].scalar(x, params, height)
    assert vector == pytest.approx(expected, abs=1e-15)
    assert scalar == pytest.approx(expected, abs=1e-15)


MEMBERSHIP_SHAPES = [s for s in SHAPES.values() if not s.value]
CURVE_PARAMS = {"s_shape": (1, 4), "z_shape": (1, 4), "pi_shape": (0, 2, 3, 5),
                "spike": (2, 3), "cosine": (2, 3), "concave": (4, 1), "semi_ellipse": (1, 4),
                "arc": (4, 1), "sigmoid_difference": (1, 4, 3, 4), "sigmoid_product": (1, 4, -3, 4),
                "gaussian_product": (2, 0.5, 3, 1), "binary": (2, -math.inf),
                "discrete": (0, 0, 1, 1, 2, 1, 3, 0.2, 4, 0)}
"""Valid parameters of fuzzylite's further shapes (some mirrored, to test both ways)."""


@pytest.mark.parametrize("shape", MEMBERSHIP_SHAPES, ids=lambda s: s.name)
def test_scalar_twin_equals_kernel_everywhere(shape):
    params = {"triangle": (1, 2, 4), "trapezoid": (0, 1, 3, 5), "left_shoulder": (1, 3),
              "right_shoulder": (2, 4), "gaussian": (2, 1.5), "bell": (2, 1.5, 2),
              "sigmoid": (2, 3), "ramp": (4, 1), "rectangle": (1, 3), "singleton": (2,),
              **CURVE_PARAMS}[shape.name]
    xs = np.concatenate([np.linspace(-1, 6, 701), params])
    vector = membership(shape.name, xs, np.array([params]), np.array([0.7]))[:, 0]
    scalar = np.array([shape.scalar(float(x), params, 0.7) for x in xs])
    np.testing.assert_allclose(vector, scalar, rtol=0, atol=1e-15)


@pytest.mark.parametrize(("shape", "arity", "flat"), [("triangle", 3, ()), ("trapezoid", 4, (1,)),
                                                      ("left_shoulder", 2, ()), ("right_shoulder", 2, ()),
                                                      ("ramp", 2, ())])
def test_piecewise_linear_kernels_equal_their_scalar_twins_bit_for_bit(shape, arity, flat):
    """The kernels clip the lesser side where the points are ordered and take the branches
    where they are not (equal points: vertical sides); both give the scalar twins' branches'
    numbers exactly (single == batch rests on it), zeros' signs included, at and beside every
    point, at the infinities, for NaN, with and without a height; ramps rising and falling."""
    rng = np.random.default_rng(21)
    kernel, scalar = SHAPES[shape].kernel, SHAPES[shape].scalar
    for trial in range(60):
        params = np.sort(rng.uniform(-3, 3, arity) if trial % 2 else  # whole points: ties
                         rng.integers(-2, 3, arity).astype(float))
        if trial % 4 == 0 and 1 in flat:
            params[2] = params[1]  # a flat top: the ordered form still holds
        if shape == "ramp" and trial % 3:
            params = params[::-1].copy()  # falling
        near = np.concatenate([params, np.nextafter(params, np.inf), np.nextafter(params, -np.inf)])
        xs = np.concatenate([rng.uniform(-4, 4, 200), near, [np.inf, -np.inf, np.nan]])
        for height in (1.0, 0.7):
            got = kernel(xs[:, None], params[None, :], np.array([height]))[:, 0]
            want = np.array([scalar(float(x), tuple(params), height) for x in xs])
            np.testing.assert_array_equal(got, want, err_msg=f"{shape}{tuple(params)}")
            number = ~np.isnan(want)  # -0.0 == 0.0: the signs are compared apart
            np.testing.assert_array_equal(np.signbit(got[number]), np.signbit(want[number]))


def test_bell_and_sigmoid_in_place_give_their_formulas_bit_for_bit():
    """The kernels compute in place (and let a NaN input propagate where no slope is 0); the
    numbers are their formulas' written out in full, slopes of 0 included (h/2 and 1/2)."""
    rng = np.random.default_rng(22)
    xs = np.concatenate([rng.uniform(-6, 6, 500), [0.0, 1.0, -np.inf, np.inf, np.nan]])[:, None]
    for trial in range(20):
        c, w, s = rng.uniform(-3, 3), rng.uniform(0.2, 3), rng.choice([0.0, 0.5, 2.0, -1.0, 3.7])
        heights = np.array([1.0 if trial % 2 else 0.6, 0.9])
        bell = np.array([[c, w, s], [c + 1, w, 2.0]])
        with np.errstate(all="ignore"):
            want = 1.0 / (1.0 + np.power(np.abs((xs - bell[:, 0]) / bell[:, 1]), 2.0 * bell[:, 2]))
            want = np.where(np.isnan(xs), np.nan, want * heights)
        np.testing.assert_array_equal(SHAPES["bell"].kernel(xs, bell, heights), want)
        sigmoid = np.array([[c, s], [c - 1, -4.0]])
        with np.errstate(all="ignore"):
            want = 1.0 / (1.0 + np.exp(np.where(sigmoid[:, 1] == 0.0, 0.0,
                                                -sigmoid[:, 1] * (xs - sigmoid[:, 0]))))
            want = np.where(np.isnan(xs), np.nan, want * heights)
        np.testing.assert_array_equal(SHAPES["sigmoid"].kernel(xs, sigmoid, heights), want)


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


ZONE_CASES = [(s.name, p) for s in MEMBERSHIP_SHAPES for p in (
    {"triangle": (1, 2, 4), "trapezoid": (0, 1, 3, 5), "left_shoulder": (1, 3),
     "right_shoulder": (2, 4), "gaussian": (2, 1.5), "bell": (2, 1.5, 2), "sigmoid": (2, 3),
     "ramp": (4, 1), "rectangle": (1, 3), "singleton": (2,), **CURVE_PARAMS}[s.name],)] + [
    ("ramp", (1, 4)), ("concave", (1, 4)), ("arc", (1, 4)), ("binary", (2, math.inf)),
    ("gaussian_product", (3, 0.5, 2, 1)), ("discrete", (0, 1, 1, 1, 2, 0)),
    ("discrete", (0, 0, 1, 1, 2, 0.5, 3, 1, 4, 0)), ("discrete", (1, 0.5, 2, 0.5))]


@pytest.mark.parametrize(("shape", "params"), ZONE_CASES, ids=[f"{s}{p}" for s, p in ZONE_CASES])
def test_zones_bound_the_kernel(shape, params):
    """Where a membership is > 0 lies in the support; inside the core it is 1 (coverage
    analysis relies on both: no false alarm)."""
    support_, core = zones(shape, params)
    xs = np.concatenate([np.linspace(-2, 7, 901), params])
    xs = xs[np.isfinite(xs)]
    mu = membership(shape, xs, np.array([params]), np.ones(1))[:, 0]

    def inside(interval, x):
        low, high, low_closed, high_closed = interval
        return (low < x < high) or (x == low and low_closed) or (x == high and high_closed)

    assert all(inside(support_, x) for x, m in zip(xs, mu, strict=True) if m > 0)
    if core is not None:
        assert all(m == pytest.approx(1.0, abs=1e-12) for x, m in zip(xs, mu, strict=True) if inside(core, x))
    assert zones(shape, params, height=0.5)[1] is None  # below full height nothing is 1


@pytest.mark.parametrize(("shape", "params", "message"), [
    ("s_shape", (2, 1), "s_shape needs start < end; found [2, 1]"),
    ("pi_shape", (0, 2, 1, 3), "pi_shape needs bottom_left < top_left <= top_right < bottom_right"),
    ("spike", (0, 0), "spike needs width > 0; found width = 0"),
    ("concave", (1, 1), "concave needs inflection != end; found [1, 1]"),
    ("gaussian_product", (0, 1, 1, -1), "gaussian_product needs sigma_b > 0; found sigma_b = -1"),
    ("binary", (0, 0), "binary needs start != direction; found [0, 0]"),
    ("binary", (-math.inf, 1), "binary needs a finite start; found [-inf, 1]"),
    ("cosine", (0, math.inf), "cosine parameters must be finite; found [0, inf]"),
    ("discrete", (0, 0, 1), ("discrete needs points [x1, y1, x2, y2, ...]: an even number of "
                             "parameters, 4 at least; found 3")),
    ("discrete", (0, 0, 0, 1), "discrete needs x1 < x2 < ...; found x = 0, 0"),
    ("discrete", (0, 0, 1, 1.5), "discrete needs every y in [0, 1]; found y = 0, 1.5"),
])
def test_check_params_of_the_curves(shape, params, message):
    problem = check_params(shape, params)
    assert problem is not None and problem.startswith(message)
    assert check_params(shape, CURVE_PARAMS[shape]) is None


def test_binary_discrete_and_curves_in_the_defuzzifier_checks():
    """A binary step and discrete points are piecewise linear (centroid_exact integrates
    them); the curves are not."""
    linear = {"binary", "discrete"}
    assert all(SHAPES[name].breakpoints is not None for name in linear)
    assert all(SHAPES[name].breakpoints is None for name in set(CURVE_PARAMS) - linear)
    assert SHAPES["discrete"].breakpoints((0, 0, 1, 1, 3, 0)) == (0, 1, 3)


def test_discrete_terms_of_different_lengths_share_one_kernel_call():
    """The compiler pads shorter point lists with NaN; the kernel drops the padding."""
    params = padded([(0, 0, 1, 1), (0, 1, 1, 0, 2, 1)])
    assert params.shape == (2, 6) and np.isnan(params[0, 4:]).all()
    got = membership("discrete", np.array([0.5, 1.5]), params, np.ones(2))
    np.testing.assert_allclose(got, [[0.5, 0.5], [1.0, 0.5]])


@pytest.mark.parametrize("shape", [s for s in MEMBERSHIP_SHAPES if s.inverse is not None],
                         ids=lambda s: s.name)
def test_inverse_memberships_undo_the_kernel(shape):
    """Tsukamoto's x for a degree y: the membership at that x is y again."""
    params = {"left_shoulder": (1, 3), "right_shoulder": (2, 4), "sigmoid": (2, 3),
              "ramp": (4, 1), **CURVE_PARAMS}[shape.name]
    y = np.linspace(0.05, 0.75, 15)
    x = shape.inverse(np.array([params] * len(y), dtype=float), y, np.full(len(y), 0.8))
    np.testing.assert_allclose(membership(shape.name, x, np.array([params]), [0.8])[:, 0], y,
                               atol=1e-12)


@pytest.mark.parametrize("shape", ["triangle", "rectangle", "gaussian"])
def test_rule_set_rows_are_the_kernels_numbers(shape: str) -> None:
    """The learner's per-rule sets on a grid equal the shape's kernel bit for bit: centres on
    grid points (so a, b and c are hit exactly), between them, off the grid, and a width below
    the centre's rounding (a side of zero length, where the short formula would give NaN)."""
    from fuzzyengine.fuzzy.shapes import rule_set_params, rule_set_rows

    grid = np.linspace(-1.0, 1.0, 101)
    rng = np.random.default_rng(4)
    for width in (0.1, 0.05, 0.02 + 1e-9, 3.0):
        centres = np.concatenate([grid[::7], rng.uniform(-1.5, 1.5, 40)])
        params = rule_set_params(shape, centres, width)
        expected = SHAPES[shape].kernel(grid[:, None], params, np.ones(len(params))).T
        np.testing.assert_array_equal(rule_set_rows(shape, grid, centres, width), expected)
    far = np.array([1e6, 0.5])
    got = rule_set_rows(shape, np.array([1e6, 0.5, 0.0]), far, 1e-12)
    params = rule_set_params(shape, far, 1e-12)
    np.testing.assert_array_equal(
        got, SHAPES[shape].kernel(np.array([[1e6], [0.5], [0.0]]), params, np.ones(2)).T)
