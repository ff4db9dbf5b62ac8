"""Where terms and rules can be non-zero: exact supports, coverage gaps and no-fire regions.

Each universe is cut into *pieces* at every endpoint of its terms' supports and cores (where
the membership is > 0, and where it is 1): breakpoints ``low = p0 < p1 < ... < pk = high`` give
the points ``{p_j}`` (even piece numbers ``2j``) and the open intervals ``(p_j, p_j+1)`` (odd
numbers).  On one piece each term is 0 throughout or > 0 throughout, and 1 throughout or < 1
throughout, so "can this atom be > 0 here" is exact per piece, and a set of pieces is a
bitmask (a Python int).  The hedges very, somewhat, extremely, seldom and the powers ``^h``
(h > 0) keep 0 and 1 where they are; ``not`` swaps "> 0" with "< 1".

A rule's premise becomes clauses in disjunctive normal form, negations pushed down to the
atoms (``not (a and b)`` > 0 iff a < 1 or b < 1): exact for min/max and product/probabilistic
sum, and for the other norms an over-estimate of where rules fire, so no false alarm.  The
search for input combinations where no clause can fire walks the inputs in order holding the
set of live clauses as a bitset, and prunes a branch as soon as the set is empty (a dead
region, reported) or contains a set already shown to cover the remaining inputs.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..dsl.statements import And, Atom, Not, Or, Premise
from ..fuzzy.shapes import Interval, zones
from ..limits import MAX_NO_FIRE_WORK
from ..model.declarations import Term, Variable

Clause = dict[str, int]
"""A conjunction: for each constrained input, the pieces where all its atoms can be > 0."""
Region = tuple[tuple[int, int, int], ...]
"""A dead region: (input number, first piece, last piece) for each input it constrains."""

MAX_CLAUSES = 64
"""A premise whose DNF would have more clauses is taken to fire anywhere (no false alarm)."""


def support_and_core(term: Term) -> tuple[Interval | None, Interval | None]:
    """Where ``term``'s membership is > 0 and where it is 1 (None: nowhere), exactly: the
    shape's zones (:func:`fuzzyengine.fuzzy.shapes.zones`), no core below full height."""
    return zones(term.shape, term.params, term.height)


