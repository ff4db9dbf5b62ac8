"""Running a reproduction: train every variant over the seeds, then evaluate, over a pool.

Two phases of independent jobs, each run in a process pool of ``jobs`` workers (``jobs = 1``:
in this process) or as tasks on a Dask cluster (the jobs write into the output folder, so a
cluster of several machines needs it on a file system they share):

1. a training job per variant: :func:`~fuzzyengine.training.train.train` of every seed as the
   agents of one batch (each seed's numbers those of its own run) in a scratch folder, the
   measures of every experiment that reads that training (:mod:`.measures`) taken on the spot
   for each seed, and each seed's ``learned.yaml``, ``metrics.csv`` and curve files copied to
   ``OUT/learned/VARIANT/seed-S/``;
2. an evaluation job per (experiment, seed) for the experiments that run controllers
   (:mod:`.evaluations`), reading those learned rulesets.

Every seed's results depend on that seed alone, and results are gathered by job and seed,
never by finishing order, so they do not depend on the number of workers.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import IO, Any

from ..atomic import write_atomic
from ..cluster import gathered
from ..training.train import Trained, seed_folder, train
from .evaluations import Evaluated
from .experiments import EXPERIMENTS
from .spec import Experiment, Spec, Variant

LEARNED = "learned"
KEPT = ("learned.yaml", "metrics.csv", "curve-*.csv")
"""The training files kept per variant and seed (checkpoints are not)."""
Done = Callable[[int, int], None]
"""Called with (jobs done, jobs in all) as jobs finish."""
Measures = dict[tuple[str, str], tuple[dict[str, float], Any]]
"""One seed's training measures by (experiment, label): its scalars and its series."""


@dataclass(frozen=True)
class TrainingJob:
    """One variant trained for every seed, and the training measures that read it:
    (experiment, its declaration, label, behaviour)."""

    variant: Variant
    seeds: tuple[int, ...]
    out: Path
    readers: tuple[tuple[str, str, dict[str, Any], str, str], ...]


@dataclass(frozen=True)
class EvaluationJob:
    """One experiment evaluated for one seed."""

    experiment: Experiment
    seed: int
    out: Path


@dataclass(frozen=True)
class Gathered:
    """Everything measured: per (experiment, group) the scalars of each seed, per
    (experiment, key) the series of each seed, the trajectory documents by (experiment,
    group, seed), and each variant's training (wall, CPU) seconds, all its seeds together."""

    scalars: dict[tuple[str, str], list[dict[str, float]]]
    series: dict[tuple[str, str], list[Any]]
    documents: dict[tuple[str, str, int], dict[str, Any]]
    seconds: dict[str, tuple[float, float]]


def learned_path(out: Path, variant: str, seed: int) -> Path:
    """Where the learned ruleset of ``variant`` for ``seed`` is kept."""
    return out / LEARNED / variant / f"seed-{seed}" / "learned.yaml"


def training_jobs(spec: Spec, seeds: Sequence[int], out: Path) -> list[TrainingJob]:
    """A job per variant, for every seed, with the measures that read its training."""
    jobs = []
    for variant in spec.variants:
        readers = tuple((e.name, e.kind, dict(e.data), label, e.data["behaviour"])
                        for e in spec.experiments if EXPERIMENTS[e.kind].training
                        for label, name in e.data["variants"].items() if name == variant.name)
        jobs.append(TrainingJob(variant, tuple(seeds), out, readers))
    return jobs


def run_training(job: TrainingJob) -> tuple[list[Measures], tuple[float, float]]:
    """Train every seed in one batch, measure, keep the files; each seed's measures (in the
    order of ``job.seeds``) and the training's (wall, CPU) seconds."""
    variant = job.variant
    started, cpu = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory(prefix="fuzzyengine-reproduce-") as scratch:
        trained: dict[tuple[int, str], Trained] = {}
        for behaviour in variant.behaviours or (None,):
            result = train(variant.ruleset, scratch, seeds=job.seeds, behaviour=behaviour,
                           steps=variant.steps, trials=variant.trials)
            trained.update({(t.context.seed, t.training.behaviour): t for t in result.trained})
        seconds = (time.perf_counter() - started, time.process_time() - cpu)
        for seed in job.seeds:
            kept = learned_path(job.out, variant.name, seed).parent
            kept.mkdir(parents=True, exist_ok=True)
            for pattern in KEPT:
                for file in sorted(seed_folder(scratch, seed).glob(pattern)):
                    write_atomic(kept / file.name, partial(_copy, file))
    measured: list[Measures] = [{} for _ in job.seeds]
    for name, kind, declaration, label, behaviour in job.readers:
        measure = EXPERIMENTS[kind].training
        assert measure is not None  # readers are the training kinds
        each = measure([trained[seed, behaviour] for seed in job.seeds], declaration)
        for measures, values in zip(measured, each, strict=True):
            measures[name, label] = values
    return measured, seconds


