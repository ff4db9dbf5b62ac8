"""The training loop: N agents learning one behaviour in a world, trial after trial.

Each batched step runs, for every agent still in its run: observe x(t); the declared
reinforcement r(t) and failure conditions (plus the plant's own failure); inference μ(t);
:func:`~.learner.critique`; :func:`~.learner.act` and the plant's step to x(t+1).  Where the
trial ends at x(t) (a failure, an :class:`~.plant.EndingPlant`'s own end such as a goal
reached, or the world's ``max_steps``), that agent alone is then reset from x(t) (the plant
may restart it from where it ended) and its action discarded.  ``prev(x)`` on a trial's first
step is x itself.  An agent's run ends after ``trials`` trials, after ``steps`` steps in all
(a step budget, for continuing tasks), or when a trial reaches ``max_steps`` and the world
says that solves the task; the loop then steps only the others.

Every step checks the learner's weights, predictions and TD errors: where one is no longer
finite (rates too large for the task make eqs. 21-24 diverge), training stops with E513
naming the step, the agent, the array and the rates that feed it, instead of learning on NaN.

Because every agent draws from its own random streams (:mod:`.streams`), an agent's run does
not depend on which agents step beside it (of its seed or of others, :meth:`Session.joined
<.session.Session.joined>`), nor on how the loop is cut into calls of :func:`run`: a batch
reproduces single runs, and a resumed run an uninterrupted one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..compiler.behaviour import compile_behaviour
from ..config.source import Document, load_document
from ..config.validation import load
from ..errors import ConfigError, Diagnostic
from ..expressions.expression import Expression
from ..model.declarations import Behaviour
from .learner import act, critique, exploration_scale, outputs, strengths
from .plant import EndingPlant, PlantState, TrainingWorld
from .session import AgentRows, Context, Session, TrialRecord, assign_rows
from .spec import ROOT, BehaviourLearning, LearningSpec, build_learning
from .state import LearnerState, reset_trials
from .tables import compile_learning

TrialCallback = Callable[[TrialRecord], None]
"""Called with the record of each trial as it ends (progress lines, metrics.jsonl)."""
Stop = Callable[[], bool]
"""Asked after every batched step: true to stop there (e.g. on Ctrl-C)."""
WATCHED = (("reinforcement", "reinforcement r(t)", ()),
           ("td", "TD error r̂ (eq. 21)", ("beta", "gamma")),
           ("critic", "critic weight v (eq. 23)", ("beta", "gamma")),
           ("actor", "actor weight ω (eq. 24)", ("alpha",)),
           ("previous", "prediction p (eq. 22)", ("beta", "gamma")))
"""What the divergence check watches, in causal order: the array (of the learner, or
``reinforcement`` and ``td``), its words, and the rates that feed it."""


def prepare(ruleset_path: str | Path, world: TrainingWorld, seed: int,
            behaviour: str | None = None) -> Context:
    """Load, check and compile a ruleset's learning behaviour for ``world``; ConfigError if
    invalid."""
    ruleset = load(ruleset_path)
    document = load_document(ruleset_path)
    chosen = _choose(document, build_learning(document, ruleset), behaviour)
    model = ruleset.behaviour(chosen.behaviour)
    assert model is not None  # build_learning checked the name
    tables = compile_behaviour(model)
    _check_plant(model, world)
    prev = sorted({n for a in chosen.actions for n in a.reinforcement.uses_prev}
                  | {n for f in chosen.failures for n in f.condition.uses_prev})
    learned = {a.output for a in chosen.actions}
    passthrough = tuple((name, tables.output_names.index(name)) for name in world.plant.actions
                        if name not in learned)
    endings = world.plant.endings if isinstance(world.plant, EndingPlant) else ()
    return Context(document, ruleset, model, chosen, tables,
                   compile_learning(chosen, model, tables), world, seed,
                   dict(ruleset.constants), tuple(prev), passthrough, endings)


def _choose(document: Document, spec: LearningSpec, behaviour: str | None
            ) -> BehaviourLearning:
    """The learning of ``behaviour``, or of the only learning behaviour (E510 otherwise)."""
    names = [b.behaviour for b in spec.behaviours]
    chosen = spec.behaviour(behaviour) if behaviour else (
        spec.behaviours[0] if len(names) == 1 else None)
    if chosen is not None:
        return chosen
    if not names:
        problem = "the ruleset declares no learning"
    else:
        wanted = f"no behaviour '{behaviour}' learns" if behaviour else f"{len(names)} learn"
        problem = f"{wanted}; choose one of {', '.join(names)}"
    raise ConfigError([document.diagnostic(("learning",), "E510", problem)])


def _check_plant(model: Behaviour, world: TrainingWorld) -> None:
    """E601: the behaviour's inputs must be the plant's signals; E602: every plant action must
    be an output of the behaviour."""
    plant = world.plant
    problems = [Diagnostic(v.loc, "E601", f"behaviour '{model.name}' reads input '{v.name}', "
                           f"which world '{world.name}' does not give (it gives "
                           f"{', '.join(plant.signals)})")
                for v in model.inputs if v.name not in plant.signals]
    given = [o.name for o in model.outputs]
    problems += [Diagnostic(model.loc, "E602", f"world '{world.name}' takes action '{name}', "
                            f"which behaviour '{model.name}' does not output (its outputs are "
                            f"{', '.join(given)})")
                 for name in plant.actions if name not in given]
    if problems:
        raise ConfigError(problems)


def running(session: Session, trials: int, steps: int | None = None) -> AgentRows:
    """Rows of the agents whose run is not over (``steps``: the step budget, if any)."""
    counters = session.counters
    over = (counters["trials"] >= trials) | (counters["solved"] > 0)
    if steps is not None:
        over |= counters["total_steps"] >= steps
    return np.flatnonzero(~over)


def run(context: Context, session: Session, trials: int, progress: TrialCallback | None = None,
        budget: int | None = None, steps: int | None = None, stop: Stop | None = None
        ) -> list[TrialRecord]:
    """Step the running agents until every run is over (or ``budget`` batched steps, or
    ``stop`` says so)."""
    records: list[TrialRecord] = []
    spent = 0
    with np.errstate(over="ignore", invalid="ignore"):  # _check_finite reports, with the step
        while (budget is None or spent < budget) and not (stop is not None and stop()):
            rows = running(session, trials, steps)
            if not rows.size:
                break
            part = session.take(rows)
            spent += _advance(context, part, (trials, steps), records, (progress, stop),
                              None if budget is None else budget - spent)
            session.put(rows, part)
    return records


def _advance(context: Context, part: Session, limits: tuple[int, int | None],
             records: list[TrialRecord], callbacks: tuple[TrialCallback | None, Stop | None],
             budget: int | None) -> int:
    """Step every agent of ``part`` until one's run is over, ``budget`` is spent or the
    ``stop`` callback says so."""
    count = 0
    trials, steps = limits
    progress, stop = callbacks
    while budget is None or count < budget:
        ended = _step(context, part)
        count += 1
        for record in ended:
            records.append(record)
            if progress is not None:
                progress(record)
        spent = steps is not None and bool((part.counters["total_steps"] >= steps).any())
        if (ended or spent) and running(part, trials, steps).size < len(part.agents):
            break
        if stop is not None and stop():
            break
    return count


def _step(context: Context, s: Session) -> list[TrialRecord]:
    """One batched step of every agent in ``s`` (module docstring); the trials it ended.

    An agent whose trial ends at this step is stepped like the others and then reset from the
    state before the step: its action is discarded, and the noise it drew is spent, so every
    agent draws once per step.
    """
    plant, spec, learning = context.world.plant, context.spec, context.learning
    observed = plant.observe(s.plant)
    prev = {n: np.where(s.learner.first, observed[n], s.previous[n]) for n in context.prev_names}
    reinforcement, causes = _signals(context, {**context.constants, **observed}, prev)
    causes.append(plant.failed(s.plant))
    failed = causes[0]
    for cause in causes[1:]:
        failed = failed | cause
    inputs = np.array([observed[n] for n in context.tables.input_names]).T
    mu = strengths(context.tables, inputs)
    learner, td = critique(learning, s.learner, mu, reinforcement, failed)
    steps = s.counters["steps"]
    ending = _endings(context, s, failed)
    limit = context.world.max_steps
    ended = failed | (ending > 0)
    if limit is not None:
        ended = ended | (steps >= limit)
    noise = s.noise.draw(learning.actions)
    if any(a.schedule is not None and a.sigma > 0.0 for a in spec.actions):  # else σ(k) = σ(0)
        noise = exploration_scale(spec.actions, s.counters["total_steps"]) * noise
    given = outputs(learning, context.tables, learner, mu, inputs) if context.passthrough \
        else None
    action, learner = act(learning, context.tables, learner, mu, noise, inputs, given)
    _check_finite(context, s, learner, {"reinforcement": reinforcement, "td": td})
    actions = {name: action[:, m] for m, name in enumerate(learning.action_names)}
    if given is not None:
        actions.update({name: given[:, o] for name, o in context.passthrough})
    before = s.plant
    s.plant = plant.step(before, actions)
    s.previous = {n: observed[n] for n in context.prev_names}
    s.learner = reset_trials(learner, ended)
    if not ended.any():
        steps += 1
        s.counters["total_steps"] += 1
        return []
    steps += ~ended
    s.counters["total_steps"] += ~ended
    s.plant = _restarted(s.plant, plant.reset(before, ended, s.plant_rngs), ended)
    return _end_trials(context, s, ended, (failed, ending), causes)


def _signals(context: Context, env: dict[str, Any], prev: dict[str, NDArray[Any]]
             ) -> tuple[FloatArray, list[NDArray[Any]]]:
    """The reinforcements r(t) ``(N, M)`` and the declared failure conditions at x(t); an
    expression declared twice (the same text) is evaluated once."""
    values: dict[str, NDArray[Any]] = {}
    def value(expression: Expression) -> NDArray[Any]:
        if expression.text not in values:
            values[expression.text] = expression.evaluate(env, prev)
        return values[expression.text]
    spec = context.spec
    return (np.array([value(a.reinforcement) for a in spec.actions]).T,
            [value(f.condition) for f in spec.failures])


def _check_finite(context: Context, s: Session, learner: LearnerState,
                 signals: dict[str, NDArray[Any]]) -> None:
    """E513 where a watched array (:data:`WATCHED`: of ``learner`` after the step of ``s``'s
    agents, or of ``signals``: the reinforcements and TD errors) is no longer finite, blaming
    the first in the chain r → r̂ → v, ω → p; the step, agent, seed and trial named are the
    first such agent's (a batch may hold several seeds).  One sum is the fast path: it is
    finite when every value is."""
    arrays = [signals[name] if name in signals else getattr(learner, name)
              for name, _, _ in WATCHED]
    total = 0.0
    for values in arrays:
        total += values.sum()
    if math.isfinite(total):
        return
    for values, (_, words, rates) in zip(arrays, WATCHED, strict=True):
        flat = values.reshape(len(values), -1)
        bad = ~np.isfinite(flat)
        if bad.any():
            row, column = (int(k[0]) for k in np.nonzero(bad))
            raise ConfigError([_diverged(context, s, row, (words, flat[row, column], column),
                                         rates)])


def _diverged(context: Context, s: Session, row: int, found: tuple[str, float, int],
              rates: tuple[str, ...]) -> Diagnostic:
    """The E513 diagnostic, located at the first rate to blame (or, for a reinforcement, at
    its action)."""
    spec = context.spec
    words, value, column = found
    counters = s.counters
    where = (f"training of behaviour '{spec.behaviour}' diverged at step "
             f"{int(counters['total_steps'][row]) + 1} of agent {int(s.agents[row])} of seed "
             f"{int(s.seeds[row])} (trial "
             f"{int(counters['trials'][row]) + 1}): its {words} became {value}")
    stops = "training stops there, so no checkpoint holds these values"
    if not rates:
        action = spec.actions[column % len(spec.actions)]
        return Diagnostic(action.loc, "E513", f"{where}; the reinforcement of "
                          f"'{action.output}' must be a finite number at every state; {stops}")
    values = ", ".join(f"{rate} = {getattr(spec, rate):g}" for rate in rates)
    path = (*ROOT, spec.behaviour, "parameters", rates[0])
    return Diagnostic(context.document.locate(path, key=True), "E513",
                      f"{where} with {values}; lower {' or '.join(repr(r) for r in rates)}; "
                      f"{stops}")


def _endings(context: Context, s: Session, failed: NDArray[np.bool_]) -> NDArray[np.int64]:
    """The plant's own trial ends (0: none; k: ``context.endings[k - 1]``), where not failed."""
    if not context.endings:
        return np.zeros(len(failed), dtype=np.int64)
    plant = cast(EndingPlant, context.world.plant)
    return np.where(failed, 0, plant.ends(s.plant))


