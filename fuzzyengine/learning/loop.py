"""The training loop: N agents learning one behaviour in a world, trial after trial.

Each batched step runs, for every agent still in its run: observe x(t); the declared
reinforcement r(t) and failure conditions (plus the plant's own failure); inference μ(t);
:func:`~.learner.critique`; :func:`~.learner.act` and the plant's step to x(t+1).  Where the
trial ends at x(t) (a failure, or the world's ``max_steps``), that agent alone is then reset
and its action discarded.  ``prev(x)`` on a trial's first step is x itself.  An agent's run
ends after ``trials`` trials, or when a trial reaches ``max_steps`` and the world says that
solves the task; the loop then steps only the others.

Because every agent draws from its own random streams (:mod:`.streams`), an agent's run does
not depend on which agents step beside it, nor on how the loop is cut into calls of
:func:`run`: a batch reproduces single runs, and a resumed run an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..compiler import compile_behaviour
from ..errors import ConfigError, Diagnostic
from ..model import Behaviour
from ..source import Document, load_document
from ..validate import load
from .learner import act, critique, outputs, strengths
from .plant import World, load_world
from .session import Context, Rows, Session, TrialRecord
from .spec import BehaviourLearning, LearningSpec, build_learning
from .state import reset_trials
from .tables import compile_learning

Progress = Callable[[TrialRecord], None]


def prepare(ruleset_path: str | Path, world: str | Path | World, seed: int,
            behaviour: str | None = None) -> Context:
    """Load, check and compile a ruleset's learning behaviour, and load ``world`` (a world
    document's path, or a :class:`~.plant.World` built in code); ConfigError if invalid."""
    ruleset = load(ruleset_path)
    document = load_document(ruleset_path)
    chosen = _choose(document, build_learning(document, ruleset), behaviour)
    model = ruleset.behaviour(chosen.behaviour)
    assert model is not None  # build_learning checked the name
    tables = compile_behaviour(model)
    world = world if isinstance(world, World) else load_world(world)
    _check_plant(model, world)
    prev = sorted({n for a in chosen.actions for n in a.reinforcement.uses_prev}
                  | {n for f in chosen.failures for n in f.condition.uses_prev})
    learned = {a.output for a in chosen.actions}
    passthrough = tuple((name, tables.output_names.index(name)) for name in world.plant.actions
                        if name not in learned)
    return Context(document, ruleset, model, chosen, tables,
                   compile_learning(chosen, model, tables), world, seed,
                   dict(ruleset.constants), tuple(prev), passthrough)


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


def _check_plant(model: Behaviour, world: World) -> None:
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


def running(session: Session, trials: int) -> Rows:
    """Rows of the agents whose run is not over."""
    counters = session.counters
    over = (counters["trials"] >= trials) | (counters["solved"] > 0)
    return np.flatnonzero(~over)


def run(context: Context, session: Session, trials: int, progress: Progress | None = None,
        budget: int | None = None) -> list[TrialRecord]:
    """Step the running agents until every run is over (or ``budget`` batched steps)."""
    records: list[TrialRecord] = []
    spent = 0
    while budget is None or spent < budget:
        rows = running(session, trials)
        if not rows.size:
            break
        part = session.take(rows)
        spent += _advance(context, part, trials, records, progress,
                          None if budget is None else budget - spent)
        session.put(rows, part)
    return records


def _advance(context: Context, part: Session, trials: int, records: list[TrialRecord],
             progress: Progress | None, budget: int | None) -> int:
    """Step every agent of ``part`` until one's run is over or ``budget`` is spent."""
    count = 0
    while budget is None or count < budget:
        ended = _step(context, part)
        count += 1
        if ended:
            records.extend(ended)
            for record in ended:
                if progress is not None:
                    progress(record)
            if running(part, trials).size < len(part.agents):
                break
    return count


def _step(context: Context, s: Session) -> list[TrialRecord]:
    """One batched step of every agent in ``s`` (module docstring); the trials it ended.

    An agent whose trial ends at this step is stepped like the others and then reset: its
    action is discarded, and the noise it drew is spent, so every agent draws once per step.
    """
    plant, spec, learning = context.world.plant, context.spec, context.learning
    observed = plant.observe(s.plant)
    prev = {n: np.where(s.learner.first, observed[n], s.previous[n]) for n in context.prev_names}
    env = {**context.constants, **observed}
    reinforcement = np.array([a.reinforcement.evaluate(env, prev) for a in spec.actions]).T
    causes = [*(f.condition.evaluate(env, prev) for f in spec.failures), plant.failed(s.plant)]
    failed = causes[0]
    for cause in causes[1:]:
        failed = failed | cause
    mu = strengths(context.tables, np.array([observed[n] for n in context.tables.input_names]).T)
    learner, _ = critique(learning, s.learner, mu, reinforcement, failed)
    steps = s.counters["steps"]
    limit = context.world.max_steps
    ended = failed | (steps >= limit) if limit is not None else failed
    action, learner = act(learning, context.tables, learner, mu, s.noise.draw(learning.actions))
    actions = {name: action[:, m] for m, name in enumerate(learning.action_names)}
    if context.passthrough:
        given = outputs(learning, context.tables, learner, mu)
        actions.update({name: given[:, o] for name, o in context.passthrough})
    s.plant = plant.step(s.plant, actions)
    s.previous = {n: observed[n] for n in context.prev_names}
    s.learner = reset_trials(learner, ended)
    if not ended.any():
        steps += 1
        s.counters["total_steps"] += 1
        return []
    steps += ~ended
    s.counters["total_steps"] += ~ended
    s.plant = plant.reset(s.plant, ended, s.plant_rngs)
    return _end_trials(context, s, ended, ended & ~failed, causes)


def _end_trials(context: Context, s: Session, ended: NDArray[Any], truncated: NDArray[Any],
                causes: list[NDArray[Any]]) -> list[TrialRecord]:
    """Count and record the trials that ended at this step."""
    names = [*(f.name for f in context.spec.failures), "world"]
    counters = s.counters
    records = []
    for row in np.flatnonzero(ended):
        cause = next((n for n, c in zip(names, causes, strict=True) if c[row]), "")
        counters["trials"][row] += 1
        records.append(TrialRecord(int(s.agents[row]), int(counters["trials"][row]),
                                   int(counters["steps"][row]), not truncated[row], cause,
                                   int(counters["total_steps"][row])))
    counters["steps"][ended] = 0
    if context.world.stop_at_max_steps:
        counters["solved"][truncated] = 1
    return records
