"""Load YAML documents safely, keeping the source position of every node.

PyYAML's composer gives nodes with marks; we construct plain Python data from them ourselves so
that (1) every value and every mapping key keeps its ``Location``, (2) only the YAML core
schema's tags are accepted (``!!python/object`` and friends are refused with our error, never
constructed), and (3) duplicate keys are reported instead of silently overwritten.

Documents may ``include:`` other documents of the same kind; the includer's values override the
included ones by deep merge (mappings merged key by key, everything else replaced).  Each value
keeps the location of the file it came from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError, Diagnostic, Location

JsonPath = tuple[str | int, ...]

MAX_FILE_BYTES = 16 * 1024 * 1024
"""Refuse larger config files outright: no ruleset or world needs more, and a huge file must
give a clear message rather than exhaust memory."""

_SAFE_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:seq",
    "tag:yaml.org,2002:map",
}


@dataclass
class Document:
    """A loaded YAML document: plain data plus the location of every node, by JSON path."""

    path: str
    data: Any
    locations: dict[JsonPath, Location] = field(default_factory=dict)
    key_locations: dict[JsonPath, Location] = field(default_factory=dict)
    lines: dict[str, list[str]] = field(default_factory=dict)
    text_origins: dict[JsonPath, tuple[Location, int | None]] = field(default_factory=dict)
    """Where the text of each string scalar starts, and for block scalars (``|``, ``>``) the
    indentation that every one of its lines carries in the file (None for inline scalars)."""

    def text_location(self, path: JsonPath, line: int, column: int) -> Location:
        """The file location of (``line``, ``column``), 1-based, inside the string at ``path``.

        Used to place positions found by a parser of embedded text (a DSL block) in the file.
        """
        origin, indent = self.text_origins.get(tuple(path), (self.locate(path), None))
        if indent is None:
            return origin.shifted(line, column)
        return Location(origin.file, origin.line + line - 1, indent + column)

    def locate(self, path: JsonPath, *, key: bool = False) -> Location:
        """Location of the node at ``path`` (its key if ``key``), else of its nearest ancestor."""
        path = tuple(path)
        if key and path in self.key_locations:
            return self.key_locations[path]
        while path not in self.locations and path:
            path = path[:-1]
        return self.locations.get(path, Location(self.path, 1, 1))

    def source_line(self, location: Location) -> str | None:
        """The text of the line at ``location``, for caret context in messages."""
        lines = self.lines.get(location.file)
        if lines and 1 <= location.line <= len(lines):
            return lines[location.line - 1]
        return None

    def diagnostic(self, path: JsonPath, code: str, message: str, *, key: bool = False,
                   severity: str = "error") -> Diagnostic:
        """A diagnostic placed at the node at ``path``."""
        return Diagnostic(self.locate(path, key=key), code, message, severity)


def _loc(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


class _Builder:
    """Turns a composed YAML node tree into data, recording locations and problems."""

    def __init__(self, file: str, text: str) -> None:
        self.file = file
        self.locations: dict[JsonPath, Location] = {}
        self.key_locations: dict[JsonPath, Location] = {}
        self.problems: list[Diagnostic] = []
        self.text_origins: dict[JsonPath, tuple[Location, int | None]] = {}
        self._scalars = yaml.SafeLoader("")
        self._lines = text.splitlines()

    def build(self, node: yaml.Node, path: JsonPath) -> Any:
        self.locations[path] = _loc(self.file, node)
        if node.tag not in _SAFE_TAGS:
            self.problems.append(Diagnostic(
                _loc(self.file, node), "E002",
                f"YAML tag '{node.tag}' is not allowed: configs may only use plain mappings, "
                "lists, strings, numbers, booleans and null"))
            return None
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        value = self._scalars.construct_object(node)
        if isinstance(value, str):
            self.text_origins[path] = self._text_origin(node)
        return value

    def _text_origin(self, node: yaml.ScalarNode) -> tuple[Location, int | None]:
        """Where a string's text starts; for block scalars, also the indentation of its lines."""
        start = _loc(self.file, node)
        if node.style not in ("|", ">"):
            quoted = 1 if node.style in ("'", '"') else 0
            return Location(self.file, start.line, start.column + quoted), None
        for number in range(start.line, len(self._lines)):  # lines after the indicator
            text = self._lines[number]
            if text.strip():
                return Location(self.file, number + 1, 1), len(text) - len(text.lstrip(" "))
        return Location(self.file, start.line + 1, 1), 0

    def _mapping(self, node: yaml.MappingNode, path: JsonPath) -> dict[str, Any]:
        result: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                self.problems.append(Diagnostic(
                    _loc(self.file, key_node), "E003",
                    "YAML merge keys ('<<') are not supported: use 'include' to share content"))
                continue
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag not in _SAFE_TAGS:
                self.problems.append(Diagnostic(
                    _loc(self.file, key_node), "E003", "mapping keys must be plain scalars"))
                continue
            key = str(self._scalars.construct_object(key_node))
            if key in result:
                first = self.key_locations[(*path, key)]
                self.problems.append(Diagnostic(
                    _loc(self.file, key_node), "E004",
                    f"duplicate key '{key}' (first given at line {first.line})"))
                continue
            self.key_locations[(*path, key)] = _loc(self.file, key_node)
            result[key] = self.build(value_node, (*path, key))
        return result


