"""Defuzzifiers against hand-computed values; the exact centroid against a very fine grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyengine.fuzzy.defuzzifiers import (
    DEFUZZIFIERS,
    bisector,
    centroid,
    centroid_exact,
    check_method,
    grid_points,
    implicate,
    largest_of_maximum,
    mean_of_maximum,
    set_segments,
    smallest_of_maximum,
    weighted_average,
    weighted_sum,
)
from fuzzyengine.fuzzy.shapes import SHAPES

GRID = np.arange(5.0)  # 0, 1, 2, 3, 4


def test_centroid_of_samples():
    # (1*1 + 2*1) / (1 + 1) = 1.5 ; (0*2 + 4*1) / 3 = 4/3
    got = centroid(GRID, np.array([[0, 1, 1, 0, 0], [2, 0, 0, 0, 1]], dtype=float))
    np.testing.assert_allclose(got, [1.5, 4 / 3])


def test_nothing_fired_gives_nan_never_zero():
    empty = np.zeros((1, 5))
    for kernel in (centroid, bisector, mean_of_maximum, smallest_of_maximum, largest_of_maximum):
        assert np.isnan(kernel(GRID, empty)[0]), kernel.__name__


def test_bisector_is_fuzzylites_rule():
    # cumsum 1..5 / 5 - 0.5 -> |.| = .3 .1 .1 .3 .5: the minimum at x = 1 and 2 -> mean 1.5
    assert bisector(GRID, np.ones((1, 5)))[0] == 1.5
    # mu = 0 0 0 1 3: cumsum / 4 = 0 0 0 .25 1 -> |.| = .5 .5 .5 .25 .5 -> x = 3
    assert bisector(GRID, np.array([[0, 0, 0, 1, 3.0]]))[0] == 3.0


def test_maxima():
    mu = np.array([[0, 0.5, 1, 1, 0.2]])
    assert mean_of_maximum(GRID, mu)[0] == 2.5      # (2 + 3) / 2
    assert smallest_of_maximum(GRID, mu)[0] == 2.0
    assert largest_of_maximum(GRID, mu)[0] == 3.0


def test_weighted_methods_in_coo_form():
    rows, w, z = np.array([0, 0, 1]), np.array([1.0, 3.0, 0.5]), np.array([10.0, 20.0, 4.0])
    # row 0: (1*10 + 3*20) / (1 + 3) = 17.5; row 1: 4; row 2: nothing fired
    np.testing.assert_array_equal(weighted_average(rows, w, z, 3), [17.5, 4.0, np.nan])
    # row 0: 10 + 60 = 70; row 1: 0.5 * 4 = 2
    np.testing.assert_array_equal(weighted_sum(rows, w, z, 3), [70.0, 2.0, np.nan])


def test_grid_points():
    np.testing.assert_allclose(grid_points("centroid", 0, 10, 3, None), [0, 5, 10])
    # midpoints: 0 + (i + 0.5) * 10 / 5
    np.testing.assert_allclose(grid_points("centroid_midpoint", 0, 10, None, 5), [1, 3, 5, 7, 9])
    np.testing.assert_allclose(grid_points("bisector", 0, 10, None, 2), [2.5, 7.5])


def test_midpoints_are_fuzzylites_to_the_last_bit():
    """Midpoints as fuzzylite's Op::midpoints gives them (its documented formula):
    start + (i + 0.5) * ((end - start) / resolution).  On [-1, 2] at resolution 3 the step
    is 1.0 exactly, so the points are -0.5, 0.5, 1.5 exactly; on [0.1, 0.7] at 3 the step 0.6 / 3 rounds to
    0.19999999999999998, and the first point 0.1 + 0.5 * that rounds to 0.2 (the weighted
    mean of the ends used before, (2.5 * 0.1 + 0.5 * 0.7) / 3, gave 0.19999999999999998)."""
    assert grid_points("centroid_midpoint", -1.0, 2.0, None, 3).tolist() == [-0.5, 0.5, 1.5]
    assert (0.7 - 0.1) / 3 == 0.19999999999999998
    assert grid_points("centroid_midpoint", 0.1, 0.7, None, 3)[0] == 0.2


def _exact(sets, degrees, implication="min", aggregation="max", low=0.0, high=3.0):
    pieces = [set_segments(shape, params, 1.0, low, high) for shape, params in sets]
    owner = np.concatenate([np.full(len(p[0]), k) for k, p in enumerate(pieces)])
    segments = tuple(np.concatenate([p[j] for p in pieces]) for j in range(4))
    clipped, source = implicate(segments, np.asarray(degrees, dtype=float)[owner], implication)
    return centroid_exact(clipped, owner[source], len(sets), aggregation)


def test_exact_centroid_of_one_triangle_and_its_clipped_trapezoid():
    # triangle (0, 1, 3): centroid (0 + 1 + 3) / 3
    assert _exact([("triangle", (0, 1, 3))], [1.0]) == pytest.approx(4 / 3, abs=1e-14)
    # clipped at 0.5: pieces 0..0.5 (area 1/8, x 1/3), 0.5..2 (3/4, x 1.25), 2..3 (1/4, x 7/3):
    # moment 1/24 + 15/16 + 7/12 = 75/48, area 9/8 -> 25/18
    assert _exact([("triangle", (0, 1, 3))], [0.5]) == pytest.approx(25 / 18, abs=1e-14)
    # product scales, centroid unchanged
    assert _exact([("triangle", (0, 1, 3))], [0.5], "product") == pytest.approx(4 / 3, abs=1e-14)


def test_exact_centroid_of_an_upper_envelope():
    # A = (0, 1, 2) at 1, B = (1, 2, 3) clipped at 0.5; envelope: A on [0, 1.5], B on [1.5, 3]
    # areas .5 + .375 + .5 + .125 = 1.5; moments 1/3 + 11/24 + 1 + 1/3 = 2.125 -> 17/12
    sets = [("triangle", (0, 1, 2)), ("triangle", (1, 2, 3))]
    assert _exact(sets, [1.0, 0.5]) == pytest.approx(17 / 12, abs=1e-14)
    # with a sum the moments add: (1 * 1 + 0.75 * 2) / (1 + 0.75)
    assert _exact(sets, [1.0, 0.5], aggregation="unbounded_sum") == pytest.approx(2.5 / 1.75, abs=1e-14)


def test_exact_centroid_handles_vertical_sides_shoulders_and_rectangles():
    # rectangle [1, 2] clipped at .4 and a left shoulder (0.5, 1) on [0, 3]: both by hand
    # shoulder: 1 on [0, .5], falls to 0 at 1 -> envelope with .4 rectangle: shoulder on [0, .6]
    # then .4 on [.6, 1]?  no: the rectangle starts at 1; shoulder < .4 on (.6, 1] -> shoulder.
    # areas: [0, .5] .5; [.5, 1] .25; [1, 2] .4 -> 1.15
    # moments: .125; int_.5^1 x (2 - 2x) dx = [x^2 - 2x^3/3] = (1 - 2/3) - (.25 - 1/12) = 1/6;
    # .4 * 1.5 = .6 -> (0.125 + 1/6 + 0.6) / 1.15
    sets = [("rectangle", (1, 2)), ("left_shoulder", (0.5, 1))]
    expected = (0.125 + 1 / 6 + 0.6) / 1.15
    assert _exact(sets, [0.4, 1.0]) == pytest.approx(expected, abs=1e-14)
    # a vertical side: triangle (1, 1, 2) = right triangle, centroid 1 + 1/3
    assert _exact([("triangle", (1, 1, 2))], [1.0]) == pytest.approx(4 / 3, abs=1e-14)


def test_nothing_fired_exact_is_nan():
    assert math.isnan(_exact([("triangle", (0, 1, 2))], [0.0]))


@pytest.mark.parametrize("seed", range(5))
def test_exact_centroid_equals_a_million_point_grid_where_101_points_fail(seed):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0.1, 0.9, 5)
    half = 0.004 + rng.uniform(0, 0.006, 5)  # narrow: a few hundredths of the universe
    degrees = rng.uniform(0.2, 1.0, 5)
    sets = [("triangle", (c - h, c, c + h)) for c, h in zip(centres, half, strict=True)]
    exact = _exact(sets, degrees, low=0.0, high=1.0)
    params = np.array([p for _, p in sets])

    def on_grid(x):
        mu = SHAPES["triangle"].kernel(x[:, None], params, np.ones(5))
        return centroid(x, np.minimum(mu, degrees).max(axis=1))

    fine = float(on_grid(grid_points("centroid_midpoint", 0.0, 1.0, None, 1_000_000)))
    coarse = float(on_grid(np.linspace(0.0, 1.0, 101)))
    assert abs(exact - fine) < 1e-6
    assert abs(exact - coarse) > 1e-4


def test_check_method():
    assert check_method("centroid_exact", "min", "max", ("triangle", "trapezoid")) is None
    assert check_method("centroid_exact", "min", "max", ("gaussian",)) == \
        "centroid_exact needs piecewise-linear output sets; found gaussian"
    assert check_method("centroid_exact", "min", "probabilistic_sum", ("triangle",)).startswith(
        "centroid_exact needs implication min or product and aggregation max or unbounded_sum")
    assert check_method("weighted_average", "min", "max", ("sigmoid",)) == \
        "weighted_average needs output sets with a centre; found sigmoid"
    assert check_method("weighted_average", "min", "max", ("constant", "linear")) is None
    assert check_method("centroid", "min", "max", ("singleton",)).startswith("centroid samples a grid")
    assert check_method("median", "min", "max", ()).startswith("unknown defuzzifier 'median'")


def test_registry_kinds():
    assert {d.kind for d in DEFUZZIFIERS.values()} == {"grid", "weighted", "exact"}
    assert DEFUZZIFIERS["centroid"].kernel is DEFUZZIFIERS["centroid_midpoint"].kernel
