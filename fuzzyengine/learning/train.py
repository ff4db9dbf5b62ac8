"""``fuzzyengine train``: learn a behaviour in a world, writing results to a folder, resumable.

:func:`train` writes into ``out_dir``:

- ``checkpoint.npz``: the whole session (every agent's learner, plant, random streams and
  counters) and the trial records so far, with JSON metadata (:mod:`.checkpoint`); saved every
  ``checkpoint_every`` batched steps and at the end.  If it exists, training resumes from it
  (it must have been written for the same ruleset, world, seed and agents); a larger budget
  of trials or steps then extends a finished run.
- ``metrics.csv``: one row per ended trial: agent, trial, steps, failed, cause, total_steps.
- ``learned.yaml`` (``learned-agentK.yaml`` for several agents): the learned behaviour as a
  plain ruleset (:mod:`.export`).

:func:`run_resumable` is the part shared with :mod:`.declared` (rulesets that declare their
training): resume or start, step in chunks, checkpoint, report.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .checkpoint import check_match, fingerprint, load_checkpoint, save_checkpoint
from .export import export_ruleset, learned_rules, write_text_atomic
from .learner import learned_centres
from .loop import Progress, prepare, run, running
from .plant import World
from .session import Context, Session, TrialRecord

CHECKPOINT, METRICS = "checkpoint.npz", "metrics.csv"
COLUMNS = ("agent", "trial", "steps", "failed", "cause", "total_steps")


@dataclass(frozen=True)
class Limits:
    """When an agent's run is over: after ``trials`` trials, or ``steps`` steps (if given)."""

    trials: int
    steps: int | None = None


Monitor = Callable[[Context, Session, Sequence[TrialRecord], Limits], None]
"""Called every :data:`MONITOR_CHUNK` batched steps with the run so far (progress lines)."""
MONITOR_CHUNK = 250
"""Batched steps between calls of a monitor."""


@dataclass(frozen=True)
class TrainingResult:
    """What :func:`train` did: every trial record (resumed ones included), the final session,
    its context, and the files written."""

    records: tuple[TrialRecord, ...]
    session: Session
    context: Context
    files: tuple[Path, ...]


def train(ruleset_path: str | Path, world_path: str | Path | World, trials: int, seed: int,
          out_dir: str | Path, progress: Progress | None = None, *, agents: int = 1,
          behaviour: str | None = None, checkpoint_every: int | None = None,
          steps: int | None = None, monitor: Monitor | None = None) -> TrainingResult:
    """Train ``agents`` independent agents for up to ``trials`` trials (and ``steps`` steps)
    each (module docstring).

    Raises ConfigError for bad configs and CheckpointError for a checkpoint of another run.
    """
    context = prepare(ruleset_path, world_path, seed, behaviour)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    checkpoint = out / CHECKPOINT
    session, records = run_resumable(context, checkpoint, Limits(trials, steps), agents=agents,
                                     progress=progress, checkpoint_every=checkpoint_every,
                                     monitor=monitor)
    files = [checkpoint, out / METRICS]
    write_text_atomic(out / METRICS, metrics_csv(records))
    for row, agent in enumerate(session.agents):
        name = "learned.yaml" if len(session.agents) == 1 else f"learned-agent{agent}.yaml"
        write_text_atomic(out / name, export_agents([(context, session)], row))
        files.append(out / name)
    return TrainingResult(tuple(sorted(records, key=lambda r: (r.agent, r.trial))), session,
                          context, tuple(files))