@dataclass(frozen=True)
class Partition:
    """The pieces of one universe (see the module docstring)."""

    points: tuple[float, ...]

    @classmethod
    def of(cls, variable: Variable) -> Partition:
        """The pieces of ``variable``'s universe cut at its terms' support/core endpoints."""
        low, high = variable.universe
        cuts = {low, high}
        for term in variable.terms:
            for interval in support_and_core(term):
                if interval is not None:
                    cuts.update(x for x in interval[:2] if low < x < high)
        return cls(tuple(sorted(cuts)))

    @property
    def full(self) -> int:
        """The mask of every piece."""
        return (1 << (2 * len(self.points) - 1)) - 1

    def mask(self, interval: Interval | None) -> int:
        """The pieces inside ``interval``."""
        if interval is None:
            return 0
        low, high, low_closed, high_closed = interval
        bits = 0
        for j, x in enumerate(self.points):
            if low < x < high or (x == low and low_closed) or (x == high and high_closed):
                bits |= 1 << (2 * j)
            if j + 1 < len(self.points) and low <= x and self.points[j + 1] <= high:
                bits |= 1 << (2 * j + 1)
        return bits

    def describe(self, first: int, last: int) -> str:
        """Pieces ``first..last`` as ``[a, b)``-style text, or ``x`` for a single point."""
        if first == last and first % 2 == 0:
            return _number(self.points[first // 2])
        left = "[" if first % 2 == 0 else "("
        right = "]" if last % 2 == 0 else ")"
        return (f"{left}{_number(self.points[first // 2])}, "
                f"{_number(self.points[(last + 1) // 2])}{right}")

    def runs(self, bits: int) -> list[tuple[int, int]]:
        """The maximal runs (first, last) of consecutive pieces in ``bits``."""
        found: list[tuple[int, int]] = []
        piece = 0
        while bits >> piece:
            if bits >> piece & 1:
                end = piece
                while bits >> (end + 1) & 1:
                    end += 1
                found.append((piece, end))
                piece = end
            piece += 1
        return found


def _number(x: float) -> str:
    return f"{x:.10g}"


class Literals:
    """Piece masks of the atoms of one behaviour's premises, and premises as DNF clauses."""

    def __init__(self, inputs: Sequence[Variable]) -> None:
        self.partitions = {v.name: Partition.of(v) for v in inputs}
        self._terms: dict[tuple[str, str], tuple[int, int]] = {}
        for variable in inputs:
            partition = self.partitions[variable.name]
            for term in variable.terms:
                support, core = support_and_core(term)
                self._terms[variable.name, term.name] = (partition.mask(support),
                                                         partition.mask(core))

    def atom(self, atom: Atom) -> tuple[int, int]:
        """The pieces where ``atom`` can be > 0, and where it is 1."""
        positive, one = self._terms[atom.variable, atom.term]
        full = self.partitions[atom.variable].full
        for hedge in reversed(atom.hedges):
            if hedge == "not":
                positive, one = full & ~one, full & ~positive
        return positive, one

    def clauses(self, premise: Premise, negated: bool = False) -> list[Clause]:
        """The live DNF clauses of ``premise`` (of its complement if ``negated``)."""
        if isinstance(premise, Atom):
            positive, one = self.atom(premise)
            bits = self.partitions[premise.variable].full & ~one if negated else positive
            return [{premise.variable: bits}] if bits else []
        if isinstance(premise, Not):
            return self.clauses(premise.operand, not negated)
        if not negated and isinstance(premise, And) and all(
                isinstance(p, Atom) for p in premise.operands):  # the common case, made fast
            return self._conjunction(premise.operands)  # type: ignore[arg-type]
        parts = [self.clauses(p, negated) for p in premise.operands]
        if isinstance(premise, Or) != negated:  # a disjunction (or a negated conjunction)
            return [clause for part in parts for clause in part]
        product: list[Clause] = [{}]
        for part in parts:
            product = [merged for left in product for right in part
                       if (merged := _conjoin(left, right)) is not None]
            if len(product) > MAX_CLAUSES:
                return [{}]
        return product

    def _conjunction(self, atoms: Sequence[Atom]) -> list[Clause]:
        clause: Clause = {}
        for atom in atoms:
            bits = self.atom(atom)[0] & clause.get(atom.variable, -1)
            if not bits:
                return []
            clause[atom.variable] = bits
        return [clause]


def _conjoin(left: Clause, right: Clause) -> Clause | None:
    merged = dict(left)
    for name, bits in right.items():
        merged[name] = merged.get(name, bits) & bits
        if not merged[name]:
            return None
    return merged


def _bitsets(groups: dict[int | None, bytearray]) -> dict[int | None, int]:
    return {mask: int.from_bytes(buffer, "little") for mask, buffer in groups.items()}


class NoFireSearch:
    """Input regions where none of ``clauses`` can fire (see the module docstring).

    Regions are reported minimal: an input is left out when the region stays dead for every
    value of it.  The walk stops after ``max_regions`` regions, ``max_steps`` branches or
    :data:`~fuzzyengine.limits.MAX_NO_FIRE_WORK` words of clause sets handled (a branch over
    many pieces of a large rule base costs far more than one over a few); ``complete`` then
    says False.
    """

    def __init__(self, partitions: Sequence[Partition], names: Sequence[str],
                 clauses: Sequence[Clause], max_regions: int = 1000,
                 max_steps: int = 50_000) -> None:
        self.partitions = partitions
        self.complete = True
        self._regions: dict[Region, None] = {}
        self._limits = (max_regions, max_steps, MAX_NO_FIRE_WORK)
        self._steps = 0
        self._work = 0
        self._words = 1 + len(clauses) // 64  # the cost of one operation on a clause set
        size = (len(clauses) + 8) // 8
        self._live: list[list[int]] = []  # per input and piece: the clauses that can fire
        self._free = [(1 << len(clauses)) - 1]  # clauses constraining no input from here on
        for name, partition in zip(reversed(names), reversed(partitions), strict=True):
            groups: dict[int | None, bytearray] = {None: bytearray(size)}
            for k, clause in enumerate(clauses):
                groups.setdefault(clause.get(name), bytearray(size))[k >> 3] |= 1 << (k & 7)
            bitsets = _bitsets(groups)
            free = bitsets.pop(None)
            self._free.insert(0, self._free[0] & free)
            self._live.insert(0, [free | _union(b for m, b in bitsets.items()
                                                if m is not None and m >> p & 1)
                                  for p in range(2 * len(partition.points) - 1)])
        # Pieces where nothing can fire whatever the other inputs are: reported on their own.
        self._dead = [sum(1 << p for p, bits in enumerate(live) if not bits)
                      for live in self._live]

    def run(self) -> list[Region]:
        """The minimal dead regions, in universe order."""
        for level, dead in enumerate(self._dead):
            for first, last in self.partitions[level].runs(dead):
                self._regions[self._minimal(((level, first, last),))] = None
        self._walk(0, self._free[-1], ())
        return _joined(list(self._regions))

    def _walk(self, level: int, alive: int, prefix: Region) -> bool:
        """Whether every combination of the inputs from ``level`` on is covered."""
        if level == len(self._live) or alive & self._free[level]:
            return True
        self._steps += 1
        if self._steps > self._limits[1] or len(self._regions) >= self._limits[0] \
                or self._spent(2 * len(self._live[level])):  # its runs, then their sort
            self.complete = False
            return False
        covered: list[int] = []
        result = True
        last_input = level + 1 == len(self._live)
        for first, last, live in sorted(self._runs(level, alive), key=lambda r: r[2].bit_count()):
            span = (1 << (last + 1)) - (1 << first)
            whole = span | self._dead[level] == self.partitions[level].full
            here = prefix if whole else (*prefix, (level, first, last))
            if not live:
                self._regions[self._minimal(here)] = None
                result = False
            elif last_input:
                continue  # a live clause fires on the whole run: nothing further to walk
            elif self._spent(len(covered)):  # the subset tests below
                self.complete = False
                return False
            elif not any(c & live == c for c in covered):
                if self._walk(level + 1, live, here):
                    covered.append(live)
                else:
                    result = False
        return result

    def _spent(self, operations: int) -> bool:
        """Count ``operations`` on clause sets; whether the work is over its bound."""
        self._work += operations * self._words
        return self._work > self._limits[2]

    def _runs(self, level: int, alive: int) -> list[tuple[int, int, int]]:
        """Runs of consecutive pieces of input ``level`` with the same live clauses (pieces
        dead on their own left out)."""
        runs: list[tuple[int, int, int]] = []
        for piece, bits in enumerate(self._live[level]):
            live = alive & bits
            if not bits:
                continue
            if runs and runs[-1][2] == live and runs[-1][1] == piece - 1:
                runs[-1] = (runs[-1][0], piece, live)
            else:
                runs.append((piece, piece, live))
        return runs

    def _minimal(self, region: Region) -> Region:
        """``region`` without the inputs it does not need to stay dead."""
        kept = list(region)
        for item in region:
            trial = [other for other in kept if other is not item]
            if self._is_dead(trial):
                kept = trial
        return tuple(kept)

    def _is_dead(self, region: list[tuple[int, int, int]]) -> bool:
        """Whether no clause can fire anywhere in the box ``region``."""
        alive = self._free[-1]
        for level, first, last in region:
            alive &= _union(self._live[level][first:last + 1])
        return not alive


def _joined(regions: list[Region]) -> list[Region]:
    """``regions`` with neighbours joined: two dead boxes that differ only in one input, on
    adjacent runs of pieces, are one dead box."""
    changed = True
    while changed:
        changed = False
        groups: dict[tuple[Region, int], list[tuple[int, int]]] = {}
        for region in regions:
            for position, (level, first, last) in enumerate(region):
                rest = region[:position] + region[position + 1:]
                groups.setdefault((rest, level), []).append((first, last))
        for (rest, level), spans in groups.items():
            spans.sort()
            joined = [spans[0]]
            for first, last in spans[1:]:
                if first == joined[-1][1] + 1:
                    joined[-1] = (joined[-1][0], last)
                else:
                    joined.append((first, last))
            if len(joined) < len(spans):
                old = {tuple(sorted((*rest, (level, *span)))) for span in spans}
                regions = [r for r in regions if r not in old]
                regions += [tuple(sorted((*rest, (level, *span)))) for span in joined]
                changed = True
                break
    return sorted(regions)


def _union(bitsets: Iterable[int]) -> int:
    total = 0
    for bits in bitsets:
        total |= bits
    return total
