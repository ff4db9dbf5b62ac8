"""Load YAML documents safely, keeping the source position of every node.

PyYAML's composer gives nodes with marks; we construct plain Python data from them ourselves so
that (1) every value and every mapping key keeps its ``Location``, (2) only the YAML core
schema's tags are accepted (``!!python/object`` and friends are refused with our error, never
constructed), (3) duplicate keys are reported instead of silently overwritten, (4) keys are
names, read as their text, and only ``true``/``false`` are booleans, as YAML 1.2's core schema
reads them (YAML 1.1 would make a term ``off`` the boolean False), and (5) a value its tag
cannot make (``!!int abc``), an integer too long to read or beyond the largest float is a
located E006, not a traceback.

Documents may ``include:`` other documents of the same kind; the includer's values override the
included ones by deep merge (mappings merged key by key, everything else replaced).  Each value
keeps the location of the file it came from.
"""

from __future__ import annotations

import os
import re
import stat
import sys
from collections.abc import Callable, Hashable, Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from ..errors import ConfigError, Diagnostic, Location
from ..limits import MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES
from .file_reads import READS, FileRead

JsonPath = tuple[str | int, ...]
T = TypeVar("T")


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


class _Loader(yaml.SafeLoader):
    """The safe loader, reading booleans and numbers as YAML 1.2's core schema does (and
    editors checking a config against its JSON Schema): ``1e-9`` and ``2.5E3`` are floats,
    where YAML 1.1 asks for a dot and a signed exponent (``1.0e-9``, ``2.5E+3``) and reads
    them as text; see the resolvers below for the rest."""


class _FastLoader(getattr(yaml, "CSafeLoader", _Loader)):  # type: ignore[misc]
    """:class:`_Loader` on libyaml's C parser where PyYAML was built with it (else the same as
    :class:`_Loader`): 20 times faster to compose; only documents it composes without error are
    taken from it (:func:`_compose`)."""


_BOOL, _INT, _FLOAT = (f"tag:yaml.org,2002:{kind}" for kind in ("bool", "int", "float"))
for _loader in (_Loader, _FastLoader):
    # YAML 1.2's core schema for booleans and numbers.  YAML 1.1 also reads yes, no, on, off,
    # y, n as booleans, so a term or value named `off` would become False; 1:30 as the
    # sexagesimal 90, 010 as the octal 8, and 1_000 as 1000: here they stay text (a field
    # then says it wants a boolean or a number) and 010 is ten.
    _loader.yaml_implicit_resolvers = {
        first: [(tag, pattern) for tag, pattern in resolvers if tag not in (_BOOL, _INT, _FLOAT)]
        for first, resolvers in _loader.yaml_implicit_resolvers.items()}
    _loader.add_implicit_resolver(_BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                  list("tTfF"))
    _loader.add_implicit_resolver(_INT, re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"),
                                  list("-+0123456789"))
    _loader.add_implicit_resolver(
        _FLOAT, re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                           r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
        list("-+.0123456789"))


def _core_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int:
    """An integer as YAML 1.2's core schema reads it: decimal (leading zeros too), ``0o`` octal
    or ``0x`` hexadecimal."""
    text = str(loader.construct_scalar(node))
    base = {"0o": 8, "0x": 16}.get(text[:2], 10)
    return int(text[2:] if base != 10 else text, base)


_Loader.add_constructor(_INT, _core_int)


def _tag_problem(node: yaml.Node, implicit: bool) -> str:
    """Why a node with a tag outside the core schema is refused: an explicit tag
    (``!!python/object``...), or (``implicit``) a plain scalar YAML 1.1 reads as something
    else, such as a date."""
    if implicit:
        kind = node.tag.rsplit(":", 1)[-1]
        return (f"the plain value '{node.value}' reads as a YAML {kind}, which configs do not "
                "use: quote it to mean the text")
    return (f"YAML tag '{node.tag}' is not allowed: configs may only use plain mappings, "
            "lists, strings, numbers, booleans and null")


