"""Membership shapes: one vectorised kernel per shape name, its equation in the docstring.

Each :class:`Shape` has a numpy ``kernel(x, params, heights)`` that evaluates ``k`` terms of the
shape at ``N`` points at once: ``x`` has shape (N, 1), ``params`` (k, arity) and ``heights``
(k,); the result has shape (N, k).  ``scalar(x, params, height)`` is the same formula in plain
Python for the single-sample fast path, where numpy's call overhead dominates; a test checks
the two agree.  Conventions follow fuzzylite (``Triangle`` is 1 at ``x == b``; vertical sides
allowed), so results match it to rounding.

NaN policy: a NaN input gives a NaN membership, for every shape (fuzzylite's behaviour; only
reachable with ``out_of_range: evaluate``).  Every membership is multiplied by the term's height.
Infinite inputs give the limits of the formulas (0 or the height: also ``evaluate`` only).  The
kernels run with numpy's floating-point warnings off (:func:`_quiet`): ``np.where`` computes
every branch everywhere, and the branch not taken may divide by zero or overflow.

``constant`` and ``linear`` are Takagi-Sugeno *values*, not memberships: their kernels take the
whole input matrix (N, I) and ``params`` (k, I + 1) = coefficients then constant term.
"""

from __future__ import annotations

from typing import Any

import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[Any]
Kernel = Callable[[Array, Array, Array], Array]
Scalar = Callable[[float, Sequence[float], float], float]

_NAMES = {
    "triangle": ("a", "b", "c"), "trapezoid": ("a", "b", "c", "d"),
    "left_shoulder": ("c", "d"), "right_shoulder": ("a", "b"),
    "gaussian": ("mean", "sigma"), "bell": ("centre", "width", "slope"),
    "sigmoid": ("inflection", "slope"), "ramp": ("start", "end"),
    "rectangle": ("start", "end"), "singleton": ("value",), "constant": ("value",),
    "linear": ("constant",),
}


@dataclass(frozen=True)
class Shape:
    """A membership (or Takagi-Sugeno value) shape.

    ``breakpoints(params)`` lists where a piecewise-linear shape changes slope (None for curved
    shapes): :func:`fuzzyengine.defuzzifiers.centroid_exact` integrates between them exactly.
    ``centre(params)`` is the point weighted defuzzifiers use for a set (None if it has none).
    """

    name: str
    params: tuple[str, ...]
    kernel: Kernel
    scalar: Scalar | None
    breakpoints: Callable[[Sequence[float]], tuple[float, ...]] | None = None
    centre: Callable[[Sequence[float]], float] | None = None
    value: bool = False


def _quiet(kernel: Kernel) -> Kernel:
    """``kernel`` without numpy's floating-point warnings (see the module docstring)."""
    @functools.wraps(kernel)
    def quiet(x: Array, params: Array, heights: Array) -> Array:
        with np.errstate(all="ignore"):
            return kernel(x, params, heights)
    return quiet


def _cols(params: Array) -> list[Array]:
    return [params[:, j] for j in range(params.shape[1])]


def _finish(x: Array, y: Array, heights: Array) -> Array:
    out: Array = np.where(np.isnan(x), np.nan, y * heights)
    return out


@_quiet
def _triangle(x: Array, params: Array, heights: Array) -> Array:
    r"""Triangle(a, b, c): 0 outside [a, c]; h at x = b; h(x-a)/(b-a) below b; h(c-x)/(c-b) above."""
    a, b, c = _cols(params)
    side = np.where(x < b, (x - a) / (b - a), (c - x) / (c - b))
    y = np.where((x < a) | (x > c), 0.0, np.where(x == b, 1.0, side))
    return _finish(x, y, heights)


def _triangle_s(x: float, p: Sequence[float], h: float) -> float:
    a, b, c = p
    if math.isnan(x):
        return math.nan
    if x < a or x > c:
        return 0.0
    if x == b:
        return h
    return h * ((x - a) / (b - a) if x < b else (c - x) / (c - b))


@_quiet
def _trapezoid(x: Array, params: Array, heights: Array) -> Array:
    r"""Trapezoid(a, b, c, d): 0 outside [a, d]; h on [b, c]; linear sides (a = b = -inf or
    c = d = inf give an open shoulder)."""
    a, b, c, d = _cols(params)
    side = np.where(x < b, (x - a) / (b - a), (d - x) / (d - c))
    y = np.where((x < a) | (x > d), 0.0, np.where((b <= x) & (x <= c), 1.0, side))
    return _finish(x, y, heights)


