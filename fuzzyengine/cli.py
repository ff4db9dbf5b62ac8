"""The ``fuzzyengine`` command line: one sub-command per module in :mod:`fuzzyengine.commands`.

This is the only layer that prints or exits.  Exit codes: 0 success, 1 invalid input (a config
that fails validation, inputs refused by a declared policy), 2 usage or I/O errors.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .commands import COMMANDS
from .commands._common import UsageError
from .errors import ConfigError, FuzzyEngineError, render_diagnostics

EXIT_OK, EXIT_INVALID, EXIT_USAGE = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command."""
    parser = argparse.ArgumentParser(
        prog="fuzzyengine",
        description="Declarative fuzzy rule engine: validate, infer, explain, learn.")
    parser.add_argument("--version", action="version", version=f"fuzzyengine {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in COMMANDS:
        command.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.handler(args)
        return code
    except UsageError as exc:
        print(f"fuzzyengine {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ConfigError as exc:
        print(render_diagnostics(exc.diagnostics, getattr(args, "format", "text")), file=sys.stderr)
        return EXIT_INVALID
    except FuzzyEngineError as exc:
        print(f"fuzzyengine {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except OSError as exc:
        print(f"fuzzyengine {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"fuzzyengine {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
