"""``fuzzyengine reproduce SPEC``: train from scratch over seeds, write figures and a report.

SPEC is a ``kind: reproduction`` file (the navigator's is rulesets/navigator/reproduction.yaml:
the engine knows no reproduction of its own); it is validated first, with located errors.
Every variant is trained for every seed (the seeds as agents of one batch, as ``train
--seeds`` does) and the experiments run in a pool of ``--jobs`` processes
(:mod:`fuzzyengine.reproduction`); the results do not depend on ``--jobs``.  Progress ("runs
done / total") goes to stderr unless ``--quiet``; the files written are listed on stdout.
"""

from __future__ import annotations

import argparse
import sys

from ._common import add_cluster_options, cluster_of, positive_int, progress_of

DEFAULT_OUT = "runs/reproduction"


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``reproduce`` sub-command."""
    parser = subparsers.add_parser(
        "reproduce", help="train from scratch over seeds; write figures, results and report",
        description="Run a declared reproduction: train every variant for each seed, run the "
                    "experiments, check the claims; write results.json, report.md, figures.")
    parser.add_argument("spec", metavar="SPEC",
                        help="a 'kind: reproduction' file, e.g. rulesets/navigator/reproduction.yaml")
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder (default {DEFAULT_OUT})")
    parser.add_argument("--seeds", type=positive_int, metavar="K",
                        help="seeds 0..K-1 (default: the spec's)")
    parser.add_argument("--quick", action="store_true",
                        help="the spec's quick budgets (fewer seeds, shorter runs)")
    parser.add_argument("--jobs", type=positive_int, default=2, metavar="J",
                        help="worker processes (default 2)")
    add_cluster_options(parser, "the jobs")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    parser.set_defaults(handler=handle_reproduce)


def handle_reproduce(args: argparse.Namespace) -> int:
    """Reproduce, then list the files written and say which figures were skipped."""
    from ..reproduction import reproduce

    with progress_of("reproduce", "runs", args.quiet) as advance, cluster_of(args) as client:
        done = reproduce(args.spec, args.out, seeds=args.seeds, quick=args.quick,
                         jobs=args.jobs, progress=advance, client=client)
    for path in (done.results, done.report, *done.figures):
        print(path)
    if done.skipped:
        print(f"fuzzyengine reproduce: figures skipped: {done.skipped}", file=sys.stderr)
    print(f"fuzzyengine reproduce: {done.seconds:.0f} s", file=sys.stderr)
    return 0
