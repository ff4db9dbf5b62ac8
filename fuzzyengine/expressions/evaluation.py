"""The expression language's syntax tree, its function tables, and its compilation to numpy.

:mod:`fuzzyengine.expressions.expression` parses and checks text into the frozen nodes below; this module
turns a checked tree into a tree of closures, once, so that evaluating on a batch costs only
the numpy calls (no parsing, no dispatch on node types).

Shapes.  Every array in an environment has the batch axis first: a per-sample scalar has
shape ``(N,)``, a vector (one value per sensor, say) ``(N, K)``; constants are floats.  Which
names are vectors is declared when parsing, so the compiler knows each node's *rank* (0: one
value per sample, 1: one per vector element) and lines a rank-0 operand up with a rank-1 one
by giving it a trailing axis (``(N,)`` → ``(N, 1)``); after that, broadcasting is numpy's.
Reductions (``sum``, ``count``, ``min_over``, ``max_over``, ``any``, ``all``) act on the last
axis and give rank 0.

Arithmetic is numpy's, including its special values: ``x / 0`` is ±inf, ``0 / 0``,
``sqrt(-1)`` and ``log(-1)`` are nan, ``log(0)`` is -inf, overflow is inf; nan propagates
through ``min`` and ``max``; a comparison with nan is false (``A when nan < 1 else B`` is B).
Both branches of ``when`` are computed, so an unselected branch may hold inf or nan harmlessly;
:meth:`Expression.evaluate` silences numpy's warnings for that reason.  Guard denominators
explicitly (``x / max(d, floor)``) where a value must stay finite.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import reduce
from typing import Any

import numpy as np

from ..errors import InputError

NUMBER = "number"
BOOLEAN = "boolean"
"""The two static kinds: a value is a number or a condition (the result of a comparison)."""

Env = Mapping[str, Any]
Evaluator = Callable[[Env, Env], Any]
"""A compiled node: (current values, previous values) → array, float or bool."""


def _pos() -> Any:
    return field(default=(1, 1), compare=False, repr=False, kw_only=True)


@dataclass(frozen=True)
class Number:
    """A numeric literal (or the built-in constants ``pi``, ``inf``)."""

    value: float
    pos: tuple[int, int] = _pos()
    """(line, column) in the expression's text, 1-based; not part of equality."""


@dataclass(frozen=True)
class Name:
    """A variable or declared constant, read from the environment."""

    name: str
    pos: tuple[int, int] = _pos()


@dataclass(frozen=True)
class Unary:
    """``-x`` or ``not c``."""

    op: str
    operand: Node
    pos: tuple[int, int] = _pos()


@dataclass(frozen=True)
class Binary:
    """Arithmetic (``+ - * / ^``), a comparison, or ``and``/``or``."""

    op: str
    left: Node
    right: Node
    pos: tuple[int, int] = _pos()


@dataclass(frozen=True)
class Call:
    """``f(a, b, ...)``, a reduction ``sum(x where c)``, or ``prev(x)``."""

    function: str
    args: tuple[Node, ...]
    where: Node | None = None
    pos: tuple[int, int] = _pos()


@dataclass(frozen=True)
class When:
    """``value when condition else otherwise``; a missing ``else`` means 0."""

    value: Node
    condition: Node
    otherwise: Node | None = None
    pos: tuple[int, int] = _pos()


Node = Number | Name | Unary | Binary | Call | When


def children(node: Node) -> tuple[Node, ...]:
    """The direct sub-expressions of ``node``, in source order."""
    if isinstance(node, Unary):
        return (node.operand,)
    if isinstance(node, Binary):
        return (node.left, node.right)
    if isinstance(node, Call):
        return node.args + ((node.where,) if node.where is not None else ())
    if isinstance(node, When):
        tail = (node.otherwise,) if node.otherwise is not None else ()
        return (node.value, node.condition, *tail)
    return ()


@dataclass(frozen=True)
class Operator:
    """An operator's kernel and static kinds (of every operand, and of its result)."""

    kernel: Callable[..., Any]
    operand: str = NUMBER
    result: str = NUMBER


def _power(base: Any, exponent: Any) -> Any:
    """``base ^ exponent`` by numpy: ``(-8)^(1/3)`` is nan, never complex.

    Arrays take ndarray's fast paths for ``x^2``, ``x^0.5``, ``x^-1`` (``np.power`` is ~100x
    slower on them).
    """
    if isinstance(base, np.ndarray):
        return base**exponent
    return np.power(base, exponent)


UNARY = {"-": Operator(operator.neg), "not": Operator(np.logical_not, BOOLEAN, BOOLEAN)}
BINARY = {
    "+": Operator(operator.add), "-": Operator(operator.sub), "*": Operator(operator.mul),
    "/": Operator(np.true_divide), "^": Operator(_power),
    "<": Operator(operator.lt, NUMBER, BOOLEAN), "<=": Operator(operator.le, NUMBER, BOOLEAN),
    ">": Operator(operator.gt, NUMBER, BOOLEAN), ">=": Operator(operator.ge, NUMBER, BOOLEAN),
    "==": Operator(operator.eq, NUMBER, BOOLEAN), "!=": Operator(operator.ne, NUMBER, BOOLEAN),
    "and": Operator(np.logical_and, BOOLEAN, BOOLEAN),
    "or": Operator(np.logical_or, BOOLEAN, BOOLEAN),
}


@dataclass(frozen=True)
class Function:
    """An elementwise function: its kernel and how many arguments it takes (``None``: any)."""

    kernel: Callable[..., Any]
    min_args: int = 1
    max_args: int | None = 1


