"""What every training run shares: resume or start, step in chunks, checkpoint, log, report.

:func:`run_resumable` runs one behaviour's session (every agent's learner, plant, random
streams and counters) with its trial records, checkpointed
(:mod:`fuzzyengine.learning.checkpoint`, with JSON metadata) every ``checkpoint_every`` batched
steps, at the end, and when SIGINT (Ctrl-C) or SIGTERM stops training (at the step it arrived
in; :class:`TrainingInterrupted`).  The session may hold the agents of several seeds, stepped
as one batch (:class:`SeedRun`): each seed keeps its own checkpoint and trial log, exactly the
ones a run of that seed alone keeps.  If a checkpoint exists, that seed resumes from it (it
must have been written for the same ruleset, behaviour, world, seed and agents); a larger
budget of trials or steps then extends a finished run.  A killed run (SIGKILL, a power cut)
resumes from its last checkpoints (each seed's may be of another step: a seed's run does not
depend on when it pauses); the resumed run equals an uninterrupted one bit for bit
(:mod:`fuzzyengine.learning.loop`).

:class:`TrialLog` writes ``metrics.jsonl`` (keys :data:`TRIAL_KEYS`), appended as training
goes; on resuming it is rewritten from the checkpoints' records first, so a crash loses no row
and a resumed run duplicates none (a kill may leave a torn last line, which that rewrite
removes).  Rows come in the order trials ended, except that a resumed run's restored rows come
by agent and trial (the same order for one agent).  Load it with
``pandas.read_json(path, lines=True)``, or ``[json.loads(line) for line in open(path)]``.
:func:`metrics_csv` is the one ``metrics.csv`` format; :func:`export_agents` the learned
ruleset.  :func:`fuzzyengine.training.train.train` puts them together.
"""

from __future__ import annotations

import csv
import io
import json
import signal
import threading
import weakref
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..atomic import remove_stale_temporaries, write_text_atomic
from ..errors import CheckpointError
from ..learning.checkpoint import check_match, fingerprint, load_checkpoint, save_checkpoint
from ..learning.export import learned_rules, learned_ruleset_yaml
from ..learning.learner import learned_centres
from ..learning.loop import TrialCallback, run, running
from ..learning.session import Context, Session, TrialRecord

METRICS, TRIAL_LOG = "metrics.csv", "metrics.jsonl"
COLUMNS = ("behaviour", "agent", "trial", "start", "steps", "failed", "cause", "total_steps")
TRIAL_KEYS = ("behaviour", "agent", "trial", "start", "steps", "failed", "cause", "total_steps")
"""Keys of a ``metrics.jsonl`` row: the behaviour; the agent (from 0); the trial (from 1); its
start pose (episodic protocols; else null); its length in steps; whether it failed (true or
false); the failure's condition or the ending (``world``, ``trapped``, ``goal``...; "" for a
trial cut at the world's ``max_steps``); the agent's steps in all when it ended."""
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@dataclass(frozen=True)
class TrialLimits:
    """When an agent's run is over: after ``trials`` trials, or ``steps`` steps (if given)."""

    trials: int
    steps: int | None = None


Log = Callable[[Sequence[TrialRecord]], None]
"""Given the records restored from a checkpoint, then each chunk's new ones (metrics.jsonl)."""
Monitor = Callable[[Context, Session, Sequence[TrialRecord], TrialLimits], None]
"""Called every :data:`MONITOR_CHUNK` batched steps with the run so far (progress lines)."""
MONITOR_CHUNK = 250
"""Batched steps between calls of a monitor."""


class TrainingInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped training; the session was checkpointed at the step it
    stopped at, one checkpoint per seed (running again resumes from there)."""

    def __init__(self, signal_number: int, checkpoints: Sequence[Path], steps: int) -> None:
        self.signal_number, self.checkpoints, self.steps = signal_number, tuple(checkpoints), steps
        super().__init__(f"{signal.Signals(signal_number).name} after {steps:,} steps; "
                         f"{self.saved}")

    @property
    def saved(self) -> str:
        """Where the checkpoints were saved, in words."""
        first, count = self.checkpoints[0], len(self.checkpoints)
        return f"checkpoint saved to {first}" if count == 1 else \
            f"{count} checkpoints saved, one per seed folder: {first}, ..."


@dataclass(frozen=True)
class SeedRun:
    """One seed's share of a batched run: the run's context with that seed (every share's
    of the same behaviour and world), its checkpoint, and the log of its trials."""

    context: Context
    checkpoint: Path
    log: Log | None = None


def run_resumable(runs: Sequence[SeedRun], limits: TrialLimits, *, agents: int = 1,
                  progress: TrialCallback | None = None, checkpoint_every: int | None = None,
                  monitor: Monitor | None = None) -> list[tuple[Session, list[TrialRecord]]]:
    """Resume each seed of ``runs`` from its checkpoint (or start ``agents`` fresh agents of
    it), step them all as one batch until every run is over, saving the checkpoints every
    ``checkpoint_every`` batched steps and at the end; on SIGINT or SIGTERM, save them at the
    current step and raise TrainingInterrupted.  Each seed's records are given to its log:
    the restored ones (by agent and trial), then each chunk's new ones in the order their
    trials ended (the same for one agent).  Returns each seed's session and records, in the
    order of ``runs``."""
    parts = [_resumed(part, agents) for part in runs]
    session = Session.joined([part_session for part_session, _ in parts])
    records = [record for _, part_records in parts for record in part_records]
    context = runs[0].context
    chunk = checkpoint_every if monitor is None else min(checkpoint_every or MONITOR_CHUNK,
                                                         MONITOR_CHUNK)
    unsaved = 0
    with _signals_noted() as received:
        while running(session, limits.trials, limits.steps).size and not received:
            new = run(context, session, limits.trials, progress, chunk, limits.steps,
                      stop=lambda: bool(received))
            records += new
            for part in runs:
                if part.log is not None:
                    part.log(_of_seed(new, part.context.seed))
            unsaved += chunk or 0
            if monitor is not None:
                monitor(context, session, records, limits)
            if checkpoint_every is not None and unsaved >= checkpoint_every and not received:
                _save_seeds(runs, session, records)
                unsaved = 0
        _save_seeds(runs, session, records)
    if received:
        raise TrainingInterrupted(received[0], [part.checkpoint for part in runs],
                                  int(session.counters["total_steps"].sum()))
    return [(session.of_seed(part.context.seed), _of_seed(records, part.context.seed))
            for part in runs]


def _resumed(part: SeedRun, agents: int) -> tuple[Session, list[TrialRecord]]:
    """One seed's session and records from its checkpoint (or fresh), the records logged."""
    checkpoint = part.checkpoint
    remove_stale_temporaries(checkpoint.parent, [checkpoint.name])
    if checkpoint.exists():
        session, records = restore_session(checkpoint, part.context, agents)
    else:
        session, records = Session.start(part.context, range(agents)), []
    if part.log is not None:
        part.log(records)
    return session, records


def _of_seed(records: Sequence[TrialRecord], seed: int) -> list[TrialRecord]:
    """The records of the agents of ``seed``, in order."""
    return [record for record in records if record.seed == seed]


def _save_seeds(runs: Sequence[SeedRun], session: Session, records: list[TrialRecord]) -> None:
    """Save each seed's share of ``session`` and ``records`` to its checkpoint."""
    for part in runs:
        seed = part.context.seed
        save_session(part.checkpoint, part.context, session.of_seed(seed),
                     _of_seed(records, seed))


@contextmanager
def _signals_noted() -> Iterator[list[int]]:
    """Within, SIGINT and SIGTERM are noted in the list given instead of interrupting, so
    that training stops between two steps with a consistent session to save.  A signal that
    is ignored stays ignored: whoever set SIG_IGN (a shell starting a background job ignores
    SIGINT for it, ``nohup``-like wrappers, ``trap '' INT``) asked for it not to stop the run.
    Only the main thread can handle signals: elsewhere they keep their handlers."""
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return
    previous = {number: signal.signal(number, lambda got, _frame: received.append(got))
                for number in STOP_SIGNALS if signal.getsignal(number) is not signal.SIG_IGN}
    try:
        yield received
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler if handler is not None else signal.SIG_DFL)


class TrialLog:
    """``metrics.jsonl`` (module docstring): rewritten by the first :meth:`write` of a run
    (with the records restored from checkpoints, so nothing is written before a checkpoint
    has been accepted), appended to by the others."""

    def __init__(self, path: Path) -> None:
        self.path, self.started = path, False

    def write(self, context: Context, records: Sequence[TrialRecord],
              start_of: Callable[[int], str] | None = None) -> None:
        """Write one row per record (:func:`trial_rows`)."""
        text = "".join(json.dumps(row) + "\n" for row in trial_rows(context, records, start_of))
        if not self.started:
            remove_stale_temporaries(self.path.parent, [self.path.name])
            write_text_atomic(self.path, text)
            self.started = True
        elif text:
            with self.path.open("a", encoding="utf-8") as handle:
                handle.write(text)


def trial_rows(context: Context, records: Sequence[TrialRecord],
               start_of: Callable[[int], str] | None = None) -> list[dict[str, Any]]:
    """``records`` as metrics.jsonl rows (:data:`TRIAL_KEYS`); ``start_of(k)`` names the start
    pose of the k-th trial (from 0) of an episodic protocol."""
    return [{"behaviour": context.behaviour.name, "agent": r.agent, "trial": r.trial,
             "start": start_of(r.trial - 1) if start_of is not None else None,
             "steps": r.steps, "failed": r.failed, "cause": r.cause,
             "total_steps": r.total_steps} for r in records]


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
    return learned_ruleset_yaml(first.document, first.ruleset, learned, note)


