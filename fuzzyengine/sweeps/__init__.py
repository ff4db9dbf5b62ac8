"""Declared sweeps: variants x training worlds x seeds, each trained and evaluated, summarised.

A ``kind: sweep`` file (schemas/sweep.schema.json; :mod:`.spec`) names ruleset variants (a
ruleset and values replaced in it), training worlds, seeds and evaluations.  :func:`sweep` runs
every task (:mod:`.tasks`: one variant in one world for one seed) in a pool of local processes
or as tasks on a Dask cluster (:func:`~fuzzyengine.cluster.gathered`, the machinery the
reproduction runs on), and writes into the output folder:

- ``tasks/VARIANT/WORLD/seed-S.json``: each task's parameters and metrics, written atomically
  by the task itself as it finishes; a re-run skips every task whose file holds its current
  parameters (resume), so a sweep cut short, or extended by seeds or variants, runs only
  what is missing;
- ``learned/VARIANT/WORLD/seed-S/``: the learned ruleset and the training's metrics.csv;
- ``summary.csv`` and ``summary.md`` (:mod:`.summary`): per variant and world, each metric's
  median [min, max] over seeds, and the failed tasks; ``figures/METRIC.png`` per declared
  metric (matplotlib optional).

A task that fails is reported with its parameters (stderr, summary.md and ``failed.json``);
the others go on, and the sweep says how many failed (``fuzzyengine sweep`` exits 1).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from ..atomic import write_text_atomic
from ..cluster import gathered
from .spec import Sweep, check_sweep, load_sweep
from .summary import summary_csv, summary_markdown, summary_rows, write_figures, write_summary
from .tasks import Task, finished, run_task, sweep_tasks

__all__ = ["Sweep", "Swept", "Task", "check_sweep", "load_sweep", "sweep", "sweep_tasks"]

FAILED = "failed.json"


@dataclass(frozen=True)
class Swept:
    """What a sweep did: tasks in all, run now, found finished; the failures (each the task's
    parameters and its error); the files written and why figures were not drawn."""

    tasks: int
    ran: int
    resumed: int
    failed: tuple[dict[str, Any], ...]
    files: tuple[Path, ...]
    skipped: str | None


def sweep(spec_path: str | Path, out: str | Path, *, processes: int = 1,
          client: Any | None = None, progress: Callable[[int, int], None] | None = None
          ) -> Swept:
    """Run the sweep at ``spec_path`` into ``out`` (module docstring); ConfigError for a bad
    spec.  ``processes`` local processes run the tasks (1: this one), or, given a
    ``distributed.Client``, its cluster does (``out`` on a file system its workers share);
    ``progress(done, total)`` as tasks finish."""
    spec = load_sweep(spec_path)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    tasks = sweep_tasks(spec)
    results = {task.key: finished(folder, task) for task in tasks}
    todo = [task for task in tasks if results[task.key] is None]
    count = [0]

    def done() -> None:
        count[0] += 1
        if progress is not None:
            progress(count[0], len(todo))

    outcomes = gathered(partial(run_task, folder), todo, processes, client, done)
    results.update({task.key: outcome for task, outcome in zip(todo, outcomes, strict=True)})
    ordered = [results[task.key] for task in tasks]
    kept = [r for r in ordered if r is not None and "error" not in r]
    failed = tuple(r for r in ordered if r is not None and "error" in r)
    return _summarised(spec, folder, kept, failed, len(tasks), len(todo))


def _summarised(spec: Sweep, folder: Path, kept: list[dict[str, Any]],
                failed: tuple[dict[str, Any], ...], total: int, ran: int) -> Swept:
    """Write the summary, the figures and the failures; what was done."""
    metrics = list(spec.metrics) or list(dict.fromkeys(m for r in kept for m in r["metrics"]))
    rows = summary_rows(kept, metrics)
    figures, skipped = ([], None) if not (spec.figures and spec.metrics) else \
        write_figures(rows, metrics, folder)
    table = summary_csv(rows, metrics)
    text = summary_markdown(spec.name, spec.description, rows, metrics, failed, figures,
                            skipped)
    files = list(write_summary(folder, table, text))
    failures = folder / FAILED
    if failed:
        write_text_atomic(failures, json.dumps(list(failed), indent=1) + "\n")
        files.append(failures)
    else:
        failures.unlink(missing_ok=True)  # an earlier run's failures, run again and passed
    return Swept(total, ran, total - ran, failed, (*files, *(folder / f for f in figures)),
                 skipped)
