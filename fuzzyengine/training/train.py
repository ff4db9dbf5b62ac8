"""``train``: the one way to train a ruleset's learning behaviours, resumably, into a folder.

:func:`train` trains every behaviour the ruleset's ``training:`` section declares (or the one
named), each in the world and under the protocol its training declares (:mod:`.protocol`; the
robot plant of :mod:`fuzzyengine.training.robot_plant` runs it), one after the other.  A
behaviour the ruleset does not declare a training for trains in the world given, a world that
declares its own trials (the cart-pole; :class:`~.protocol.WorldTrials`).  Each behaviour is
resumable from its own checkpoint.  Given several ``seeds``, it trains each behaviour's agents of
every seed as one batch (each drawing exactly the numbers a run of its seed alone draws) and
writes into each seed's own folder ``out_dir/seed-S`` (:func:`seed_folder`) exactly the files
``train(..., seed=S)`` writes into it.  It writes into ``out_dir`` (or each seed's folder):

- ``checkpoint-BEHAVIOUR.npz``: that behaviour's session (:func:`~.resumable.run_resumable`);
  running the same call again continues from it (and skips a behaviour already done); a larger
  budget of trials or steps then extends a finished run;
- ``learned.yaml`` (``learned-agentK.yaml`` for several agents): the whole ruleset with every
  trained behaviour's learned centres written into its rules (:mod:`fuzzyengine.learning.export`),
  including behaviours trained into the same folder by an earlier call (from their checkpoints);
- ``metrics.csv``: one row per ended trial (:func:`~.resumable.metrics_csv`): behaviour, agent,
  trial, start (episodic protocols; else empty), steps, failed, cause, total_steps;
- ``metrics.jsonl``: the same trials as JSON lines (:data:`~.resumable.TRIAL_KEYS`), appended as
  training goes (:func:`~.resumable.run_resumable`): first the behaviours not trained by this
  call (from their checkpoints), then each trained one in turn;
- ``curve-BEHAVIOUR-W.csv`` for each declared curve window W: per agent and window of W
  steps, the failures, the ends without failure (e.g. ``trapped``), the distance travelled,
  the cells visited and the world's free cells
  (:class:`~fuzzyengine.training.robot_plant.RobotPlant`).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..atomic import folder_lock, remove_stale_temporaries, write_text_atomic
from ..config.source import Document, load_document
from ..config.validation import load
from ..errors import FuzzyEngineError
from ..learning.loop import TrialCallback, prepare
from ..learning.plant import TrainingWorld
from ..learning.session import Context, Session, TrialRecord
from .protocol import BehaviourTraining, Episodic, WorldTrials, build_training
from .resumable import (
    METRICS,
    TRIAL_LOG,
    Monitor,
    SeedRun,
    TrialLimits,
    TrialLog,
    export_agents,
    metrics_csv,
    restore_session,
    run_resumable,
)
from .worlds import load_training_world

NO_TRIAL_LIMIT = 2**62
"""The trial limit of a run that ends at its step budget (a continuing protocol, or world
trials given only steps)."""


@dataclass(frozen=True)
class Trained:
    """One behaviour's training: what was declared, the run's constants and final session, and
    every trial record (by agent and trial)."""

    training: BehaviourTraining
    context: Context
    session: Session
    records: tuple[TrialRecord, ...]


@dataclass(frozen=True)
class TrainingResult:
    """Every behaviour trained, in training order (seed by seed, for several), and the files
    written."""

    trained: tuple[Trained, ...]
    files: tuple[Path, ...]


class TrainingRequestError(FuzzyEngineError, ValueError):
    """A call of :func:`train` that does not say where or how long to train a behaviour the
    ruleset declares no training for (a usage error, not a config error)."""


def limits_of(training: BehaviourTraining) -> TrialLimits:
    """When a run under ``training``'s protocol is over: after all its trials (episodic, world
    trials) or its step budget (continuing, world trials)."""
    protocol = training.protocol
    if isinstance(protocol, Episodic):
        return TrialLimits(protocol.trials)
    if isinstance(protocol, WorldTrials):
        return TrialLimits(protocol.trials, protocol.steps)
    return TrialLimits(NO_TRIAL_LIMIT, protocol.steps)


def declared_trainings(ruleset_path: str | Path) -> tuple[BehaviourTraining, ...]:
    """The trainings ``ruleset_path`` declares (empty without a ``training:`` section)."""
    document = load_document(ruleset_path)
    return build_training(document, load(ruleset_path))


def train(ruleset_path: str | Path, out_dir: str | Path, seed: int | None = None, *,
          seeds: Sequence[int] | None = None, behaviour: str | None = None,
          world: str | Path | TrainingWorld | None = None, steps: int | None = None,
          trials: int | None = None, agents: int = 1, progress: TrialCallback | None = None,
          monitor: Monitor | None = None, checkpoint_every: int | None = None
          ) -> TrainingResult:
    """Train ``agents`` independent agents of each behaviour (module docstring), of ``seed``
    (default 0) into ``out_dir``, or of each of ``seeds`` into its :func:`seed_folder`, all
    seeds in one batch (ValueError for both, for no seeds or for one given twice).

    ``behaviour``: only that one.  ``world`` replaces the world of ``behaviour`` (or, without
    it, of the first declared behaviour); for a behaviour without a declared training it is
    required, a world file that declares its own trials or a plant built in code.  ``steps``
    replaces continuing protocols' step budget (and bounds world trials), ``trials`` episodic
    protocols' trials per start (and is the number of world trials).  The result holds every
    seed's trainings and files, seed by seed in the order given.

    Raises ConfigError for bad configs (and for training that diverges, E513),
    TrainingRequestError when a behaviour without a declared training is given no world or
    no budget, CheckpointError for a checkpoint of another run, and
    :class:`~.resumable.TrainingInterrupted` on SIGINT or SIGTERM.
    """
    folders = _folders(Path(out_dir), seed, seeds)
    document = load_document(ruleset_path)
    everything = build_training(document, load(ruleset_path))
    chosen = everything if behaviour is None else tuple(
        t for t in everything if t.behaviour == behaviour)
    with ExitStack() as locks:
        for folder in folders.values():
            folder.mkdir(parents=True, exist_ok=True)
            # a second run into the same folder is refused, not interleaved
            locks.enter_context(folder_lock(folder))
        logs = {number: TrialLog(folder / TRIAL_LOG) for number, folder in folders.items()}
        first = next(iter(folders))
        if chosen:
            first_world = _world_file(world)
            overridden = [t.with_overrides(world=first_world if not number else None, steps=steps,
                                           trials=trials) for number, t in enumerate(chosen)]
            runs = [(_context(ruleset_path, document, t, first), t) for t in overridden]
        else:
            runs = [_in_world(ruleset_path, everything, behaviour, world, (first, trials, steps))]
        names = [training.behaviour for _, training in runs]
        kept = [(_context(ruleset_path, document, t, first), t) for t in everything
                if t.behaviour not in names
                and any((folder / _checkpoint(t)).exists() for folder in folders.values())]
        restored = {number: [_restored(replace(context, seed=number), t, folder / _checkpoint(t),
                                       agents, logs[number])
                             for context, t in kept if (folder / _checkpoint(t)).exists()]
                    for number, folder in folders.items()}
        by_seed = [_train_one(context, training, folders, agents,
                              (progress, monitor, checkpoint_every, logs))
                   for context, training in runs]
        order = [*(t.behaviour for t in everything), *names]
        trained, files = [], []
        for number, folder in folders.items():
            mine = [seeds_trained[number] for seeds_trained in by_seed]
            trained += mine
            files += [folder / _checkpoint(t.training) for t in mine]
            files += _write_results(sorted([*mine, *restored[number]],
                                           key=lambda t: order.index(t.training.behaviour)),
                                    folder)
        return TrainingResult(tuple(trained), tuple(files))


def seed_folder(out_dir: str | Path, seed: int) -> Path:
    """The folder of ``seed`` in a run of several seeds into ``out_dir``."""
    return Path(out_dir) / f"seed-{seed}"


def _folders(out: Path, seed: int | None, seeds: Sequence[int] | None) -> dict[int, Path]:
    """The folder of each seed trained (:func:`train`), in the order given."""
    if seeds is None:
        return {0 if seed is None else seed: out}
    if seed is not None:
        raise ValueError(f"give one seed or several, not both; found seed {seed} and seeds "
                         f"{list(seeds)}")
    if not seeds or len(set(seeds)) < len(seeds):
        raise ValueError(f"seeds must name each seed once, at least one; found "
                         f"{list(seeds) or 'none'}")
    return {number: seed_folder(out, number) for number in seeds}


def _world_file(world: str | Path | TrainingWorld | None) -> Path | None:
    """The world file replacing a declared training's world (a robot world is a file)."""
    if isinstance(world, TrainingWorld):
        raise TrainingRequestError("a declared training runs in a world file, not a plant "
                                   "built in code")
    return Path(world) if world is not None else None