_SURROGATE = re.compile("[\ud800-\udfff]")
"""A code point of the UTF-16 surrogate range, which a YAML escape can give but UTF-8 refuses."""


def _shown(node: yaml.Node) -> str:
    """A scalar's text as a message quotes it: a long one cut in the middle, its size said."""
    text = str(node.value)
    return text if len(text) <= 40 else f"{text[:20]}...{text[-10:]} ({len(text):,} characters)"


def _unreadable(node: yaml.Node, problem: Exception) -> str:
    """Why a scalar could not be made a value: a tag it does not fit (``!!int abc``,
    ``!!bool maybe``) or an integer too long for Python to read (``problem`` says which)."""
    kind = node.tag.rsplit(":", 1)[-1]
    if kind == "int" and "digits" in str(problem):
        return (f"the integer '{_shown(node)}' is too long to read: write a number of at most "
                "4,300 digits")
    wanted = {"int": "an integer", "float": "a number", "bool": "true or false"}.get(kind, kind)
    return f"the value '{_shown(node)}' is not a YAML {kind}: write {wanted}, or drop the tag"


def _loc(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


class _Builder:
    """Turns a composed YAML node tree into data, recording locations and problems."""

    def __init__(self, file: str, lines: list[str]) -> None:
        self.file = file
        self.locations: dict[JsonPath, Location] = {}
        self.key_locations: dict[JsonPath, Location] = {}
        self.problems: list[Diagnostic] = []
        self.text_origins: dict[JsonPath, tuple[Location, int | None]] = {}
        self._scalars = _Loader("")
        self._lines = lines

    def build(self, node: yaml.Node, path: JsonPath) -> Any:
        self.locations[path] = _loc(self.file, node)
        if node.tag not in _SAFE_TAGS:
            self._refuse(node)
            return None
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        try:
            value = self._scalars.construct_object(node)
        except (ValueError, KeyError) as problem:
            self.problems.append(Diagnostic(_loc(self.file, node), "E006",
                                            _unreadable(node, problem)))
            return None
        if isinstance(value, int) and not isinstance(value, bool) \
                and abs(value) > sys.float_info.max:   # every number ends up a float
            self.problems.append(Diagnostic(
                _loc(self.file, node), "E006", f"the integer '{_shown(node)}' is beyond the "
                f"largest number a config can hold ({sys.float_info.max:.3g})"))
            return None
        if isinstance(value, str) and isinstance(node, yaml.ScalarNode):
            if self._surrogate(node, value):
                return None
            self.text_origins[path] = self._text_origin(node)
        return value

    def _surrogate(self, node: yaml.Node, text: str) -> bool:
        """Report a text holding an unpaired surrogate (from a YAML escape): no UTF-8 file,
        output or export can hold one, so it would fail later, wherever the text is written."""
        found = _SURROGATE.search(text)
        if found is not None:
            escaped = text.encode("utf-8", "backslashreplace").decode("utf-8")
            shown = escaped if len(escaped) <= 40 else f"{escaped[:20]}...{escaped[-10:]}"
            self.problems.append(Diagnostic(
                _loc(self.file, node), "E006", f"the text '{shown}' holds an unpaired "
                f"surrogate (U+{ord(found.group()):04X}), which UTF-8 cannot encode: write the "
                "character itself, or a \\U escape of its code point"))
        return found is not None

    def _refuse(self, node: yaml.Node) -> None:
        """Report a node whose tag is outside the core schema (once, if aliased)."""
        mark = node.start_mark
        line = self._lines[mark.line] if mark.line < len(self._lines) else ""
        implicit = isinstance(node, yaml.ScalarNode) and line[mark.column:][:1] != "!" \
            and node.tag == self._scalars.resolve(  # type: ignore[no-untyped-call]
                yaml.ScalarNode, node.value, (True, False))
        problem = Diagnostic(_loc(self.file, node), "E002", _tag_problem(node, implicit))
        if problem not in self.problems:
            self.problems.append(problem)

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
            key = key_node.value   # a key is a name: its text, as YAML 1.2 reads it
            if self._surrogate(key_node, key):
                continue
            if key in result:
                first = self.key_locations[(*path, key)]
                self.problems.append(Diagnostic(
                    _loc(self.file, key_node), "E004",
                    f"duplicate key '{key}' (first given at line {first.line})"))
                continue
            self.key_locations[(*path, key)] = _loc(self.file, key_node)
            result[key] = self.build(value_node, (*path, key))
        return result


@contextmanager
def recorded_reads() -> Iterator[list[FileRead]]:
    """Within it, a :func:`session` of its own (so no file is taken from an outer one unread)
    in which every file :func:`read_text` reads is listed: what a load was made of, for a
    cache of its result to check.  Not under :func:`overlaid`: an overlay is not a file."""
    if _OVERLAYS.get():
        raise RuntimeError("recorded_reads() under overlaid(): the overlay is not a file")
    reads: list[FileRead] = []
    listing, fresh = READS.set(reads), _SESSION.set({})
    try:
        yield reads
    finally:
        _SESSION.reset(fresh)
        READS.reset(listing)


def read_text(path: str | Path) -> str:
    """Read a config file as UTF-8, refusing oversized, unreadable or special files (devices,
    pipes: they could block or never end) with our error."""
    path = Path(path)
    where = Location(str(path), 1, 1)
    try:
        status = path.stat()
    except OSError as exc:
        raise ConfigError([Diagnostic(where, "E001",
                                      f"cannot read file: {exc.strerror}")]) from None
    size = status.st_size
    if not (stat.S_ISREG(status.st_mode) or stat.S_ISDIR(status.st_mode)):  # dirs: OSError below
        raise ConfigError([Diagnostic(where, "E001", "not a regular file (a device, pipe or "
                                      "socket); configs are read from plain files")])
    if size > MAX_FILE_BYTES:
        raise ConfigError([Diagnostic(where, "E001",
                                      f"file is {size} bytes; config files are limited to "
                                      f"{MAX_FILE_BYTES} bytes")])
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError([Diagnostic(where, "E001",
                                      f"cannot read file: {exc.strerror}")]) from None
    reads = READS.get()
    if reads is not None:
        reads.append(FileRead.of(path, data))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        where = Location(str(path), data.count(b"\n", 0, exc.start) + 1, exc.start - line_start + 1)
        raise ConfigError([Diagnostic(where, "E001",
                                      f"file is not UTF-8 text (byte {exc.start})")]) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")  # as text mode reads newlines


def parse_yaml(text: str, file: str) -> Document:
    """Parse one YAML document from ``text``; raise ConfigError on syntax or tag problems, and
    on documents too deep or too large (:data:`MAX_DEPTH`, :data:`MAX_NODES`) before composing
    them."""
    lines = text.splitlines()
    try:
        node = _compose(text, file)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = _syntax_problem(exc)
        line, column, problem = _indentation_problem(lines, exc) or (line, column, problem)
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow, anywhere
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - text.rfind("\n", 0, exc.position)
        problem = f"unacceptable character #x{exc.character:04x}: {exc.reason}"
    else:
        problem = ""
    if problem:
        context = lines[line - 1] if 0 < line <= len(lines) else None
        raise ConfigError([Diagnostic(Location(file, line, column), "E001",
                                      f"invalid YAML: {problem}", context=context)])
    builder = _Builder(file, lines)
    data = builder.build(node, ()) if node is not None else None
    if builder.problems:
        raise ConfigError(builder.problems)
    return Document(file, data, builder.locations, builder.key_locations,
                    {file: lines}, builder.text_origins)


def _compose(text: str, file: str) -> yaml.Node | None:
    """The node tree of ``text``, its size checked first (:func:`_check_size`).  The C parser
    tries first; a document it refuses is parsed again by PyYAML's own (checking the size as
    it composes), whose messages (and acceptance) are the ones reported, so the C parser
    changes only the speed."""
    try:
        yaml.reader.Reader(text)  # PyYAML's check for characters YAML does not allow
        _check_size(yaml.parse(text, Loader=_FastLoader), file)
        return yaml.compose(text, Loader=_FastLoader)
    except yaml.YAMLError:
        pass
    loader = _CheckedLoader(text, file)
    try:
        return loader.get_single_node()
    finally:
        loader.dispose()


class _CheckedLoader(_Loader):
    """:class:`_Loader` checking the document's size as it composes (:class:`_NodeCounter`),
    so that PyYAML's own parser, 20 times slower than libyaml's, reads the text once."""

    def __init__(self, text: str, file: str) -> None:
        super().__init__(text)
        self._counter = _NodeCounter(file)

    def get_event(self) -> yaml.Event:
        event: yaml.Event = super().get_event()  # type: ignore[no-untyped-call]
        self._counter.check(event)
        return event


def _syntax_problem(exc: yaml.MarkedYAMLError) -> str:
    """PyYAML's problem, and where the construct it was found in starts: an unclosed quote or
    bracket is only noticed where the next one starts, or at the end of the file."""
    start = exc.context_mark
    if not exc.context or start is None:
        return str(exc.problem)
    at = f"line {start.line + 1}, column {start.column + 1}"
    for prefix in ("while scanning ", "while parsing "):
        if exc.context.startswith(prefix):
            return f"{exc.problem} (in {exc.context.removeprefix(prefix)} that starts at {at})"
    return f"{exc.context} ({at}), {exc.problem}"


_INDENTATION_PROBLEMS = ("mapping values are not allowed here", "could not find expected ':'",
                         "expected <block end>")
_BLOCK_HEADER = re.compile(r"^( *)(?:- )?([^#\s][^#]*?):\s*[|>][-+0-9]*\s*(?:#.*)?$")


def _indent(text: str) -> int:
    return len(text) - len(text.lstrip(" "))


def _indentation_problem(lines: list[str], exc: yaml.MarkedYAMLError
                         ) -> tuple[int, int, str] | None:
    """Our words for PyYAML's indentation refusals, at the line that causes them: a line that
    left a ``key: |`` block, one indented deeper than the line above (whose value is given),
    or one that lines up with no key above it.  None when it is none of these."""
    if not str(exc.problem).startswith(_INDENTATION_PROBLEMS) or exc.problem_mark is None:
        return None
    keyed = exc.problem == "could not find expected ':'" and exc.context_mark is not None
    number = (exc.context_mark if keyed else exc.problem_mark).line   # type: ignore[union-attr]
    if number >= len(lines):
        return None
    indent = _indent(lines[number])
    above = [i for i in range(number) if lines[i].strip() and not lines[i].lstrip().startswith("#")]
    if not above:
        return None
    block = _enclosing_block(lines, above, indent, at_key=keyed)
    if block is not None:
        header, key, content = block
        return (number + 1, indent + 1,
                f"this line left the `{key}: |` block of line {header + 1}: it is indented "
                f"{indent} spaces, the block's lines {content}; indent it as the block's "
                "first line")
    if keyed:
        return (number + 1, indent + 1,
                "this line stands where a key is expected but has no ':' after it: write "
                "`key: value`, or indent it under the value it continues")
    previous = lines[above[-1]]
    if indent > _indent(previous) and not previous.rstrip().endswith(":") \
            and ": " in previous and not previous.lstrip().startswith("- "):
        return (number + 1, indent + 1,
                f"this line is indented deeper ({indent} spaces) than the line above "
                f"({_indent(previous)}), whose value is given there: the keys of one mapping "
                "start in the same column, and a nested mapping goes under a key ending in ':'")
    levels = sorted({_indent(lines[i]) for i in above})
    if indent not in levels and indent < _indent(previous):
        return (number + 1, indent + 1,
                f"this line is indented {indent} spaces, in line with no key above it (they "
                f"start at {', '.join(map(str, levels))} spaces): line it up with the keys of "
                "its mapping")
    return None


def _enclosing_block(lines: list[str], above: list[int], indent: int, *, at_key: bool
                     ) -> tuple[int, str, int] | None:
    """The ``key: |`` block the lines just above belong to, if this line (``indent`` spaces)
    is indented less than its lines and more than its key (or, ``at_key``: a line with no ':'
    in line with the key, which YAML read as a key): (header line, key, content indent)."""
    for k in range(len(above) - 1, -1, -1):   # upwards, each line looked at once
        header = above[k]
        match = _BLOCK_HEADER.match(lines[header])
        if match and k + 1 < len(above):
            content = _indent(lines[above[k + 1]])
            if len(match.group(1)) < indent < content or (
                    at_key and len(match.group(1)) == indent):
                return header, match.group(2), content
            return None
        if _indent(lines[header]) <= indent:
            return None
    return None


def _check_size(events: Iterable[yaml.Event], file: str) -> None:
    """Refuse, from the parser's events and before anything is built, a document too deep,
    too large or with a cycle (:meth:`_NodeCounter.check`)."""
    counter = _NodeCounter(file)
    for event in events:
        counter.check(event)


class _NodeCounter:
    """Counts the nodes a stream of parser events builds, each alias as what it repeats."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.count = 0
        self.sizes: dict[str, int] = {}  # anchor -> nodes it stands for
        self.opened: list[tuple[str | None, int]] = []  # open collections: anchor, count then

    def check(self, event: yaml.Event) -> None:
        """Count ``event``; raise ConfigError (E005) once the document is nested deeper than
        MAX_DEPTH, expands to more than MAX_NODES nodes or has an alias inside its own anchor
        (a cycle).  Undefined aliases are left to the composer, which reports them."""
        problem = self.add(event)
        if problem is None and self.count > MAX_NODES:
            problem = (f"the document has more than {MAX_NODES} nodes (counting what each "
                       "alias repeats); configs are limited to that many")
        if problem:
            mark = event.start_mark  # the parser marks every event it makes
            line, column = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
            raise ConfigError([Diagnostic(Location(self.file, line, column), "E005", problem)])

    def add(self, event: yaml.Event) -> str | None:
        """Count ``event``; what is wrong with the document so far, if anything."""
        if isinstance(event, yaml.AliasEvent):
            self.count += self.sizes.get(event.anchor, 1) if event.anchor else 1
            if any(anchor == event.anchor for anchor, _ in self.opened):
                return f"alias '*{event.anchor}' refers to a node that contains it (a cycle)"
        elif isinstance(event, yaml.ScalarEvent):
            self.count += 1
            if event.anchor:
                self.sizes[event.anchor] = 1
        elif isinstance(event, yaml.CollectionStartEvent):
            self.opened.append((event.anchor, self.count))
            self.count += 1
            if len(self.opened) > MAX_DEPTH:
                return f"lists and mappings are nested more than {MAX_DEPTH} levels deep"
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, start = self.opened.pop()
            if anchor:
                self.sizes[anchor] = self.count - start
        return None


def resolved(path: Path) -> Path | None:
    """``path`` with symlinks resolved, or None if that fails (a symlink loop)."""
    try:
        return path.resolve()
    except (OSError, RuntimeError):  # RuntimeError: Python < 3.13 on a symlink loop
        return None


def load_document(path: str | Path, *, allow_outside: bool = False,
                  _seen: tuple[Path, ...] = ()) -> Document:
    """Load ``path`` and every document it ``include``s, merged (the includer wins).

    Includes are resolved relative to the including file and may not leave the top document's
    directory unless ``allow_outside``; include cycles are reported.  Inside a :func:`session`
    each file's tree is loaded once (the navigator's ruleset reaches avoidance.yaml through
    six includes, and ``validate`` loads it again for every ruleset that includes it).
    """
    document = _load_tree(Path(path), allow_outside, _seen)[0]
    overlay = None if _seen else (_OVERLAYS.get() or {}).get(resolved(Path(path)) or Path(path))
    if overlay is None:
        return document
    merged = Document(document.path, {}, {}, {}, {}, {})
    _merge_into(merged, document)
    _merge_into(merged, overlay)
    merged.path = document.path
    return merged


_OVERLAYS: ContextVar[dict[Path, Document] | None] = ContextVar("fuzzyengine_overlays",
                                                                default=None)


@contextmanager
def overlaid(path: str | Path, overlay: Document) -> Iterator[None]:
    """Within it, loading the document at ``path`` gives it with ``overlay`` deep-merged over
    it (as if ``path`` were included by a file holding ``overlay``), each overlaid value located
    where ``overlay`` has it.  A sweep's variant is a ruleset with some values replaced; a
    file written for it elsewhere could not include the ruleset (includes stay in their
    folder), and one written beside it would change the user's folder."""
    key = resolved(Path(path)) or Path(path)
    token = _OVERLAYS.set({**(_OVERLAYS.get() or {}), key: overlay})
    try:
        yield
    finally:
        _OVERLAYS.reset(token)


