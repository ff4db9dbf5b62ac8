"""Declared reproductions: train from scratch over seeds, measure, check claims, report.

A ``kind: reproduction`` file (schemas/reproduction.schema.json; :mod:`.spec`) declares ruleset
variants to train, experiments of a few generic kinds (:mod:`.experiments`) and claims with bars.
:func:`reproduce` trains each variant for every seed (the seeds as agents of one batch) and
evaluates in a process pool (:mod:`.runner`), and writes into the output folder
``results.json`` (:mod:`.results`), ``report.md`` (:mod:`.report`), a figure per experiment as
PNG and SVG (:mod:`.figures`; matplotlib optional), the trajectories
(``trajectories/EXPERIMENT/GROUP-seed-S.json``, for ``fuzzyengine plot run``) and the learned
rulesets (``learned/VARIANT/seed-S/``).
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import write_text_atomic
from .figures import figure_names, write_figures
from .report import report_markdown
from .results import results_document
from .runner import Done, Gathered, run_all
from .spec import Spec, check_reproduction, load_spec

__all__ = ["Reproduced", "Spec", "check_reproduction", "load_spec", "reproduce"]

RESULTS, REPORT = "results.json", "report.md"


@dataclass(frozen=True)
class Reproduced:
    """What a reproduction wrote: results.json, report.md, the figures, and why figures were
    skipped (None if drawn)."""

    results: Path
    report: Path
    figures: tuple[Path, ...]
    skipped: str | None
    seconds: float


def _command() -> str:
    """The command line that ran, its program by name: a path of the machine it ran on
    (a virtualenv's ``bin/fuzzyengine``) means nothing in a committed results file."""
    return shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])


def reproduce(spec_path: str | Path, out: str | Path, *, seeds: int | None = None,
              quick: bool = False, jobs: int = 2, progress: Done | None = None,
              client: Any | None = None) -> Reproduced:
    """Run the reproduction at ``spec_path`` into ``out`` (module docstring); ConfigError for
    a bad spec.  ``seeds`` replaces the declared number of seeds (0..seeds-1); ``client``: a
    ``distributed.Client`` whose cluster runs the jobs instead of ``jobs`` local processes."""
    started, load = time.perf_counter(), os.getloadavg()[0]
    spec = load_spec(spec_path, quick=quick)
    chosen = list(range(seeds if seeds is not None else spec.seeds))
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    gathered = run_all(spec, chosen, folder, jobs, progress, client)
    _write_trajectories(gathered, folder)
    figures, skipped = write_figures(spec, gathered, chosen, folder)
    run = {"numpy": np.__version__, "python": platform.python_version(),
           "platform": f"{platform.system()} {platform.machine()}",
           "jobs": jobs if client is None else "dask",
           "cpus": os.cpu_count() or 1, "load_average": round(load, 1), "command": _command(),
           "training_cpu_seconds": round(sum(cpu for _, cpu in gathered.seconds.values()), 1),
           "training_seconds": {variant: {"wall": round(wall, 1), "cpu": round(cpu, 1)}
                                for variant, (wall, cpu) in sorted(gathered.seconds.items())},
           "wall_seconds": round(time.perf_counter() - started, 1)}
    document = results_document(spec, chosen, gathered, run)
    results = folder / RESULTS
    write_text_atomic(results, json.dumps(document, indent=1) + "\n")
    report = folder / REPORT
    write_text_atomic(report, report_markdown(document, figure_names(spec), skipped) + "\n")
    return Reproduced(results, report, tuple(figures), skipped,
                      time.perf_counter() - started)


def _write_trajectories(gathered: Gathered, folder: Path) -> None:
    """Each trajectory document as JSON, for ``fuzzyengine plot run``."""
    for (experiment, group, seed), document in sorted(gathered.documents.items()):
        path = folder / "trajectories" / experiment / f"{group}-seed-{seed}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, json.dumps(document) + "\n")