def _in_world(ruleset_path: str | Path, declared: tuple[BehaviourTraining, ...],
              behaviour: str | None, world: str | Path | TrainingWorld | None,
              budget: tuple[int, int | None, int | None]) -> tuple[Context, BehaviourTraining]:
    """The context and training of ``behaviour`` (None: the only learning one), which the
    ruleset declares no training for, in ``world`` for the budget (seed, trials, steps)."""
    seed, trials, steps = budget
    if world is None or (trials is None and steps is None):
        what = (f"behaviour '{behaviour}' has no declared training (the ruleset trains "
                f"{', '.join(t.behaviour for t in declared)})" if declared
                else "the ruleset declares no training")
        raise TrainingRequestError(f"{what}: give a world and trials (or steps)")
    plant = world if isinstance(world, TrainingWorld) else load_training_world(world)
    context = prepare(ruleset_path, plant, seed, behaviour)
    return context, BehaviourTraining(context.behaviour.name, plant, WorldTrials(
        trials if trials is not None else NO_TRIAL_LIMIT, steps), None)


def _checkpoint(training: BehaviourTraining) -> str:
    """The checkpoint file name of ``training``'s behaviour."""
    return f"checkpoint-{training.behaviour}.npz"


def _start_of(training: BehaviourTraining) -> Callable[[int], str] | None:
    """The start pose of a trial (from 0) under ``training``'s protocol, if episodic."""
    protocol = training.protocol
    return protocol.start_of if isinstance(protocol, Episodic) else None


