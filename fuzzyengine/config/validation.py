"""The front door for config files: ``validate(paths)`` for people and CI, ``load(path)`` for code.

Every file goes through the same passes, each reporting *all* its problems at once:

1. loading (YAML syntax, safe tags, duplicate keys, includes: :mod:`fuzzyengine.config.source`);
2. the schema pass for the document's ``kind`` (:mod:`fuzzyengine.config.schema`);
3. only if the schema pass is clean, the kind's own checks — for ``kind: ruleset`` the model
   build (:mod:`fuzzyengine.model.build`: names, grids) and, if that is clean, the semantic pass
   (:mod:`fuzzyengine.semantics.checks`: coverage, no-fire regions, duplicates...).

Kinds and the checks of each are listed in :mod:`fuzzyengine.config.kinds`, resolved when a
document of that kind is first checked.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ConfigError, Diagnostic, did_you_mean
from .kinds import KINDS, resolve
from .schema import check_schema
from .source import Document, load_document, parse_file, parse_yaml, read_text, resolved, session

if TYPE_CHECKING:  # the model is built by a later layer, resolved through RULESET_PASSES
    from ..model.declarations import Ruleset

CONFIG_SUFFIXES = (".yaml", ".yml")
RULESET_PASSES = "fuzzyengine.semantics.passes:ruleset_passes"
"""The build and semantic passes of a ruleset, which ``load`` runs to return the model."""


def validate(*paths: str | Path, skip_without_kind: bool = False) -> list[Diagnostic]:
    """Every diagnostic of every config file under ``paths`` (files, or folders walked for
    ``*.yaml``/``*.yml``), each reported once.  Never raises on a bad config.

    A file of a folder ``include``d by another file being checked is checked as part of its
    includer only (like ``.rules`` files, which are checked as part of their ruleset); named
    itself, or reached only through an include cycle, it is checked on its own too.  With
    ``skip_without_kind``, files with no top-level ``kind:`` line are not fuzzyengine configs
    and are skipped (for pre-commit hooks over every YAML file of a
    repository); a ``kind`` that is present but unknown is still an error.

    >>> validate("rulesets/examples/tipper.yaml")
    []
    >>> broken = "tests/fixtures/invalid/dsl_block_scalar.yaml"
    >>> [(d.code, d.location.line) for d in validate(broken)]
    [('E401', 21), ('E401', 23)]
    """
    with session():  # each file parsed, loaded and checked once, however many include it
        files = _config_files([Path(path) for path in paths])
        if skip_without_kind:
            files = [file for file in files if not _without_kind(file)]
        return list(dict.fromkeys(d for file in files for d in _check_file(file)))


_TOP_LEVEL_KIND = re.compile(r"^kind[ \t]*:", re.MULTILINE)


def _without_kind(file: Path) -> bool:
    """Whether a readable ``file`` has no top-level ``kind:`` line (unreadable files are
    reported, not skipped)."""
    try:
        return _TOP_LEVEL_KIND.search(read_text(file)) is None
    except ConfigError:
        return False


def load_with_diagnostics(path: str | Path) -> tuple[Ruleset, list[Diagnostic]]:
    """The ruleset at ``path`` and its warnings; raises ConfigError with every diagnostic
    (errors and warnings) of the first pass that found an error."""
    with session():
        document = _load(path)
        problems = _dispatch(document, "ruleset") or check_schema(document, "ruleset")
        if problems:
            raise ConfigError(_with_context(problems, document))
        ruleset, diagnostics = resolve(RULESET_PASSES)(document)
    diagnostics = _with_context(diagnostics, document)
    if _errors(diagnostics):
        raise ConfigError(diagnostics)
    return ruleset, diagnostics


def load(path: str | Path) -> Ruleset:
    """The ruleset at ``path`` (a frozen :class:`~fuzzyengine.model.declarations.Ruleset`); raises
    ConfigError carrying every diagnostic of the first pass that found an error.

    >>> [b.name for b in load("rulesets/examples/tipper.yaml").behaviours]
    ['tipping']
    >>> load("tests/fixtures/invalid/dsl_block_scalar.yaml")
    Traceback (most recent call last):
    ...
    fuzzyengine.errors.ConfigError: tests/fixtures/invalid/dsl_block_scalar.yaml:21:27: ...
    """
    return load_with_diagnostics(path)[0]


def _errors(diagnostics: Iterable[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if d.severity == "error"]


def _load(path: str | Path) -> Document:
    try:
        return load_document(path)
    except ConfigError as exc:
        raise ConfigError(_with_context(exc.diagnostics, None)) from None


def validate_text(text: str, file: str) -> list[Diagnostic]:
    """Every diagnostic of a config given as ``text`` (named ``file`` in the messages, which
    carry their source lines): what an importer checks before it writes what it made."""
    try:
        document = parse_yaml(text, file)
    except ConfigError as exc:
        return exc.diagnostics
    with session():
        return _check_document(document)


def _check_file(file: Path) -> list[Diagnostic]:
    try:
        document = _load(file)
    except ConfigError as exc:
        return exc.diagnostics
    return _check_document(document)


def _check_document(document: Document) -> list[Diagnostic]:
    problems = _dispatch(document)
    if problems:
        return _with_context(problems, document)
    kind = KINDS[document.data["kind"]]
    diagnostics = check_schema(document, kind.schema)
    if not _errors(diagnostics):
        diagnostics += resolve(kind.check)(document)
    return _with_context(diagnostics, document)


def _dispatch(document: Document, expected: str | None = None) -> list[Diagnostic]:
    """Problems with the document's ``kind`` (missing, unknown, or not ``expected``)."""
    data = document.data
    kind = data.get("kind") if isinstance(data, dict) else None
    known = sorted(KINDS) if expected is None else [expected]
    listed = ", ".join(f"'{k}'" for k in known)
    if kind is None:
        found = "the document is empty" if data is None else "the document has no 'kind'"
        return [document.diagnostic((), "E010", f"{found}; expected a mapping with 'kind' set "
                                    f"to one of {listed}")]
    if kind in known:
        return []
    hint = did_you_mean(kind, known) if isinstance(kind, str) else ""
    return [document.diagnostic(("kind",), "E012",
                                f"'kind' must be one of {listed}; found {kind!r}{hint}")]