def _trapezoid_s(x: float, p: Sequence[float], h: float) -> float:
    a, b, c, d = p
    if math.isnan(x):
        return math.nan
    if x < a or x > d:
        return 0.0
    if b <= x <= c:
        return h
    return h * ((x - a) / (b - a) if x < b else (d - x) / (d - c))


@_quiet
def _left_shoulder(x: Array, params: Array, heights: Array) -> Array:
    r"""LeftShoulder(c, d): h for x <= c, h(d-x)/(d-c) on (c, d), 0 for x >= d."""
    c, d = _cols(params)
    y = np.where(x <= c, 1.0, np.where(x >= d, 0.0, (d - x) / (d - c)))
    return _finish(x, y, heights)


def _left_shoulder_s(x: float, p: Sequence[float], h: float) -> float:
    c, d = p
    if math.isnan(x):
        return math.nan
    if x <= c:
        return h
    return 0.0 if x >= d else h * ((d - x) / (d - c))


@_quiet
def _right_shoulder(x: Array, params: Array, heights: Array) -> Array:
    r"""RightShoulder(a, b): 0 for x <= a, h(x-a)/(b-a) on (a, b), h for x >= b."""
    a, b = _cols(params)
    y = np.where(x <= a, 0.0, np.where(x >= b, 1.0, (x - a) / (b - a)))
    return _finish(x, y, heights)


def _right_shoulder_s(x: float, p: Sequence[float], h: float) -> float:
    a, b = p
    if math.isnan(x):
        return math.nan
    if x <= a:
        return 0.0
    return h if x >= b else h * ((x - a) / (b - a))


@_quiet
def _gaussian(x: Array, params: Array, heights: Array) -> Array:
    r"""Gaussian(m, s) = h exp(-(x-m)^2 / (2 s^2)), computed as h exp(-z^2 / 2), z = (x-m)/s:
    neither a tiny sigma nor a far x can give 0/0 (z overflows to inf, and exp(-inf) = 0)."""
    m, s = _cols(params)
    z = (x - m) / s
    return _finish(x, np.exp(-0.5 * (z * z)), heights)


def _gaussian_s(x: float, p: Sequence[float], h: float) -> float:
    m, s = p
    z = (x - m) / s
    return h * math.exp(-0.5 * (z * z)) if not math.isnan(x) else math.nan


@_quiet
def _bell(x: Array, params: Array, heights: Array) -> Array:
    r"""Bell(c, w, s) = h / (1 + |(x-c)/w|^(2s))."""
    c, w, s = _cols(params)
    y = 1.0 / (1.0 + np.power(np.abs((x - c) / w), 2.0 * s))  # 0^(negative) = inf: 0
    return _finish(x, y, heights)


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


@_quiet
def _sigmoid(x: Array, params: Array, heights: Array) -> Array:
    r"""Sigmoid(i, s) = h / (1 + exp(-s (x - i))); slope 0 is h/2 everywhere, infinite x too."""
    i, s = _cols(params)
    y = 1.0 / (1.0 + np.exp(np.where(s == 0.0, 0.0, -s * (x - i))))
    return _finish(x, y, heights)


def _sigmoid_s(x: float, p: Sequence[float], h: float) -> float:
    i, s = p
    if math.isnan(x):
        return math.nan
    z = -s * (x - i) if s != 0.0 else 0.0
    return 0.0 if z > 709.0 else h * (1.0 / (1.0 + math.exp(z)))


@_quiet
def _ramp(x: Array, params: Array, heights: Array) -> Array:
    r"""Ramp(s, e): 0 before s, h from e on, h(x-s)/(e-s) between; mirrored when s > e."""
    s, e = _cols(params)
    up = s < e
    between = (x - s) / (e - s)
    reached = np.where(up, x >= e, x <= e)
    started = np.where(up, x > s, x < s)
    y = np.where(reached, 1.0, np.where(started, between, 0.0))
    return _finish(x, y, heights)


def _ramp_s(x: float, p: Sequence[float], h: float) -> float:
    s, e = p
    if math.isnan(x):
        return math.nan
    if (x >= e) if s < e else (x <= e):
        return h
    if (x > s) if s < e else (x < s):
        return h * ((x - s) / (e - s))
    return 0.0


