"""``fuzzyengine sweep SPEC --out DIR``: train and evaluate every task of a declared sweep.

SPEC is a ``kind: sweep`` file (variants x training worlds x seeds, and the evaluations run on
each trained result); it is validated first, with located errors.  The tasks run in ``--jobs``
local processes, or on a Dask cluster (``--workers N``: a local one; ``--scheduler ADDRESS``
or ``$DASK_SCHEDULER_ADDRESS``: a running one), with the same results.  A re-run into the same
folder skips the finished tasks.  The files written are listed on stdout; a failed task is
reported on stderr with its parameters, and the command then exits 1.
"""

from __future__ import annotations

import argparse
import sys

from ._common import add_cluster_options, cluster_of, positive_int, progress_of


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``sweep`` sub-command."""
    parser = subparsers.add_parser(
        "sweep", help="train and evaluate variants x worlds x seeds; summary tables, figures",
        description="Run a declared sweep: train every variant in every training world for "
                    "every seed, evaluate each result, and write a result file per task, "
                    "summary.csv, summary.md (median [min, max] over seeds) and figures. "
                    "Finished tasks are skipped when run again into the same folder.")
    parser.add_argument("spec", metavar="SPEC", help="a 'kind: sweep' file")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--jobs", type=positive_int, default=1, metavar="J",
                        help="local worker processes (default 1: in this process)")
    add_cluster_options(parser, "the tasks")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    parser.set_defaults(handler=handle_sweep)


def handle_sweep(args: argparse.Namespace) -> int:
    """Sweep, list the files written, report the failed tasks (exit 1 if any)."""
    from ..sweeps import sweep

    with progress_of("sweep", "tasks", args.quiet) as advance, cluster_of(args) as client:
        done = sweep(args.spec, args.out, processes=args.jobs, client=client, progress=advance)
    for path in done.files:
        print(path)
    print(f"fuzzyengine sweep: {done.tasks} tasks: {done.ran} run, {done.resumed} finished "
          f"before, {len(done.failed)} failed", file=sys.stderr)
    if done.skipped:
        print(f"fuzzyengine sweep: figures skipped: {done.skipped}", file=sys.stderr)
    for failure in done.failed:
        task = failure["task"]
        print(f"fuzzyengine sweep: task {task['variant']}/{task['world']}/seed-{task['seed']} "
              f"failed: {failure['error']}", file=sys.stderr)
    return 1 if done.failed else 0
