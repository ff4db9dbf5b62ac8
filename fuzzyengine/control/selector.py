"""The behaviour selector at run time: pure functions of (inputs, state) and the behaviours.

A :class:`Selector` runs a :class:`~fuzzyengine.control.selector_spec.SelectorSpec` on N robots at
once.  Each :meth:`Selector.step`:

1. asks every candidate behaviour for its action on all robots;
2. evaluates the potential's variables now, predicts them one step ahead under each
   candidate's action (the K candidates stacked as K·N rows, one evaluation per expression),
   and evaluates the potential on the current and predicted rows together ((K + 1)·N rows):
   candidate k's change is value(predicted) - value(now) (the paper's c_a, c_g);
3. evaluates the step terms (eq. 29's Π), then the choice rules in order, first match wins;
4. takes each robot's action from its chosen behaviour (asking a behaviour that is not a
   candidate only for the robots that chose it), and updates the state (eq. 29's Γ).

Nothing here knows what the behaviours are: they are reached through ``act(name, rows)``.

Speed: a step evaluates some 25 small expressions.  They run through their compiled
evaluators (:func:`evaluate_expression`) inside one ``numpy.errstate`` per step, the inputs
checked once per step, instead of paying
:meth:`~fuzzyengine.expressions.expression.Expression.evaluate`'s per-call checks.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..errors import InputError
from ..expressions.expression import Expression
from .selector_spec import SelectorSpec

RobotRows = NDArray[np.intp] | None
"""Which robots a call is for: their row indices, or None for all."""
Act = Callable[[str, RobotRows], FloatArray]
"""``act(behaviour, rows)``: that behaviour's actions (len(rows) or N, actions) on those robots
(None: all), columns in the selector's ``actions`` order."""
State = dict[str, FloatArray]
_NO_PREV: dict[str, Any] = {}


def evaluate_expression(expr: Expression, env: Mapping[str, Any]) -> Any:
    """``expr`` on ``env`` by its compiled evaluator (no prev() values: the readers refuse
    prev() in selectors and controllers).  Call inside ``numpy.errstate(all="ignore")``, as
    :meth:`Expression.evaluate` would, with every name of ``expr.names`` in ``env``."""
    return expr.evaluator(env, _NO_PREV)


def guarded(what: str, names: tuple[str, ...], inputs: Mapping[str, Any],
            step: Callable[[], Any]) -> Any:
    """``step()`` with numpy's warnings silenced; InputError if ``inputs`` lacks one of
    ``names`` or the arrays do not fit together (shapes)."""
    missing = [name for name in names if name not in inputs]
    if missing:
        raise InputError(f"{what} needs the inputs {', '.join(missing)}")
    try:
        with np.errstate(all="ignore"):
            return step()
    except InputError:
        raise
    except (ValueError, TypeError, IndexError) as exc:
        shapes = ", ".join(f"{n}: {np.shape(inputs[n])}" for n in names)
        raise InputError(f"{what} cannot run on inputs of shapes {shapes}: {exc}") from None


def broadcast_rows(value: Any, count: int) -> FloatArray:
    """``value`` (a float, or an array whose first axis is the robots) with ``count`` rows."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 0 or array.shape[0] != count:
        return np.broadcast_to(array, (count, *array.shape[1:]))
    return array


@dataclass(frozen=True)
class Choice:
    """One selector step: the chosen behaviour per robot (index into ``behaviours``), the
    actions (N, A), the next state, and what was computed, each (N,), for traces: the state,
    the candidates' changes (and, as ``CANDIDATE.TERM``, each scalar potential term's share),
    the scalar terms, and the potential's scalar terms and value now (``potential.TERM``,
    ``potential.value``)."""

    chosen: NDArray[np.intp]
    actions: FloatArray
    state: State
    record: dict[str, FloatArray]


@dataclass(frozen=True)
class PotentialValues:
    """The potential's scalar terms and value (``value``) now (N,) and, per candidate,
    predicted (K, N)."""

    now: dict[str, FloatArray]
    predicted: dict[str, FloatArray]

    def changes(self) -> FloatArray:
        """Each candidate's change of the potential (K, N)."""
        return self.predicted["value"] - self.now["value"]


