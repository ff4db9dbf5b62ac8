"""``fuzzyengine infer`` and ``fuzzyengine explain``: run a compiled ruleset on given inputs."""

from __future__ import annotations

import argparse
import csv
import json
import os
import stat
import sys
from typing import TYPE_CHECKING, TextIO

from ..limits import MAX_BATCH_BYTES
from ._common import UsageError, parse_assignments, ruleset_file

if TYPE_CHECKING:
    import _csv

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
    infer.add_argument("--batch", metavar="FILE.csv",
                       help="CSV with a header of input names; output columns are appended")
    infer.add_argument("-o", "--output", metavar="OUT.csv", help="where --batch writes (default stdout)")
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
    from ..config.validation import load
    from ..inference.engine import compile_ruleset

    return compile_ruleset(load(ruleset_file(args.ruleset))).behaviour(args.behaviour)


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
    from ..inference.evaluation import evaluate, infer_one

    if args.batch and args.inputs:
        raise UsageError("give --input or --batch, not both (a batch's inputs are its columns)")
    tables = _behaviour_tables(args)
    if args.batch:
        _check_batch_file(args.batch)
        # utf-8-sig: a byte-order mark, as spreadsheet programs write, is not part of the header
        with open(args.batch, newline="", encoding="utf-8-sig") as source:
            header, rows, matrix = _read_batch(source, tables.input_names, args.batch)
        outputs = evaluate(tables, matrix).outputs
        if args.output:
            with open(args.output, "w", newline="", encoding="utf-8") as sink:
                _write_batch(sink, header, rows, tables.output_names, outputs)
        else:
            _write_batch(sys.stdout, header, rows, tables.output_names, outputs)
        return 0
    values = infer_one(tables, _input_vector(tables, args))
    result = {name: float(v) for name, v in zip(tables.output_names, values, strict=True)}
    if args.json:
        print(json.dumps({"outputs": result}))
    else:
        for name, value in result.items():
            print(f"{name} = {value:.6g}")
    return 0


def _check_batch_file(file: str) -> None:
    """Refuse a batch that is not a plain file or is over MAX_BATCH_BYTES, before reading."""
    status = os.stat(file)  # OSError (missing, unreadable): exit code 2 from cli.main
    if not stat.S_ISREG(status.st_mode):
        raise UsageError(f"{file} is not a regular file")
    if status.st_size > MAX_BATCH_BYTES:
        raise UsageError(f"{file} is {status.st_size} bytes; batches are limited to "
                         f"{MAX_BATCH_BYTES} bytes (split the file)")


def _read_batch(source: TextIO, input_names: tuple[str, ...], file: str
                ) -> tuple[list[str], list[list[str]], Array]:
    reader = csv.reader(source)
    try:
        return _parse_batch(reader, input_names, file)
    except UnicodeDecodeError:
        raise SystemExit(f"fuzzyengine infer: error: {file} is not UTF-8 text (near line "
                         f"{reader.line_num + 1})") from None
    except csv.Error as exc:
        raise SystemExit(f"fuzzyengine infer: error: {file}:{reader.line_num}: not valid CSV "
                         f"({exc})") from None


def _parse_batch(reader: _csv.Reader, input_names: tuple[str, ...], file: str
                 ) -> tuple[list[str], list[list[str]], Array]:
    import numpy as np

    header = next(reader, None)
    if header is None:
        raise SystemExit(f"fuzzyengine infer: error: {file} is empty (expected a header row)")
    header = [h.strip() for h in header]
    missing = [n for n in input_names if n not in header]
    if missing:
        raise SystemExit(f"fuzzyengine infer: error: {file}: header lacks input column(s) "
                         f"{', '.join(missing)}; found {', '.join(header)}")
    columns = [header.index(n) for n in input_names]
    rows, lines = [], []  # the rows (blank lines skipped) and the line each one ends on
    for row in reader:
        if row:
            rows.append(row)
            lines.append(reader.line_num)
    matrix = np.empty((len(rows), len(columns)))
    for k, (row, number) in enumerate(zip(rows, lines, strict=True)):
        try:
            matrix[k] = [float(row[c]) for c in columns]
        except (ValueError, IndexError):
            raise SystemExit(f"fuzzyengine infer: error: {file}:{number}: expected "
                             f"{len(header)} numeric columns, found {row}") from None
    return header, rows, matrix


def _write_batch(sink: TextIO, header: list[str], rows: list[list[str]],
                 output_names: tuple[str, ...], outputs: Array) -> None:
    writer = csv.writer(sink, lineterminator="\n")
    writer.writerow([*header, *output_names])
    for row, values in zip(rows, outputs, strict=True):
        writer.writerow([*row, *(repr(float(v)) for v in values)])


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