def metrics_csv(rows: Iterable[tuple[str, str, TrialRecord]]) -> str:
    """The metrics.csv text (columns :data:`COLUMNS`) of ``rows``, each (behaviour, the name of
    the trial's start pose, or "" where the protocol schedules none, record), in order.  Every
    training run writes this one format, declared or not."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(COLUMNS)
    for behaviour, start, r in rows:
        writer.writerow([behaviour, r.agent, r.trial, start, r.steps, int(r.failed), r.cause,
                         r.total_steps])
    return text.getvalue()


_IDENTITIES: weakref.WeakKeyDictionary[Context, dict[str, Any]] = weakref.WeakKeyDictionary()
"""Each live context's part of :func:`_identity`: fingerprinting its tables and world took
0.09 s a checkpoint (a navigator's training saves 24), and a context never changes."""


def _identity(context: Context, agents: list[int]) -> dict[str, Any]:
    """What a checkpoint must agree on with the run resuming it (the exploration schedules
    live in the spec, not the tables, so they are fingerprinted beside them)."""
    fixed = _IDENTITIES.get(context)
    if fixed is None:
        schedules = tuple(action.schedule for action in context.spec.actions)
        fixed = _IDENTITIES[context] = {
            "ruleset": context.ruleset.name, "behaviour": context.behaviour.name,
            "tables_sha256": fingerprint(context.tables, context.learning, schedules),
            "world": context.world.name, "world_sha256": fingerprint(context.world),
            "seed": context.seed}
    return {**fixed, "agents": agents}


def save_session(path: Path, context: Context, session: Session,
                 records: list[TrialRecord]) -> None:
    """Checkpoint ``session`` and ``records`` (by agent and trial, so that extending a run's
    budget gives the checkpoint of a run given the larger budget from the start) atomically
    at ``path``.  A checkpoint holds agents of one seed, ``context``'s, which it records (a
    session of several seeds is saved a seed at a time: :func:`run_resumable`)."""
    if np.any(session.seeds != context.seed):
        raise ValueError(f"a checkpoint holds agents of seed {context.seed} only; found seeds "
                         f"{sorted(set(session.seeds.tolist()))}")
    causes = ["", "world", *(f.name for f in context.spec.failures), *context.endings]
    records = sorted(records, key=lambda r: (r.agent, r.trial))
    arrays = session.arrays()
    arrays.update({f"records.{name}": np.array([getattr(r, name) for r in records],
                                               dtype=np.int64)
                   for name in RECORD_COLUMNS if name != "cause"})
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
    _check_arrays(path, arrays, Session.start(context, range(agents)).arrays())
    try:
        columns = [arrays.pop(f"records.{k}") for k in RECORD_COLUMNS]
        causes = metadata["causes"]
        if not all(c.ndim == 1 and c.dtype == np.int64 for c in columns) or \
                not all(0 <= int(c) < len(causes) for c in columns[4]):
            raise ValueError("the trial records are not columns of trial numbers")
        records = [TrialRecord(int(a), int(t), int(s), bool(f), str(causes[c]), int(n),
                               context.seed) for a, t, s, f, c, n in zip(*columns, strict=True)]
        return Session.restore(arrays, metadata, context.seed), records
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise CheckpointError(f"checkpoint {path} is damaged: {type(exc).__name__}: {exc}"
                              ) from None


RECORD_COLUMNS = ("agent", "trial", "steps", "failed", "cause", "total_steps")
"""The trial records' columns in a checkpoint (``records.NAME``)."""


def _check_arrays(path: Path, arrays: dict[str, NDArray[Any]],
                  fresh: dict[str, NDArray[Any]]) -> None:
    """The checkpoint's session arrays are those of a fresh session of this run, by name,
    dtype and shape (a plant's state may widen beyond the agents' axis: odometry grows)."""
    names = set(fresh) | {f"records.{k}" for k in RECORD_COLUMNS}
    wrong = [f"'{n}' is missing" for n in sorted(names - set(arrays))]
    wrong += [f"'{n}' is not this run's" for n in sorted(set(arrays) - names)]
    for name, value in fresh.items():
        got = arrays.get(name)
        if got is None:
            continue
        same = got.shape[:1] == value.shape[:1] and got.ndim == value.ndim \
            if name.startswith("plant.") else got.shape == value.shape
        if got.dtype != value.dtype or not same:
            wrong.append(f"'{name}' is {got.dtype} {got.shape}, expected {value.dtype} "
                         f"{value.shape}")
    if wrong:
        raise CheckpointError(f"checkpoint {path} does not hold this run's arrays: "
                              + "; ".join(wrong[:5]) + (" ..." if len(wrong) > 5 else ""))
