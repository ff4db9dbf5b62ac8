"""``fuzzyengine validate PATH...``: both passes over files and folders, for people and CI."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import render_diagnostics


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``validate`` sub-command."""
    parser = subparsers.add_parser(
        "validate", help="check rulesets and worlds (folders are walked)",
        description="Check configs; exit 0 if valid, 1 if any error, 2 if a path is unusable.")
    parser.add_argument("paths", nargs="+", metavar="PATH",
                        help="a config file, or a folder (walked for *.yaml and *.yml)")
    parser.add_argument("--format", choices=("text", "json", "github"), default="text",
                        help="text for people, json (a list of diagnostics, docs/cli.md), "
                             "github (workflow annotations)")
    parser.add_argument("--skip-without-kind", action="store_true",
                        help="skip files with no top-level 'kind:' line (YAML that is not a "
                             "fuzzyengine config); an unknown kind is still an error")
    parser.set_defaults(handler=handle_validate)


def handle_validate(args: argparse.Namespace) -> int:
    """Validate every path; print all diagnostics; the exit code says if any error was found."""
    from ..config.validation import validate

    missing = [p for p in args.paths if not Path(p).exists()]
    if missing:
        print(f"fuzzyengine validate: error: no such file or folder: {', '.join(missing)}",
              file=sys.stderr)
        return 2
    diagnostics = validate(*args.paths, skip_without_kind=args.skip_without_kind)
    errors = sum(d.severity == "error" for d in diagnostics)
    warnings = len(diagnostics) - errors
    if diagnostics or args.format == "json":
        print(render_diagnostics(diagnostics, args.format))
    if args.format == "text":
        status = "invalid" if errors else "valid"
        print(f"{status}: {errors} error{'s' * (errors != 1)}, "
              f"{warnings} warning{'s' * (warnings != 1)}", file=sys.stderr)
    return 1 if errors else 0
