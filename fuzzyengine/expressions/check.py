"""The expression language's static checks: each node's kind (number or condition) and rank.

:class:`Checker` walks a parsed tree once and collects every problem with its position:
unknown function (E481), number of arguments (E482), kinds (E483), misuse of ``prev`` or
``where`` (E484), reductions that read no vector (E486).  :func:`suggestion` says "did you
mean" for an unknown function or name.  Used by :func:`fuzzyengine.expressions.expression.parse_expression`.
"""

from __future__ import annotations

from ..errors import did_you_mean
from .evaluation import (
    BINARY,
    BOOLEAN,
    FUNCTIONS,
    NUMBER,
    PREV,
    REDUCTIONS,
    UNARY,
    Binary,
    Call,
    Name,
    Node,
    Number,
    Unary,
    When,
    children,
)

__all__ = ["Checker", "Problem", "suggestion"]

_SHOWN = 12
"""How many candidates an "unknown name" message lists when none is close."""


def suggestion(name: str, candidates: list[str], what: str) -> str:
    """``; did you mean 'x'?`` for a close candidate, else (some of) the candidates."""
    folded = [c for c in candidates if c.lower() == name.lower()]
    hint = f"; did you mean '{folded[0]}'?" if folded else did_you_mean(name, candidates)
    if hint:
        return hint
    if not candidates:
        return f"; no {what} are declared"
    shown = ", ".join(candidates[:_SHOWN]) + (", ..." if len(candidates) > _SHOWN else "")
    return f"; the known {what} are {shown}"


_KIND_WORDS = {NUMBER: "a number", BOOLEAN: "a condition"}
Problem = tuple[tuple[int, int], str, str]


class Checker:
    """Computes each node's (kind, rank) and collects every problem (position, code, message).

    Rank 0 is one value per sample, 1 one per element of a declared vector.  After a problem
    a node still reports the kind it should have had, so one slip gives one message.
    """

    def __init__(self, vectors: frozenset[str]) -> None:
        self.vectors = vectors
        self.problems: list[Problem] = []

    def check(self, node: Node) -> tuple[str, int]:
        if isinstance(node, Number):
            return NUMBER, 0
        if isinstance(node, Name):
            return NUMBER, int(node.name in self.vectors)
        if isinstance(node, Unary):
            spec = UNARY[node.op]
            return spec.result, self.expect(node.operand, spec.operand,
                                            f"the operand of '{node.op}'")
        if isinstance(node, Binary):
            spec = BINARY[node.op]
            left = self.expect(node.left, spec.operand, f"the left side of '{node.op}'")
            right = self.expect(node.right, spec.operand, f"the right side of '{node.op}'")
            return spec.result, max(left, right)
        if isinstance(node, When):
            ranks = [self.expect(node.value, NUMBER, "the value before 'when'"),
                     self.expect(node.condition, BOOLEAN, "the test after 'when'")]
            if node.otherwise is not None:
                ranks.append(self.expect(node.otherwise, NUMBER, "the value after 'else'"))
            return NUMBER, max(ranks)
        return self.call(node)

    def expect(self, node: Node, kind: str, what: str) -> int:
        """Check ``node`` and that it is of ``kind``; its rank."""
        found, rank = self.check(node)
        if found != kind:
            self.report(node, "E483",
                        f"{what} must be {_KIND_WORDS[kind]}, found {_KIND_WORDS[found]}")
        return rank

    def report(self, node: Node, code: str, message: str) -> None:
        self.problems.append((node.pos, code, message))

    def call(self, node: Call) -> tuple[str, int]:
        if node.function == PREV:
            return self.prev(node)
        if node.function in REDUCTIONS:
            return self.reduction(node)
        if node.function not in FUNCTIONS:
            known = sorted([*FUNCTIONS, *REDUCTIONS, PREV])
            self.report(node, "E481", f"unknown function '{node.function}'"
                        + suggestion(node.function, known, "functions"))
            return NUMBER, max([self.check(arg)[1] for arg in children(node)], default=0)
        spec = FUNCTIONS[node.function]
        self.arity(node, spec.min_args, spec.max_args)
        if node.where is not None:
            self.report(node.where, "E484", f"'where' only goes in a reduction "
                        f"({', '.join(REDUCTIONS)}); {node.function} is elementwise")
        single = len(node.args) == 1
        return NUMBER, max([self.expect(arg, NUMBER, f"the argument of {node.function}" if single
                                        else f"argument {i} of {node.function}")
                            for i, arg in enumerate(node.args, 1)], default=0)

    def arity(self, node: Call, low: int, high: int | None) -> None:
        found = len(node.args)
        if low <= found and (high is None or found <= high):
            return
        plural = "" if low == 1 else "s"
        wanted = f"at least {low} arguments" if high is None else f"{low} argument{plural}"
        over = f"{node.function}_over"
        hint = f" (to reduce over a vector, use {over})" if over in REDUCTIONS else ""
        self.report(node, "E482", f"{node.function} takes {wanted}, found {found}" + hint)

    def prev(self, node: Call) -> tuple[str, int]:
        if len(node.args) == 1 and isinstance(node.args[0], Name) and node.where is None:
            return NUMBER, int(node.args[0].name in self.vectors)
        self.report(node, "E484", "prev takes one variable name, e.g. prev(psi)")
        return NUMBER, 0

    def reduction(self, node: Call) -> tuple[str, int]:
        spec = REDUCTIONS[node.function]
        if len(node.args) != 1:
            self.report(node, "E482", f"{node.function} takes 1 argument (and an optional "
                        f"'where' test), found {len(node.args)}")
            return spec.result, 0
        rank = self.expect(node.args[0], spec.operand, f"the argument of {node.function}")
        if node.where is not None:
            rank = max(rank, self.expect(node.where, BOOLEAN, "the test after 'where'"))
        if rank == 0:
            declared = ", ".join(sorted(self.vectors)) or "none"
            self.report(node, "E486", f"{node.function} reduces over a vector, but its argument "
                        f"reads no vector variable (declared vectors: {declared})")
        return spec.result, 0
