"""``fuzzyengine import`` and ``fuzzyengine export``: fuzzylite FLL, IEC 61131-7 FCL, MATLAB FIS."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import UsageError, number_in, positive_int, ruleset_file


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``import`` and ``export`` sub-commands."""
    importer = subparsers.add_parser(
        "import", help="turn an FLL, FCL or FIS engine into a ruleset YAML",
        description="Import a fuzzylite (.fll), IEC 61131-7 (.fcl) or MATLAB (.fis) engine.")
    importer.add_argument("file", metavar="FILE", help="FILE.fll, FILE.fcl or FILE.fis")
    importer.add_argument("-o", "--output", metavar="RULESET.yaml",
                          help="where to write the ruleset (default: stdout)")
    importer.add_argument("--threshold", type=number_in(0, 1), default=0.0, metavar="T",
                          help="rules fire only at degrees >= T (1e-6 reproduces fuzzylite C++)")
    importer.add_argument("--resolution", type=positive_int, default=1000, metavar="N",
                          help="centroid resolution when the file gives none (FCL; FIS in "
                               "the fuzzylite dialect)")
    importer.add_argument("--dialect", choices=("matlab", "octave", "fuzzylite"),
                          default="matlab",
                          help="FIS: evaluate as MATLAB's evalfis (default), Octave's "
                               "fuzzy-logic-toolkit or fuzzylite (docs/interop.md)")
    importer.set_defaults(handler=handle_import)
    exporter = subparsers.add_parser(
        "export", help="write a ruleset (learned ones too) as FLL, FCL, FIS or C99",
        description="Export a ruleset; learned per-rule centres become ordinary terms (FLL, "
                    "FCL, FIS: one behaviour, for MATLAB's or Octave's evalfis) or compiled "
                    "sets (C: NAME.h and NAME.c, C99 with <math.h> only: one "
                    "behaviour, an expression controller, or a selector with its behaviours).")
    exporter.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    exporter.add_argument("--to", choices=("fll", "fcl", "fis", "c"), required=True, dest="fmt")
    exporter.add_argument("--behaviour", metavar="NAME", help="export only this behaviour")
    exporter.add_argument("--dialect", choices=("matlab", "octave"),
                          help="FIS: the file gives our numbers in MATLAB's evalfis (default) or "
                               "Octave's fuzzy-logic-toolkit (docs/interop.md)")
    exporter.add_argument("--controller", metavar="NAME",
                          help="C: the selector (with its behaviours), an expression controller "
                               "or a behaviour, by name as run --controller takes it ('-' "
                               "reads as '_'); without it or --behaviour, the ruleset's only "
                               "behaviour")
    exporter.add_argument("--prefix", metavar="NAME",
                          help="C: the files' and functions' name (default: the behaviour's "
                               "or controller's)")
    exporter.add_argument("-o", "--output", metavar="FILE",
                          help="default: stdout; for C, the folder NAME.h and NAME.c go into "
                               "(required)")
    exporter.set_defaults(handler=handle_export)


def _emit(text: str, output: str | None) -> None:
    if output:
        from ..atomic import write_text_atomic

        write_text_atomic(output, text)
    else:
        print(text, end="" if text.endswith("\n") else "\n")


def handle_import(args: argparse.Namespace) -> int:
    """Print or write the imported ruleset YAML (ConfigError → located diagnostics, exit 1).

    The YAML is validated before anything is written: an engine that converts but is not a
    valid ruleset (a feature fuzzyengine refuses, a rule base with a contradiction...) exits 1
    with the ruleset's errors, located in the YAML it would have written, and writes nothing."""
    from ..config.validation import validate_text
    from ..errors import ConfigError, Diagnostic, Location
    from ..interop import import_file

    text = import_file(args.file, activation_threshold=args.threshold,
                       resolution=args.resolution, dialect=args.dialect)
    name = f"{args.output or Path(args.file).name + '.yaml'} (not written)"
    errors = [d for d in validate_text(text, name) if d.severity == "error"]
    if errors:
        raise ConfigError([Diagnostic(Location(args.file, 1, 1), "E085", (
            f"{Path(args.file).name} converts to a ruleset that does not validate (its "
            f"{len(errors)} error{'s' if len(errors) > 1 else ''} below); nothing was written")),
            *errors])
    _emit(text, args.output)
    return 0


def handle_export(args: argparse.Namespace) -> int:
    """Print or write the ruleset as FLL, FCL or FIS text, or write NAME.h and NAME.c."""
    from ..config.validation import load

    path = ruleset_file(args.ruleset)
    ruleset = load(path)
    if args.dialect is not None and args.fmt != "fis":
        raise UsageError("--dialect chooses whose evalfis a FIS file is for; give --to fis")
    if args.fmt == "c":
        return _export_c(ruleset, path, args)
    if args.prefix is not None:
        raise UsageError("--prefix names C files; give --to c")
    if args.controller is not None:
        raise UsageError("--controller chooses what C exports; give --to c (or --behaviour)")
    from ..interop import export_ruleset

    _emit(export_ruleset(ruleset, args.fmt, args.behaviour, dialect=args.dialect or "matlab"),
          args.output)
    return 0


def _export_c(ruleset: Any, path: Path, args: argparse.Namespace) -> int:
    """Write NAME.h and NAME.c into the ``-o`` folder and list them."""
    from ..atomic import write_text_atomic
    from ..errors import ConfigError, InputError
    from ..interop.c_controllers import export_controller
    from ..interop.c_export import export_c

    if args.output is None:
        raise UsageError("--to c writes two files: give -o FOLDER")
    if args.behaviour is not None and args.controller is not None:
        raise UsageError("give --behaviour or --controller, not both")
    try:
        if args.behaviour is not None:
            header, source = export_c(ruleset, args.behaviour, args.prefix)
            name = args.prefix or args.behaviour
        else:
            controller = args.controller.replace("-", "_") if args.controller else None
            unit = export_controller(path, controller, args.prefix)
            header, source, name = unit.header, unit.source, unit.name
    except (ConfigError, InputError):
        raise
    except ValueError as error:  # a prefix that is no C identifier
        raise UsageError(str(error)) from None
    folder = Path(args.output)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"-o {folder}: not a folder (--to c writes {name}.h and {name}.c)")
    folder.mkdir(parents=True, exist_ok=True)
    for file, text in ((folder / f"{name}.h", header), (folder / f"{name}.c", source)):
        write_text_atomic(file, text)
        print(file)
    return 0