def _copy(source: Path, handle: IO[bytes]) -> None:
    """``source``'s bytes into ``handle`` (the atomic writer's; the kept files are small)."""
    handle.write(source.read_bytes())


def run_evaluation(job: EvaluationJob) -> Evaluated:
    """One experiment's evaluation for one seed, on the kept learned rulesets."""
    evaluate = EXPERIMENTS[job.experiment.kind].evaluation
    assert evaluate is not None  # jobs are made for the evaluation kinds only
    return evaluate(job.experiment.data, job.seed,
                    lambda variant: learned_path(job.out, variant, job.seed))


def run_all(spec: Spec, seeds: Sequence[int], out: Path, workers: int,
            progress: Done | None = None, client: Any | None = None) -> Gathered:
    """Both phases (module docstring), in a pool of ``workers`` local processes or, given a
    ``distributed.Client``, as tasks on its cluster (:func:`~fuzzyengine.cluster.gathered`)."""
    trainings = training_jobs(spec, seeds, out)
    evaluations = [EvaluationJob(e, seed, out) for e in spec.experiments
                   if EXPERIMENTS[e.kind].evaluation for seed in seeds]
    total, finished = len(trainings) + len(evaluations), [0]

    def done() -> None:
        finished[0] += 1
        if progress is not None:
            progress(finished[0], total)

    # Longest first, so that the pool ends together (a stable sort: ties keep their order).
    order = sorted(range(len(trainings)), key=lambda i: _cost(trainings[i].variant),
                   reverse=True)
    trained = gathered(run_training, [trainings[i] for i in order], workers, client, done)
    by_job = dict(zip(order, trained, strict=True))
    evaluated = gathered(run_evaluation, evaluations, workers, client, done)
    trained_jobs = [(trainings[i], by_job[i][0], by_job[i][1]) for i in range(len(trainings))]
    return _gather(spec, seeds, trained_jobs, list(zip(evaluations, evaluated, strict=True)))


def _cost(variant: Variant) -> tuple[bool, int, bool, int]:
    """A rough order of a training's length, for scheduling only: the declared budgets (no
    ``steps`` given) before any shortened one, then more steps, then every declared behaviour
    before a named few."""
    return (variant.steps is None, variant.steps or 0, not variant.behaviours,
            len(variant.behaviours))


def _gather(spec: Spec, seeds: Sequence[int],
            trained: list[tuple[TrainingJob, list[Measures], tuple[float, float]]],
            evaluated: list[tuple[EvaluationJob, Evaluated]]) -> Gathered:
    """The jobs' results arranged by experiment, group and seed (in seed order)."""
    index = {seed: k for k, seed in enumerate(seeds)}
    scalars: dict[tuple[str, str], list[dict[str, float]]] = {}
    series: dict[tuple[str, str], list[Any]] = {}
    documents: dict[tuple[str, str, int], dict[str, Any]] = {}
    seconds = {}

    def put(store: dict[tuple[str, str], list[Any]], key: tuple[str, str], seed: int,
            value: Any) -> None:
        store.setdefault(key, [None] * len(seeds))[index[seed]] = value

    for job, by_seed, spent in trained:
        seconds[job.variant.name] = spent
        for seed, measured in zip(job.seeds, by_seed, strict=True):
            for key, (values, sequence) in measured.items():
                put(scalars, key, seed, values)
                put(series, key, seed, sequence)
    for evaluation, result in evaluated:
        name, seed = evaluation.experiment.name, evaluation.seed
        for group, values in result.groups.items():
            put(scalars, (name, group), seed, values)
        for series_key, sequence in result.series.items():
            put(series, (name, series_key), seed, sequence)
        documents.update({(name, group, seed): document
                          for group, document in result.documents.items()})
    return Gathered(scalars, series, documents, seconds)
