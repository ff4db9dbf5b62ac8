"""Whether a shape's parameters make sense: counts, finiteness, magnitude and each shape's own
constraint (:data:`CONSTRAINTS`), as messages for located diagnostics."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

from ...limits import MAX_MAGNITUDE
from .base import Shape
from .discrete import check_points

Constraint = Callable[[str, Sequence[float]], str | None]


def too_large(values: Sequence[float]) -> bool:
    """Whether a finite one of ``values`` exceeds :data:`MAX_MAGNITUDE` in magnitude."""
    return any(math.isfinite(v) and abs(v) > MAX_MAGNITUDE for v in values)


def listed(p: Sequence[float]) -> str:
    """``[1, 2, 3]``: parameters as a message shows them."""
    return "[" + ", ".join(f"{v:g}" for v in p) + "]"


def _ordered(relation: str, names: str, strict: bool) -> Constraint:
    """``a <= b <= c`` (or ``<``) over the parameters."""
    def check(shape: str, p: Sequence[float]) -> str | None:
        pairs = itertools.pairwise(p)
        ok = all(a < b for a, b in pairs) if strict else all(a <= b for a, b in pairs)
        return None if ok else f"{shape} needs {f' {relation} '.join(names.split())}; found {listed(p)}"
    return check


def _positive(index: int, name: str) -> Constraint:
    def check(shape: str, p: Sequence[float]) -> str | None:
        return None if p[index] > 0 else f"{shape} needs {name} > 0; found {name} = {p[index]:g}"
    return check


def _nonzero(index: int, name: str) -> Constraint:
    def check(shape: str, p: Sequence[float]) -> str | None:
        return None if p[index] != 0 else f"{shape} needs {name} != 0; found {name} = 0"
    return check


def _distinct(names: str) -> Constraint:
    def check(shape: str, p: Sequence[float]) -> str | None:
        return None if p[0] != p[1] else f"{shape} needs {' != '.join(names.split())}; found {listed(p)}"
    return check


def _both(first: Constraint, second: Constraint) -> Constraint:
    def check(shape: str, p: Sequence[float]) -> str | None:
        return first(shape, p) or second(shape, p)
    return check


def _pi(shape: str, p: Sequence[float]) -> str | None:
    a, b, c, d = p
    if a < b <= c < d:
        return None
    return (f"{shape} needs bottom_left < top_left <= top_right < bottom_right; found "
            f"{listed(p)}")


CONSTRAINTS: dict[str, Constraint] = {
    "triangle": _ordered("<=", "a b c", False), "trapezoid": _ordered("<=", "a b c d", False),
    "rectangle": _ordered("<=", "start end", False),
    "left_shoulder": _ordered("<", "c d", True), "right_shoulder": _ordered("<", "a b", True),
    "ramp": _distinct("start end"), "gaussian": _positive(1, "sigma"),
    "bell": _nonzero(1, "width"),
    "s_shape": _ordered("<", "start end", True), "z_shape": _ordered("<", "start end", True),
    "pi_shape": _pi, "spike": _positive(1, "width"), "cosine": _positive(1, "width"),
    "concave": _distinct("inflection end"), "semi_ellipse": _ordered("<", "start end", True),
    "arc": _distinct("start end"), "binary": _distinct("start direction"),
    "gaussian_product": _both(_positive(1, "sigma_a"), _positive(3, "sigma_b")),
    "discrete": check_points,
}
"""Each shape's own condition on its parameters (none: any finite numbers)."""

def _infinite(shape: str, p: Sequence[float]) -> str | None:
    """Infinite parameters: only a trapezoid's outer shoulders (``a = b = -inf`` or
    ``c = d = inf``) and a binary's direction may be infinite."""
    if shape == "trapezoid":
        a, b, c, d = p
        if (a == -math.inf) != (b == -math.inf) or (c == math.inf) != (d == math.inf) \
                or math.inf in (a, b) or -math.inf in (c, d):
            return f"trapezoid may only be open as a = b = -inf or c = d = inf; found {listed(p)}"
        return None
    if shape == "binary":
        return None if math.isfinite(p[0]) else f"binary needs a finite start; found {listed(p)}"
    return None if all(math.isfinite(v) for v in p) else \
        f"{shape} parameters must be finite; found {listed(p)}"


def check_params(shapes: dict[str, Shape], shape: str, params: Sequence[float]) -> str | None:
    """Why ``params`` do not suit ``shape`` among ``shapes`` (a message), or None if they do."""
    if shape not in shapes:
        return f"unknown shape '{shape}'; expected one of {', '.join(shapes)}"
    names = shapes[shape].params
    if len(params) != len(names) and not shapes[shape].variadic:
        return (f"{shape} needs {len(names)} parameter{'s' if len(names) > 1 else ''} "
                f"({', '.join(names)}); found {len(params)}")
    if any(math.isnan(v) for v in params):
        return f"{shape} parameters must be numbers; found NaN in {listed(params)}"
    problem = _infinite(shape, params)
    if problem is None and too_large(params):
        problem = f"{shape} parameters must lie within +-{MAX_MAGNITUDE:g}; found {listed(params)}"
    constraint = CONSTRAINTS.get(shape)
    return problem or (constraint(shape, params) if constraint else None)
