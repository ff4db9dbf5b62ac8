"""The rule statements the DSL reads and writes: premises, consequents, rules and grids.

Frozen, located nodes (:func:`~fuzzyengine.errors.located`: a location is not part of
equality).  Premises are small expression trees (:class:`Atom`, :class:`Not`, :class:`And`,
:class:`Or`); a :class:`Grid` stands for every combination of the terms of its variables and is
expanded into plain :class:`Rule` objects when the model is built
(:mod:`fuzzyengine.model.build`).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import Location, located

HEDGES = ("not", "very", "somewhat", "extremely", "seldom")
"""The hedge words; a power hedge ``^h`` (x to the power h > 0, finite) is the string
:func:`power_hedge` writes."""


def power_hedge(exponent: float) -> str:
    """The hedge ``^h``: its exponent written as a whole number when it is one, else ``repr``."""
    value = float(exponent)
    return f"^{int(value)}" if value.is_integer() and abs(value) < 1e15 else f"^{value!r}"


def hedge_power(hedge: str) -> float | None:
    """The exponent of a power hedge ``^h``; None for a hedge word."""
    return float(hedge[1:]) if hedge.startswith("^") else None


@dataclass(frozen=True)
class Atom:
    """``VARIABLE is HEDGE... TERM``; hedges apply right to left (``very not x`` = very(not x),
    ``^3 very x`` = (x^2)^3)."""

    variable: str
    term: str
    hedges: tuple[str, ...] = ()
    loc: Location = located()


@dataclass(frozen=True)
class Not:
    """``not (EXPR)``: the complement 1 - x."""

    operand: Premise
    loc: Location = located()


@dataclass(frozen=True)
class And:
    """Conjunction of two or more premises (the block's conjunction T-norm)."""

    operands: tuple[Premise, ...]
    loc: Location = located()


@dataclass(frozen=True)
class Or:
    """Disjunction of two or more premises (the block's disjunction S-norm)."""

    operands: tuple[Premise, ...]
    loc: Location = located()


Premise = Atom | Not | And | Or


@dataclass(frozen=True)
class Consequent:
    """``VARIABLE is ...``: a named term (with hedges), a centre for a per-rule set, or ``?``.

    Exactly one of ``term`` and ``centre`` is set, unless ``learned``: then neither is, and the
    rule's set sits at the variable's ``rule_sets.initial_centre`` until learning moves it.
    """

    variable: str
    term: str | None = None
    centre: float | None = None
    learned: bool = False
    hedges: tuple[str, ...] = ()
    loc: Location = located()


@dataclass(frozen=True)
class Rule:
    """``if PREMISE then CONSEQUENT, ... [with WEIGHT]``.

    ``tag`` names where the rule came from (``grid``, or the tag of the rules item it was
    written in, e.g. ``seed``), so learning can treat expert seeds apart.
    """

    premise: Premise
    consequents: tuple[Consequent, ...]
    weight: float = 1.0
    tag: str = ""
    loc: Location = located()


@dataclass(frozen=True)
class GridAxis:
    """One variable of a grid statement and the terms it ranges over (empty = all terms)."""

    variable: str
    terms: tuple[str, ...] = ()
    loc: Location = located()


@dataclass(frozen=True)
class Grid:
    """``grid A, B in [x, y], ... then OUT is ?, ...``: one conjunctive rule per combination.

    Expanded at build time, first axis slowest (row-major), into rules tagged ``grid``.  An
    explicit rule whose premise is exactly one cell's conjunction replaces that cell's
    consequents for the outputs it names.
    """

    axes: tuple[GridAxis, ...]
    consequents: tuple[Consequent, ...]
    weight: float = 1.0
    loc: Location = located()


Statement = Rule | Grid