def subdocument(document: Document, path: JsonPath) -> Document:
    """The node at ``path`` of ``document`` as a document of its own, every location kept
    (so a diagnostic about one of its values points into ``document``'s file)."""
    node: Any = document.data
    for part in path:
        node = node[part]
    cut = len(path)

    def under(table: dict[JsonPath, Any]) -> dict[JsonPath, Any]:
        return {p[cut:]: v for p, v in table.items() if p[:cut] == path}

    return Document(document.path, node, under(document.locations),
                    under(document.key_locations), dict(document.lines),
                    under(document.text_origins))


_SESSION: ContextVar[dict[Hashable, Any] | None] = ContextVar("fuzzyengine_session", default=None)


@contextmanager
def session() -> Iterator[None]:
    """Within it, the files read are taken not to change: :func:`load_document` loads each
    one once, and :func:`memoized` results are kept, until the outermost session ends.  The
    documents it returns are shared, so they must not be modified (nothing does)."""
    token = _SESSION.set({}) if _SESSION.get() is None else None
    try:
        yield
    finally:
        if token is not None:
            _SESSION.reset(token)


class Same:
    """A key part that is its object by identity (a Document is mutable, so unhashable); the
    key keeps the object alive, so its ``id`` is not reused while the key is kept."""

    __slots__ = ("thing",)

    def __init__(self, thing: object) -> None:
        self.thing = thing

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Same) and other.thing is self.thing

    def __hash__(self) -> int:
        return id(self.thing)