@_quiet
def _rectangle(x: Array, params: Array, heights: Array) -> Array:
    r"""Rectangle(s, e): h on the closed interval [s, e], else 0."""
    s, e = _cols(params)
    return _finish(x, ((s <= x) & (x <= e)).astype(float), heights)


def _rectangle_s(x: float, p: Sequence[float], h: float) -> float:
    s, e = p
    return math.nan if math.isnan(x) else (h if s <= x <= e else 0.0)


@_quiet
def _singleton(x: Array, params: Array, heights: Array) -> Array:
    r"""Singleton(v): h at x = v, else 0."""
    return _finish(x, (x == params[:, 0]).astype(float), heights)


def _singleton_s(x: float, p: Sequence[float], h: float) -> float:
    return math.nan if math.isnan(x) else (h if x == p[0] else 0.0)


@_quiet
def _linear(inputs: Array, params: Array, heights: Array) -> Array:
    r"""Linear(c_1..c_I, k) = sum_j c_j x_j + k (Takagi-Sugeno; height ignored, as fuzzylite)."""
    out: Array = inputs @ params[:, :-1].T + params[:, -1]
    return out


def _mid(p: Sequence[float]) -> float:
    return (p[0] + p[1]) / 2.0


SHAPES: dict[str, Shape] = {
    "triangle": Shape("triangle", _NAMES["triangle"], _triangle, _triangle_s,
                      lambda p: tuple(p), lambda p: p[1]),
    "trapezoid": Shape("trapezoid", _NAMES["trapezoid"], _trapezoid, _trapezoid_s,
                       lambda p: tuple(v for v in p if math.isfinite(v)),
                       lambda p: (p[1] + p[2]) / 2.0),
    "left_shoulder": Shape("left_shoulder", _NAMES["left_shoulder"], _left_shoulder,
                           _left_shoulder_s, lambda p: tuple(p)),
    "right_shoulder": Shape("right_shoulder", _NAMES["right_shoulder"], _right_shoulder,
                            _right_shoulder_s, lambda p: tuple(p)),
    "gaussian": Shape("gaussian", _NAMES["gaussian"], _gaussian, _gaussian_s,
                      centre=lambda p: p[0]),
    "bell": Shape("bell", _NAMES["bell"], _bell, _bell_s, centre=lambda p: p[0]),
    "sigmoid": Shape("sigmoid", _NAMES["sigmoid"], _sigmoid, _sigmoid_s),
    "ramp": Shape("ramp", _NAMES["ramp"], _ramp, _ramp_s, lambda p: tuple(p)),
    "rectangle": Shape("rectangle", _NAMES["rectangle"], _rectangle, _rectangle_s,
                       lambda p: tuple(p), _mid),
    "singleton": Shape("singleton", _NAMES["singleton"], _singleton, _singleton_s,
                       centre=lambda p: p[0]),
    "constant": Shape("constant", _NAMES["constant"], _linear, None,
                      centre=lambda p: p[0], value=True),
    "linear": Shape("linear", _NAMES["linear"], _linear, None, value=True),
}


def membership(shape: str, x: Array, params: Array, heights: Array) -> Array:
    """Memberships (N, k) of ``k`` terms of ``shape`` at the points ``x`` (N,)."""
    return SHAPES[shape].kernel(np.asarray(x, dtype=float).reshape(-1, 1),
                                np.asarray(params, dtype=float).reshape(len(heights), -1),
                                np.asarray(heights, dtype=float))


def _ordered(values: Sequence[float], strict: bool = False) -> bool:
    pairs = itertools.pairwise(values)
    return all(a < b for a, b in pairs) if strict else all(a <= b for a, b in pairs)


def _order_problem(shape: str, p: Sequence[float]) -> str | None:
    names = _NAMES[shape]
    if shape in ("triangle", "trapezoid", "rectangle"):
        ok, relation = _ordered(p), " <= "
    elif shape in ("left_shoulder", "right_shoulder"):
        ok, relation = _ordered(p, strict=True), " < "
    elif shape == "ramp":
        ok, relation = p[0] != p[1], " != "
    elif shape == "gaussian":
        return None if p[1] > 0 else f"gaussian needs sigma > 0; found sigma = {p[1]:g}"
    elif shape == "bell":
        return None if p[1] != 0 else "bell needs width != 0; found width = 0"
    else:
        return None
    return None if ok else f"{shape} needs {relation.join(names)}; found {_listed(p)}"


MAX_MAGNITUDE = 1e150
"""The largest magnitude of a finite number in a ruleset's universes, parameters,
coefficients and per-rule set widths: the product of two such numbers (a coefficient times an
input) and sums of many (a centroid's moments) stay finite, so no step of inference
overflows."""


