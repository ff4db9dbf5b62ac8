"""The discrete shape: a membership curve given by points, linear between them.

``params`` are the points flattened, ``[x1, y1, x2, y2, ...]`` with x strictly increasing and
every y in [0, 1], at least two points: fuzzylite's ``Discrete``.  Between two points the
membership is interpolated linearly; before the first point it is y1 and after the last yn
(the constant extension of ``numpy.interp``, as fuzzylite).  Terms of one group may have
different numbers of points: the compiler pads shorter rows with NaN, which the kernel drops.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from ...arrays import Array
from .base import Interval, Shape, finish, pointwise, quiet


def points(params: Sequence[float]) -> tuple[Sequence[float], Sequence[float]]:
    """The x and y coordinates of the points in ``params`` (NaN padding dropped)."""
    values = [v for v in params if not math.isnan(v)]
    return values[0::2], values[1::2]


@quiet
def _discrete(x: Array, params: Array, heights: Array) -> Array:
    r"""Discrete(x1, y1, ..., xn, yn) = h interp(x; x_i, y_i): y_i + (y_{i+1} - y_i)
    (x - x_i) / (x_{i+1} - x_i) on [x_i, x_{i+1}]; y1 before x1 and yn after xn."""
    # x is (N, 1), one input for every term, or (N, k), term j's input in column j (terms of
    # several inputs evaluated together)
    inputs = np.broadcast_to(x, (len(x), len(params)))
    curves = [np.interp(inputs[:, j], *points(row)) for j, row in enumerate(params.tolist())]
    y = np.stack(curves, axis=1) if curves else np.zeros((len(x), 0))
    return finish(x, y, heights)


def _zones(p: Sequence[float]) -> tuple[Interval | None, Interval | None]:
    """Support: from the last zero before the first positive point to the first zero after
    the last one (open there; unbounded if an end point is positive): zeros between positive
    points are left in, an over-estimate.  Core: the span between the first and the last
    point at 1 if every point between them is at 1, else none claimed (an under-estimate)."""
    xs, ys = points(p)
    positive = [i for i, y in enumerate(ys) if y > 0]
    if not positive:
        return None, None
    first, last = positive[0], positive[-1]
    low = -math.inf if first == 0 else xs[first - 1]
    high = math.inf if last == len(ys) - 1 else xs[last + 1]
    support = (low, high, first == 0, last == len(ys) - 1)
    ones = [i for i, y in enumerate(ys) if y == 1.0]
    if not ones or any(y != 1.0 for y in ys[ones[0]:ones[-1] + 1]):
        return support, None
    core_low = -math.inf if ones[0] == 0 else xs[ones[0]]
    core_high = math.inf if ones[-1] == len(ys) - 1 else xs[ones[-1]]
    return support, (core_low, core_high, True, True)


def check_points(shape: str, p: Sequence[float]) -> str | None:
    """Pairs, at least two points, x strictly increasing, y in [0, 1]."""
    if len(p) % 2 or len(p) < 4:
        return (f"{shape} needs points [x1, y1, x2, y2, ...]: an even number of parameters, "
                f"4 at least; found {len(p)}")
    xs, ys = points(p)
    if any(a >= b for a, b in itertools.pairwise(xs)):
        return f"{shape} needs x1 < x2 < ...; found x = {', '.join(f'{v:g}' for v in xs)}"
    if any(not 0.0 <= y <= 1.0 for y in ys):
        return f"{shape} needs every y in [0, 1]; found y = {', '.join(f'{v:g}' for v in ys)}"
    return None


DISCRETE = Shape("discrete", ("x1", "y1", "x2", "y2"), _discrete, pointwise(_discrete), _zones,
                 breakpoints=lambda p: tuple(points(p)[0]), variadic=True)
"""The discrete shape (``params`` lists the first two points; more may follow)."""