class Selector:
    """A compiled selector (the module docstring says what a step does)."""

    def __init__(self, spec: SelectorSpec) -> None:
        self.spec = spec
        self.name = spec.name
        self.behaviours = spec.behaviours
        self.index = {name: i for i, name in enumerate(self.behaviours)}
        self.constants = dict(spec.constants)
        self.inputs = tuple(name for name, _ in spec.inputs)
        potential = spec.potential
        self._tiled = () if potential is None else _read_before_bound(
            potential.prediction, {*self.constants, *spec.actions})
        self._scalars = () if potential is None else \
            (*(name for name, expr in potential.terms if not expr.vector), "value")

    def start(self, count: int) -> State:
        """The state of ``count`` robots at a run's start."""
        return {s.name: np.full(count, s.initial) for s in self.spec.state}

    def step(self, inputs: Mapping[str, FloatArray], state: State, act: Act) -> Choice:
        """One decision for every robot (``inputs`` each (N,) or (N, K); ``state`` from
        :meth:`start` or the previous step)."""
        result: Choice = guarded(f"selector '{self.name}'", self.inputs, inputs,
                                 lambda: self._step(inputs, state, act))
        return result

    def _step(self, inputs: Mapping[str, FloatArray], state: State, act: Act) -> Choice:
        count = len(next(iter(state.values()))) if state else len(next(iter(inputs.values())))
        env: dict[str, Any] = {**self.constants, **inputs, **state}
        record = dict(state.items())
        known: dict[str, FloatArray] = {}
        if self.spec.candidates:
            for _, behaviour in self.spec.candidates:
                known[behaviour] = act(behaviour, None)
            values = self.potential(env, [known[b] for _, b in self.spec.candidates], count)
            changes = values.changes()
            for k, (name, _) in enumerate(self.spec.candidates):
                env[name] = record[name] = changes[k]
                record.update({f"{name}.{term}": values.predicted[term][k] - now
                               for term, now in values.now.items() if term != "value"})
            record.update({f"potential.{name}": v for name, v in values.now.items()})
        for name, expr in self.spec.terms:
            env[name] = evaluate_expression(expr, env)
            if not expr.vector:
                record[name] = broadcast_rows(env[name], count)
        chosen = self._choose(env, count)
        actions = self._actions(chosen, known, act, count)
        env.update(zip(self.spec.actions, actions.T, strict=True))
        following = {s.name: broadcast_rows(evaluate_expression(s.update, env), count).copy()
                     for s in self.spec.state}
        return Choice(chosen, actions, following, record)

    def potential(self, env: Mapping[str, Any], candidate_actions: list[FloatArray], count: int
                  ) -> PotentialValues:
        """The potential now and under each candidate's action ((count, A) each)."""
        spec = self.spec.potential
        assert spec is not None  # only called when there are candidates, which need one
        now: dict[str, Any] = dict(env)
        for name, expr in spec.variables:
            now[name] = evaluate_expression(expr, now)
        k = len(candidate_actions)
        ahead: dict[str, Any] = {name: np.concatenate([broadcast_rows(now[name], count)] * k)
                                 for name in self._tiled}
        ahead.update(self.constants)
        ahead.update(zip(self.spec.actions, np.concatenate(candidate_actions).T, strict=True))
        for name, expr in spec.prediction:
            ahead[name] = evaluate_expression(expr, ahead)
        rows: dict[str, Any] = dict(self.constants)
        for name, _ in spec.variables:
            rows[name] = np.concatenate([broadcast_rows(now[name], count),
                                         broadcast_rows(ahead[name], k * count)])
        for name, expr in spec.terms:
            rows[name] = evaluate_expression(expr, rows)
        rows["value"] = evaluate_expression(spec.value, rows)
        full = {name: broadcast_rows(rows[name], (k + 1) * count) for name in self._scalars}
        return PotentialValues({name: v[:count] for name, v in full.items()},
                               {name: v[count:].reshape(k, count) for name, v in full.items()})

    def _choose(self, env: Mapping[str, Any], count: int) -> NDArray[np.intp]:
        """The first rule that holds, per robot (the last rule always holds)."""
        chosen = np.zeros(count, np.intp)
        open_rows = np.ones(count, bool)
        for rule in self.spec.choose:
            hold = open_rows if rule.when is None else \
                open_rows & np.broadcast_to(evaluate_expression(rule.when, env), (count,))
            chosen[hold] = self.index[rule.behaviour]
            open_rows = open_rows & ~hold
        return chosen

    def _actions(self, chosen: NDArray[np.intp], known: dict[str, FloatArray], act: Act,
                 count: int) -> FloatArray:
        """Each robot's action from its chosen behaviour."""
        picked = np.unique(chosen)
        if len(picked) == 1:
            name = self.behaviours[int(picked[0])]
            return known[name] if name in known else act(name, None)
        actions = np.empty((count, len(self.spec.actions)))
        for i in picked:
            name = self.behaviours[int(i)]
            rows = np.flatnonzero(chosen == i)
            actions[rows] = known[name][rows] if name in known else act(name, rows)
        return actions


def _read_before_bound(bindings: tuple[tuple[str, Expression], ...], skip: set[str]
                       ) -> tuple[str, ...]:
    """The names ``bindings`` read before binding them themselves (and not in ``skip``):
    the current values a prediction needs, once per candidate."""
    bound, read = set(skip), []
    for name, expr in bindings:
        read += [n for n in sorted(expr.names) if n not in bound and n not in read]
        bound.add(name)
    return tuple(read)