def too_large(values: Sequence[float]) -> bool:
    """Whether a finite one of ``values`` exceeds :data:`MAX_MAGNITUDE` in magnitude."""
    return any(math.isfinite(v) and abs(v) > MAX_MAGNITUDE for v in values)


def _listed(p: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:g}" for v in p) + "]"


def check_params(shape: str, params: Sequence[float]) -> str | None:
    """Why ``params`` do not suit ``shape`` (a message for a diagnostic), or None if they do.

    Counts, ordering (``a <= b <= c``...), finiteness (only a trapezoid's outer shoulders may be
    infinite: ``a = b = -inf`` or ``c = d = inf``), magnitude (:data:`MAX_MAGNITUDE`) and
    positivity of ``sigma``.  ``linear`` terms carry their constant in ``params`` and their
    coefficients apart.
    """
    if shape not in SHAPES:
        return f"unknown shape '{shape}'; expected one of {', '.join(SHAPES)}"
    names = _NAMES[shape]
    if len(params) != len(names):
        return (f"{shape} needs {len(names)} parameter{'s' if len(names) > 1 else ''} "
                f"({', '.join(names)}); found {len(params)}")
    if any(math.isnan(v) for v in params):
        return f"{shape} parameters must be numbers; found NaN in {_listed(params)}"
    infinite = [not math.isfinite(v) for v in params]
    if shape == "trapezoid":
        a, b, c, d = params
        if (a == -math.inf) != (b == -math.inf) or (c == math.inf) != (d == math.inf) \
                or math.inf in (a, b) or -math.inf in (c, d):
            return f"trapezoid may only be open as a = b = -inf or c = d = inf; found {_listed(params)}"
    elif any(infinite):
        return f"{shape} parameters must be finite; found {_listed(params)}"
    if too_large(params):
        return (f"{shape} parameters must lie within +-{MAX_MAGNITUDE:g}; found "
                f"{_listed(params)}")
    return _order_problem(shape, params)


def check_rule_sets(shape: str, half_width: float) -> str | None:
    """Why per-rule output sets of ``shape`` and ``half_width`` are unusable, or None."""
    if shape not in RULE_SET_SHAPES:
        return (f"per-rule output sets must be one of {', '.join(RULE_SET_SHAPES)}; "
                f"found '{shape}'")
    if not (half_width > 0 and math.isfinite(half_width)) and shape != "singleton":
        return f"rule_sets.half_width must be a positive number; found {half_width:g}"
    if too_large([half_width]):
        return f"rule_sets.half_width must be at most {MAX_MAGNITUDE:g}; found {half_width:g}"
    return None


RULE_SET_SHAPES = ("triangle", "rectangle", "gaussian", "singleton")
"""Shapes a per-rule output set may take; its params come from (centre, half_width)."""


def rule_set_params(shape: str, centres: Array, half_width: float) -> Array:
    """Parameters (R, arity) of per-rule sets of ``shape`` centred at ``centres`` (R,).

    triangle: (c - w, c, c + w); rectangle: (c - w, c + w); gaussian: (c, w) (sigma = w);
    singleton: (c,).
    """
    c = np.asarray(centres, dtype=float)
    columns = {"triangle": (c - half_width, c, c + half_width),
               "rectangle": (c - half_width, c + half_width),
               "gaussian": (c, np.full_like(c, half_width)), "singleton": (c,)}[shape]
    return np.stack(columns, axis=-1)


def support(shape: str, params: Array) -> tuple[Array, Array]:
    """Closed interval (low (k,), high (k,)) outside which terms of ``shape`` are 0
    (infinite for shapes with unbounded support)."""
    p = np.asarray(params, dtype=float)
    k = p.shape[0]
    inf = np.full(k, np.inf)
    if shape in ("triangle", "trapezoid"):
        return p[:, 0], p[:, -1]
    if shape == "rectangle":
        return p.min(axis=1), p.max(axis=1)
    if shape == "singleton":
        return p[:, 0], p[:, 0]
    if shape == "left_shoulder":
        return -inf, p[:, 1]
    if shape == "right_shoulder":
        return p[:, 0], inf
    if shape == "ramp":
        return np.where(p[:, 0] < p[:, 1], p[:, 0], -inf), np.where(p[:, 0] < p[:, 1], inf, p[:, 0])
    return -inf, inf