def _clip(x: Any, low: Any, high: Any) -> Any:
    """``clip(x, lo, hi)`` = min(max(x, lo), hi), elementwise."""
    return np.minimum(np.maximum(x, low), high)


FUNCTIONS = {
    "abs": Function(np.abs), "sqrt": Function(np.sqrt), "exp": Function(np.exp),
    "log": Function(np.log), "sin": Function(np.sin), "cos": Function(np.cos),
    "tan": Function(np.tan), "sign": Function(np.sign), "floor": Function(np.floor),
    "ceil": Function(np.ceil), "atan2": Function(np.arctan2, 2, 2), "clip": Function(_clip, 3, 3),
    "min": Function(lambda *xs: reduce(np.minimum, xs), 2, None),
    "max": Function(lambda *xs: reduce(np.maximum, xs), 2, None),
}


@dataclass(frozen=True)
class Reduction:
    """A reduction over a vector's last axis: ``ufunc.reduce`` from ``identity``.

    Elements where the ``where`` test is false are replaced by the identity, so an empty
    selection gives sum 0, count 0, min_over inf, max_over -inf, any false, all true.
    """

    ufunc: np.ufunc
    identity: float | bool
    operand: str = NUMBER
    result: str = NUMBER


REDUCTIONS = {
    "sum": Reduction(np.add, 0.0), "min_over": Reduction(np.minimum, np.inf),
    "max_over": Reduction(np.maximum, -np.inf), "count": Reduction(np.add, 0.0, BOOLEAN),
    "any": Reduction(np.logical_or, False, BOOLEAN, BOOLEAN),
    "all": Reduction(np.logical_and, True, BOOLEAN, BOOLEAN),
}
PREV = "prev"
"""``prev(x)``: the value of ``x`` at the previous step, read from the second environment."""


def build_evaluator(node: Node, vectors: frozenset[str]) -> Evaluator:
    """Compile a checked tree into closures; ``vectors`` are the names with shape (N, K)."""
    return _compile(node, vectors)[0]


def _compile(node: Node, vectors: frozenset[str]) -> tuple[Evaluator, int, bool]:
    """(evaluator, rank, constant) of ``node``; constant subtrees are evaluated once here."""
    if isinstance(node, Number):
        return _constant(node.value), 0, True
    if isinstance(node, Name):
        return _lookup(node.name, current=True), int(node.name in vectors), False
    if isinstance(node, Call) and node.function == PREV:
        name = node.args[0]
        assert isinstance(name, Name)  # checked by the parser
        return _lookup(name.name, current=False), int(name.name in vectors), False
    parts = [_compile(child, vectors) for child in children(node)]
    rank = max(part[1] for part in parts)
    evaluators = [f if r == rank else _as_column(f) for f, r, _ in parts]
    evaluator = _combine(node, evaluators)
    if isinstance(node, Call) and node.function in REDUCTIONS:
        rank = 0
    if all(part[2] for part in parts):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return _constant(evaluator({}, {})), rank, True
    return evaluator, rank, False


def _constant(value: Any) -> Evaluator:
    return lambda env, prev: value


def _lookup(name: str, current: bool) -> Evaluator:
    if current:
        return lambda env, prev: env[name]
    return lambda env, prev: prev[name]


def _as_column(evaluator: Evaluator) -> Evaluator:
    """A per-sample operand met with a vector: (N,) → (N, 1), so it pairs with each element."""
    def column(env: Env, prev: Env) -> Any:
        value = evaluator(env, prev)
        return value[:, None] if isinstance(value, np.ndarray) and value.ndim == 1 else value
    return column


def _combine(node: Node, parts: list[Evaluator]) -> Evaluator:
    """The evaluator of ``node`` given those of its children (in :func:`children` order)."""
    if isinstance(node, Unary):
        return _apply(UNARY[node.op].kernel, parts)
    if isinstance(node, Binary):
        return _apply(BINARY[node.op].kernel, parts)
    if isinstance(node, When):
        value, condition = parts[0], parts[1]
        otherwise = parts[2] if len(parts) == 3 else _constant(0.0)
        return lambda env, prev: np.where(condition(env, prev), value(env, prev),
                                          otherwise(env, prev))
    assert isinstance(node, Call)
    if node.function in REDUCTIONS:
        test = parts[1] if node.where is not None else None
        return _reducer(node.function, parts[0], test)
    return _apply(FUNCTIONS[node.function].kernel, parts)


def _apply(kernel: Callable[..., Any], parts: list[Evaluator]) -> Evaluator:
    if len(parts) == 1:
        (only,) = parts
        return lambda env, prev: kernel(only(env, prev))
    if len(parts) == 2:
        left, right = parts
        return lambda env, prev: kernel(left(env, prev), right(env, prev))
    return lambda env, prev: kernel(*[part(env, prev) for part in parts])


def _reducer(name: str, body: Evaluator, test: Evaluator | None) -> Evaluator:
    """``name(body where test)`` over the last axis (Reduction's docstring: empty selections)."""
    spec = REDUCTIONS[name]
    ufunc, identity = spec.ufunc, spec.identity
    dtype = bool if spec.result == BOOLEAN else float

    def run(env: Env, prev: Env) -> Any:
        values = body(env, prev)
        values = np.asarray(values if test is None else np.where(test(env, prev), values, identity))
        if values.ndim != 2:
            raise InputError(
                f"{name}(...) reduces over the last axis of vectors of shape (N, K), but its "
                f"argument has shape {values.shape}: give per-sample scalars as (N,) arrays "
                "and vectors as (N, K) arrays")
        return ufunc.reduce(values, axis=-1, dtype=dtype, initial=identity)
    return run