def memoized(key: Hashable, compute: Callable[[], T]) -> T:
    """``compute()``, once per ``key`` inside a :func:`session` (every time outside one).  A
    key naming a document holds ``Same(document)``; callers must not modify the result (give
    them a copy)."""
    memo = _SESSION.get()
    if memo is None:
        return compute()
    if key not in memo:
        memo[key] = compute()
    result: T = memo[key]
    return result


def _load_tree(path: Path, allow_outside: bool, seen: tuple[Path, ...]
               ) -> tuple[Document, frozenset[Path]]:
    """The document at ``path`` with its includes merged, and every file it was made of.  In
    a session, a tree loaded before is used again unless one of its files is in ``seen`` (an
    include cycle, reported by loading it afresh); failures are not kept."""
    memo = _SESSION.get()
    if memo is None:
        return _read_tree(path, allow_outside, seen)
    root = seen[0].parent if seen else None
    key = ("document", str(path), resolved(path), allow_outside, root)  # str: the file names
    # in its locations are as given
    found: tuple[Document, frozenset[Path]] | None = memo.get(key)
    if found is None or not found[1].isdisjoint(seen):
        found = memo[key] = _read_tree(path, allow_outside, seen)
    return found


def parse_file(path: Path) -> Document:
    """The document of the file at ``path``, without its includes; inside a :func:`session`
    each file is read and parsed once, its failure kept too (``validate`` reads every file's
    includes before it loads them, and a 16 MiB file takes seconds to parse)."""
    def parse() -> Document | ConfigError:
        try:
            return parse_yaml(read_text(path), str(path))
        except ConfigError as exc:
            return exc

    found = memoized(("parsed", str(path), resolved(path)), parse)
    if isinstance(found, ConfigError):
        raise ConfigError(found.diagnostics)
    return found


