"""Membership shapes: one vectorised kernel per shape name, its equation in the docstring.

:data:`SHAPES` is the registry, by the names the ruleset schema lists: the first version's
shapes (:mod:`.basic`: piecewise-linear sets, gaussian, bell, sigmoid, and the Takagi-Sugeno
``constant`` and ``linear`` values), fuzzylite's further curves (:mod:`.curves`) and its
point-list ``discrete`` shape (:mod:`.discrete`, the one with a variable number of
parameters: :func:`padded` gives a group of them one array).  Each
:class:`Shape` has a numpy ``kernel(x, params, heights)`` evaluating ``k`` terms at ``N``
points at once (``x`` (N, 1), ``params`` (k, arity), ``heights`` (k,); result (N, k)), a
plain-Python ``scalar`` twin for one point, and its ``zones`` (support and core) for coverage
analysis.  Parameter checks are in :mod:`.checks`.

NaN policy: a NaN input gives a NaN membership, for every shape (fuzzylite's behaviour; only
reachable with ``out_of_range: evaluate``).  Every membership is multiplied by the term's height.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ...arrays import Array
from ...limits import MAX_MAGNITUDE
from . import checks
from .base import Interval, Shape
from .basic import BASIC
from .checks import too_large
from .curves import CURVES
from .discrete import DISCRETE

__all__ = ["MAX_MAGNITUDE", "RULE_SET_SHAPES", "SHAPES", "Interval", "Shape", "check_params",
           "check_rule_sets", "membership", "padded", "rule_set_params", "rule_set_rows", "support",
           "too_large", "zones"]

SHAPES: dict[str, Shape] = {shape.name: shape for shape in (*BASIC, *CURVES, DISCRETE)}
"""Every shape by name, in the schema's order."""


def membership(shape: str, x: Array, params: Array, heights: Array) -> Array:
    """Memberships (N, k) of ``k`` terms of ``shape`` at the points ``x`` (N,)."""
    return SHAPES[shape].kernel(np.asarray(x, dtype=float).reshape(-1, 1),
                                np.asarray(params, dtype=float).reshape(len(heights), -1),
                                np.asarray(heights, dtype=float))


def padded(rows: Sequence[Sequence[float]]) -> Array:
    """Parameter rows as one array (k, longest), shorter rows padded with NaN (only discrete
    terms differ in length; its kernel drops the padding)."""
    width = max((len(r) for r in rows), default=0)
    out: Array = np.array([[*r, *[math.nan] * (width - len(r))] for r in rows], dtype=float)
    return out.reshape(len(rows), width)


def check_params(shape: str, params: Sequence[float]) -> str | None:
    """Why ``params`` do not suit ``shape`` (a message for a diagnostic), or None if they do.

    Counts, ordering (``a <= b <= c``...) and each shape's own condition (sigma > 0...),
    finiteness (only a trapezoid's outer shoulders, ``a = b = -inf`` or ``c = d = inf``, and a
    binary's direction may be infinite) and magnitude (:data:`MAX_MAGNITUDE`).  ``linear``
    terms carry their constant in ``params`` and their coefficients apart.
    """
    return checks.check_params(SHAPES, shape, params)


def zones(shape: str, params: Sequence[float], height: float = 1.0
          ) -> tuple[Interval | None, Interval | None]:
    """Where a term of ``shape`` is > 0 (its support) and where it is 1 (its core; None below
    full height), as intervals (see :data:`~.base.Zones`)."""
    support_, core = SHAPES[shape].zones(params)
    return support_, core if height >= 1.0 else None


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
    if shape == "triangle":  # the one a learner places every step: only its columns
        return np.stack((c - half_width, c, c + half_width), axis=-1)
    columns = {"rectangle": (c - half_width, c + half_width),
               "gaussian": (c, np.full_like(c, half_width)), "singleton": (c,)}[shape]
    return np.stack(columns, axis=-1)


def rule_set_rows(shape: str, grid: Array, centres: Array, half_width: float) -> Array:
    """Per-rule sets of ``shape`` centred at ``centres`` (R,) on the finite points ``grid``
    (P,), (R, P): the kernel's numbers bit for bit.

    A learner moves its triangles every step, so they take a shorter formula,
    max(0, min((x - a)/(b - a), (c - x)/(c - b))): each side is at most 1 below b (above b)
    and at least 1 above it, both are exactly 1 at b and negative outside [a, c], so the
    envelope is the kernel's piecewise choice; a side of zero length (a width under the
    centre's rounding) goes to the kernel, as do the other shapes.  The triangle's corners are
    :func:`rule_set_params`' numbers, made as columns (R, 1) without stacking them."""
    if shape == "triangle":
        b = np.asarray(centres, dtype=float)[:, None]
        a, c = b - half_width, b + half_width
        rise, fall = b - a, c - b
        if (rise > 0).all() and (fall > 0).all():
            out: Array = np.maximum(0.0, np.minimum((grid - a) / rise, (c - grid) / fall))
            return out
    params = rule_set_params(shape, centres, half_width)
    kernel: Array = SHAPES[shape].kernel(grid[:, None], params, np.ones(len(params))).T
    return kernel


def support(shape: str, params: Array) -> tuple[Array, Array]:
    """Closed interval (low (k,), high (k,)) outside which terms of ``shape`` are 0
    (infinite for shapes with unbounded support).  Vectorised for the per-rule set shapes,
    which inference places at every step; from :func:`zones` otherwise."""
    p = np.asarray(params, dtype=float)
    if shape in ("triangle", "trapezoid"):
        return p[:, 0], p[:, -1]
    if shape == "rectangle":
        return p.min(axis=1), p.max(axis=1)
    if shape == "singleton":
        return p[:, 0], p[:, 0]
    if shape == "gaussian":
        return np.full(len(p), -np.inf), np.full(len(p), np.inf)
    ends = [zones(shape, tuple(row))[0] or (math.nan, math.nan) for row in p.tolist()]
    return np.array([e[0] for e in ends]), np.array([e[1] for e in ends])
