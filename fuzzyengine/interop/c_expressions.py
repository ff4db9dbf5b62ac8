"""The expression language as C99, for one robot per call, with numpy's numbers.

:class:`Emitter` writes the statements of one C function: each named binding (a controller's
term, a selector's potential variable, prediction entry, term or state update) becomes a local
``double`` where it is first read, so nothing unread is computed (C warns of unused
variables) and everything the engine computes and uses is.  A binding of a vector (one value
per sensor) is never stored: a reduction (``sum``, ``count``, ``min_over``, ``max_over``,
``any``, ``all``) is one loop over the ``n`` elements, placed before the statement that reads
it, computing in its body the vector bindings it reads, per element.  Vector inputs are read
from ``in[]`` (:class:`VectorInput`); nothing needs a size known at export time, no heap, no
array sized by ``n``.

The numbers are the engine's (:mod:`fuzzyengine.expressions.evaluation`): IEEE arithmetic,
both of numpy's special values and its choices where C differs - ``min``/``max``/``clip``
propagate NaN and give the second operand on ties (numpy's ``minimum``, ``maximum``);
``sign(-0)`` is 0; ``x^2``, ``x^0.5``, ``x^-1`` are ``x * x``, ``sqrt``, ``1 / x`` as
ndarray's fast paths make them (``(-inf)^0.5`` is NaN, not ``pow``'s inf); a sum adds in
numpy's pairwise order (eight interleaved partial sums, for vectors of up to 128 elements;
longer ones may differ in the last bits); subtrees of numbers and the ruleset's constants
are computed here, by the engine's own evaluator.  The C library's ``exp``, ``log``, ``sin``,
``cos``, ``tan``, ``atan2`` and ``pow`` may differ from numpy's in the last bit.  A function
or operator with no C counterpart (none today) is refused with a located E086.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from ..expressions.evaluation import (
    PREV,
    Binary,
    Call,
    Name,
    Node,
    Number,
    Unary,
    When,
    build_evaluator,
    children,
)
from ..expressions.expression import Expression
from .c_export import c_number

__all__ = ["CANNOT_C", "SUPPORT", "Binding", "Emitter", "Lazy", "Scalar", "Scope", "VectorInput",
           "expression_binding", "support_functions"]

CANNOT_C = "E086"
"""An expression (or a controller's part) that has no C counterpart."""

_BINARY_C = {"+": "+", "-": "-", "*": "*", "/": "/", "<": "<", "<=": "<=", ">": ">",
             ">=": ">=", "==": "==", "!=": "!=", "and": "&&", "or": "||"}
_UNARY_C = {"-": "-", "not": "!"}
_FUNCTIONS_C = {"abs": "fabs", "sqrt": "sqrt", "exp": "exp", "log": "log", "sin": "sin",
                "cos": "cos", "tan": "tan", "sign": "fz_sign", "floor": "floor", "ceil": "ceil",
                "atan2": "atan2"}
_FOLDS_C = {"min": "fz_min", "max": "fz_max"}
_POWERS_C = {2.0: "({0} * {0})", 0.5: "sqrt({0})", -1.0: "(1.0 / {0})"}
"""ndarray's fast paths of ``x ** c`` (numpy's ``fast_scalar_power``) that differ from pow."""
_REDUCTIONS_C = {"sum": "0.0", "count": "0.0", "min_over": "INFINITY",
                 "max_over": "-INFINITY", "any": "0", "all": "1"}
"""Each reduction's start (its identity, as the engine's Reduction)."""

SUPPORT: dict[str, str] = {
    "fz_min": "static double fz_min(double a, double b) { return (a < b || a != a) ? a : b; }\n",
    "fz_max": "static double fz_max(double a, double b) { return (a > b || a != a) ? a : b; }\n",
    "fz_sign": ("static double fz_sign(double x) "
                "{ return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : x == 0.0 ? 0.0 : x; }\n"),
    "fz_sum": """\
/* numpy's pairwise sum of n values given one at a time (up to 128: eight partial sums). */
typedef struct { double r[8], total; int i, n; } fz_sum;
static void fz_sum_start(fz_sum *a, int n) { a->total = 0.0; a->i = 0; a->n = n; }
static void fz_sum_fold(fz_sum *a) {
    a->total = ((a->r[0] + a->r[1]) + (a->r[2] + a->r[3])) + ((a->r[4] + a->r[5]) + (a->r[6] + a->r[7]));
}
static void fz_sum_add(fz_sum *a, double x) {
    int blocks = a->n - a->n % 8;
    if (a->n < 8) a->total += x;
    else if (a->i < 8) a->r[a->i] = x;
    else if (a->i < blocks) a->r[a->i % 8] += x;
    else {
        if (a->i == blocks) fz_sum_fold(a);
        a->total += x;
    }
    a->i++;
}
static double fz_sum_end(fz_sum *a) {
    if (a->n >= 8 && a->n % 8 == 0) fz_sum_fold(a);
    return 0.0 + a->total;
}
""",
}
"""The helpers generated code may call, by name (emitted only when called: C warns of unused
static functions)."""


def support_functions(code: str) -> dict[str, str]:
    """The helpers ``code`` calls, in :data:`SUPPORT`'s order."""
    return {name: text for name, text in SUPPORT.items() if name in code}


@dataclass(frozen=True)
class Scalar:
    """A value per robot already in C: an input ``in[k]``, a state field, a local."""

    code: str


@dataclass(frozen=True)
class VectorInput:
    """A vector input: element ``j`` is ``in[offset + j]`` (``offset`` a C expression)."""

    offset: str


@dataclass(eq=False)
class Lazy:
    """A binding computed where first read: ``make(loop)`` gives its C expression (``loop``:
    the reduction loop reading it per element, for a vector; None for a scalar)."""

    label: str
    vector: bool
    make: Callable[[Loop | None], str]


Binding = Scalar | VectorInput | Lazy
Scope = Mapping[str, Binding]


def expression_binding(emitter: Emitter, label: str, expr: Expression, scope: Scope) -> Lazy:
    """``expr`` over ``scope`` (the names bound before it), computed where first read."""
    return Lazy(label, expr.vector, lambda loop: emitter.code(expr, expr.root, scope, loop))


@dataclass
class Loop:
    """A reduction loop being written: the statements of its body, and the vector bindings
    already computed there (each once per element)."""

    lines: list[str] = field(default_factory=list)
    computed: dict[int, str] = field(default_factory=dict)


class Emitter:
    """Writes one C function's statements (``lines``, in order) from expressions over named
    bindings; ``constants`` are the ruleset's (their subtrees are computed here)."""

    def __init__(self, constants: Mapping[str, float], indent: str = "    ") -> None:
        self.constants = dict(constants)
        self.indent = indent
        self.lines: list[str] = []
        self.computed: dict[int, str] = {}
        self.count = 0

    def local(self, label: str, code: str, ctype: str = "double") -> str:
        """A new local ``LABEL_K`` holding ``code``; its name."""
        self.count += 1
        name = f"{label}_{self.count}"
        self.lines.append(f"{self.indent}{ctype} {name} = {code};")
        return name

    def read(self, binding: Binding) -> str:
        """A scalar binding's C expression (computing it first if it is lazy)."""
        assert not isinstance(binding, VectorInput)
        return self._read(binding, None)

    def expression(self, expr: Expression, scope: Scope) -> str:
        """The C expression of a per-robot number (a double) or condition (an int)."""
        return self.code(expr, expr.root, scope, None)

    def _read(self, binding: Binding, loop: Loop | None) -> str:
        if isinstance(binding, Scalar):
            return binding.code
        if isinstance(binding, VectorInput):
            assert loop is not None  # the checker's ranks: vectors are read inside reductions
            return f"in[{binding.offset} + j]"
        if binding.vector:
            assert loop is not None
            if id(binding) not in loop.computed:
                code = binding.make(loop)
                self.count += 1
                loop.computed[id(binding)] = name = f"{binding.label}_{self.count}"
                loop.lines.append(f"double {name} = {code};")
            return loop.computed[id(binding)]
        if id(binding) not in self.computed:
            self.computed[id(binding)] = self.local(binding.label, binding.make(None))
        return self.computed[id(binding)]

    def code(self, expr: Expression, node: Node, scope: Scope, loop: Loop | None) -> str:
        """The C expression of ``node`` (of ``expr``, which locates errors) over ``scope``;
        inside ``loop``, per element ``j``."""
        folded = self._constant(node)
        if folded is not None:
            return folded
        if isinstance(node, Name):
            return self._read(scope[node.name], loop)
        parts = [self.code(expr, child, scope, loop) for child in children(node)
                 if not (isinstance(node, Call) and node.function in _REDUCTIONS_C)]
        if isinstance(node, Unary) and node.op in _UNARY_C:
            return f"({_UNARY_C[node.op]}{parts[0]})"
        if isinstance(node, Binary) and node.op == "^":
            exponent = self._constant_value(node.right)
            if exponent is not None and float(exponent) in _POWERS_C:
                return _POWERS_C[float(exponent)].format(parts[0])
            return f"pow({parts[0]}, {parts[1]})"
        if isinstance(node, Binary) and node.op in _BINARY_C:
            return f"({parts[0]} {_BINARY_C[node.op]} {parts[1]})"
        if isinstance(node, When):
            return f"({parts[1]} ? {parts[0]} : {parts[2] if len(parts) == 3 else '0.0'})"
        if isinstance(node, Call):
            call = self._call(expr, node, scope, parts)
            if call is not None:
                return call
        raise ConfigError([expr.diagnostic(node.pos, CANNOT_C, (
            f"cannot export to C: '{_describe(node)}' has no C counterpart"))])

    def _call(self, expr: Expression, node: Call, scope: Scope, args: list[str]) -> str | None:
        """A function's or reduction's C (None: it has none)."""
        if node.function in _REDUCTIONS_C:
            return self._reduction(expr, node, scope)
        if node.function in _FUNCTIONS_C:
            return f"{_FUNCTIONS_C[node.function]}({', '.join(args)})"
        if node.function in _FOLDS_C:
            folded = args[0]
            for arg in args[1:]:
                folded = f"{_FOLDS_C[node.function]}({folded}, {arg})"
            return folded
        if node.function == "clip":
            return f"fz_min(fz_max({args[0]}, {args[1]}), {args[2]})"
        return None

    def _reduction(self, expr: Expression, node: Call, scope: Scope) -> str:
        """A loop over the elements before the current statement; the result's local."""
        loop = Loop()
        body = self.code(expr, node.args[0], scope, loop)
        test = None if node.where is None else self.code(expr, node.where, scope, loop)
        start = _REDUCTIONS_C[node.function]
        element = body if test is None else f"{test} ? {body} : {start}"
        if node.function == "count":
            element = f"{body} ? 1.0 : 0.0" if test is None else f"({test} && {body}) ? 1.0 : 0.0"
        self.count += 1
        result = f"{node.function}_{self.count}"
        fold = {"sum": f"fz_sum_add(&{result}_acc, e);", "count": f"{result} += e;",
                "min_over": f"{result} = fz_min({result}, e);",
                "max_over": f"{result} = fz_max({result}, e);",
                "any": f"{result} = {result} || e;", "all": f"{result} = {result} && e;"}
        kind = "int" if node.function in ("any", "all") else "double"
        pad = self.indent
        if node.function == "sum":
            self.lines += [f"{pad}fz_sum {result}_acc;", f"{pad}fz_sum_start(&{result}_acc, n);"]
        else:
            self.lines.append(f"{pad}{kind} {result} = {start};")
        self.lines += [f"{pad}for (int j = 0; j < n; j++) {{",
                       *(f"{pad}    {line}" for line in loop.lines),
                       f"{pad}    {kind} e = {element};",
                       f"{pad}    {fold[node.function]}", f"{pad}}}"]
        if node.function == "sum":
            self.lines.append(f"{pad}double {result} = fz_sum_end(&{result}_acc);")
        return result

    def _constant_value(self, node: Node) -> float | bool | None:
        """The value of a subtree of numbers and constants, as the engine computes it."""
        if not all(isinstance(n, Number) or (isinstance(n, Name) and n.name in self.constants)
                   for n in _leaves(node)):
            return None
        with np.errstate(all="ignore"):
            value = build_evaluator(node, frozenset())(self.constants, {})
        return bool(value) if isinstance(value, (bool, np.bool_)) else float(value)

    def _constant(self, node: Node) -> str | None:
        value = self._constant_value(node)
        if value is None:
            return None
        if isinstance(value, bool):
            return "1" if value else "0"
        return f"({c_number(value)})" if value < 0 else c_number(value)


def _leaves(node: Node) -> Iterator[Node]:
    """The subtree's names, numbers and ``prev()`` calls (never constant)."""
    if isinstance(node, (Name, Number)) or (isinstance(node, Call) and node.function == PREV):
        yield node if not isinstance(node, Call) else Name(PREV)
        return
    for child in children(node):
        yield from _leaves(child)


def _describe(node: Node) -> str:
    if isinstance(node, Call):
        return f"{node.function}()"
    if isinstance(node, (Unary, Binary)):
        return node.op
    return type(node).__name__
