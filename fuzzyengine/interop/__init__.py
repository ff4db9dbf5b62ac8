"""Interoperability with FuzzyLite (FLL), IEC 61131-7 (FCL) and MATLAB (FIS): import to our
YAML; export back to FLL and FCL.

    yaml_text = import_file("tipper.fll")                   # ConfigError with FILE:LINE:COL
    yaml_text = import_text(text, "fcl", "tipper.fcl", activation_threshold=1e-6)
    ruleset = import_ruleset("tipper.fll")                  # the model, ready to compile
    fll_text = export_ruleset(load("tipper.yaml"), "fll")   # runs on fuzzylite

Importing reads the file into a fuzzylite-shaped record (:mod:`.fll`, :mod:`.fcl`,
:mod:`.fis`), converts it to a ruleset document (:mod:`.convert`: every unsupported feature is
a diagnostic naming it) and writes the YAML with the source's comments (:mod:`.yamlout`).
Exporting (:mod:`.plan`, :mod:`.export`) writes a model :class:`~fuzzyengine.model.declarations.Ruleset`
as FLL or FCL, exactly or not at all.  Diagnostic codes: E080 syntax, E081 unsupported
feature, E082 invalid value, E083 unknown or repeated name, E084 cannot export, E085 an import
that does not validate, E086 an expression with no C counterpart.
"""

from __future__ import annotations

from pathlib import Path

from ..config.schema import check_schema
from ..config.source import parse_yaml, read_text
from ..errors import ConfigError, Diagnostic, Location
from ..model.build import build_ruleset
from ..model.declarations import Ruleset
from .convert import ImportOptions, to_document
from .export import export_ruleset
from .fcl import read_fcl
from .fis import DIALECTS, read_fis
from .fll import read_fll
from .records import SYNTAX, EngineDef
from .yamlout import dump

READERS = {"fll": read_fll, "fcl": read_fcl, "fis": read_fis}
"""Importable formats by name (the file suffix)."""

__all__ = ["READERS", "ImportOptions", "export_ruleset", "import_file", "import_ruleset",
           "import_text"]


def import_text(text: str, fmt: str, file: str = "<text>", *,
                activation_threshold: float = 0.0, resolution: int = 1000,
                dialect: str = "matlab") -> str:
    """The YAML ruleset for the engine ``text`` written in ``fmt`` (``fll``, ``fcl``, ``fis``).

    ``activation_threshold``: rules fire only at degrees >= this (1e-6 reproduces fuzzylite
    C++).  ``resolution``: of integral defuzzifiers when the file gives none (FCL; FIS in the
    ``fuzzylite`` dialect).  ``dialect``: whose evaluation a FIS file gets, ``matlab``,
    ``octave`` or ``fuzzylite`` (:mod:`.fis`; docs/interop.md).
    Raises ConfigError with every problem, each at ``file``:line:col.
    """
    reader = READERS.get(fmt)
    if reader is None or dialect not in DIALECTS:
        what, value, known = (("format", fmt, list(READERS)) if reader is None else
                              ("FIS dialect", dialect, list(DIALECTS)))
        raise ConfigError([Diagnostic(Location(file, 1, 1), SYNTAX,
                                      f"unknown {what} '{value}'; expected one of "
                                      f"{', '.join(known)}")])
    engine: EngineDef = read_fis(text, file, dialect) if fmt == "fis" else reader(text, file)
    document, notes = to_document(engine, ImportOptions(activation_threshold, resolution))
    origin = {"fll": "FuzzyLite Language", "fcl": "IEC 61131-7 FCL", "fis": "MATLAB FIS"}[fmt]
    notes[()].leading.insert(0, f"Imported from {Path(file).name} ({origin}) by fuzzyengine.")
    return dump(document, notes)


def import_file(path: str | Path, *, activation_threshold: float = 0.0,
                resolution: int = 1000, dialect: str = "matlab") -> str:
    """:func:`import_text` of the file at ``path``, its format from the suffix."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in READERS:
        raise ConfigError([Diagnostic(Location(str(path), 1, 1), SYNTAX,
                                      f"cannot tell the format of '{path.name}': expected a "
                                      f"file ending in {', '.join('.' + f for f in READERS)}")])
    return import_text(read_text(path), fmt, str(path), activation_threshold=activation_threshold,
                       resolution=resolution, dialect=dialect)


def import_ruleset(path: str | Path, *, activation_threshold: float = 0.0,
                   resolution: int = 1000, dialect: str = "matlab") -> Ruleset:
    """The model of the engine at ``path``: :func:`import_file`, then the schema and build
    passes of :func:`fuzzyengine.load` on the YAML (named ``PATH.yaml`` in messages).

    The semantic pass is left to ``fuzzyengine validate`` on the written YAML: it lints rule
    bases (no-fire regions...) that fuzzylite runs as they are.
    """
    text = import_file(path, activation_threshold=activation_threshold, resolution=resolution,
                       dialect=dialect)
    document = parse_yaml(text, f"{path}.yaml")
    problems = check_schema(document, "ruleset")
    if not problems:
        ruleset, problems = build_ruleset(document)
    errors = [d for d in problems if d.severity == "error"]
    if errors:
        raise ConfigError(errors)
    return ruleset