def _read_tree(path: Path, allow_outside: bool, seen: tuple[Path, ...]
               ) -> tuple[Document, frozenset[Path]]:
    document = parse_file(path)
    files = {resolved(path) or path}
    data = document.data
    if not isinstance(data, dict) or "include" not in data:
        return document, frozenset(files)
    includes = data["include"]
    if not isinstance(includes, list) or not all(isinstance(i, str) for i in includes):
        raise ConfigError([document.diagnostic(("include",), "E101",
                                               "'include' must be a list of file paths")])
    root = seen[0].parent if seen else path.resolve().parent
    merged = Document(document.path, {}, {}, {}, {}, {})
    problems: list[Diagnostic] = []
    seen = (*seen, path.resolve())
    for index, name in enumerate(includes):
        target = resolved(path.parent / name)
        problem = _include_problem(name, target, None if allow_outside else root, seen)
        if problem is not None:
            problems.append(document.diagnostic(("include", index), *problem))
            continue
        assert target is not None  # one that does not resolve is a problem above
        try:  # loaded by the path as written, so that its messages name it so (not absolute)
            included, its_files = _load_tree(Path(os.path.normpath(path.parent / name)),
                                             allow_outside, seen)
        except ConfigError as exc:
            problems.extend(exc.diagnostics)
            continue
        _merge_into(merged, included)
        files |= its_files
    if problems:
        raise ConfigError(problems)
    without_include = {k: v for k, v in data.items() if k != "include"}
    _merge_into(merged, Document(document.path, without_include, document.locations,
                                 document.key_locations, document.lines, document.text_origins))
    merged.path = document.path
    return merged, frozenset(files)