def read_text(path: str | Path) -> str:
    """Read a config file as UTF-8, refusing oversized or unreadable files with our error."""
    path = Path(path)
    where = Location(str(path), 1, 1)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise ConfigError([Diagnostic(where, "E001", f"cannot read file: {exc.strerror}")]) from None
    if size > MAX_FILE_BYTES:
        raise ConfigError([Diagnostic(where, "E001",
                                      f"file is {size} bytes; config files are limited to "
                                      f"{MAX_FILE_BYTES} bytes")])
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([Diagnostic(where, "E001",
                                      f"file is not UTF-8 text (byte {exc.start})")]) from None
    except OSError as exc:
        raise ConfigError([Diagnostic(where, "E001", f"cannot read file: {exc.strerror}")]) from None


def parse_yaml(text: str, file: str) -> Document:
    """Parse one YAML document from ``text``; raise ConfigError on syntax or tag problems."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file, 1, 1)
        lines = text.splitlines()
        context = lines[where.line - 1] if 0 < where.line <= len(lines) else None
        raise ConfigError([Diagnostic(where, "E001", f"invalid YAML: {exc.problem}",
                                      context=context)]) from None
    except yaml.YAMLError as exc:  # e.g. a second document in the stream
        raise ConfigError([Diagnostic(Location(file, 1, 1), "E001", f"invalid YAML: {exc}")]) from None
    builder = _Builder(file, text)
    data = builder.build(node, ()) if node is not None else None
    if builder.problems:
        raise ConfigError(builder.problems)
    return Document(file, data, builder.locations, builder.key_locations,
                    {file: text.splitlines()}, builder.text_origins)


def load_document(path: str | Path, *, allow_outside: bool = False,
                  _seen: tuple[Path, ...] = ()) -> Document:
    """Load ``path`` and every document it ``include``s, merged (the includer wins).

    Includes are resolved relative to the including file and may not leave the top document's
    directory unless ``allow_outside``; include cycles are reported.
    """
    path = Path(path)
    document = parse_yaml(read_text(path), str(path))
    data = document.data
    if not isinstance(data, dict) or "include" not in data:
        return document
    includes = data["include"]
    if not isinstance(includes, list) or not all(isinstance(i, str) for i in includes):
        raise ConfigError([document.diagnostic(("include",), "E101",
                                               "'include' must be a list of file paths")])
    root = _seen[0].parent if _seen else path.resolve().parent
    merged = Document(document.path, {}, {}, {}, {}, {})
    problems: list[Diagnostic] = []
    for index, name in enumerate(includes):
        target = (path.parent / name).resolve()
        where = ("include", index)
        if not allow_outside and not target.is_relative_to(root):
            problems.append(document.diagnostic(where, "E102",
                                                f"include '{name}' leaves the directory {root}"))
        elif target in (*_seen, path.resolve()):
            problems.append(document.diagnostic(where, "E103", f"include cycle through '{name}'"))
        elif not target.is_file():
            problems.append(document.diagnostic(where, "E104", f"included file '{name}' not found"))
        else:
            try:
                _merge_into(merged, load_document(target, allow_outside=allow_outside,
                                                  _seen=(*_seen, path.resolve())))
            except ConfigError as exc:
                problems.extend(exc.diagnostics)
    if problems:
        raise ConfigError(problems)
    without_include = {k: v for k, v in data.items() if k != "include"}
    _merge_into(merged, Document(document.path, without_include, document.locations,
                                 document.key_locations, document.lines, document.text_origins))
    merged.path = document.path
    return merged


def _merge_into(target: Document, source: Document) -> None:
    """Deep-merge ``source`` into ``target`` (source wins), carrying locations along."""
    target.data = _merge_value(target.data, source.data, (), target, source)
    target.lines.update(source.lines)


def _merge_value(old: Any, new: Any, path: JsonPath, target: Document, source: Document) -> Any:
    if isinstance(old, dict) and isinstance(new, dict):
        result = dict(old)
        for key, value in new.items():
            result[key] = _merge_value(old.get(key), value, (*path, key), target, source)
        target.locations.setdefault(path, source.locations.get(path, Location(source.path, 1, 1)))
        return result
    for table_name in ("locations", "key_locations", "text_origins"):
        table = getattr(target, table_name)
        for stale in [p for p in table if p[:len(path)] == path and len(p) > len(path)]:
            del table[stale]
        for p, loc in getattr(source, table_name).items():
            if p[:len(path)] == path:
                table[p] = loc
    return new
