"""Defuzzifiers: the registry DEFUZZIFIERS of kernels turning an output's fuzzy set into a number.

Three kinds (``Defuzzifier.kind``):

- ``grid``: the aggregated set sampled at grid points, ``kernel(grid (P,), mu (N, P)) -> (N,)``.
  ``centroid`` samples ``linspace(low, high, points)`` (both ends: the paper's eqs. 12-13),
  ``centroid_trapezoidal`` the same points by the trapezoidal rule (Octave's), ``centroid_midpoint``
  fuzzylite's midpoints ``low + (i + 1/2)(high - low)/N``; bisector and the maxima methods sample
  either (``points`` or ``resolution``).
- ``weighted``: per-rule (or per-term) weights w and values z in COO form, ``kernel(rows, w, z,
  n) -> (n,)``: weighted_average = sum w z / sum w, weighted_sum = sum w z; ``tsukamoto`` is the
  weighted average with z = the x where a fired monotonic term's membership equals its degree
  (fuzzylite's Tsukamoto; ``Shape.inverse``).
- ``exact``: :func:`centroid_exact`, closed form for piecewise-linear sets.

Every kernel gives NaN for a row where no rule fired (sum of memberships or weights is 0); the
``no_rule_fired`` policy is applied by inference, never a silent 0.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..arrays import Array
from .shapes import SHAPES


@dataclass(frozen=True)
class Defuzzifier:
    """A named defuzzification kernel and its kind (``grid``, ``weighted`` or ``exact``)."""

    name: str
    kind: str
    kernel: Callable[..., Array] | None




def _midpoints(method: str, points: int | None, resolution: int | None) -> bool:
    return method == "centroid_midpoint" or (resolution is not None and points is None)


def grid_size(method: str, points: int | None, resolution: int | None) -> int:
    """How many points :func:`grid_points` samples (known before any is made)."""
    if _midpoints(method, points, resolution):
        return int(resolution if resolution is not None else 1000)
    return int(points if points is not None else 101)


def grid_points(method: str, low: float, high: float, points: int | None,
                resolution: int | None) -> Array:
    """Sample points of a grid method: ``linspace(low, high, points)`` (``points`` given) or
    fuzzylite's midpoints ``low + (i + 0.5)(high - low)/resolution``, i = 0..resolution-1.

    The midpoints are computed as fuzzylite computes them, ``low + (i + 0.5) * dx`` with
    ``dx = (high - low) / resolution``, to the last bit (an ulp decides which of two tied
    maxima mean_of_maximum takes).  The ``points`` grid is the weighted mean
    ``((n - 1 - i) low + i high) / (n - 1)`` of the ends, so that a universe symmetric about 0
    gets a grid exactly symmetric about 0 (``low + i step`` is not: ``linspace(-1, 1, 11)``
    has -0.19999999999999996 but 0.20000000000000018), and mirror-symmetric rule bases give
    mirror-symmetric outputs.
    """
    n = grid_size(method, points, resolution)
    grid: Array
    if _midpoints(method, points, resolution):
        grid = low + (np.arange(n) + 0.5) * ((high - low) / n)
    else:
        t, total = np.arange(n, dtype=float), float(max(n - 1, 1))
        grid = ((total - t) * low + t * high) / total
    return grid


def centroid(grid: Array, mu: Array) -> Array:
    """Discrete centre of gravity z = sum_p x_p mu_p / sum_p mu_p (eqs. 12-13; NaN if sum mu = 0)."""
    num = np.asarray((mu * grid).sum(axis=-1))
    den = np.asarray(mu.sum(axis=-1))
    out: Array = np.divide(num, den, out=np.full(den.shape, np.nan), where=den != 0.0)
    return out


def centroid_trapezoidal(grid: Array, mu: Array) -> Array:
    """Centre of gravity by the trapezoidal rule, trapz(x, x mu) / trapz(x, mu): the ends
    weigh half (Octave's fuzzy-logic-toolkit, defuzz.m; NaN if the area is 0)."""
    weights = np.ones(grid.shape[-1])
    weights[[0, -1]] = 0.5
    num = np.asarray((mu * (weights * grid)).sum(axis=-1))
    den = np.asarray((mu * weights).sum(axis=-1))
    out: Array = np.divide(num, den, out=np.full(den.shape, np.nan), where=den != 0.0)
    return out


def bisector(grid: Array, mu: Array) -> Array:
    """The x splitting the area in two halves: fuzzylite's rule, the mean of the grid points
    where |cumsum(mu)/sum(mu) - 1/2| is smallest (NaN if sum mu = 0).  When the whole area is
    on one point (a spike: that gap is 1/2 at every point), it is that point, not the mean of
    the whole grid that the rule would give."""
    with np.errstate(divide="ignore", invalid="ignore"):
        area = np.nancumsum(mu, axis=-1)
        gap = np.abs(area / area[..., -1:] - 0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        smallest = np.nanmin(gap, axis=-1, keepdims=True)
        closest = (gap == smallest) & ((smallest < 0.5) | (mu > 0))
        out: Array = np.nanmean(np.where(closest, grid, np.nan), axis=-1)
    return out


def _of_maximum(reduce: Callable[..., Array]) -> Callable[[Array, Array], Array]:
    def kernel(grid: Array, mu: Array) -> Array:
        top = (mu > 0) & (mu == mu.max(axis=-1, keepdims=True))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return reduce(np.where(top, grid, np.nan), axis=-1)
    return kernel


mean_of_maximum = _of_maximum(np.nanmean)
mean_of_maximum.__doc__ = "Mean of the grid points where mu is maximal and > 0 (NaN if none)."
smallest_of_maximum = _of_maximum(np.nanmin)
smallest_of_maximum.__doc__ = "Smallest grid point where mu is maximal and > 0 (NaN if none)."
largest_of_maximum = _of_maximum(np.nanmax)
largest_of_maximum.__doc__ = "Largest grid point where mu is maximal and > 0 (NaN if none)."


def weighted_average(rows: Array, weights: Array, values: Array, n: int) -> Array:
    """Per row: sum_g w_g z_g / sum_g w_g over its (row, w, z) entries (NaN if sum w = 0)."""
    num = np.bincount(rows, weights * values, minlength=n)
    den = np.bincount(rows, weights, minlength=n)
    with np.errstate(divide="ignore", invalid="ignore"):
        out: Array = np.where(den != 0.0, num / den, np.nan)
    return out


def weighted_sum(rows: Array, weights: Array, values: Array, n: int) -> Array:
    """Per row: sum_g w_g z_g (NaN if no rule fired, i.e. sum w = 0)."""
    num = np.bincount(rows, weights * values, minlength=n)
    den = np.bincount(rows, weights, minlength=n)
    out: Array = np.where(den != 0.0, num, np.nan)
    return out


Segments = tuple[Array, Array, Array, Array]
"""Linear pieces (x0, x1, y0, y1), each (S,), with x0 < x1."""


def set_segments(shape: str, params: tuple[float, ...], height: float, low: float,
                 high: float) -> Segments:
    """The piecewise-linear set ``shape(params)`` on [low, high] as linear pieces.

    Between consecutive breakpoints the set is linear, so each piece's end values are the
    one-sided limits, extrapolated from two interior samples (vertical sides drop out: they
    enclose no area).
    """
    breaks = SHAPES[shape].breakpoints
    if breaks is None:
        raise ValueError(f"centroid_exact needs piecewise-linear sets; '{shape}' is curved")
    cuts = np.unique(np.clip([low, high, *breaks(params)], low, high))
    x0, x1 = cuts[:-1], cuts[1:]
    q1, q3 = x0 + (x1 - x0) / 4.0, x0 + 3.0 * (x1 - x0) / 4.0
    kernel = SHAPES[shape].kernel
    p = np.asarray([params], dtype=float)
    h = np.asarray([height])
    f1 = kernel(q1.reshape(-1, 1), p, h)[:, 0]
    f3 = kernel(q3.reshape(-1, 1), p, h)[:, 0]
    slope = (f3 - f1) / (q3 - q1)
    return x0, x1, f1 - slope * (q1 - x0), f1 + slope * (x1 - q1)


def implicate(segments: Segments, degree: Array, implication: str) -> tuple[Segments, Array]:
    """Each piece under ``implication`` by its set's ``degree`` (S,): ``product`` scales it,
    ``min`` clips it at the degree, splitting a piece where it crosses the degree.  Also returns
    the index (S',) of the original piece each new piece came from."""
    x0, x1, y0, y1 = segments
    if implication == "product":
        return (x0, x1, y0 * degree, y1 * degree), np.arange(len(x0))
    cross = (y0 - degree) * (y1 - degree) < 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = np.where(cross, x0 + (degree - y0) * (x1 - x0) / (y1 - y0), x1)
    source = np.concatenate([np.arange(len(x0)), np.flatnonzero(cross)])
    d = degree[source]
    new = (np.concatenate([x0, xc[cross]]), np.concatenate([xc, x1[cross]]),
           np.concatenate([y0, d[len(x0):]]),
           np.concatenate([np.where(cross, degree, y1), y1[cross]]))
    return (new[0], new[1], np.minimum(new[2], d), np.minimum(new[3], d)), source


def _moments(x0: Array, x1: Array, y0: Array, y1: Array) -> tuple[float, float]:
    """(area, first moment) of the linear pieces: exact integrals of mu and x mu."""
    width = x1 - x0
    area = width * (y0 + y1) / 2.0
    moment = width * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0
    return float(area.sum()), float(moment.sum())


def _lines(segments: Segments, owner: Array, cuts: Array, n_sets: int) -> tuple[Array, Array]:
    """Slope and intercept (n_sets, J) of every set on each interval between ``cuts``."""
    x0, x1, y0, y1 = segments
    slope = np.zeros((n_sets, len(cuts) - 1))
    icept = np.zeros_like(slope)
    first = np.searchsorted(cuts, x0)
    last = np.searchsorted(cuts, x1)
    with np.errstate(divide="ignore", invalid="ignore"):  # pieces of width 0 (a split at a
        m = (y1 - y0) / (x1 - x0)  # crossing that rounds onto an end) cover no interval
        q = y0 - m * x0
    for s in range(len(x0)):
        slope[owner[s], first[s]:last[s]] = m[s]
        icept[owner[s], first[s]:last[s]] = q[s]
    return slope, icept


def _envelope(m: Array, q: Array, u: float, v: float) -> tuple[float, float]:
    """(area, moment) of max_i (m_i x + q_i) on [u, v], exactly: between consecutive points
    where two of the lines cross, one line is the highest throughout, so each such piece is
    integrated as the line highest at its midpoint.  (Deciding at the piece's ends instead
    fails where lines tie there.)  One of the lines is the zero line, so the max is never
    negative."""
    with np.errstate(divide="ignore", invalid="ignore"):  # parallel lines never cross
        cross = (q[None, :] - q[:, None]) / (m[:, None] - m[None, :])
    points = np.unique(np.concatenate(([u, v], cross[(cross > u) & (cross < v)])))
    x0, x1 = points[:-1], points[1:]
    top = np.argmax(np.outer(m, (x0 + x1) / 2.0) + q[:, None], axis=0)
    return _moments(x0, x1, m[top] * x0 + q[top], m[top] * x1 + q[top])


def centroid_exact(segments: Segments, owner: Array, n_sets: int, aggregation: str) -> float:
    """Exact centroid of the aggregation of ``n_sets`` implicated piecewise-linear sets.

    ``segments`` are the sets' linear pieces, ``owner`` (S,) the set of each piece.
    ``unbounded_sum``: sum of moments / sum of areas (integration is linear).  ``max``: the
    upper envelope; on each interval between the sorted union of all breakpoints every set is
    linear, and the max of linear functions is integrated exactly by :func:`_envelope`.
    NaN if the area is 0 (no rule fired).
    """
    if aggregation == "unbounded_sum":
        area, moment = _moments(*segments)
    else:
        cuts = np.unique(np.concatenate([segments[0], segments[1]]))
        slope, icept = _lines(segments, owner, cuts, n_sets + 1)
        area = moment = 0.0
        for k in range(len(cuts) - 1):
            a, b = _envelope(slope[:, k], icept[:, k], float(cuts[k]), float(cuts[k + 1]))
            area, moment = area + a, moment + b
    return moment / area if area > 0.0 else float("nan")


EXACT_AGGREGATIONS = ("max", "unbounded_sum")
EXACT_IMPLICATIONS = ("min", "product")

DEFUZZIFIERS: dict[str, Defuzzifier] = {
    "centroid": Defuzzifier("centroid", "grid", centroid),
    "centroid_trapezoidal": Defuzzifier("centroid_trapezoidal", "grid", centroid_trapezoidal),
    "centroid_midpoint": Defuzzifier("centroid_midpoint", "grid", centroid),
    "centroid_exact": Defuzzifier("centroid_exact", "exact", None),
    "bisector": Defuzzifier("bisector", "grid", bisector),
    "mean_of_maximum": Defuzzifier("mean_of_maximum", "grid", mean_of_maximum),
    "smallest_of_maximum": Defuzzifier("smallest_of_maximum", "grid", smallest_of_maximum),
    "largest_of_maximum": Defuzzifier("largest_of_maximum", "grid", largest_of_maximum),
    "weighted_average": Defuzzifier("weighted_average", "weighted", weighted_average),
    "weighted_sum": Defuzzifier("weighted_sum", "weighted", weighted_sum),
    "tsukamoto": Defuzzifier("tsukamoto", "weighted", weighted_average),
}


def check_method(method: str, implication: str, aggregation: str,
                 set_shapes: tuple[str, ...]) -> str | None:
    """Why ``method`` cannot defuzzify sets of ``set_shapes`` under these operators, or None.

    ``centroid_exact`` needs piecewise-linear sets, implication min or product and aggregation
    max or unbounded_sum; tsukamoto needs monotonic sets; the other weighted methods need sets
    with a centre (or TS values); grid methods cannot see singletons.
    """
    if method not in DEFUZZIFIERS:
        return f"unknown defuzzifier '{method}'; expected one of {', '.join(DEFUZZIFIERS)}"
    kind = DEFUZZIFIERS[method].kind
    shapes = [SHAPES[s] for s in set_shapes]
    if kind == "exact":
        curved = sorted({s.name for s in shapes if s.breakpoints is None})
        if curved:
            return f"centroid_exact needs piecewise-linear output sets; found {', '.join(curved)}"
        if implication not in EXACT_IMPLICATIONS or aggregation not in EXACT_AGGREGATIONS:
            return ("centroid_exact needs implication min or product and aggregation max or "
                    f"unbounded_sum; found implication {implication}, aggregation {aggregation}")
    elif method == "tsukamoto":
        bad = sorted({s.name for s in shapes if s.inverse is None})
        if bad:
            monotonic = ", ".join(s.name for s in SHAPES.values() if s.inverse is not None)
            return (f"tsukamoto needs monotonic output sets ({monotonic}); found "
                    f"{', '.join(bad)}")
    elif kind == "weighted":
        bad = sorted({s.name for s in shapes if s.centre is None and not s.value})
        if bad:
            return f"{method} needs output sets with a centre; found {', '.join(bad)}"
    elif any(s.value or s.name == "singleton" for s in shapes):
        return f"{method} samples a grid and needs fuzzy sets; use weighted_average for these terms"
    return None
