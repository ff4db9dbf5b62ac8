"""``fuzzyengine infer`` and ``fuzzyengine explain``: run a compiled ruleset on given inputs."""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import stat
import sys
from typing import IO, TYPE_CHECKING, Any, TextIO

from ._common import UsageError, cluster_of, parse_assignments, positive_int, ruleset_file

if TYPE_CHECKING:
    from ..arrays import Array
    from ..compiler.tables import BehaviourTables

# numpy, the compiler and the inference are imported inside the handlers: `fuzzyengine --help`
# and `fuzzyengine validate` do not need them (tests/test_startup.py).




def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``infer`` and ``explain`` sub-commands."""
    infer = subparsers.add_parser(
        "infer", help="evaluate a ruleset for given inputs (or a CSV batch)",
        description="Evaluate one behaviour of a ruleset on NAME=VALUE inputs or a CSV batch.")
    _common_arguments(infer)
    infer.add_argument("--json", action="store_true", help='print {"outputs": {...}}')
    infer.add_argument("--batch", metavar="FILE",
                       help="CSV with a header of input names, or Parquet (.parquet, .pq; needs "
                            "pyarrow) with columns of those names; streamed, output columns "
                            "appended")
    infer.add_argument("-o", "--output", metavar="OUT",
                       help="where --batch writes, replaced whole when done (default stdout; "
                            "Parquet for a Parquet batch)")
    infer.add_argument("--workers", type=positive_int, metavar="N",
                       help="score --batch on a local Dask cluster of N worker processes "
                            "(needs fuzzyengine[dask]; the same outputs)")
    infer.add_argument("--scheduler", metavar="ADDRESS",
                       help="score --batch on the running Dask cluster at ADDRESS (default: "
                            "$DASK_SCHEDULER_ADDRESS if set, else this process)")
    infer.add_argument("--backend", choices=("numpy", "numba"), default="numpy",
                       help="numba: compiled loops for Mamdani centroids and grid rule bases "
                            "(needs fuzzyengine[numba]; the same numbers; default numpy)")
    infer.set_defaults(handler=handle_infer)
    explain = subparsers.add_parser(
        "explain", help="show which rules fired, by how much, and how each output was formed")
    _common_arguments(explain)
    explain.add_argument("--json", action="store_true", help="print the explanation as JSON")
    explain.set_defaults(handler=handle_explain)


def _common_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    parser.add_argument("--behaviour", metavar="NAME",
                        help="which behaviour (needed when the ruleset has several)")
    parser.add_argument("--input", action="append", metavar="NAME=VALUE", dest="inputs",
                        help="an input value; repeat for each input")


def _behaviour_tables(args: argparse.Namespace) -> BehaviourTables:
    from ..inference.table_cache import load_engine

    return load_engine(ruleset_file(args.ruleset)).behaviour(args.behaviour)


def _input_vector(tables: BehaviourTables, args: argparse.Namespace) -> Array:
    given = parse_assignments(args.inputs, "--input")
    names = list(tables.input_names)
    unknown = sorted(set(given) - set(names))
    missing = [n for n in names if n not in given]
    if unknown or missing:
        problems = []
        if missing:
            problems.append(f"missing --input for {', '.join(missing)}")
        if unknown:
            problems.append(f"no input called {', '.join(unknown)}")
        raise UsageError(f"{'; '.join(problems)} (behaviour '{tables.name}' takes "
                         f"{', '.join(names)})")
    import numpy as np

    return np.array([given[n] for n in names], dtype=float)


def handle_infer(args: argparse.Namespace) -> int:
    """Print the outputs for one input vector, or append outputs to every row of a CSV."""
    from ..inference.evaluation import infer_one

    if args.batch and args.inputs:
        raise UsageError("give --input or --batch, not both (a batch's inputs are its columns)")
    if not args.batch and (args.workers is not None or args.scheduler is not None):
        raise UsageError("--workers and --scheduler score a --batch on a Dask cluster; give --batch")
    tables = _behaviour_tables(args)
    _require(args.backend)
    if args.batch:
        from ..atomic import write_atomic
        from .batch_parquet import PARQUET_SUFFIXES, infer_parquet


        _check_batch_file(args.batch)
        parquet_in, parquet_out = (str(name).lower().endswith(PARQUET_SUFFIXES)
                                   for name in (args.batch, args.output or ""))
        if parquet_in != parquet_out and (args.output or parquet_in):
            raise UsageError("a Parquet batch writes Parquet and a CSV batch CSV: give -o "
                             f"OUT{'.parquet' if parquet_in else '.csv'}")
        with cluster_of(args) as client:
            how = (args.backend, client)
            if parquet_in:
                write_atomic(args.output, lambda handle: infer_parquet(tables, args.batch, handle,
                                                                       how))
            elif args.output:
                write_atomic(args.output, lambda handle: _infer_batch_into(tables, args.batch,
                                                                           handle, how))
            else:
                _infer_batch(tables, args.batch, sys.stdout, how)
        return 0
    values = infer_one(tables, _input_vector(tables, args), backend=args.backend)
    result = {name: float(v) for name, v in zip(tables.output_names, values, strict=True)}
    if args.json:
        print(json.dumps({"outputs": result}))
    else:
        for name, value in result.items():
            print(f"{name} = {value:.6g}")
    return 0


def _require(backend: str) -> None:
    """A backend whose library is missing is a usage problem (exit 2), named with its extra."""
    from ..inference.compiled import BackendUnavailableError, require

    try:
        require(backend)
    except BackendUnavailableError as exc:
        raise UsageError(str(exc)) from None


def _check_batch_file(file: str) -> None:
    """Refuse a batch that is not a plain file (a FIFO or a device may never end)."""
    status = os.stat(file)  # OSError (missing, unreadable): exit code 2 from cli.main
    if not stat.S_ISREG(status.st_mode):
        raise UsageError(f"{file} is not a regular file")


def _infer_batch_into(tables: BehaviourTables, file: str, handle: IO[bytes],
                      how: tuple[str, Any]) -> None:
    """:func:`_infer_batch` into a binary handle (the atomic writer's), as UTF-8."""
    sink = io.TextIOWrapper(handle, encoding="utf-8", newline="")
    try:
        _infer_batch(tables, file, sink, how)
    finally:
        sink.detach()  # the writer flushes, syncs and closes the handle itself


def _infer_batch(tables: BehaviourTables, file: str, sink: TextIO, how: tuple[str, Any]) -> None:
    """Stream ``file``'s rows through the behaviour into ``sink``, a chunk at a time (``how``:
    the backend and the cluster's client, or None, :func:`.batch_scoring.scored`); a policy
    error names the line of the row (its index among all rows is in the message too)."""
    from ..errors import InputError
    from .batch_csv import Chunk, read_chunks, read_header, write_chunk
    from .batch_scoring import PolicyError, scored

    def located(chunk: Chunk, first_row: int, exc: PolicyError) -> Exception:
        line = chunk.numbers[exc.row - first_row] if exc.row is not None else None
        return type(exc)(f"{file}:{line}: {exc}" if line else str(exc))

    # utf-8-sig: a byte-order mark, as spreadsheet programs write, is not part of the header
    with open(file, newline="", encoding="utf-8-sig") as source:
        lines = None
        try:
            header, columns, lines = read_header(source, tables.input_names, file)
            head = io.StringIO()  # written with the first chunk: a bad first chunk writes nothing
            csv.writer(head, lineterminator="\n").writerow([*header, *tables.output_names])
            chunks = read_chunks(lines, header, columns, file)
            for chunk, outputs in scored(tables, chunks, lambda c: c.inputs, how, located):
                sink.write(head.getvalue())
                head = io.StringIO()
                write_chunk(sink, chunk, outputs)
            sink.write(head.getvalue())  # a batch of no rows: the header alone
        except UnicodeDecodeError:
            near = lines.number + 1 if lines is not None else 1
            raise InputError(f"{file} is not UTF-8 text (near line {near})") from None
    sink.flush()


def handle_explain(args: argparse.Namespace) -> int:
    """Print the rules that fired, their degrees, and each output's formation."""
    from ..inference.explain import explain

    tables = _behaviour_tables(args)
    explanation = explain(tables, _input_vector(tables, args))
    if args.json:
        print(json.dumps(explanation.as_dict(), indent=2))
    else:
        print(explanation.render())
    return 0