def _config_files(paths: list[Path]) -> list[Path]:
    """The files named in ``paths`` and the config files of its folders, in order, without the
    folders' files that a checked file includes (those are checked as part of it).  A file
    named itself is always checked, and so is a file that only an include cycle reaches (no
    checked file would cover it: a cycle's error went unreported)."""
    named = {path.resolve() for path in paths if not path.is_dir()}
    files = list(dict.fromkeys(file for path in paths for file in _walk(path)))
    edges = {file.resolve(): _includes(file) for file in files if file.is_file()}
    included = {target for targets in edges.values() for target in targets}
    roots = [file for file in edges if file not in included or file in named]
    covered: set[Path] = set()
    stack = [target for root in roots for target in edges[root]]
    while stack:
        target = stack.pop()
        if target not in covered:
            covered.add(target)
            stack += edges.get(target, [])
    return [file for file in files
            if not file.is_file() or file.resolve() in named or file.resolve() not in covered]


def _walk(path: Path) -> Iterator[Path]:
    """``path`` itself, or the config files under a folder, sorted."""
    if not path.is_dir():
        yield path
        return
    yield from sorted(p for p in path.rglob("*") if p.suffix in CONFIG_SUFFIXES and p.is_file())


def _includes(file: Path) -> list[Path]:
    """The files ``file`` includes (resolved); none if it cannot be read (reported later)."""
    try:
        data = parse_file(file).data
    except ConfigError:
        return []
    names = data.get("include") if isinstance(data, dict) else None
    if not isinstance(names, list):
        return []
    targets = (resolved(file.parent / name) for name in names if isinstance(name, str))
    return [target for target in targets if target is not None]


def _with_context(diagnostics: list[Diagnostic], document: Document | None) -> list[Diagnostic]:
    """The diagnostics, each with the line of the file it points at as ``context`` (for the
    caret), if that file can be read; else with the context it came with."""
    cache: dict[str, list[str] | None] = {}

    def line_of(diagnostic: Diagnostic) -> str | None:
        loc = diagnostic.location
        text = document.source_line(loc) if document is not None else None
        if text is None:
            if loc.file not in cache:
                try:
                    cache[loc.file] = read_text(loc.file).splitlines()
                except ConfigError:
                    cache[loc.file] = None
            lines = cache[loc.file]
            text = lines[loc.line - 1] if lines and 1 <= loc.line <= len(lines) else None
        return text

    return [dataclasses.replace(d, context=line_of(d) or d.context) for d in diagnostics]
