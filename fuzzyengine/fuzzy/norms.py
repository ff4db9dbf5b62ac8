"""T-norms, S-norms and hedges: registries of vectorised operators (fuzzylite's formulas).

A :class:`Norm` has an elementwise ``binary(a, b)`` and a ``reduce(values, axis)`` along one
axis.  Min, max, product and plain sum use numpy's own reductions; the others fold in order,
``f(...f(f(v0, v1), v2)...)``, which is also what a rule's chain of ``and`` gives.  An S-norm
used for aggregation folds from 0 (``S(...S(S(0, m1), m2)...)``); every S-norm here has 0 as its
identity, so :func:`aggregate` simply folds the values.

Hedges (``very``, ``somewhat``...) are unary modifiers of a membership degree.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..arrays import Array
from ..dsl.statements import hedge_power

Binary = Callable[[Array, Array], Array]


@dataclass(frozen=True)
class Norm:
    """A named binary fuzzy operator and its reduction along an axis."""

    name: str
    binary: Binary
    numpy_reduce: Callable[..., Array] | None = None

    def reduce(self, values: Array, axis: int = 0, where: Array | None = None) -> Array:
        """Combine ``values`` along ``axis`` (numpy's reduction where there is one, else a fold).

        ``where`` (broadcastable to ``values``) leaves out the values where it is False, which
        must hold this norm's identity: numpy's
        reductions (min, product, max, sum) take them as they are, exactly; the fold skips them,
        since an identity is not exact in floating point for every norm
        (max(0, 1 + 1e-18 - 1) = 0).  Every slice needs one value kept."""
        if self.numpy_reduce is not None:
            return self.numpy_reduce(values, axis=axis)
        moved = np.moveaxis(np.asarray(values, dtype=float), axis, 0)
        if where is None:
            result = moved[0]
            for item in moved[1:]:
                result = self.binary(result, item)
            return np.asarray(result, dtype=float)
        kept = np.moveaxis(np.broadcast_to(where, np.shape(values)), axis, 0)
        result, started = moved[0], kept[0]
        for item, keep in zip(moved[1:], kept[1:], strict=True):
            result = np.where(keep, np.where(started, self.binary(result, item), item), result)
            started = started | keep
        return np.asarray(result, dtype=float)


def _bounded_difference(a: Array, b: Array) -> Array:
    """max(0, a + b - 1) (Lukasiewicz T-norm), fuzzylite's formula: it rounds 1 + b - 1 to 0
    for b below 1.1e-16, as fuzzylite does (the firing never folds in an absent input's 1)."""
    difference: Array = np.maximum(0.0, a + b - 1.0)
    return difference


def _drastic_product(a: Array, b: Array) -> Array:
    """min(a, b) if max(a, b) = 1, else 0."""
    return np.where(np.maximum(a, b) == 1.0, np.minimum(a, b), 0.0)


def _einstein_product(a: Array, b: Array) -> Array:
    """(a b) / (2 - (a + b - a b))."""
    product: Array = (a * b) / (2.0 - (a + b - a * b))
    return product


def _hamacher_product(a: Array, b: Array) -> Array:
    """(a b) / (a + b - a b), and 0 when a + b = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a + b != 0.0, (a * b) / (a + b - a * b), 0.0)


def _nilpotent_minimum(a: Array, b: Array) -> Array:
    """min(a, b) if a + b > 1, else 0, fuzzylite's formula: 1 + b rounds to 1 for b below
    1.1e-16, as in fuzzylite (the firing never folds in an absent input's 1)."""
    return np.where(a + b > 1.0, np.minimum(a, b), 0.0)


def _probabilistic_sum(a: Array, b: Array) -> Array:
    """A + b - a b (algebraic sum)."""
    total: Array = a + b - a * b
    return total


def _bounded_sum(a: Array, b: Array) -> Array:
    """min(1, a + b)."""
    total: Array = np.minimum(1.0, a + b)
    return total


def _drastic_sum(a: Array, b: Array) -> Array:
    """max(a, b) if min(a, b) = 0, else 1."""
    return np.where(np.minimum(a, b) == 0.0, np.maximum(a, b), 1.0)


def _einstein_sum(a: Array, b: Array) -> Array:
    """(a + b) / (1 + a b)."""
    total: Array = (a + b) / (1.0 + a * b)
    return total


def _hamacher_sum(a: Array, b: Array) -> Array:
    """(a + b - 2 a b) / (1 - a b), and 1 when a b = 1.  Near 1 that form cancels (a = 1, b one
    ulp below: a + b rounds to 2, and 2u / u = 2), so where either operand is at least 1/2 it
    is computed as 1 - (1 - a)(1 - b) / (1 - a b), the same rearranged, which is exact at 1 but
    cancels near 0 (where the first form is exact)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        near_one = 1.0 - (1.0 - a) * (1.0 - b) / (1.0 - a * b)
        near_zero = (a + b - 2.0 * a * b) / (1.0 - a * b)
        return np.where(a * b != 1.0, np.where(np.maximum(a, b) >= 0.5, near_one, near_zero),
                        1.0)


def _nilpotent_maximum(a: Array, b: Array) -> Array:
    """max(a, b) if a + b < 1, else 1."""
    return np.where(a + b < 1.0, np.maximum(a, b), 1.0)


def _normalized_sum(a: Array, b: Array) -> Array:
    """(a + b) / max(1, a + b)."""
    out: Array = (a + b) / np.maximum(1.0, a + b)
    return out


TNORMS: dict[str, Norm] = {
    "min": Norm("min", np.minimum, np.minimum.reduce),
    "product": Norm("product", np.multiply, np.multiply.reduce),
    "bounded_difference": Norm("bounded_difference", _bounded_difference),
    "drastic_product": Norm("drastic_product", _drastic_product),
    "einstein_product": Norm("einstein_product", _einstein_product),
    "hamacher_product": Norm("hamacher_product", _hamacher_product),
    "nilpotent_minimum": Norm("nilpotent_minimum", _nilpotent_minimum),
}
"""T-norms, for conjunction and implication."""

SNORMS: dict[str, Norm] = {
    "max": Norm("max", np.maximum, np.maximum.reduce),
    "probabilistic_sum": Norm("probabilistic_sum", _probabilistic_sum),
    "bounded_sum": Norm("bounded_sum", _bounded_sum),
    "drastic_sum": Norm("drastic_sum", _drastic_sum),
    "einstein_sum": Norm("einstein_sum", _einstein_sum),
    "hamacher_sum": Norm("hamacher_sum", _hamacher_sum),
    "nilpotent_maximum": Norm("nilpotent_maximum", _nilpotent_maximum),
    "normalized_sum": Norm("normalized_sum", _normalized_sum),
    "unbounded_sum": Norm("unbounded_sum", np.add, np.add.reduce),
}
"""S-norms, for disjunction and aggregation (``unbounded_sum`` is the plain sum)."""


def _extremely(x: Array) -> Array:
    """2x^2 for x <= 0.5, else 1 - 2(1 - x)^2 (fuzzylite's Extremely)."""
    return np.where(x <= 0.5, 2.0 * x * x, 1.0 - 2.0 * (1.0 - x) * (1.0 - x))


def _seldom(x: Array) -> Array:
    """sqrt(x/2) for x <= 0.5, else 1 - sqrt((1 - x)/2) (fuzzylite's Seldom).

    The inverse of ``extremely``: it pulls degrees towards 0.5, keeping 0, 0.5 and 1.
    """
    return np.where(x <= 0.5, np.sqrt(0.5 * x), 1.0 - np.sqrt(0.5 * (1.0 - x)))


HEDGES: dict[str, Callable[[Array], Array]] = {
    "not": lambda x: 1.0 - x,
    "very": lambda x: x * x,
    "somewhat": np.sqrt,
    "extremely": _extremely,
    "seldom": _seldom,
}
"""Hedges: not = 1 - x, very = x^2, somewhat = sqrt(x), extremely (see :func:`_extremely`),
seldom (see :func:`_seldom`)."""


def _extremely_s(x: float) -> float:
    return 2.0 * x * x if x <= 0.5 else 1.0 - 2.0 * (1.0 - x) * (1.0 - x)


def _seldom_s(x: float) -> float:
    return math.sqrt(0.5 * x) if x <= 0.5 else 1.0 - math.sqrt(0.5 * (1.0 - x))


SCALAR_HEDGES: dict[str, Callable[[float], float]] = {
    "not": lambda x: 1.0 - x,
    "very": lambda x: x * x,
    "somewhat": math.sqrt,
    "extremely": _extremely_s,
    "seldom": _seldom_s,
}
"""The hedges on one float, with the arithmetic of :data:`HEDGES` in the same order (so the
same numbers: +, -, * and sqrt are correctly rounded in both); ValueError below 0 for sqrt.
A power hedge ``^h`` is ``math.pow`` here (ValueError below 0 too), ``np.power`` there: C's
``pow`` both, unless numpy's SIMD build differs from it by an ulp."""


def apply_scalar_hedges(hedges: tuple[str, ...], value: float) -> float:
    """:func:`apply_hedges` on one float (:data:`SCALAR_HEDGES`)."""
    for hedge in reversed(hedges):
        exponent = hedge_power(hedge)
        value = SCALAR_HEDGES[hedge](value) if exponent is None else math.pow(value, exponent)
    return value


def apply_hedges(hedges: tuple[str, ...], values: Array) -> Array:
    """``values`` modified by ``hedges`` applied right to left (``very not x`` = very(not x)); a
    power hedge ``^h`` is x^h (:func:`~fuzzyengine.dsl.statements.hedge_power`)."""
    for hedge in reversed(hedges):
        exponent = hedge_power(hedge)
        values = HEDGES[hedge](values) if exponent is None else np.power(values, exponent)
    return values


def aggregate(snorm: str, values: Array, axis: int = 0) -> Array:
    """Aggregation folded from 0, ``S(...S(S(0, v0), v1)...)``, along ``axis`` (0 if empty)."""
    values = np.asarray(values, dtype=float)
    if values.shape[axis] == 0:
        return np.zeros(np.delete(values.shape, axis))
    return SNORMS[snorm].reduce(values, axis=axis)
