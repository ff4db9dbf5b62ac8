"""The rule statements of a behaviour, read from the ruleset document: DSL text given inline
(a block scalar, or a list of strings and ``{text: ...}`` items) or in files beside the YAML.

:class:`StatementReader` is the part of the model builder (:mod:`fuzzyengine.model.build`) that
reads: it parses each text with :func:`fuzzyengine.dsl.parser.parse_rules`, placing every position in
its file (block scalars keep their line structure), refuses rule files that leave the ruleset's
folder (E105) or are missing (E106), and collects every diagnostic instead of stopping at one.
"""

from __future__ import annotations

import os
from functools import partial
from pathlib import Path
from typing import Any

from ..config.source import Document, JsonPath, memoized, read_text, resolved
from ..dsl.parser import parse_rules
from ..dsl.statements import Statement
from ..errors import ConfigError, Diagnostic, Location

__all__ = ["StatementReader"]


class StatementReader:
    """Reads a document's rule statements, appending every problem to ``diagnostics``."""

    def __init__(self, document: Document) -> None:
        self.document = document
        self.diagnostics: list[Diagnostic] = []

    def report(self, where: JsonPath | Location, code: str, message: str) -> None:
        """Record a problem at a document path (its key, if it has one) or a location."""
        loc = where if isinstance(where, Location) else self.document.locate(where, key=True)
        self.diagnostics.append(Diagnostic(loc, code, message))

    def statements(self, path: JsonPath, rules: str | list[Any]) -> list[Statement]:
        """The DSL statements of a behaviour's ``rules`` (a text, or a list of items)."""
        if isinstance(rules, str):
            return self._parse(rules, path, "")
        statements: list[Statement] = []
        for index, item in enumerate(rules):
            where = (*path, index)
            if isinstance(item, str):
                statements += self._parse(item, where, "")
            elif not item.get("enabled", True):
                continue
            elif "text" in item:
                statements += self._parse(item["text"], (*where, "text"), item.get("tag", ""))
            else:
                statements += self._rules_file(where, item["file"], item.get("tag", ""))
        return statements

    def _parse(self, text: str, where: JsonPath, tag: str) -> list[Statement]:
        """Parse DSL text found at a document path (a string scalar)."""
        locate = partial(self.document.text_location, where)
        try:
            return parse_rules(_block_lines(self.document, where, text), locate, tag)
        except ConfigError as exc:
            self.diagnostics.extend(exc.diagnostics)
            return []

    def _rules_file(self, where: JsonPath, name: str, tag: str) -> list[Statement]:
        """The statements of a DSL file named relative to the YAML file that names it."""
        here = Path(self.document.locate(where).file).parent
        target = Path(os.path.normpath(here / name))
        root = Path(self.document.path).resolve().parent
        real = resolved(target)
        if real is None:
            self.report((*where, "file"), "E106", f"rules file '{name}' is a symlink loop")
        elif not real.is_relative_to(root):
            self.report((*where, "file"), "E105",
                        f"rules file '{name}' leaves the ruleset's folder")
        elif not target.exists():
            self.report((*where, "file"), "E106", f"rules file '{name}' not found")
        elif target.is_dir():
            self.report((*where, "file"), "E106", f"rules file '{name}' is a folder")
        else:
            statements, problems = memoized(("rules file", real, tag),
                                            lambda: _parsed_file(target, tag))
            self.diagnostics.extend(problems)
            return list(statements)
        return []


def _parsed_file(path: Path, tag: str) -> tuple[list[Statement], list[Diagnostic]]:
    """The statements of the DSL file at ``path``, or its problems: once per file and tag in a
    session (the navigator's seed rules are named by every variant that includes it)."""
    try:
        return parse_rules(read_text(path), partial(Location, str(path)), tag), []
    except ConfigError as exc:
        return [], exc.diagnostics


def _block_lines(document: Document, path: JsonPath, value: str) -> str:
    """The lines of the block scalar at ``path`` (whose value is ``value``) as written in the
    file; ``value`` itself if it is not a block scalar.

    The DSL ignores newlines, so this text means what the scalar's value means, except that
    it keeps the line structure a folded scalar (``>``) loses: positions stay true to the file
    and a ``#`` comment ends at its own line instead of swallowing the folded next one.
    """
    origin, indent = document.text_origins.get(path, (None, None))
    lines = document.lines.get(origin.file) if origin is not None else None
    if origin is None or indent is None or not lines:
        return value
    block = []
    for line in lines[origin.line - 1:]:
        if line.strip() and len(line) - len(line.lstrip(" ")) < indent:
            break
        block.append(line[indent:])
    text = "\n".join(block)
    return text if text.split() == value.split() else value  # the same words, or no guess