def _include_problem(name: str, target: Path | None, root: Path | None,
                     seen: tuple[Path, ...]) -> tuple[str, str] | None:
    """(code, message) if the include ``name`` (resolved: ``target``) cannot be loaded: a
    symlink loop, outside ``root`` (None: anywhere allowed), a cycle through ``seen``, not a
    file."""
    if target is None:
        return "E104", f"included file '{name}' is a symlink loop"
    if root is not None and not target.is_relative_to(root):
        return "E102", f"include '{name}' leaves the directory {root}"
    if target in seen:
        return "E103", f"include cycle through '{name}'"
    if target.is_dir():
        return "E104", f"included file '{name}' is a folder"
    if not target.is_file():
        return "E104", f"included file '{name}' not found"
    return None


def _merge_into(target: Document, source: Document) -> None:
    """Deep-merge ``source`` into ``target`` (source wins), carrying locations along: below each
    value ``source`` replaces, its locations replace ``target``'s."""
    replaced: set[JsonPath] = set()
    target.data = _merge_value(target.data, source.data, (), target, source, replaced)
    for table_name in ("locations", "key_locations", "text_origins"):
        table = getattr(target, table_name)
        for stale in [p for p in table if any(p[:k] in replaced for k in range(len(p)))]:
            del table[stale]
        table.update((p, loc) for p, loc in getattr(source, table_name).items()
                     if any(p[:k] in replaced for k in range(len(p) + 1)))
    target.lines.update(source.lines)


def _merge_value(old: Any, new: Any, path: JsonPath, target: Document, source: Document,
                 replaced: set[JsonPath]) -> Any:
    """``new`` merged over ``old``, adding to ``replaced`` the paths where ``new`` replaces."""
    if isinstance(old, dict) and isinstance(new, dict):
        result = dict(old)
        for key, value in new.items():
            result[key] = _merge_value(old.get(key), value, (*path, key), target, source,
                                       replaced)
        target.locations.setdefault(path, source.locations.get(path, Location(source.path, 1, 1)))
        return result
    replaced.add(path)
    return new
