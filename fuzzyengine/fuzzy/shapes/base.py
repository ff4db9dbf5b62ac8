"""What every shape module builds on: the :class:`Shape` record and the kernels' helpers.

A kernel ``kernel(x, params, heights)`` evaluates ``k`` terms of one shape at ``N`` points at
once: ``x`` has shape (N, 1), ``params`` (k, arity) and ``heights`` (k,); the result has shape
(N, k).  A NaN input gives a NaN membership, and every membership is multiplied by the term's
height (:func:`finish`).  Kernels run with numpy's floating-point warnings off (:func:`quiet`):
``np.where`` computes every branch everywhere, and the branch not taken may divide by zero or
overflow.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ...arrays import Array

Kernel = Callable[[Array, Array, Array], Array]
Inverse = Callable[[Array, Array, Array], Array]
"""``inverse(params, y, heights)``: for M entries (params (M, arity), degrees y (M,), heights
(M,)), the x (M,) where a monotonic shape's membership equals y (Tsukamoto's consequent)."""
Scalar = Callable[[float, Sequence[float], float], float]
Interval = tuple[float, float, bool, bool]
"""``(low, high, low_closed, high_closed)``; infinite ends for unbounded intervals."""
Zones = Callable[[Sequence[float]], tuple[Interval | None, Interval | None]]
"""A shape's *support* (where its membership is > 0) and *core* (where it is 1) for given
parameters, exactly, or over-estimated for the support where rounding could make a
membership tiny instead of 0 (None: nowhere)."""

EVERYWHERE: Interval = (-np.inf, np.inf, True, True)


@dataclass(frozen=True)
class Shape:
    """A membership (or Takagi-Sugeno value) shape.

    ``scalar`` is the same formula as ``kernel`` on one point in plain Python, for the
    single-sample fast path (None for value shapes).  ``zones`` gives the support and core
    (:data:`Zones`), which coverage analysis and the compiler's slot count read.
    ``breakpoints(params)`` lists where a piecewise-linear shape changes slope (None for curved
    shapes): :func:`fuzzyengine.fuzzy.defuzzifiers.centroid_exact` integrates between them exactly.
    ``centre(params)`` is the point weighted defuzzifiers use for a set (None if it has none).
    ``variadic``: ``params`` names the least parameters; more may follow in the same pattern
    (the discrete shape's points).  ``inverse`` (monotonic shapes only, else None) solves
    membership = y for x (:data:`Inverse`), as the ``tsukamoto`` defuzzifier needs.
    """

    name: str
    params: tuple[str, ...]
    kernel: Kernel
    scalar: Scalar | None
    zones: Zones
    breakpoints: Callable[[Sequence[float]], tuple[float, ...]] | None = None
    centre: Callable[[Sequence[float]], float] | None = None
    value: bool = False
    variadic: bool = False
    inverse: Inverse | None = None


def quiet(kernel: Kernel) -> Kernel:
    """``kernel`` without numpy's floating-point warnings (see the module docstring)."""
    @functools.wraps(kernel)
    def quieted(x: Array, params: Array, heights: Array) -> Array:
        with np.errstate(all="ignore"):
            return kernel(x, params, heights)
    return quieted


def columns(params: Array) -> list[Array]:
    """The parameter columns (each (k,)) of ``params`` (k, arity)."""
    return [params[:, j] for j in range(params.shape[1])]


def finish(x: Array, y: Array, heights: Array) -> Array:
    """Memberships ``y`` times the heights, NaN where the input is NaN."""
    out: Array = np.where(np.isnan(x), np.nan, y * heights)
    return out


def finish_propagating(y: Array, heights: Array) -> Array:
    """:func:`finish` for a formula that is NaN wherever its input is (exp of a NaN): ``y``
    (a fresh array) times the heights in place, skipped where every height is 1 (y · 1 = y)."""
    if not bool((heights == 1.0).all()):
        y *= heights
    return y


def pointwise(kernel: Kernel) -> Scalar:
    """The scalar twin of ``kernel``: the kernel itself on one point (for curved shapes whose
    plain-Python copy would only duplicate the formula)."""
    def scalar(x: float, params: Sequence[float], height: float) -> float:
        return float(kernel(np.array([[x]]), np.array([params], dtype=float),
                            np.array([height]))[0, 0])
    return scalar