def _context(ruleset_path: str | Path, document: Document, training: BehaviourTraining,
             seed: int) -> Context:
    """The run's constants for a declared training, in its robot world."""
    from .robot_plant import robot_world

    return prepare(ruleset_path, robot_world(training, document), seed, training.behaviour)


def _train_one(context: Context, training: BehaviourTraining, folders: dict[int, Path],
               agents: int,
               reporting: tuple[TrialCallback | None, Monitor | None, int | None,
                                dict[int, TrialLog]]) -> dict[int, Trained]:
    """Train one behaviour in its world, the agents of every seed in one batch, each seed
    resuming from the checkpoint in its folder; its training by seed."""
    progress, monitor, checkpoint_every, logs = reporting
    start_of = _start_of(training)
    runs = []
    for number, folder in folders.items():
        seeded = replace(context, seed=number)
        runs.append(SeedRun(seeded, folder / _checkpoint(training),
                            partial(logs[number].write, seeded, start_of=start_of)))
    sessions = run_resumable(runs, limits_of(training), agents=agents, progress=progress,
                             checkpoint_every=checkpoint_every, monitor=monitor)
    return {part.context.seed: Trained(training, part.context, session,
                                       tuple(sorted(records, key=lambda r: (r.agent, r.trial))))
            for part, (session, records) in zip(runs, sessions, strict=True)}


