"""fuzzylite's other membership shapes: S, Z and Pi curves, spike, cosine, concave, arcs,
sigmoid combinations, the two-sided gaussian and the binary step.

The equations are fuzzylite's (pyfuzzylite 8 ``term.py``), written here as vectorised kernels
with the conventions of :mod:`.base` (NaN in, NaN out; times the height; infinite inputs give
the formulas' limits).  Their scalar twins are the kernels on one point
(:func:`~.base.pointwise`): these shapes are rare in the fast single-sample path.  Square roots
of ``r^2 - (x - c)^2`` are taken of the value clipped at 0, so rounding at a circle's ends
gives 0, not NaN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ...arrays import Array
from .base import EVERYWHERE, Interval, Kernel, Shape, Zones, columns, finish, pointwise, quiet

Zoned = tuple[Interval | None, Interval | None]


def _s_curve(x: Array, s: Array, e: Array) -> Array:
    """0 for x <= s; 2((x-s)/(e-s))^2 up to the midpoint; 1 - 2((x-e)/(e-s))^2 up to e; 1."""
    rise = np.where(x <= 0.5 * (s + e), 2.0 * np.square((x - s) / (e - s)),
                    1.0 - 2.0 * np.square((x - e) / (e - s)))
    y: Array = np.where(x <= s, 0.0, np.where(x < e, rise, 1.0))
    return y


def _z_curve(x: Array, s: Array, e: Array) -> Array:
    """1 for x <= s; 1 - 2((x-s)/(e-s))^2 below the midpoint; 2((x-e)/(e-s))^2 up to e; 0."""
    fall = np.where(x < 0.5 * (s + e), 1.0 - 2.0 * np.square((x - s) / (e - s)),
                    2.0 * np.square((x - e) / (e - s)))
    y: Array = np.where(x <= s, 1.0, np.where(x < e, fall, 0.0))
    return y


def _logistic(x: Array, inflection: Array, slope: Array) -> Array:
    """1 / (1 + exp(-slope (x - inflection))) (the sigmoid without its height)."""
    y: Array = 1.0 / (1.0 + np.exp(-slope * (x - inflection)))
    return y


def _bell_curve(x: Array, mean: Array, sigma: Array) -> Array:
    """exp(-z^2 / 2) with z = (x - mean) / sigma (the gaussian without its height)."""
    z = (x - mean) / sigma
    y: Array = np.exp(-0.5 * (z * z))
    return y


def _root(r: Array, d: Array) -> Array:
    """sqrt(r^2 - d^2), 0 where rounding makes the difference negative."""
    y: Array = np.sqrt(np.maximum(r * r - d * d, 0.0))
    return y


@quiet
def _s_shape(x: Array, params: Array, heights: Array) -> Array:
    r"""SShape(s, e) = h S(x): 0 up to s, rising quadratically to h at e (see :func:`_s_curve`)."""
    s, e = columns(params)
    return finish(x, _s_curve(x, s, e), heights)


@quiet
def _z_shape(x: Array, params: Array, heights: Array) -> Array:
    r"""ZShape(s, e) = h Z(x): h up to s, falling quadratically to 0 at e (:func:`_z_curve`)."""
    s, e = columns(params)
    return finish(x, _z_curve(x, s, e), heights)


@quiet
def _pi_shape(x: Array, params: Array, heights: Array) -> Array:
    r"""PiShape(a, b, c, d) = h SShape(a, b)(x) ZShape(c, d)(x)."""
    a, b, c, d = columns(params)
    return finish(x, _s_curve(x, a, b) * _z_curve(x, c, d), heights)


@quiet
def _spike(x: Array, params: Array, heights: Array) -> Array:
    r"""Spike(c, w) = h exp(-|10 (x - c) / w|)."""
    c, w = columns(params)
    return finish(x, np.exp(-np.abs(10.0 / w * (x - c))), heights)


@quiet
def _cosine(x: Array, params: Array, heights: Array) -> Array:
    r"""Cosine(c, w) = h (1 + cos(2 pi (x - c) / w)) / 2 on [c - w/2, c + w/2], else 0."""
    c, w = columns(params)
    within = np.isfinite(x) & (x >= c - 0.5 * w) & (x <= c + 0.5 * w)
    y = np.where(within, 0.5 * (1.0 + np.cos(2.0 / w * np.pi * (x - c))), 0.0)
    return finish(x, y, heights)


@quiet
def _concave(x: Array, params: Array, heights: Array) -> Array:
    r"""Concave(i, e): increasing (i < e) h (e - i) / (2e - i - x) below e; decreasing (i > e)
    h (i - e) / (i - 2e + x) above e; h elsewhere."""
    i, e = columns(params)
    y = np.where((i <= e) & (x < e), (e - i) / (2.0 * e - i - x),
                 np.where((i >= e) & (x > e), (i - e) / (i - 2.0 * e + x), 1.0))
    return finish(x, y, heights)


@quiet
def _semi_ellipse(x: Array, params: Array, heights: Array) -> Array:
    r"""SemiEllipse(s, e) = h sqrt(r^2 - (x - c)^2) / r on [s, e], r = (e - s)/2, c = s + r."""
    s, e = columns(params)
    r = (e - s) / 2.0
    y = np.where((x >= s) & (x <= e), _root(r, x - (s + r)) / r, 0.0)
    return finish(x, y, heights)


@quiet
def _arc(x: Array, params: Array, heights: Array) -> Array:
    r"""Arc(s, e): a quarter circle of radius r = |e - s| centred at e, h sqrt(r^2 - (x-e)^2)/r
    between s and e, h beyond e and 0 before s (mirrored when s > e)."""
    s, e = columns(params)
    r = np.abs(e - s)
    rising = s < e
    between = np.where(rising, (s <= x) & (x <= e), (e <= x) & (x <= s))
    beyond = np.where(rising, x > e, x < e)
    y = np.where(between, _root(r, x - e) / r, np.where(beyond, 1.0, 0.0))
    return finish(x, y, heights)


@quiet
def _sigmoid_difference(x: Array, params: Array, heights: Array) -> Array:
    r"""SigmoidDifference(l, rise, fall, r) = h |sigmoid(l, rise)(x) - sigmoid(r, fall)(x)|."""
    left, rise, fall, right = columns(params)
    y = np.abs(_logistic(x, left, rise) - _logistic(x, right, fall))
    return finish(x, y, heights)


@quiet
def _sigmoid_product(x: Array, params: Array, heights: Array) -> Array:
    r"""SigmoidProduct(l, rise, fall, r) = h sigmoid(l, rise)(x) sigmoid(r, fall)(x)."""
    left, rise, fall, right = columns(params)
    return finish(x, _logistic(x, left, rise) * _logistic(x, right, fall), heights)


@quiet
def _gaussian_product(x: Array, params: Array, heights: Array) -> Array:
    r"""GaussianProduct(m_a, s_a, m_b, s_b) = h a b, a = gaussian(m_a, s_a)(x) below m_a (else
    1), b = gaussian(m_b, s_b)(x) above m_b (else 1): a two-sided gaussian."""
    ma, sa, mb, sb = columns(params)
    a = np.where(x < ma, _bell_curve(x, ma, sa), 1.0)
    b = np.where(x > mb, _bell_curve(x, mb, sb), 1.0)
    return finish(x, a * b, heights)


@quiet
def _binary(x: Array, params: Array, heights: Array) -> Array:
    r"""Binary(s, d): h for x >= s if the direction d > s, for x <= s if d < s; else 0."""
    s, d = columns(params)
    y = np.where(((d > s) & (x >= s)) | ((d < s) & (x <= s)), 1.0, 0.0)
    return finish(x, y, heights)


def _s_inverse(params: Array, y: Array, heights: Array) -> Array:
    """SShape(s, e) = y at x = s + (e - s) sqrt(y / 2h) for y <= h/2, else
    e - (e - s) sqrt((h - y) / 2h)."""
    s, e = params[:, 0], params[:, 1]
    with np.errstate(all="ignore"):
        x: Array = np.where(y <= heights / 2.0, s + (e - s) * np.sqrt(y / (2.0 * heights)),
                            e - (e - s) * np.sqrt((heights - y) / (2.0 * heights)))
    return x


def _z_inverse(params: Array, y: Array, heights: Array) -> Array:
    """ZShape(s, e) = y at x = e - (e - s) sqrt(y / 2h) for y <= h/2, else
    s + (e - s) sqrt((h - y) / 2h)."""
    s, e = params[:, 0], params[:, 1]
    with np.errstate(all="ignore"):
        x: Array = np.where(y <= heights / 2.0, e - (e - s) * np.sqrt(y / (2.0 * heights)),
                            s + (e - s) * np.sqrt((heights - y) / (2.0 * heights)))
    return x


def _concave_inverse(params: Array, y: Array, heights: Array) -> Array:
    """Concave(i, e) = y at x = h (i - e) / y + 2e - i."""
    i, e = params[:, 0], params[:, 1]
    with np.errstate(all="ignore"):
        x: Array = heights * (i - e) / y + 2.0 * e - i
    return x


def _arc_inverse(params: Array, y: Array, heights: Array) -> Array:
    """Arc(s, e) = y at x = e -+ sqrt(r^2 - (y r / h)^2), r = e - s (- if s < e)."""
    s, e = params[:, 0], params[:, 1]
    r = e - s
    x: Array = e + np.where(s < e, -1.0, 1.0) * _root(r, y * r / heights)
    return x


def _rising(p: Sequence[float]) -> Zoned:
    """Positive after p[0], 1 from p[1] on."""
    return (p[0], math.inf, False, True), (p[1], math.inf, True, True)


def _falling(p: Sequence[float]) -> Zoned:
    """1 up to p[0], positive before p[1]."""
    return (-math.inf, p[1], True, False), (-math.inf, p[0], True, True)


def _concave_zones(p: Sequence[float]) -> Zoned:
    """Positive everywhere (it only tends to 0), 1 from the end on (or up to it)."""
    core = (p[1], math.inf, True, True) if p[0] < p[1] else (-math.inf, p[1], True, True)
    return EVERYWHERE, core


def _arc_zones(p: Sequence[float]) -> Zoned:
    if p[0] < p[1]:
        return _rising(p)
    return (-math.inf, p[0], True, False), (-math.inf, p[1], True, True)


def _gaussian_product_zones(p: Sequence[float]) -> Zoned:
    return EVERYWHERE, (p[0], p[2], True, True) if p[0] <= p[2] else None


def _binary_zones(p: Sequence[float]) -> Zoned:
    step = (p[0], math.inf, True, True) if p[1] > p[0] else (-math.inf, p[0], True, True)
    return step, step


def _middle(p: Sequence[float]) -> float:
    return (p[0] + p[-1]) / 2.0


def _curve(name: str, params: str, kernel: Kernel, zones: Zones, **extra: Any) -> Shape:
    """A curved shape: its scalar twin is the kernel on one point."""
    return Shape(name, tuple(params.split()), kernel, pointwise(kernel), zones, **extra)


CURVES: tuple[Shape, ...] = (
    _curve("s_shape", "start end", _s_shape, _rising, inverse=_s_inverse),
    _curve("z_shape", "start end", _z_shape, _falling, inverse=_z_inverse),
    _curve("pi_shape", "bottom_left top_left top_right bottom_right", _pi_shape,
           lambda p: ((p[0], p[3], False, False), (p[1], p[2], True, True)),
           centre=lambda p: (p[1] + p[2]) / 2.0),
    _curve("spike", "centre width", _spike, lambda p: (EVERYWHERE, (p[0], p[0], True, True)),
           centre=lambda p: p[0]),
    _curve("cosine", "centre width", _cosine,
           lambda p: ((p[0] - p[1] / 2, p[0] + p[1] / 2, True, True), (p[0], p[0], True, True)),
           centre=lambda p: p[0]),
    _curve("concave", "inflection end", _concave, _concave_zones, inverse=_concave_inverse),
    _curve("semi_ellipse", "start end", _semi_ellipse,
           lambda p: ((p[0], p[1], True, True), (_middle(p), _middle(p), True, True)),
           centre=_middle),
    _curve("arc", "start end", _arc, _arc_zones, inverse=_arc_inverse),
    _curve("sigmoid_difference", "left rising falling right", _sigmoid_difference,
           lambda p: (EVERYWHERE, None)),
    _curve("sigmoid_product", "left rising falling right", _sigmoid_product,
           lambda p: (EVERYWHERE, None)),
    _curve("gaussian_product", "mean_a sigma_a mean_b sigma_b", _gaussian_product,
           _gaussian_product_zones),
    _curve("binary", "start direction", _binary, _binary_zones, breakpoints=lambda p: (p[0],)),
)
"""fuzzylite's further shapes, in the order the schema lists them."""