def _restarted(stepped: PlantState, restarted: PlantState, ended: NDArray[np.bool_]
               ) -> PlantState:
    """``stepped`` with the rows in ``ended`` taken from ``restarted``."""
    return {name: assign_rows(values, ended, restarted[name][ended])
            for name, values in stepped.items()}


def _end_trials(context: Context, s: Session, ended: NDArray[Any],
                how: tuple[NDArray[np.bool_], NDArray[np.int64]], causes: list[NDArray[Any]]
                ) -> list[TrialRecord]:
    """Count and record the trials that ended at this step (``how``: which failed, which
    ended by the plant's endings).  A failure's cause is its first declared condition that
    holds (else ``world``); an ending's its name; a cut-off trial's (``max_steps``) is empty."""
    names = [*(f.name for f in context.spec.failures), "world"]
    failed, ending = how
    counters = s.counters
    records = []
    for row in np.flatnonzero(ended):
        if failed[row]:
            cause = next(n for n, c in zip(names, causes, strict=True) if c[row])
        else:
            cause = context.endings[ending[row] - 1] if ending[row] else ""
        counters["trials"][row] += 1
        records.append(TrialRecord(int(s.agents[row]), int(counters["trials"][row]),
                                   int(counters["steps"][row]), bool(failed[row]), cause,
                                   int(counters["total_steps"][row]), int(s.seeds[row])))
    counters["steps"][ended] = 0
    if context.world.stop_at_max_steps:
        counters["solved"][ended & ~failed & (ending == 0)] = 1
    return records