def _restored(context: Context, training: BehaviourTraining, checkpoint: Path, agents: int,
              log: TrialLog) -> Trained:
    """A behaviour trained earlier into the same folder, as its checkpoint left it (so that
    learned.yaml keeps its centres), its records given to ``log``; CheckpointError if it is
    not this run's."""
    session, records = restore_session(checkpoint, context, agents)
    log.write(context, records, _start_of(training))
    return Trained(training, context, session,
                   tuple(sorted(records, key=lambda r: (r.agent, r.trial))))


def _write_results(trained: Sequence[Trained], out: Path) -> list[Path]:
    """learned.yaml, metrics.csv and the curves (module docstring); the paths written."""
    files = []
    agents = trained[0].session.agents
    for row, agent in enumerate(agents):
        name = "learned.yaml" if len(agents) == 1 else f"learned-agent{agent}.yaml"
        files.append(_written(out / name, export_agents([(t.context, t.session)
                                                         for t in trained], row)))
    files += [_written(out / METRICS, metrics_csv(metrics_rows(trained))), out / TRIAL_LOG]
    for item in trained:
        curve = item.training.curve
        for window in curve.windows if curve is not None else ():
            files.append(_written(out / f"curve-{item.training.behaviour}-{window}.csv",
                                  curve_csv(item, window)))
    return files


def _written(path: Path, text: str) -> Path:
    """``path``, written atomically with ``text`` (after removing a killed writer's leftovers)."""
    remove_stale_temporaries(path.parent, [path.name])
    write_text_atomic(path, text)
    return path


def metrics_rows(trained: Sequence[Trained]) -> Iterator[tuple[str, str, TrialRecord]]:
    """Every trial record of every behaviour, with its start pose (episodic protocols), for
    :func:`~.train.metrics_csv`."""
    for item in trained:
        start_of = _start_of(item.training)
        for r in item.records:
            start = start_of(r.trial - 1) if start_of is not None else ""
            yield item.training.behaviour, start, r


def curve_rows(item: Trained, window: int) -> list[dict[str, float]]:
    """The learning curve of ``item`` over windows of ``window`` steps (one of its declared
    curve windows), one row per agent and window: failures and each ending, counted in the
    window of the step they happened after, the distance travelled (m), the cells visited and
    the world's free cells."""
    from .robot_plant import RobotPlant

    plant = item.context.world.plant
    free = plant.free_cells() if isinstance(plant, RobotPlant) else 0
    causes = ("failures", *item.context.endings)
    rows = []
    for row, agent in enumerate(item.session.agents.tolist()):
        count = -(-int(item.session.counters["total_steps"][row]) // window)
        tallies = {cause: np.zeros(count, dtype=np.int64) for cause in causes}
        for r in item.records:
            cause = "failures" if r.failed else r.cause
            if r.agent == agent and cause in tallies and count:
                tallies[cause][min(max(r.total_steps - 1, 0) // window, count - 1)] += 1
        travel = _columns(item.session.plant[f"travel.{window}"][row], count)
        cells = _columns(item.session.plant[f"cells.{window}"][row], count)
        done = int(item.session.counters["total_steps"][row])
        rows += [{"agent": agent, "window": k + 1, "first_step": k * window + 1,
                  "last_step": min((k + 1) * window, done),
                  **{cause: int(tallies[cause][k]) for cause in causes},
                  "travel_m": round(float(travel[k]), 3), "cells": int(cells[k]),
                  "free_cells": free} for k in range(count)]
    return rows


def _columns(values: NDArray[Any], count: int) -> NDArray[Any]:
    """``values`` cut or zero-padded to ``count`` entries."""
    return np.pad(values[:count], (0, max(count - len(values), 0)))


def curve_csv(item: Trained, window: int) -> str:
    """:func:`curve_rows` as CSV text."""
    rows = curve_rows(item, window)
    text = io.StringIO()
    columns = ["agent", "window", "first_step", "last_step", "failures",
               *item.context.endings, "travel_m", "cells", "free_cells"]
    writer = csv.DictWriter(text, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


