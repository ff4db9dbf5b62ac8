"""The first shapes: piecewise-linear sets, the gaussian, bell and sigmoid, and the
Takagi-Sugeno values.

Each kernel is written twice, vectorised (``_name``) and in plain Python for one point
(``_name_s``, where numpy's call overhead dominates); a test checks the two agree.  Conventions
follow fuzzylite (``Triangle`` is 1 at ``x == b``; vertical sides allowed), so results match it
to rounding.  Infinite inputs give the limits of the formulas (0 or the height).

``constant`` and ``linear`` are Takagi-Sugeno *values*, not memberships: their kernel takes the
whole input matrix (N, I) and ``params`` (k, I + 1) = coefficients then constant term.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from ...arrays import Array
from .base import EVERYWHERE, Interval, Shape, columns, finish, finish_propagating, quiet


def _ordered(params: Array, flat: tuple[int, ...] = ()) -> bool:
    """Whether every row of ``params`` (k, arity) is finite and strictly increasing (but for
    equal neighbours at the positions ``flat``, j meaning p[j] == p[j + 1] is allowed)."""
    return all(math.isfinite(p[0]) and math.isfinite(p[-1])
               and all(u < v or (j in flat and u == v) for j, (u, v) in enumerate(itertools.pairwise(p)))
               for p in params.tolist())


def _clipped(y: Array) -> Array:
    """``y`` (a fresh array) clipped to [0, 1] in place; NaN stays NaN."""
    np.minimum(y, 1.0, out=y)
    np.maximum(y, 0.0, out=y)
    return y


@quiet
def _triangle(x: Array, params: Array, heights: Array) -> Array:
    r"""Triangle(a, b, c): 0 outside [a, c]; h at x = b; h(x-a)/(b-a) below b; h(c-x)/(c-b) above.

    With a < b < c finite, the lesser side clipped at 0 is that, bit for bit: below b,
    (x-a)/(b-a) <= 1 <= (c-x)/(c-b) (rounding is monotonic), 1 at b, negative outside, NaN for
    NaN: four passes where the branches take eleven."""
    a, b, c = columns(params)
    if _ordered(params):
        y = np.minimum((x - a) / (b - a), (c - x) / (c - b))
        return finish_propagating(np.maximum(y, 0.0, out=y), heights)
    side = np.where(x < b, (x - a) / (b - a), (c - x) / (c - b))
    y = np.where((x < a) | (x > c), 0.0, np.where(x == b, 1.0, side))
    return finish(x, y, heights)


def _triangle_s(x: float, p: Sequence[float], h: float) -> float:
    a, b, c = p
    if math.isnan(x):
        return math.nan
    if x < a or x > c:
        return 0.0
    if x == b:
        return h
    return h * ((x - a) / (b - a) if x < b else (c - x) / (c - b))


@quiet
def _trapezoid(x: Array, params: Array, heights: Array) -> Array:
    r"""Trapezoid(a, b, c, d): 0 outside [a, d]; h on [b, c]; linear sides (a = b = -inf or
    c = d = inf give an open shoulder).  With a < b <= c < d finite, the lesser side clipped
    to [0, 1], as :func:`_triangle`."""
    a, b, c, d = columns(params)
    if _ordered(params, flat=(1,)):
        return finish_propagating(_clipped(np.minimum((x - a) / (b - a), (d - x) / (d - c))), heights)
    side = np.where(x < b, (x - a) / (b - a), (d - x) / (d - c))
    y = np.where((x < a) | (x > d), 0.0, np.where((b <= x) & (x <= c), 1.0, side))
    return finish(x, y, heights)


def _trapezoid_s(x: float, p: Sequence[float], h: float) -> float:
    a, b, c, d = p
    if math.isnan(x):
        return math.nan
    if x < a or x > d:
        return 0.0
    if b <= x <= c:
        return h
    return h * ((x - a) / (b - a) if x < b else (d - x) / (d - c))


@quiet
def _left_shoulder(x: Array, params: Array, heights: Array) -> Array:
    r"""LeftShoulder(c, d): h for x <= c, h(d-x)/(d-c) on (c, d), 0 for x >= d (with c < d
    finite, the side clipped to [0, 1], as :func:`_triangle`)."""
    c, d = columns(params)
    if _ordered(params):
        return finish_propagating(_clipped((d - x) / (d - c)), heights)
    y = np.where(x <= c, 1.0, np.where(x >= d, 0.0, (d - x) / (d - c)))
    return finish(x, y, heights)


def _left_shoulder_s(x: float, p: Sequence[float], h: float) -> float:
    c, d = p
    if math.isnan(x):
        return math.nan
    if x <= c:
        return h
    return 0.0 if x >= d else h * ((d - x) / (d - c))


@quiet
def _right_shoulder(x: Array, params: Array, heights: Array) -> Array:
    r"""RightShoulder(a, b): 0 for x <= a, h(x-a)/(b-a) on (a, b), h for x >= b (with a < b
    finite, the side clipped to [0, 1], as :func:`_triangle`)."""
    a, b = columns(params)
    if _ordered(params):
        return finish_propagating(_clipped((x - a) / (b - a)), heights)
    y = np.where(x <= a, 0.0, np.where(x >= b, 1.0, (x - a) / (b - a)))
    return finish(x, y, heights)


def _right_shoulder_s(x: float, p: Sequence[float], h: float) -> float:
    a, b = p
    if math.isnan(x):
        return math.nan
    if x <= a:
        return 0.0
    return h if x >= b else h * ((x - a) / (b - a))


@quiet
def _gaussian(x: Array, params: Array, heights: Array) -> Array:
    r"""Gaussian(m, s) = h exp(-(x-m)^2 / (2 s^2)), computed as h exp(-z^2 / 2), z = (x-m)/s:
    neither a tiny sigma nor a far x can give 0/0 (z overflows to inf, and exp(-inf) = 0)."""
    m, s = columns(params)
    z = (x - m) / s
    z *= z
    z *= -0.5
    return finish_propagating(np.exp(z, out=z), heights)


def _gaussian_s(x: float, p: Sequence[float], h: float) -> float:
    m, s = p
    z = (x - m) / s
    return h * math.exp(-0.5 * (z * z)) if not math.isnan(x) else math.nan


@quiet
def _bell(x: Array, params: Array, heights: Array) -> Array:
    r"""Bell(c, w, s) = h / (1 + |(x-c)/w|^(2s)), in place; a NaN input gives NaN unless
    s = 0 (NaN^0 = 1: then :func:`finish` masks it)."""
    c, w, s = columns(params)
    y = (x - c) / w
    np.power(np.abs(y, out=y), 2.0 * s, out=y)  # 0^(negative) = inf: 0
    y += 1.0
    np.divide(1.0, y, out=y)
    return finish_propagating(y, heights) if bool((s != 0.0).all()) else finish(x, y, heights)


def _bell_s(x: float, p: Sequence[float], h: float) -> float:
    c, w, s = p
    if math.isnan(x):
        return math.nan
    u = abs((x - c) / w)
    if u == 0.0 and s < 0.0:
        return 0.0
    try:
        return h * (1.0 / (1.0 + float(u ** (2.0 * s))))
    except OverflowError:
        return 0.0


@quiet
def _sigmoid(x: Array, params: Array, heights: Array) -> Array:
    r"""Sigmoid(i, s) = h / (1 + exp(-s (x - i))); slope 0 is h/2 everywhere, infinite x too.
    In place where no slope is 0 (a NaN input then gives NaN by itself)."""
    i, s = columns(params)
    if not bool((s != 0.0).all()):
        return finish(x, 1.0 / (1.0 + np.exp(np.where(s == 0.0, 0.0, -s * (x - i)))), heights)
    y = x - i
    y *= -s
    np.exp(y, out=y)
    y += 1.0
    return finish_propagating(np.divide(1.0, y, out=y), heights)


def _sigmoid_s(x: float, p: Sequence[float], h: float) -> float:
    i, s = p
    if math.isnan(x):
        return math.nan
    z = -s * (x - i) if s != 0.0 else 0.0
    return 0.0 if z > 709.0 else h * (1.0 / (1.0 + math.exp(z)))


@quiet
def _ramp(x: Array, params: Array, heights: Array) -> Array:
    r"""Ramp(s, e): 0 before s, h from e on, h(x-s)/(e-s) between; mirrored when s > e.

    With s != e finite, (x-s)/(e-s) clipped to [0, 1] is that, as :func:`_triangle`, either
    way (falling, both terms negative); + 0.0 makes a falling ramp's -0.0 at x = s the
    branches' 0.0 where numpy's maximum keeps the first of two zeros (it is the platform's)."""
    s, e = columns(params)
    if all(math.isfinite(a) and math.isfinite(b) and a != b for a, b in params.tolist()):
        y = _clipped((x - s) / (e - s))
        y += 0.0
        return finish_propagating(y, heights)
    up = s < e
    between = (x - s) / (e - s)
    reached = np.where(up, x >= e, x <= e)
    started = np.where(up, x > s, x < s)
    y = np.where(reached, 1.0, np.where(started, between, 0.0))
    return finish(x, y, heights)


def _ramp_s(x: float, p: Sequence[float], h: float) -> float:
    s, e = p
    if math.isnan(x):
        return math.nan
    if (x >= e) if s < e else (x <= e):
        return h
    if (x > s) if s < e else (x < s):
        return h * ((x - s) / (e - s))
    return 0.0


@quiet
def _rectangle(x: Array, params: Array, heights: Array) -> Array:
    r"""Rectangle(s, e): h on the closed interval [s, e], else 0."""
    s, e = columns(params)
    return finish(x, ((s <= x) & (x <= e)).astype(float), heights)


def _rectangle_s(x: float, p: Sequence[float], h: float) -> float:
    s, e = p
    return math.nan if math.isnan(x) else (h if s <= x <= e else 0.0)


@quiet
def _singleton(x: Array, params: Array, heights: Array) -> Array:
    r"""Singleton(v): h at x = v, else 0."""
    return finish(x, (x == params[:, 0]).astype(float), heights)


def _singleton_s(x: float, p: Sequence[float], h: float) -> float:
    return math.nan if math.isnan(x) else (h if x == p[0] else 0.0)


@quiet
def _linear(inputs: Array, params: Array, heights: Array) -> Array:
    r"""Linear(c_1..c_I, k) = sum_j c_j x_j + k (Takagi-Sugeno; height ignored, as fuzzylite).

    Summed input by input from 0, then k, element by element: the same numbers for one row as
    for a batch of any size, and as :func:`linear_value` (a matrix product's rounding depends
    on the batch's shape).  Built as (terms, N) and returned transposed: each pass then runs
    along the rows (a column (N, 1) broadcast against a few terms runs a loop of a few)."""
    out = np.zeros((len(params), len(inputs)))
    for j in range(params.shape[1] - 1):
        out += params[:, j:j + 1] * inputs[:, j]
    out += params[:, -1:]
    return out.T


def linear_value(x: Sequence[float], params: Sequence[float]) -> float:
    """Linear(c_1..c_I, k) at one input vector, with :func:`_linear`'s arithmetic."""
    total = 0.0
    for value, c in zip(x, params[:-1], strict=True):
        total += value * c
    return total + params[-1]


def _ramp_inverse(params: Array, y: Array, heights: Array) -> Array:
    """Ramp(s, e) = y at x = s + (e - s) y / h."""
    s, e = params[:, 0], params[:, 1]
    x: Array = s + (e - s) * y / heights
    return x


def _sigmoid_inverse(params: Array, y: Array, heights: Array) -> Array:
    """Sigmoid(i, s) = y at x = i - ln(h / y - 1) / s."""
    with np.errstate(all="ignore"):
        x: Array = params[:, 0] + np.log(heights / y - 1.0) / -params[:, 1]
    return x


Zoned = tuple[Interval | None, Interval | None]


def _triangle_zones(p: Sequence[float]) -> Zoned:
    return (p[0], p[2], p[0] == p[1], p[1] == p[2]), (p[1], p[1], True, True)


def _trapezoid_zones(p: Sequence[float]) -> Zoned:
    return (p[0], p[3], p[0] == p[1], p[2] == p[3]), (p[1], p[2], True, True)


def _rising(p: Sequence[float]) -> Zoned:
    """Rising from 0 after p[0] to 1 from p[1] on (right shoulder, increasing ramp)."""
    return (p[0], math.inf, False, True), (p[1], math.inf, True, True)


def _falling(p: Sequence[float]) -> Zoned:
    """1 up to p[0], falling to 0 at p[1] (left shoulder; a decreasing ramp is (end, start))."""
    return (-math.inf, p[1], True, False), (-math.inf, p[0], True, True)


def _closed(p: Sequence[float]) -> Zoned:
    interval = (p[0], p[-1], True, True)
    return interval, interval


def _peaked(p: Sequence[float]) -> Zoned:
    """Positive everywhere, 1 only at p[0] (gaussian, bell)."""
    return EVERYWHERE, (p[0], p[0], True, True)


def _nowhere_one(p: Sequence[float]) -> Zoned:
    """Positive everywhere, never 1 (sigmoid; Takagi-Sugeno values have no zones at all)."""
    return EVERYWHERE, None


def _mid(p: Sequence[float]) -> float:
    return (p[0] + p[1]) / 2.0


BASIC: tuple[Shape, ...] = (
    Shape("triangle", ("a", "b", "c"), _triangle, _triangle_s, _triangle_zones,
          lambda p: tuple(p), lambda p: p[1]),
    Shape("trapezoid", ("a", "b", "c", "d"), _trapezoid, _trapezoid_s, _trapezoid_zones,
          lambda p: tuple(v for v in p if math.isfinite(v)), lambda p: (p[1] + p[2]) / 2.0),
    Shape("left_shoulder", ("c", "d"), _left_shoulder, _left_shoulder_s, _falling,
          lambda p: tuple(p), inverse=lambda p, y, h: _ramp_inverse(p[:, ::-1], y, h)),
    Shape("right_shoulder", ("a", "b"), _right_shoulder, _right_shoulder_s, _rising,
          lambda p: tuple(p), inverse=_ramp_inverse),
    Shape("gaussian", ("mean", "sigma"), _gaussian, _gaussian_s, _peaked, centre=lambda p: p[0]),
    Shape("bell", ("centre", "width", "slope"), _bell, _bell_s, _peaked, centre=lambda p: p[0]),
    Shape("sigmoid", ("inflection", "slope"), _sigmoid, _sigmoid_s, _nowhere_one,
          inverse=_sigmoid_inverse),
    Shape("ramp", ("start", "end"), _ramp, _ramp_s,
          lambda p: _rising(p) if p[0] < p[1] else _falling((p[1], p[0])), lambda p: tuple(p),
          inverse=_ramp_inverse),
    Shape("rectangle", ("start", "end"), _rectangle, _rectangle_s, _closed, lambda p: tuple(p),
          _mid),
    Shape("singleton", ("value",), _singleton, _singleton_s, _closed, centre=lambda p: p[0]),
    Shape("constant", ("value",), _linear, None, _nowhere_one, centre=lambda p: p[0],
          value=True),
    Shape("linear", ("constant",), _linear, None, _nowhere_one, value=True),
)
"""The shapes of the first version, in the order the schema lists them."""
