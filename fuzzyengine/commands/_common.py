"""Helpers shared by sub-commands: locating rulesets, parsing ``NAME=VALUE`` inputs, counts and
numbers, the Dask cluster of ``--workers`` / ``--scheduler``, and the usage error (exit 2) a
handler raises for options that do not fit together."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import FuzzyEngineError
from ..limits import MAX_SEEDS

RULESET_ENTRY = "ruleset.yaml"
"""The file a ruleset folder is loaded from (``fuzzyengine infer rulesets/navigator``)."""


def ruleset_file(path: str) -> Path:
    """``path`` itself, or the folder's ``ruleset.yaml``; OSError if neither exists."""
    candidate = Path(path)
    if candidate.is_dir():
        candidate = candidate / RULESET_ENTRY
    if not candidate.is_file():
        raise FileNotFoundError(f"no ruleset at '{path}' (expected a YAML file or a folder "
                                f"with {RULESET_ENTRY})")
    return candidate


class UsageError(FuzzyEngineError):
    """Options that are each well formed but do not fit together, or name what is not there
    (a repeated ``--input``, ``--input`` beside ``--batch``): the CLI exits 2."""


def parse_assignments(items: list[str] | None, option: str) -> dict[str, float]:
    """``["x=1.5", "y=2"]`` → ``{"x": 1.5, "y": 2.0}``; UsageError for an item that is not
    NAME=VALUE, a value that is not a number, or a name given twice."""
    values: dict[str, float] = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise UsageError(f"{option} must look like NAME=VALUE; found '{item}'")
        if name in values:
            raise UsageError(f"{option} {name} is given twice ({values[name]:g} and {text})")
        try:
            values[name] = float(text)
        except ValueError:
            raise UsageError(f"{option} {name}: expected a number, found '{text}'") from None
    return values


def whole_at_least(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse type: a whole number >= ``low`` (and <= ``high``, a limit of what a value
    may cost, checked before anything is allocated)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if value < low or (high is not None and value > high):
            wanted = f">= {low}" if high is None else f"from {low} to {high:,}"
            raise argparse.ArgumentTypeError(f"must be a whole number {wanted}; found '{text}'")
        return value

    return parse


positive_int = whole_at_least(1)
"""An argparse type: a whole number >= 1 (step budgets, counts, jobs)."""

seed_number = whole_at_least(0)
"""An argparse type: a seed, a whole number >= 0 (numpy's SeedSequence takes no negatives)."""


def seed_list(text: str) -> tuple[int, ...]:
    """An argparse type: seeds as ranges ``A-B`` (both included) and single seeds, separated
    by commas (``0-9``, ``0,3,5``, ``0-4,10``), each seed once, at most :data:`MAX_SEEDS`
    (counted before a range is expanded)."""
    seeds: list[int] = []
    for item in text.split(","):
        first, dash, last = item.strip().partition("-")
        try:
            low, high = int(first), int(last if dash else first)
        except ValueError:
            low = high = -1
        if low < 0 or high < low:
            raise argparse.ArgumentTypeError(
                f"expected seeds as A-B ranges (A <= B) or whole numbers >= 0, separated by "
                f"commas, e.g. 0-9 or 0,3,5; found '{item}' in '{text}'")
        if len(seeds) + high - low + 1 > MAX_SEEDS:
            raise argparse.ArgumentTypeError(f"expected at most {MAX_SEEDS:,} seeds; found "
                                             f"more in '{text}'")
        seeds += range(low, high + 1)
    seen: set[int] = set()
    for seed in seeds:
        if seed in seen:
            raise argparse.ArgumentTypeError(f"expected each seed once; found {seed} more "
                                             f"than once in '{text}'")
        seen.add(seed)
    return tuple(seeds)


def number_in(low: float, high: float, *, low_open: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number in [low, high] ((low, high] with ``low_open``)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and (value > low if low_open else value >= low)
                and value <= high):
            bounds = f"{'(' if low_open else '['}{low:g}, {high:g}]"
            raise argparse.ArgumentTypeError(f"must be a finite number in {bounds}; found "
                                             f"'{text}'")
        return value

    return parse


def add_cluster_options(parser: argparse.ArgumentParser, what: str) -> None:
    """``--workers N`` and ``--scheduler ADDRESS``: run ``what`` (e.g. "the tasks") on a
    Dask cluster, for commands whose work writes into ``--out``."""
    parser.add_argument("--workers", type=positive_int, metavar="N",
                        help=f"run {what} on a local Dask cluster of N worker processes "
                             "instead (needs fuzzyengine[dask]; the same results)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help=f"run {what} on the running Dask cluster at ADDRESS (default: "
                             "$DASK_SCHEDULER_ADDRESS if set; OUT must be on a file system the "
                             "workers share)")


@contextmanager
def cluster_of(args: argparse.Namespace) -> Iterator[Any]:
    """The Dask client ``--workers`` / ``--scheduler`` ask for (None: work here); both at
    once, or a cluster without dask installed, is a usage problem (exit 2)."""
    from ..cluster import ClusterUnavailableError, cluster_client

    if args.workers is not None and args.scheduler is not None:
        raise UsageError("give --workers (a local cluster) or --scheduler (a running one), not both")
    try:
        with cluster_client(args.workers, args.scheduler) as client:
            yield client
    except ClusterUnavailableError as exc:  # raised before any scoring: dask is missing
        raise UsageError(str(exc)) from None


@contextmanager
def progress_of(label: str, unit: str, quiet: bool) -> Iterator[Callable[[int, int], None]]:
    """A ``(done, total)`` callback drawing a progress bar on stderr, started when the total
    is first known (once a spec is read) and closed on exit."""
    from ..progress import Progress  # not at import: `fuzzyengine --help` needs no tqdm

    bars: list[Progress] = []

    def advance(done: int, total: int) -> None:
        if not bars:
            bars.append(Progress(label, total, unit, quiet=quiet))
        bars[0].update(done)

    try:
        yield advance
    finally:
        for bar in bars:
            bar.close()