def run_resumable(context: Context, checkpoint: Path, limits: Limits, *, agents: int = 1,
                  progress: Progress | None = None, checkpoint_every: int | None = None,
                  monitor: Monitor | None = None) -> tuple[Session, list[TrialRecord]]:
    """Resume from ``checkpoint`` (or start ``agents`` fresh agents) and run until every run
    is over, saving ``checkpoint`` every ``checkpoint_every`` batched steps and at the end."""
    if checkpoint.exists():
        session, records = restore_session(checkpoint, context, agents)
    else:
        session, records = Session.start(context, range(agents)), []
    chunk = checkpoint_every if monitor is None else min(checkpoint_every or MONITOR_CHUNK,
                                                         MONITOR_CHUNK)
    unsaved = 0
    while running(session, limits.trials, limits.steps).size:
        records += run(context, session, limits.trials, progress, chunk, limits.steps)
        unsaved += chunk or 0
        if monitor is not None:
            monitor(context, session, records, limits)
        if checkpoint_every is not None and unsaved >= checkpoint_every:
            save_session(checkpoint, context, session, records)
            unsaved = 0
    save_session(checkpoint, context, session, records)
    return session, records


def export_agents(trained: Sequence[tuple[Context, Session]], row: int) -> str:
    """The ruleset (YAML text) with the centres learned by the agent at ``row`` of each
    session written into its behaviour's rules (every context is of the same ruleset)."""
    learned = {}
    notes = []
    for context, session in trained:
        centres = learned_centres(context.learning, session.learner.actor[row:row + 1])[0]
        learned[context.behaviour.name] = learned_rules(context.behaviour, centres,
                                                        context.learning.action_names)
        counters = session.counters
        notes.append(f"behaviour '{context.behaviour.name}' in world '{context.world.name}', "
                     f"{counters['trials'][row]} trials, {counters['total_steps'][row]} steps")
    first, agent = trained[0][0], trained[0][1].agents[row]
    note = (f"Learned by fuzzyengine train from ruleset '{first.ruleset.name}', seed "
            f"{first.seed}, agent {agent}: " + "; ".join(notes) + ".")
    return export_ruleset(first.document, first.ruleset, learned, note)


def metrics_csv(records: list[TrialRecord]) -> str:
    """The records as CSV text, sorted by agent and trial."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in sorted(records, key=lambda r: (r.agent, r.trial)):
        writer.writerow([r.agent, r.trial, r.steps, int(r.failed), r.cause, r.total_steps])
    return text.getvalue()


def _identity(context: Context, agents: list[int]) -> dict[str, Any]:
    """What a checkpoint must agree on with the run resuming it."""
    return {"ruleset": context.ruleset.name, "behaviour": context.behaviour.name,
            "tables_sha256": fingerprint(context.tables, context.learning),
            "world": context.world.name, "world_sha256": fingerprint(context.world),
            "seed": context.seed, "agents": agents}


def save_session(path: Path, context: Context, session: Session,
                 records: list[TrialRecord]) -> None:
    """Checkpoint ``session`` and ``records`` (by agent and trial) atomically at ``path``."""
    causes = ["", "world", *(f.name for f in context.spec.failures), *context.endings]
    records = sorted(records, key=lambda r: (r.agent, r.trial))
    arrays = session.arrays()
    arrays.update({f"records.{name}": np.array([getattr(r, name) for r in records],
                                               dtype=np.int64)
                   for name in ("agent", "trial", "steps", "failed", "total_steps")})
    arrays["records.cause"] = np.array([causes.index(r.cause) for r in records], dtype=np.int64)
    counters = session.counters
    save_checkpoint(path, arrays, {
        **_identity(context, session.agents.tolist()), **session.metadata(), "causes": causes,
        "trials": counters["trials"].tolist(), "total_steps": counters["total_steps"].tolist()})


def restore_session(path: Path, context: Context, agents: int
                    ) -> tuple[Session, list[TrialRecord]]:
    """The session and records saved at ``path``; CheckpointError if it is not this run's."""
    arrays, metadata = load_checkpoint(path)
    check_match(path, metadata, _identity(context, list(range(agents))))
    records = [TrialRecord(int(a), int(t), int(s), bool(f), metadata["causes"][c], int(n))
               for a, t, s, f, c, n in zip(*(arrays.pop(f"records.{k}") for k in (
                   "agent", "trial", "steps", "failed", "cause", "total_steps")), strict=True)]
    return Session.restore(arrays, metadata), records
