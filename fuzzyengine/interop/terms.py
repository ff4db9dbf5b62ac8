"""FuzzyLite term classes → our term mappings (``{shape: triangle, params: [...]}``).

Each fuzzylite class maps to the shape with the same membership function (docs/design.md,
"Shapes"); a trailing extra number is the term's height.  ``Discrete`` point lists (and FCL's
``(x, y)`` points, read as Discrete) become a triangle, trapezoid or shoulder when they are
exactly one, else a ``discrete`` shape; ``Function`` (a formula) is reported by name.
"""

from __future__ import annotations

import math
from itertools import pairwise
from typing import Any

from ..errors import Location
from ..fuzzy.shapes import check_params
from .records import INVALID, UNSUPPORTED, EngineDef, TermDef, parse_number

FLL_SHAPES = {
    "Triangle": ("triangle", "a b c"), "Trapezoid": ("trapezoid", "a b c d"),
    "Gaussian": ("gaussian", "mean sigma"), "Bell": ("bell", "centre width slope"),
    "Sigmoid": ("sigmoid", "inflection slope"), "Ramp": ("ramp", "start end"),
    "Rectangle": ("rectangle", "start end"),
    "SShape": ("s_shape", "start end"), "ZShape": ("z_shape", "start end"),
    "PiShape": ("pi_shape", "bottom_left top_left top_right bottom_right"),
    "Spike": ("spike", "centre width"), "Cosine": ("cosine", "centre width"),
    "Concave": ("concave", "inflection end"), "SemiEllipse": ("semi_ellipse", "start end"),
    "Arc": ("arc", "start end"),
    "SigmoidDifference": ("sigmoid_difference", "left rising falling right"),
    "SigmoidProduct": ("sigmoid_product", "left rising falling right"),
    "GaussianProduct": ("gaussian_product", "mean_a sigma_a mean_b sigma_b"),
    "Binary": ("binary", "start direction"),
}
"""fuzzylite class -> (our shape, parameter names); the height may follow."""
VALUE_CLASSES = ("Constant", "Linear")
"""Takagi-Sugeno consequents: values rather than membership functions."""
NOT_YET = ("Function",)
"""fuzzylite terms we have no shape for (yet)."""

Mapping = dict[str, Any]


def convert_term(engine: EngineDef, term: TermDef, inputs: list[str]) -> Mapping | None:
    """Our mapping for ``term``, or None after reporting why it cannot be imported.

    ``inputs`` are the engine's input names in declaration order (a Linear term has one
    coefficient for each, then an optional constant).
    """
    values = _numbers(engine, term)
    if values is None:
        return None
    if term.kind in FLL_SHAPES:
        shape, names = FLL_SHAPES[term.kind]
        return _shaped(engine, term, shape, names.split(), values)
    if term.kind == "Constant":
        if len(values) != 1:
            return _bad(engine, term.loc, f"Constant takes 1 value; found {len(values)}")
        return {"shape": "constant", "params": values}
    if term.kind == "Linear":
        return _linear(engine, term, values, inputs)
    if term.kind == "Discrete":
        return _discrete(engine, term, values)
    if term.kind in NOT_YET:
        engine.report(term.loc, UNSUPPORTED, f"fuzzylite term '{term.kind}' is not supported yet")
    else:
        engine.report(term.loc, INVALID, f"unknown term class '{term.kind}'")
    return None


def _numbers(engine: EngineDef, term: TermDef) -> list[float] | None:
    """The term's parameters as numbers (None after reporting one that is not)."""
    if term.kind in NOT_YET:
        return []  # reported by name by the caller; its parameters may not even be numbers
    values = []
    for word, where in term.args:
        number = parse_number(word)
        if number is None:
            engine.report(where, INVALID, f"term parameter '{word}' is not a number")
            return None
        values.append(number)
    return values


def _bad(engine: EngineDef, where: Location, message: str) -> Mapping | None:
    """Report an invalid term; its mapping is None."""
    engine.report(where, INVALID, message)
    return None


def _shaped(engine: EngineDef, term: TermDef, shape: str, names: list[str],
            values: list[float]) -> Mapping | None:
    if len(values) not in (len(names), len(names) + 1):
        return _bad(engine, term.loc, f"{term.kind} takes {len(names)} parameters "
                    f"({' '.join(names)}) and an optional height; found {len(values)}")
    params, height = values[:len(names)], values[len(names)] if len(values) > len(names) else 1.0
    if shape in ("rectangle", "semi_ellipse") and params[0] > params[1]:
        params.reverse()  # fuzzylite takes these between min(s, e) and max(s, e)
    return _mapping(engine, term.loc, shape, params, height)


def _mapping(engine: EngineDef, where: Location, shape: str, params: list[float],
             height: float) -> Mapping | None:
    """``{shape, params[, height]}`` once both are checked."""
    problem = check_params(shape, params)
    if problem is not None:
        return _bad(engine, where, problem)
    if not 0.0 < height <= 1.0:
        engine.report(where, UNSUPPORTED,
                      f"term heights outside (0, 1] are not supported; found {height:g}")
        return None
    mapping: Mapping = {"shape": shape, "params": params}
    if height != 1.0:
        mapping["height"] = height
    return mapping


def _linear(engine: EngineDef, term: TermDef, values: list[float],
            inputs: list[str]) -> Mapping | None:
    """``Linear c1 ... cn [k]``: one coefficient per engine input, in declaration order."""
    if len(values) not in (len(inputs), len(inputs) + 1):
        return _bad(engine, term.loc,
                    f"Linear takes one coefficient for each of the {len(inputs)} inputs "
                    f"({', '.join(inputs)}) and an optional constant; found {len(values)} numbers")
    if not all(math.isfinite(v) for v in values):
        return _bad(engine, term.loc, "Linear coefficients must be finite")
    constant = values[len(inputs)] if len(values) > len(inputs) else 0.0
    coefficients = dict(zip(inputs, values[:len(inputs)], strict=True))
    return {"shape": "linear", "coefficients": coefficients, "constant": constant}


def _discrete(engine: EngineDef, term: TermDef, values: list[float]) -> Mapping | None:
    """Points ``x1 y1 ... xn yn [h]``, linear between and constant beyond the ends (as
    ``numpy.interp``): a triangle, trapezoid or shoulder when they are exactly one, else our
    ``discrete`` shape."""
    height = values.pop() if len(values) % 2 else 1.0
    points = _trimmed(list(zip(values[0::2], values[1::2], strict=True)))
    xs, ys = [x for x, _ in points], [y for _, y in points]
    top = max(ys, default=0.0)
    pattern = tuple(round(y / top) if top > 0 and y in (0.0, top) else -1 for y in ys)
    shape = {(0, 1, 0): "triangle", (0, 1, 1, 0): "trapezoid", (1, 0): "left_shoulder",
             (0, 1): "right_shoulder"}.get(pattern)
    if shape is None or any(a >= b for a, b in pairwise(xs)):
        return _mapping(engine, term.loc, "discrete", values, height)
    return _mapping(engine, term.loc, shape, xs, height * top)


def _trimmed(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Points without the flat runs at either end that the constant extension makes redundant
    (found by index and cut once: cutting a point at a time copied the list each time)."""
    first, last = 0, len(points) - 1
    while first < last and points[first][1] == points[first + 1][1]:
        first += 1
    while last > first and points[last][1] == points[last - 1][1]:
        last -= 1
    return points[first:last + 1]
